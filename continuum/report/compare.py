"""Figures of a `superlub compare` result (continuum.studies.compare): per-bump forces, each
reduction's error against load, the scaling exponents."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .figure import subplots

MODELS = ("tethered", "halfspace", "fe")


def plot(res, out_dir):
    """compare_forces.png (per-bump force against distance) and compare_scaling.png."""
    out_dir = Path(out_dir)
    loads = sorted({f["load"] for f in res["forces"] if "r" in f})
    if loads:
        fig, axes = subplots(1, len(loads), figsize=(4.2 * len(loads), 3.6), squeeze=False)
        for ax, load in zip(axes[0], loads):
            for i, f in enumerate(x for x in res["forces"] if x["load"] == load and "r" in x):
                r = np.asarray(f["r"]) * 1e6
                if i == 0:
                    ax.plot(r, np.asarray(f["continuum"]) * 1e3, "ks", ms=4, label="continuum (FE)")
                ax.plot(r, np.asarray(f["reduction"]) * 1e3, "o", mfc="none", color=f"C{i}",
                        label=f"{f['model']} ({f['mismatch']:.1%})")
            ax.set(xlabel="distance from the contact centre [um]", ylabel="bump force [mN]",
                   title=f"F_N = {load:g} N")
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out_dir / "compare_forces.png", dpi=110)
    plot_errors(res, out_dir / "compare_errors.png")
    rows = res["rows"]
    fig, axes = subplots(1, 2, figsize=(9, 3.8))
    for ax, q, scale, unit in ((axes[0], "n_contacts", 1.0, "N (bumps in contact)"),
                               (axes[1], "pmax_max", 1e-9, "largest P_max [GPa]")):
        for i, m in enumerate(MODELS):
            pts = [(r["normal_load"], r[f"{q}_{m}"]) for r in rows if r.get(f"{q}_{m}")]
            if pts:
                x, y = zip(*pts)
                s = res["exponents"][q][m]
                ax.loglog(x, np.asarray(y) * scale, "o-", color=f"C{i}", label=f"{m}: slope {s:.3f}")
        ax.set(xlabel="F_N [N]", ylabel=unit,
               title=f"S limit {res['exponents'][q]['S']:.3f}, O limit {res['exponents'][q]['O']:.3f}")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_dir / "compare_scaling.png", dpi=110)


ERROR_PANELS = (("n_contacts", "bumps in contact: |dN| / N"),
                ("forces", "per-bump forces: RMS / largest"),
                ("pmax_max", "largest P_max: |dP| / P"))


def plot_errors(res, path):
    """Each reduction's error against the continuum over the load, one panel per checked
    quantity, its tolerance dashed: where a reduction holds, at a glance."""
    fig, axes = subplots(1, len(ERROR_PANELS), figsize=(4.0 * len(ERROR_PANELS), 3.4))
    tolerances = {v["quantity"]: v["tolerance"] for v in res["verdicts"]}
    for ax, (q, title) in zip(axes, ERROR_PANELS):
        tol = tolerances.get(q)
        for i, (tag, name) in enumerate((("", "tethered"), (" (half-space)", "half-space"))):
            pts = sorted((v["load"], v["difference"]) for v in res["verdicts"]
                         if v["quantity"] == q + tag and v["difference"] is not None)
            if pts:
                x, y = zip(*pts)
                ax.loglog(np.asarray(x) * 1e3, np.maximum(y, 1e-5), "o-", color=f"C{i}", label=name)
        if tol is not None:
            ax.axhline(tol, ls="--", color="k", lw=0.8, label=f"tolerance {tol:.0%}")
        ax.set(xlabel="normal load F_N [mN]", ylabel="difference to the continuum", title=title)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
