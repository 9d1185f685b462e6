"""superlub report on small results: every section, non-blank images, well-formed HTML."""
import base64
import io
import re
from html.parser import HTMLParser

import numpy as np
import pytest

from continuum.cli.main import main

VOID = {"meta", "img", "br", "hr", "link", "input"}


class Checker(HTMLParser):
    """Fails on a closing tag that does not match the innermost open one."""

    def __init__(self):
        super().__init__()
        self.stack, self.images, self.headings = [], [], []
        self._in_h = False

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.append(dict(attrs)["src"])
        if tag not in VOID:
            self.stack.append(tag)
        self._in_h = tag in ("h1", "h2", "h3", "h4")

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, (tag, self.stack[-3:])
        self.stack.pop()
        self._in_h = False

    def handle_data(self, data):
        if self._in_h:
            self.headings.append(data)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = tmp_path_factory.mktemp("rep")
    scene = root / "s.toml"
    scene.write_text('[load]\nnormal_load = ["1 mN", "3 mN"]\n'
                     '[sweep]\n"coating.p_crit" = ["2 GPa", "4 GPa"]\n')
    assert main(["dem", str(scene), "--out", str(root / "dem"), "--quiet"]) == 0
    flat = root / "flat.toml"
    flat.write_text('[pattern]\nlattice = "flat"\n[load]\nnormal_load = "1 mN"\n')
    assert main(["mesh", str(flat), "--out", str(root / "mesh"), "--quiet"]) == 0
    assert main(["speed", str(scene), "--load", "3 mN", "--out", str(root / "speed"), "--quiet"]) == 0
    assert main(["report", str(root)]) == 0
    return root


def test_report_has_every_section(report):
    page = (report / "report.html").read_text()
    checker = Checker()
    checker.feed(page)
    checker.close()
    assert checker.stack == []                                  # every tag closed
    heads = " | ".join(checker.headings)
    for needle in ("Reduction sweep", "Mesh (superlub mesh)", "Scene", "Load points",
                   "Transition load F_trans", "Work and precision", "Software and machine",
                   "Commands"):
        assert needle in heads, needle
    assert "superlub dem" in page and "superlub report" in page and "numpy" in page
    md = (report / "report.md").read_text()
    for rel in re.findall(r"!\[[^]]*\]\(([^)]+)\)", md):
        assert (report / rel).exists(), rel


def test_every_image_is_non_blank(report):
    from matplotlib.image import imread
    checker = Checker()
    checker.feed((report / "report.html").read_text())
    # cof, contacts, pmax map, f_trans, the pyvista P_max view, the mesh, work-precision
    assert len(checker.images) >= 7
    for src in checker.images:
        assert src.startswith("data:image/png;base64,")
        img = imread(io.BytesIO(base64.b64decode(src.split(",", 1)[1])), format="png")
        # a blank or single-colour image has a pixel standard deviation ~0; plots are > 0.05
        assert np.asarray(img)[..., :3].std() > 0.03


