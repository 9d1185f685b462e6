"""continuum.api: scenes from dicts with units, one-line errors, figures that leave the
caller's matplotlib backend alone (the studies themselves: tests/studies/test_tutorial.py)."""
import math
import subprocess
import sys
from pathlib import Path

import pytest

from continuum import api

ROOT = Path(__file__).resolve().parents[2]


def test_a_scene_from_a_dict_converts_units_and_keeps_the_defaults():
    sc = api.scene({"coating": {"p_crit": "4 GPa"}, "load": {"normal_load": ["1 mN", "0.2 N"]}})
    assert sc.coating.p_crit == pytest.approx(4e9)
    assert sc.load.normal_load == pytest.approx((1e-3, 0.2))
    assert sc.pattern.bump_radius == pytest.approx(5e-6)       # docs/model.md section 1's default


def test_with_values_sets_keys_with_units_and_unsweeps_them():
    sc = api.scene(ROOT / "scenes" / "default.toml")
    assert "coating.p_crit" in sc.sweep
    out = api.with_values(sc, {"coating.p_crit": "3 GPa", "pattern.pitch": "4 um"})
    assert out.sweep == {} and out.coating.p_crit == pytest.approx(3e9)
    assert out.pattern.pitch == pytest.approx(4e-6) and out.source is None
    assert sc.pattern.pitch == pytest.approx(3e-6)             # the original is unchanged


@pytest.mark.parametrize("call,fragment", [
    (lambda sc: api.with_values(sc, {"coating.pcrit": "2 GPa"}), "coating.pcrit: not a scene key"),
    (lambda sc: api.with_values(sc, {"coating.p_crit": "2 m"}), "[coating] p_crit = '2 m': wrong dimension"),
    (lambda sc: api.reduction(sc, model="springs"), "model = 'springs': not a reduction"),
    (lambda sc: api.reduction_point(sc, "1 mN"), "the scene has a [sweep]"),
])
def test_bad_input_is_a_one_line_error_naming_the_key(call, fragment):
    sc = api.scene(ROOT / "scenes" / "default.toml")
    with pytest.raises(api.SceneError) as exc:
        call(sc)
    assert fragment in str(exc.value) and "\n" not in str(exc.value)


def test_compare_takes_the_commands_options(tmp_path, monkeypatch):
    """api.compare passes continuum, friction and cross_check on as `superlub compare` does
    (the run itself is compare's, tested in test_compare.py) and returns the cross-check and
    friction rows; a continuum directory without results.json is compare's one-line error,
    before any model runs."""
    from continuum.studies import compare as compare_mod
    from dem_ref.errors import InputError
    with pytest.raises(InputError) as exc:
        api.compare(ROOT / "scenes" / "default.toml", out=tmp_path / "c", continuum=tmp_path / "none")
    assert "no results.json there" in str(exc.value) and "\n" not in str(exc.value)
    assert not (tmp_path / "c").exists()
    seen = {}

    def fake(sc, out, **kw):
        seen.update(kw)
        return dict(holds=dict(range=[1e-3, 2e-3]), holds_halfspace=dict(range=None), f_trans={},
                    verdicts=[], cross_check=dict(sentence="agree"), friction=[dict(load=1e-3)])
    monkeypatch.setattr(compare_mod, "run_compare", fake)
    (tmp_path / "fe").mkdir()
    (tmp_path / "fe" / "results.json").write_text("{}")
    res = api.compare(ROOT / "scenes" / "default.toml", out=tmp_path / "c", continuum=tmp_path / "fe",
                      friction=True, cross_check=tmp_path / "bem", progress=False)
    assert seen["continuum_dir"] == tmp_path / "fe" and seen["friction"] is True
    assert seen["cross_check_dir"] == tmp_path / "bem"
    assert res.cross_check == dict(sentence="agree") and res.friction == [dict(load=1e-3)]
    assert res.holds_tethered == (1e-3, 2e-3) and res.holds_halfspace is None


def test_figures_leave_the_callers_backend_and_pyplot_alone():
    code = """
import sys
from pathlib import Path
import matplotlib
from continuum import api
pt = api.Point(1e-3, 31.0, 8e-6, 1.26e9, 0.84e9, 1e-5, 0.01, {})
hi = api.Point(3e-2, 130.0, 2e-5, 2.3e9, 1.2e9, 8e-3, 0.26, {})
st = api.Study("halfspace", [pt, hi], [api.FTrans(1.4e-2)], Path("."), {})
figs = [api.cof_figure(st), api.pmax_figure(st, p_crit=2e9), api.slide_figure(st)]
print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules, len(figs[0].axes[0].lines))
"""
    env = {"MPLBACKEND": "svg", "PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    backend, pyplot, lines = out.stdout.split()
    assert backend.lower() == "svg" and pyplot == "False"
    assert int(lines) == 2        # the COF line and the F_trans mark


def test_a_failed_point_is_in_study_failed_with_its_error(tmp_path, monkeypatch):
    """A load whose solve raises is a Point with NaN numbers and its error, listed by
    Study.failed; the other loads are solved."""
    from dem_ref.quasistatic import QuasiStatic
    real = QuasiStatic.solve

    def flaky(self, f_n):
        if f_n == 2e-3:
            raise RuntimeError("did not converge (injected)")
        return real(self, f_n)
    monkeypatch.setattr(QuasiStatic, "solve", flaky)
    sc = api.scene({"load": {"normal_load": ["1 mN", "2 mN"]}, "dem": {"qs_positions": 1}})
    st = api.reduction(sc, out=tmp_path / "study")
    assert [p.normal_load for p in st.failed] == [2e-3]
    bad = st.failed[0]
    assert "injected" in bad.error and math.isnan(bad.cof)
    good = [p for p in st.points if not p.error]
    assert len(good) == 1 and good[0].n_contacts > 0
