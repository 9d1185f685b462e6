"""pattern.png (continuum/report/pattern.py): the pattern from above with each bump's radius
and the contact at F_trans, checked on what it draws (pattern_contact) and on its pixels."""
import math

import numpy as np
import pytest

from continuum.report.pattern import pattern_contact, plot_pattern
from continuum.scene import from_dict
from dem_ref.halfspace import HalfSpace
from dem_ref.quasistatic import QuasiStatic
from dem_ref.transition import transition_load


@pytest.mark.parametrize("model", ["tethered", "halfspace"])
def test_the_drawing_of_a_graded_pattern_at_f_trans(tmp_path, model):
    """A graded hex pattern (bump_radius 8 um to 5 um over 20 um): each drawn bump carries the
    grading's radius (written out: 8 um - 3 um min(rho / 20 um, 1)); the bumps marked in
    contact are those of the reduction at F_trans, their farthest site is the contact radius,
    the outline is their convex hull (its vertices touching sites, every touching site inside
    or on it: matplotlib's point-in-polygon with a 1e-9 um margin); the window holds the
    outline; the PNG is not blank (pixel deviation > 0.03, as the report's other figures)."""
    from matplotlib.image import imread
    from matplotlib.path import Path as Polygon
    sc = from_dict({"pattern": {"bump_radius": "8 um", "radius_grading": {"to": "5 um", "over": "20 um"}},
                    "tethers": {"model": model}, "dem": {"qs_positions": 2}})
    f_t = transition_load((HalfSpace if model == "halfspace" else QuasiStatic)(sc), 1e-3)["value"]
    d = pattern_contact(sc, f_t)
    rho = np.hypot(d["xy"][:, 0], d["xy"][:, 1])
    np.testing.assert_allclose(d["radius"], 8e-6 - 3e-6 * np.minimum(rho / 20e-6, 1.0), rtol=1e-14)
    on = np.isin(d["ids"], d["touching"])
    assert on.sum() == len(d["touching"]) >= 7
    assert d["contact_radius"] == pytest.approx(rho[on].max(), rel=1e-12)
    hull = Polygon(d["outline"] * 1e6)          # the margin's sign follows the polygon's orientation
    assert any(hull.contains_points(d["xy"][on] * 1e6, radius=r).all() for r in (1e-9, -1e-9))
    touching_sites = {(round(x * 1e12), round(y * 1e12)) for x, y in d["xy"][on]}
    assert {(round(x * 1e12), round(y * 1e12)) for x, y in d["outline"]} <= touching_sites
    assert np.abs(d["outline"]).max() < d["half_width"] and d["half_width"] >= 3 * sc.pattern.pitch
    png = tmp_path / "pattern.png"
    plot_pattern(sc, f_t, png)
    assert np.asarray(imread(png))[..., :3].std() > 0.03
    assert math.isfinite(f_t)
