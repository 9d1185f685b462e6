"""A compare result's speed against error (continuum.studies.speed_error) in its report:
one figure, each model's error relative to the continuum (largest P_max, per-bump forces)
against its wall time per load point, a marker per model and a colour per load, the
continuum itself (the reference) a dotted line at its cost; and the table, one row per
model and load."""
from __future__ import annotations

import math
from pathlib import Path

from .doc import Doc
from .figure import save, subplots

FIGURE = "compare_speed.png"
CAPTION = ("speed against error: each model's difference to the continuum (largest P_max, per-bump "
           "forces) against its wall time per load point, the continuum (the reference) dotted at its cost")
MARKERS = {"tethered": "o", "halfspace": "s", "cross_check": "D"}
PANELS = (("pmax_error", "largest P_max: |dP| / P"), ("force_error", "per-bump forces: RMS / largest"))


def _shown(v):
    return v is not None and math.isfinite(v) and v > 0


def plot(entries: list[dict], path: str | Path) -> Path | None:
    """``FIGURE`` at ``path`` from the speed_error entries (module docstring); None when no
    entry has a wall time."""
    if not any(_shown(e.get("wall_time")) for e in entries):
        return None
    loads = sorted({e["load"] for e in entries})
    colour = {f: f"C{i}" for i, f in enumerate(loads)}
    fig, axes = subplots(1, len(PANELS), figsize=(5.2 * len(PANELS), 4.0))
    for ax, (key, title) in zip(axes, PANELS):
        for e in entries:
            if e["model"] == "continuum":
                if _shown(e.get("wall_time")):
                    ax.axvline(e["wall_time"], color=colour[e["load"]], ls=":", lw=1.2)
            elif _shown(e.get("wall_time")) and _shown(e.get(key)):
                ax.loglog(e["wall_time"], e[key], MARKERS.get(e["model"], "^"), color=colour[e["load"]],
                          mfc="none", ms=7)
        ax.set(xscale="log", yscale="log", xlabel="wall time per load point [s]",
               ylabel="difference to the continuum", title=title)
        ax.grid(True, which="both", alpha=0.3)
    labels = dict.fromkeys((e["model"], e["label"].split(" (")[0]) for e in entries)
    handles = [axes[0].plot([], [], MARKERS.get(m, "^"), color="0.3", mfc="none", label=lab)[0]
               if m != "continuum" else axes[0].plot([], [], ":", color="0.3", label=f"{lab} (reference)")[0]
               for m, lab in labels]
    handles += [axes[0].plot([], [], "-", color=colour[f], label=f"F_N = {f * 1e3:.3g} mN")[0] for f in loads]
    axes[-1].legend(handles=handles, fontsize=7, loc="best")
    save(fig, path)
    return Path(path)


def _pct_of(v):
    return "-" if v is None or not math.isfinite(v) else f"{v * 100:.3g} %"


def _own(e):
    if e["model"] != "continuum":
        return "-"
    err = e.get("own_error")
    return "reference" if err is None else f"reference; {err['how']}: {_pct_of(err['value'])}"


def table(doc: Doc, entries: list[dict]) -> None:
    """One row per model and load: its setting, wall time, both errors, the continuum's own."""
    doc.table(("F_N [mN]", "model", "wall time [s]", "largest P_max difference",
               "per-bump force difference (RMS, of the largest force)",
               "continuum's own error"),
              [(f"{e['load'] * 1e3:.4g}", e["label"], "-" if e.get("wall_time") is None else f"{e['wall_time']:.3g}",
                _pct_of(e.get("pmax_error")), _pct_of(e.get("force_error")), _own(e))
               for e in sorted(entries, key=lambda e: e["load"])])


def section(doc: Doc, path: Path, data: dict) -> None:
    """The heading, the figure (drawn into the result's directory) and the table; nothing
    for a result without speed_error entries (written by an older version)."""
    entries = data.get("speed_error")
    if not entries:
        return
    doc.heading("Speed against error", 3)
    doc.para("Per load, each model's cost (the wall time of its load point, as recorded when it was "
             "solved: a cached point keeps the time of its solve) against its difference to the "
             "continuum in the largest P_max and the per-bump forces (the quantities the checks "
             "compare). The continuum is the reference; its own error is shown where its points "
             "carry a refinement error. The first point of each run also carries its start-up "
             "(the reductions' compiled kernels loaded, the FE's mesh built).")
    png = plot(entries, Path(path).parent / FIGURE)
    if png is not None:
        doc.image(png, CAPTION)
    table(doc, entries)
