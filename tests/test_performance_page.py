"""docs/performance.md is what tools/performance_page.py makes from the committed bench/*.json:
no performance number on it is typed by hand, and none goes stale without this test failing."""
import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location("performance_page", ROOT / "tools" / "performance_page.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_committed_page_is_the_scripts_output():
    made = _tool().page(ROOT / "bench")
    assert (ROOT / "docs" / "performance.md").read_text() == made, \
        "docs/performance.md is out of date: run .venv/bin/python tools/performance_page.py"


def test_every_benchmark_file_is_on_the_page_with_its_runs():
    """Each bench/*.json has its section, and each section names the run(s) of its rows."""
    files = {p.name for p in (ROOT / "bench").glob("*.json")}
    text = (ROOT / "docs" / "performance.md").read_text()
    for name in files:
        assert f"bench/{name}" in text
    sections = text.split("\n## ")[1:]
    assert sections and all("Run: " in s or "Runs: " in s for s in sections)


def test_a_row_shows_the_run_it_came_from(tmp_path):
    """A rerun row's date, version and machine reach the page (and rows of two runs are told apart)."""
    tool = _tool()
    rec = {"date": "2030-01-02 03:04 UTC", "version": "9.9", "commit": "abc1234",
           "machine": {"cpu": "Test CPU", "cpus": 64, "memory_gib": 512.0, "system": "Linux", "python": "3.x",
                       "load_average": 0.5}}
    row = dict(case="qs", label="quasi-static point, F_N = 1 N", median_s=0.01, cpu_median_s=None, target_s=0.01,
               meets_target=True, contacts=522.0, steps=None, peak_mib=100.0)
    (tmp_path / "dem.json").write_text(json.dumps({"rows": [dict(row, recorded=rec), dict(row, label="old")]}))
    text = tool.page(tmp_path)
    assert "2030-01-02 03:04 UTC, superlub 9.9 (commit abc1234), Test CPU, 64 cores, 512.0 GiB" in text
    assert "| [1] |" in text and "| [2] |" in text and "[2] not recorded" in text


def test_a_benchmark_without_a_layout_gets_a_table_of_its_rows(tmp_path):
    """A new bench file (or a new section of bench/continuum.json) is on the page as it is."""
    tool = _tool()
    (tmp_path / "new.json").write_text(json.dumps({"rows": [{"case": "a", "wall_s": 1.5, "nested": {"x": 1}}]}))
    (tmp_path / "continuum.json").write_text(json.dumps({"kind": "bench-continuum", "extra": [{"n": 3}]}))
    text = tool.page(tmp_path)
    assert "## bench/new.json" in text and "| case | wall_s |" in text and "| a | 1.5 |" in text
    assert "bench/continuum.json, `extra`" in text and "| 3 |" in text