def test_report_of_an_empty_directory_is_one_line(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "no results.json" in err and "\n" not in err


def test_work_precision_converges_to_its_reference(report):
    import json
    wp = json.loads((report / "speed" / "work_precision.json").read_text())
    for e in wp["entries"]:
        assert e["errors"]["worst"] == max(v for k, v in e["errors"].items() if k != "worst")
    tethered = [e for e in wp["entries"] if e["family"].startswith("tethered")]
    # more slider positions per period approach the 64-position reference
    assert tethered[-1]["errors"]["worst"] <= tethered[0]["errors"]["worst"] + 1e-12


def test_a_transition_result_makes_its_table(tmp_path):
    """A transition study's positions become one row each: both reductions' F_trans, the
    continuum's with its error bar in mN, and the governing position."""
    from continuum.results import write_json
    pos = dict(slider_x=0.0, reductions=dict(tethered=dict(at_position=0.0111, period=0.0111),
                                             halfspace=dict(at_position=0.0138, period=0.0138)),
               points=[dict(normal_load=0.0134, pmax_max=1.99e9), dict(normal_load=0.0142, pmax_max=2.01e9)],
               f_trans=0.01383, f_trans_error=0.02, bracket=[0.0134, 0.0142], slope=0.157,
               pmax_error=0.003, f_trans_moment=0.0121)
    write_json(tmp_path / "t" / "results.json", dict(
        kind="transition", p_crit=2e9, positions=[pos, dict(pos, slider_x=1.5e-6, f_trans=0.01424)],
        governing=dict(slider_x=0.0, f_trans=0.01383, f_trans_error=0.02)))
    assert main(["report", str(tmp_path)]) == 0
    md = (tmp_path / "report.md").read_text()
    assert "F_trans at P_crit = 2 GPa per slider position" in md
    assert "| 0.00 | 11.100 | 13.800 | 13.830 +- 0.277 |" in md
    assert "| 1.50 |" in md and "Governing position: x = 0.00 um, F_trans = 13.830 mN +- 2.0%" in md
    Checker().feed((tmp_path / "report.html").read_text())


def test_calibration_section_only_with_what_was_computed(tmp_path):
    """A compare result without K_z or neighbours' shares draws no K_z section (it drew an
    empty one-row table); with a scene K_z the section holds just that column."""
    from continuum.report.compare import calibration_table
    from continuum.report.doc import Doc
    empty = Doc(tmp_path)
    calibration_table(empty, {"calibration": {}, "neighbour_share": []})
    assert empty.md == [] and empty.html == []
    some = Doc(tmp_path)
    calibration_table(some, {"calibration": {"k_z_scene": 1.5e5}, "neighbour_share": []})
    text = "\n".join(some.md)
    assert "scene K_z [N/m]" in text and "fitted K_z" not in text and "neighbours' share of the substrate" not in text


def test_every_kind_has_its_section_and_an_unknown_kind_its_points(tmp_path):
    """The renderers are registered by kind; a results.json of a kind without one still shows
    its load points and F_trans under a heading of its kind."""
    from continuum.report.page import RENDERERS, renderer
    from continuum.results import write_json
    assert set(RENDERERS) == {"dem", "fe", "mesh", "compare", "refine", "work_precision", "transition", "design"}
    assert renderer("dem") is RENDERERS["dem"] and renderer("paper").title == "paper"
    write_json(tmp_path / "p" / "results.json", dict(
        kind="paper", points=[dict(normal_load=1e-3, n_contacts=3.0, pmax_max=1.5e9)],
        f_trans=[dict(value=0.0123, params={})]))
    assert main(["report", str(tmp_path)]) == 0
    md = (tmp_path / "report.md").read_text()
    assert "## paper: p" in md and "| 1 | 3 | 1.5 |" in md and "| - | 12.3 | - |" in md


def test_a_compare_result_shows_speed_against_error(tmp_path):
    """compare's speed_error entries (continuum.studies.speed_error) become one figure and
    one table row per model and load: the reductions with both errors, the continuum as the
    reference with the refinement error its point carries, the FE cross-check."""
    from matplotlib.image import imread

    from continuum.results import write_json

    def entry(load, model, label, t, pmax=None, force=None, own=None):
        return dict(load=load, model=model, label=label, wall_time=t, pmax_error=pmax, force_error=force,
                    own_error=own)
    apex = dict(quantity="cof", value=0.0123, how="COF change with the apex cells halved (apex_change)")
    entries = [entry(f, m, lab, t, p, fe) for f in (1e-3, 2e-3)
               for m, lab, t, p, fe in (("tethered", "tethered", 0.8, 0.021, 0.05),
                                        ("halfspace", "half-space", 1.7, 0.004, 0.011))]
    entries += [entry(1e-3, "continuum", "continuum: boundary elements (8 cells per radius, level 0)", 21.0, own=apex),
                entry(2e-3, "continuum", "continuum: boundary elements (8 cells per radius, level 0)", 25.0),
                entry(1e-3, "cross_check", "continuum: dolfinx FE (P2, level 0, 126228 DOFs)", 67.0, 0.0012, 0.004)]
    write_json(tmp_path / "c" / "results.json", dict(kind="compare", rows=[], verdicts=[], speed_error=entries))
    assert main(["report", str(tmp_path)]) == 0
    png = tmp_path / "c" / "compare_speed.png"
    assert np.asarray(imread(png))[..., :3].std() > 0.03
    md = (tmp_path / "report.md").read_text()
    section = md[md.index("### Speed against error"):]
    assert f"]({png.relative_to(tmp_path).as_posix()})" in section       # the figure, once, in its section
    assert md.count("compare_speed.png") == 1
    rows = [line for line in section.splitlines() if line.startswith("| 1 |") or line.startswith("| 2 |")]
    assert len(rows) == len(entries) == 7
    assert "| 1 | tethered | 0.8 | 2.1 % | 5 % | - |" in rows
    assert "| 2 | half-space | 1.7 | 0.4 % | 1.1 % | - |" in rows
    assert ("| 1 | continuum: boundary elements (8 cells per radius, level 0) | 21 | - | - | reference; "
            "COF change with the apex cells halved (apex_change): 1.23 % |") in rows
    assert "| 2 | continuum: boundary elements (8 cells per radius, level 0) | 25 | - | - | reference |" in rows
    assert "| 1 | continuum: dolfinx FE (P2, level 0, 126228 DOFs) | 67 | 0.12 % | 0.4 % | - |" in rows
    Checker().feed((tmp_path / "report.html").read_text())
