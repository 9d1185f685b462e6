"""A `superlub fe` result in the report: its load points and the friction force against slide
distance of every point that slid (its stored ``slide_curve``), Cattaneo-Mindlin beside it
on a flat block."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from dem_ref.mindlin import full_slip_distance, shear_modulus

from .doc import Doc, Renderer
from .figure import save, subplots
from .points import points_table


def cattaneo_mindlin(x, point, nu, mu):
    """Cattaneo-Mindlin's tangential force [N] at slide distances x [m] of a Hertz contact
    (the point's normal load, Hertz radius and substrate modulus [Pa]; constant ``mu``)."""
    f, a = point["normal_load"], point["hertz_reference"]["contact_radius"]
    full = full_slip_distance(mu, f, a, shear_modulus(point["substrate_modulus"], nu), nu)
    return mu * f * (1 - np.clip(1 - np.asarray(x) / full, 0, 1) ** 1.5)


def plot_slide_curves(results, out):
    """slide_curve.png in ``out``: friction force [mN] against slide distance [nm] of each
    point that slid; for a flat scene with one mu, Cattaneo-Mindlin dashed. Returns the
    path, or None when no point slid."""
    pts = [p for p in results.get("points", []) if p.get("slide_curve") and "error" not in p]
    if not pts:
        return None
    sc = results["scene"]
    co = sc["coating"]
    flat = sc["pattern"]["lattice"] == "flat" and co["mu_low"] == co["mu_high"]
    fig, ax = subplots(figsize=(6.5, 4))
    for i, p in enumerate(pts):
        x = np.array([c["offset"] for c in p["slide_curve"]])
        q = np.array([c["friction_force"] for c in p["slide_curve"]])
        ax.plot(np.r_[0.0, x] * 1e9, np.r_[0.0, q] * 1e3, "o-", color=f"C{i}", ms=4,
                label=f"continuum, F_N = {p['normal_load'] * 1e3:.3g} mN (COF {p['cof']:.4f})")
        if flat:
            xx = np.linspace(0.0, x.max(), 100)
            ax.plot(xx * 1e9, cattaneo_mindlin(xx, p, sc["material"]["poisson_ratio"], co["mu_low"]) * 1e3,
                    "--", color=f"C{i}", lw=1, label="Cattaneo-Mindlin")
    ax.set(xlabel="slide distance [nm]", ylabel="friction force [mN]",
           title="the continuum's friction force while the slider starts to slide")
    ax.legend(fontsize=7)
    path = Path(out) / "slide_curve.png"
    save(fig, path)
    return path


def tables(doc: Doc, path: Path, data: dict) -> None:
    """The load points; slide_curve.png drawn into the study's directory (the page shows it
    with the directory's other PNGs)."""
    points_table(doc, data)
    plot_slide_curves(data, path.parent)


RENDERER = Renderer("Continuum model (superlub fe)", tables)
