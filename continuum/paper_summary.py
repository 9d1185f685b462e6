"""Markdown tables of the paper's studies from `superlub dem` results directories.

    .venv/bin/python -m continuum.paper_summary out/paper

reads out/paper/<study>/results.json for the scenes of scenes/paper/ and prints the
numbers docs/dem.md quotes: F_trans per P_crit, F_trans(R) with its fitted exponent,
COF against E at 4 N, N and COF against K_z, COF against F_N per height scatter with
the spread over seeds.
"""
import json
import sys
from pathlib import Path

import numpy as np


def _load(d, name):
    f = Path(d) / name / "results.json"
    return json.loads(f.read_text()) if f.exists() else None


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


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    root = argv[0] if argv else "out/paper"
    for name, fn in STUDIES.items():
        r = _load(root, name)
        print(f"### {name}\n")
        print("\n".join(fn(r)) if r else f"(no results: run superlub dem scenes/paper/{name}.toml --out {root}/{name})")
        print()


if __name__ == "__main__":
    main()
