"""docs/scenes.md lists every scene key with the schema's own default, range and meaning:
its generated block equals what continuum.scene.reference makes from the dataclasses now,
and every field of every section appears in it (a key added to a dataclass without
regenerating the doc fails here)."""
from pathlib import Path

from continuum.scene import SECTIONS
from continuum.scene.reference import BEGIN, END, reference
from continuum.scene.schema import fields_of

DOC = Path(__file__).resolve().parents[2] / "docs" / "scenes.md"


def test_the_docs_key_tables_are_current():
    text = DOC.read_text()
    block = BEGIN + text.split(BEGIN, 1)[1].split(END, 1)[0] + END
    assert block == reference(), "run: python -m continuum.scene.reference docs/scenes.md"


def test_every_schema_key_is_documented():
    text = DOC.read_text()
    missing = [f"[{s}] {k}" for s, cls in SECTIONS.items() for k in fields_of(cls)
               if f"### [{s}]" not in text or f"| `{k}` |" not in text.split(f"### [{s}]", 1)[1].split("### [", 1)[0]]
    assert not missing
