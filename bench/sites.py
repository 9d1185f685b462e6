"""The half-space reduction on listed sites against the hex lattice: prints a table, writes
bench/sites.json.

    .venv/bin/python bench/sites.py [--load 1.0] [--rounds 5]

One load point (8 slider positions, the paper's pattern otherwise) of the half-space reduction
on: the hex lattice; a file listing every hex site within 150 um (lattice = "sites", snapped to
the lattice: the same numbers, bit for bit); the same file without its centre bump (a vacancy);
the same sites shifted by (0.9, 0.3) um, on no lattice through the origin (the dense coupling,
influence.DenseInfluence). The cases alternate within each round, each load point solved by a
fresh solver (the kernel spectra are shared between solvers, as in a study), so the ratios
to the hex lattice are measured side by side; medians over the rounds. Every row records its
date, version and machine (continuum.results.recorded).
"""
import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# bench/continuum.py beside this file would shadow the continuum package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
from continuum.results import recorded  # noqa: E402
from continuum.scene import from_dict, load  # noqa: E402
from dem_ref.halfspace import HalfSpace  # noqa: E402
from dem_ref.lattice import lattice_sites  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
HALF = 150e-6          # the files' half-width: every region the 1 N point generates


def _scenes(tmp):
    """{case: (label, scene)} of the four cases (module doc)."""
    xy = lattice_sites(3e-6, 0.0, "hex", -HALF, HALF, -HALF, HALF)[1]
    out = {"hex": ("hex lattice", from_dict({}))}
    for case, label, pts in (("sites", "listed hex sites (snapped)", xy),
                             ("vacancy", "listed hex sites, centre vacancy", xy[np.hypot(*xy.T) > 1e-9]),
                             ("dense", "listed sites off any lattice (dense)", xy + [0.9e-6, 0.3e-6])):
        rows = [f"{x * 1e6:.9f}, {y * 1e6:.9f}" for x, y in pts]
        (tmp / f"{case}.csv").write_text("\n".join(["x [um], y [um]"] + rows) + "\n")
        (tmp / f"{case}.toml").write_text(f'[pattern]\nlattice = "sites"\nsites = "{case}.csv"\n')
        out[case] = (label, load(tmp / f"{case}.toml"))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--load", type=float, default=1.0, help="the load point [N] (default 1 N, ~900 contacts)")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "sites.json")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        scenes = _scenes(Path(tmp))
        times = {case: [] for case in scenes}
        results = {}
        for case, (_label, sc) in scenes.items():        # compile and fill the spectra cache once
            results[case] = HalfSpace(sc).solve(args.load)
        for k in range(args.rounds):
            for case, (_label, sc) in scenes.items():
                t = time.perf_counter()
                results[case] = HalfSpace(sc).solve(args.load)
                times[case].append(time.perf_counter() - t)
            print(f"round {k + 1}/{args.rounds}: " + ", ".join(f"{c} {1e3 * times[c][-1]:.0f} ms" for c in times),
                  file=sys.stderr, flush=True)
    rec, hex_median = recorded(ROOT), statistics.median(times["hex"])
    rows = []
    print(f"{'case':<40} {'median':>9} {'vs hex':>7} {'contacts':>9} {'COF':>8}")
    for case, (label, _sc) in scenes.items():
        r, med = results[case], statistics.median(times[case])
        rows.append(dict(case=case, label=label, normal_load=args.load, median_s=med, ratio_to_hex=med / hex_median,
                         contacts=r.n_contacts, cof=r.cof, pmax_max=r.pmax_max, times=times[case], recorded=rec))
        print(f"{label:<40} {1e3 * med:>7.0f} ms {med / hex_median:>7.2f} {r.n_contacts:>9.1f} {r.cof:>8.5f}")
    args.out.write_text(json.dumps({"kind": "bench-sites", "rows": rows}, indent=1) + "\n")
    print(f"written {args.out}")


if __name__ == "__main__":
    main()
