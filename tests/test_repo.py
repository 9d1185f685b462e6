"""Repository-wide checks: the model description is in the repository, and every citation of
it names a section it has.

Docstrings, docs and scenes cite docs/model.md as "docs/model.md section N" (also
"sections N-M", "sections N and M"); each N must be a numbered heading "## N." of
docs/model.md. No tracked file may point outside the project for its model (a clone from
anywhere else would have none).
"""
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "docs" / "model.md"
OUTSIDE = (".." + "/shared", "shared/" + "MODEL.md")         # split: this file is tracked too
CITATION = re.compile(r"docs/model\.md\s+sections?\s+(\d+(?:\s*(?:-|,|and)\s*\d+)*)")


def tracked_text_files():
    """(path, text) of every file git tracks (every file below the root without git), text only."""
    try:
        names = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                               check=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        names = [str(p.relative_to(ROOT)) for p in ROOT.rglob("*") if p.is_file()
                 and not {".venv", "out", ".git", "__pycache__"} & set(p.relative_to(ROOT).parts)]
    for name in names:
        try:
            yield name, (ROOT / name).read_text(encoding="utf-8")
        except (UnicodeDecodeError, FileNotFoundError, IsADirectoryError):
            continue


def cited_sections(text):
    """The section numbers a text cites, each with the citation's text."""
    for m in CITATION.finditer(text):
        numbers = [int(n) for n in re.findall(r"\d+", m.group(1))]
        if "-" in m.group(1):                        # a range N-M
            numbers = list(range(numbers[0], numbers[-1] + 1))
        for n in numbers:
            yield n, " ".join(m.group(0).split())


def model_sections():
    return {int(n) for n in re.findall(r"^## (\d+)\. ", MODEL.read_text(encoding="utf-8"), re.M)}


def test_cited_sections_parse():
    """The citation grammar the repository uses (independent of the files)."""
    text = ("docs/model.md section 2; docs/model.md sections 1-3 and\n"
            "docs/model.md sections 2 and 4; (docs/model.md section\n6)")
    assert [n for n, _ in cited_sections(text)] == [2, 1, 2, 3, 2, 4, 6]


def test_no_tracked_file_points_outside_the_project_for_its_model():
    hits = [f"{name}: {needle}" for name, text in tracked_text_files() for needle in OUTSIDE
            if needle in text]
    bare = [name for name, text in tracked_text_files()
            if re.search(r"(?<!docs/)\bMODEL\.md", text) and name != "tests/test_repo.py"]
    assert not hits and not bare, hits + bare


def test_every_cited_model_section_is_a_heading_of_docs_model_md():
    have = model_sections()
    assert have >= {1, 2, 3, 4, 5}                   # the paper's model keeps its numbering
    cited, missing = 0, []
    for name, text in tracked_text_files():
        for n, quote in cited_sections(text):
            cited += 1
            if n not in have:
                missing.append(f"{name}: {quote}")
    assert cited >= 60, "the docstrings' citations were not found"
    assert not missing, missing
