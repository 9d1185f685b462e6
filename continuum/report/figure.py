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


def save(fig, path, dpi=110):
    """Lay ``fig`` out (tight_layout) and write it to ``path`` (PNG at ``dpi``)."""
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)


def friction_axes(a_cof, a_force, cof_label="COF", cof_title="coefficient of friction"):
    """Label a pair of log-log axes: the COF and the friction force [mN] against F_N [mN]."""
    for ax in (a_cof, a_force):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("normal load F_N [mN]")
    a_cof.set(ylabel=cof_label, title=cof_title)
    a_force.set(ylabel="friction force [mN]", title="friction force")
