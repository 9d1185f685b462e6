"""A `superlub refine` study in the report: its figure (relative error against DOFs per
quantity) and its tables (the load points of every level, the convergence per quantity,
the per-bump forces between levels)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .doc import Doc, Renderer, computed, fmt
from .figure import save, subplots
from .points import points_table


def plot(levels, convergence, path):
    """Log-log |value - reference| against DOFs, one line per quantity, fitted slope."""
    fig, ax = subplots(figsize=(6.5, 4.5))
    for i, (key, c) in enumerate(convergence.items()):
        ref = c.get("hertz", c["extrapolated"])
        if ref is None or not math.isfinite(ref) or ref == 0:
            continue
        dofs = np.asarray(c["dofs"], float)
        err = np.abs(np.asarray(c["values"]) - ref) / abs(ref)
        keep = err > 0
        if keep.sum() < 2:
            continue
        slope = np.polyfit(np.log(dofs[keep]), np.log(err[keep]), 1)[0]
        ax.loglog(dofs[keep], err[keep], "o-", color=f"C{i % 10}",
                  label=f"{key} vs {'Hertz' if 'hertz' in c else 'extrapolated'}: slope {slope:.2f}")
    ax.set(xlabel="DOFs", ylabel="relative error", title=f"mesh refinement, levels {levels}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6)
    save(fig, path)


def convergence_table(doc: Doc, data: dict) -> None:
    """Per quantity: the values coarse to fine, the observed order, the extrapolation and the
    GCI (the COF and friction force only where a point slid)."""
    if not data.get("convergence"):
        return
    slid = any(computed(p, "cof") for p in data.get("points", []))
    doc.heading("Convergence", 3)
    doc.table(("quantity", "values (coarse to fine)", "observed order", "extrapolated",
               "GCI", "kind"),
              [(q, " ".join(fmt(x) for x in c["values"]), fmt(c["order"]),
                fmt(c["extrapolated"]), fmt(c["gci"]), c["kind"])
               for q, c in data["convergence"].items()
               if slid or q.split(" @")[0] not in ("cof", "friction_force")])


def bump_forces_table(doc: Doc, data: dict) -> None:
    """Per load and pair of levels: the bumps, the contacts and the per-bump force change."""
    if not data.get("bump_forces"):
        return
    doc.heading("Per-bump forces between levels", 3)
    doc.table(("F_N [N]", "levels", "bumps", "contacts", "max change / largest force", "RMS"),
              [(load, f"{st['levels'][0]} -> {st['levels'][1]}", st["bumps"],
                f"{st['contacts'][0]} -> {st['contacts'][1]}", fmt(st["max_change"]),
                fmt(st["rms_change"])) for load, steps in data["bump_forces"].items()
               for st in steps])


def tables(doc: Doc, path: Path, data: dict) -> None:
    """The load points of every level, the convergence, the per-bump forces between levels."""
    points_table(doc, data)
    convergence_table(doc, data)
    bump_forces_table(doc, data)


RENDERER = Renderer("Mesh refinement (superlub refine)", tables)
