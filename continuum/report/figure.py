"""Figures without pyplot: a plotting call neither chooses nor changes the caller's
matplotlib backend (a notebook keeps its inline one, a script its own); ``savefig`` renders
PNGs with Agg off-screen."""
from __future__ import annotations


def subplots(nrows=1, ncols=1, figsize=None, **kwargs):
    """(Figure, axes) as ``pyplot.subplots`` gives them, on a Figure no pyplot state holds
    (nothing to close; it is freed with its last reference)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kwargs)
