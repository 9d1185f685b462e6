"""Figure of a `superlub refine` study: relative error against DOFs per quantity."""
from __future__ import annotations

import math

import numpy as np

from .figure import save, subplots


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
