"""Markdown tables of the paper's studies from `superlub dem` results directories.

    .venv/bin/python -m continuum.studies.paper out/paper
    .venv/bin/python -m continuum.studies.paper out/paper out/paper_halfspace

reads out/paper/<study>/results.json for the scenes of scenes/paper/ and prints the
numbers docs/dem.md quotes: F_trans per P_crit, F_trans(R) with its fitted exponent,
COF against E at 4 N, N and COF against K_z, COF against F_N per height scatter with
the spread over seeds. With two directories (tethered, half-space) it prints both
reductions side by side: F_trans, N, P_max and COF (docs/halfspace.md).
"""
import json
import sys
from pathlib import Path

import numpy as np


def _load(d, name):
    """results.json of a study with its failed points (``error``) moved to r["errors"]."""
    f = Path(d) / name / "results.json"
    if not f.exists():
        return None
    r = json.loads(f.read_text())
    r["errors"] = [p["error"] for p in r["points"] + r["f_trans"] if "error" in p]
    r["points"] = [p for p in r["points"] if "error" not in p]
    return r


def _failures(*results):
    return [f"FAILED: {e}" for r in results for e in r["errors"]]


def _fmt(v, f="{:.4g}"):
    return "none" if v is None else f.format(v)


def p_crit(r):
    rows = ["| P_crit [GPa] | F_trans [N] |", "|---|---|"]
    rows += [f"| {ft['params']['coating.p_crit'] / 1e9:g} | {_fmt(ft['value'])} |" for ft in r["f_trans"]]
    return rows


def bump_radius(r):
    rows = ["| R [um] | F_trans [N] |", "|---|---|"]
    xs, ys = [], []
    for ft in r["f_trans"]:
        R = ft["params"]["pattern.bump_radius"]
        rows.append(f"| {R * 1e6:g} | {_fmt(ft['value'])} |")
        if ft["value"]:
            xs.append(R)
            ys.append(ft["value"])
    if len(xs) >= 2:
        slope = np.polyfit(np.log(xs), np.log(ys), 1)[0]
        rows.append(f"\nfitted exponent F_trans ∝ R^{slope:.2f} (closed forms: 3 in O, 4 in S)")
    return rows


def youngs_modulus(r):
    rows = ["| E [GPa] | COF at 4 N | N at 4 N | F_trans [N] |", "|---|---|---|---|"]
    ft = {f["params"]["material.youngs_modulus"]: f["value"] for f in r["f_trans"]}
    for p in r["points"]:
        if abs(p["normal_load"] - 4.0) < 1e-9:
            e = p["params"]["material.youngs_modulus"]
            rows.append(f"| {e / 1e9:g} | {p['cof']:.4f} | {p['n_contacts']:.0f} | {_fmt(ft[e])} |")
    return rows


def k_z(r):
    loads = sorted({p["normal_load"] for p in r["points"]})
    head = " | ".join(f"N, COF at {f:g} N" for f in loads)
    rows = [f"| K_z [N/m] | {head} |", "|---|" + "---|" * len(loads)]
    by = {}
    for p in r["points"]:
        by.setdefault(p["params"]["tethers.k_z"], {})[p["normal_load"]] = p
    for kz, pts in sorted(by.items()):
        cells = " | ".join(f"{pts[f]['n_contacts']:.0f}, {pts[f]['cof']:.4f}" for f in loads)
        rows.append(f"| {kz:g} | {cells} |")
    return rows


def height_scatter(r):
    loads = sorted({p["normal_load"] for p in r["points"]})
    dzs = sorted({p["params"]["pattern.height_scatter"] for p in r["points"]})
    rows = ["| F_N [N] | " + " | ".join(f"Dz = {dz * 1e9:g} nm" for dz in dzs) + " |",
            "|---|" + "---|" * len(dzs)]
    for f in loads:
        cells = []
        for dz in dzs:
            c = [p["cof"] for p in r["points"]
                 if p["normal_load"] == f and p["params"]["pattern.height_scatter"] == dz]
            cells.append(f"{np.mean(c):.4f} ± {np.std(c):.4f}")
        rows.append(f"| {f:g} | " + " | ".join(cells) + " |")
    ft = {}
    for x in r["f_trans"]:
        ft.setdefault(x["params"]["pattern.height_scatter"], []).append(x["value"])
    rows.append("\n| Dz [nm] | F_trans [N], mean ± std over the seeds that have one | seeds with none in range |"
                "\n|---|---|---|")
    for dz, v in sorted(ft.items()):
        have = [x for x in v if x is not None]
        stat = f"{np.mean(have):.4g} ± {np.std(have):.2g}" if have else "none"
        rows.append(f"| {dz * 1e9:g} | {stat} | {len(v) - len(have)} of {len(v)} |")
    return rows


