"""Bad [continuum] input ends with one line naming the key (no dolfinx needed)."""
import pytest

from continuum.scene import SceneError, from_dict


@pytest.mark.parametrize("key,value,fragment", [
    ("friction_rule", "pointwise", "[continuum] friction_rule: moved to [coating] friction_rule"),
    ("penalty", -1.0, "[continuum] penalty = -1.0"),
    ("element_order", 3, "[continuum] element_order = 3"),
    ("slide_distance", "1 s", "[continuum] slide_distance"),
    ("nonsense", 1, "[continuum] nonsense: unknown key"),
])
def test_bad_continuum_key_is_one_line(key, value, fragment):
    with pytest.raises(SceneError) as exc:
        from_dict({"continuum": {key: value}})
    msg = str(exc.value)
    assert fragment in msg and "\n" not in msg


def test_the_jit_build_log_becomes_one_line(capsys):
    """The root logger's INFO records (cffi's gcc commands) are dropped after one line;
    warnings still pass."""
    import logging

    import continuum.fe  # noqa: F401  (installs the filter)
    from continuum.fe.jitlog import JitLogFilter
    filt = [f for f in logging.getLogger().filters if isinstance(f, JitLogFilter)]
    assert len(filt) == 1
    filt[0].said = False
    rec = logging.LogRecord("root", logging.INFO, __file__, 1, "running build_ext", None, None)
    assert not filt[0].filter(rec) and not filt[0].filter(rec)
    assert capsys.readouterr().err.count("compiling forms") == 1
    warn = logging.LogRecord("root", logging.WARNING, __file__, 1, "real trouble", None, None)
    assert filt[0].filter(warn)


def test_user_petsc_options_of_the_fixed_prefix_reach_each_solver():
    """-superlub_<option> (PETSC_OPTIONS or the options database) lands on a solver's own
    prefix, a flag without a value included; other options are left alone."""
    from petsc4py import PETSc

    from continuum.fe.newton import user_options
    opts = PETSc.Options()
    opts["superlub_ksp_rtol"] = "1e-3"
    opts["superlub_snes_monitor"] = ""
    try:
        copied = user_options(opts, "fetest_")
        assert set(copied) >= {"ksp_rtol", "snes_monitor"}
        assert opts.getReal("fetest_ksp_rtol") == 1e-3 and opts.hasName("fetest_snes_monitor")
    finally:
        for k in ("superlub_ksp_rtol", "superlub_snes_monitor", "fetest_ksp_rtol", "fetest_snes_monitor"):
            opts.delValue(k)