STUDIES = {"p_crit": p_crit, "bump_radius": bump_radius, "youngs_modulus": youngs_modulus,
           "k_z": k_z, "height_scatter": height_scatter}


# --- two models side by side (docs/halfspace.md) ---------------------------------------
def _key(rec, drop=("pattern.seed",)):
    return tuple(sorted((k, v) for k, v in rec["params"].items() if k not in drop))


def _label(key):
    units = {"coating.p_crit": (1e9, "GPa"), "pattern.bump_radius": (1e-6, "um"),
             "material.youngs_modulus": (1e9, "GPa"), "pattern.height_scatter": (1e-9, "nm"),
             "tethers.k_z": (1.0, "N/m")}
    return ", ".join(f"{k.split('.')[-1]} {v / units.get(k, (1, ''))[0]:g} {units.get(k, (1, ''))[1]}".strip()
                     for k, v in key) or "-"


def _ratio(a, b):
    return "-" if a is None or b is None else f"{b / a:.2f}"


def compare_points(ra, rb, loads=None):
    """F_N, N, P_max and COF of both models for every swept combination (seeds averaged)."""
    rows = ["| case | F_N [N] | N tethered | N half-space | P_max tethered [GPa] | P_max half-space [GPa] "
            "| P_max ratio | COF tethered | COF half-space |", "|---|---|---|---|---|---|---|---|---|"]
    groups = {}
    for tag, r in (("a", ra), ("b", rb)):
        for p in r["points"]:
            if loads is None or any(abs(p["normal_load"] - f) < 1e-12 for f in loads):
                groups.setdefault((_key(p), p["normal_load"]), {}).setdefault(tag, []).append(p)
    for (key, f), d in sorted(groups.items()):
        if "a" not in d or "b" not in d:
            continue
        m = {t: {k: np.mean([p[k] for p in d[t]]) for k in ("n_contacts", "pmax_max", "cof")} for t in d}
        rows.append(f"| {_label(key)} | {f:g} | {m['a']['n_contacts']:.0f} | {m['b']['n_contacts']:.0f} | "
                    f"{m['a']['pmax_max'] / 1e9:.2f} | {m['b']['pmax_max'] / 1e9:.2f} | "
                    f"{m['b']['pmax_max'] / m['a']['pmax_max']:.3f} | {m['a']['cof']:.4f} | {m['b']['cof']:.4f} |")
    return rows


def compare_f_trans(ra, rb):
    """F_trans of both models per combination (seeds: mean of those with one)."""
    rows = ["| case | F_trans tethered [N] | F_trans half-space [N] | ratio |", "|---|---|---|---|"]
    vals = {}
    for tag, r in (("a", ra), ("b", rb)):
        for ft in r["f_trans"]:
            vals.setdefault(_key(ft), {}).setdefault(tag, []).append(ft["value"])
    for key, d in sorted(vals.items()):
        mean = {t: (float(np.mean([v for v in d[t] if v is not None]))
                    if any(v is not None for v in d.get(t, [])) else None) for t in ("a", "b")}
        nones = {t: sum(v is None for v in d.get(t, [])) for t in ("a", "b")}
        note = f" ({nones['a']}/{nones['b']} seeds none in range)" if any(nones.values()) else ""
        rows.append(f"| {_label(key)}{note} | {_fmt(mean['a'])} | {_fmt(mean['b'])} | "
                    f"{_ratio(mean['a'], mean['b'])} |")
    return rows


COMPARE_LOADS = {"p_crit": (1e-3, 1e-2, 0.1, 1.0, 5.0), "bump_radius": (1e-2, 1.0),
                 "youngs_modulus": (1e-2, 4.0), "k_z": None, "height_scatter": (1e-3, 1e-2, 0.1)}


def compare(root_a, root_b):
    """Markdown: every paper study through both reductions, side by side."""
    out = []
    for name in STUDIES:
        ra, rb = _load(root_a, name), _load(root_b, name)
        out.append(f"### {name}\n")
        if not (ra and rb):
            out.append("(missing results)\n")
            continue
        out += compare_f_trans(ra, rb) + [""] + compare_points(ra, rb, COMPARE_LOADS[name]) + [""]
        out += _failures(ra, rb)
    return "\n".join(out)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) == 2:                 # tethered results, half-space results
        print(compare(*argv))
        return
    root = argv[0] if argv else "out/paper"
    for name, fn in STUDIES.items():
        r = _load(root, name)
        print(f"### {name}\n")
        print("\n".join(fn(r) + _failures(r)) if r else
              f"(no results: run superlub dem scenes/paper/{name}.toml --out {root}/{name})")
        print()


if __name__ == "__main__":
    main()
