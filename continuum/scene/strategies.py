"""Hypothesis strategies for scenes, generated from the schema's own field metadata
(schema.py: every section's dataclass fields with their unit, range and choices), so a key
added to a section is drawn by construction.

    from continuum.scene.strategies import scene_dicts
    scene_dicts()                       # {section: {key: SI value or choice}}, any section
    scene_dicts(fixed={"dem": {"mode": "quasistatic"}})

Each key is left out (its default) or drawn across its whole range: a real key log-uniformly
between its ends when both are positive (an end at 0: from 1e-9 of the upper end, and 0
itself when the range holds it), uniformly when the range crosses zero, and its closed ends; an integer key
uniformly; a choice among its values and old names; the load list as one to three loads; a
table (a grading) each of its keys so. A
budget key (param(..., budget=True): [dem] max_bumps, [mesh] max_nodes, ...) is drawn up to
its default only: above it the user has chosen to spend more than a point is sized for.
Values are SI numbers (a bare number in a scene is SI). Used by tests/studies/test_bounded.py
and bench/bounded.py; needs the test extra's hypothesis.
"""
from __future__ import annotations

import math

from hypothesis import strategies as st

from dem_ref.sites import SiteTable

from .schema import SECTIONS, fields_of

OPEN_ZERO_SPAN = 1e-9      # an open lower end at 0: draw from this fraction of the upper end


def _inside(meta, v):
    lo, hi = meta["lo"], meta["hi"]
    return ((v > lo if meta["lo_open"] else v >= lo) and (v < hi if meta["hi_open"] else v <= hi))


def _upper(meta):
    return min(meta["hi"], meta["_default"]) if meta.get("budget") else meta["hi"]


def field_values(meta) -> st.SearchStrategy:
    """The values of one field across its range (module doc), SI."""
    if meta["choices"]:
        return st.sampled_from(list(meta["choices"]) + list(meta.get("aliases", {})))
    lo, hi = meta["lo"], _upper(meta)
    if meta["kind"] is int:
        return st.integers(int(lo) + (1 if meta["lo_open"] else 0),
                           int(hi) - (1 if meta["hi_open"] and hi == meta["hi"] else 0))
    ends = [v for v, is_open in ((lo, meta["lo_open"]), (hi, meta["hi_open"])) if not is_open]
    if lo >= 0.0:
        a = math.log(lo if lo > 0.0 else OPEN_ZERO_SPAN * hi)
        inner = st.floats(a, math.log(hi)).map(math.exp)
    else:
        inner = st.floats(lo, hi, exclude_min=meta["lo_open"], exclude_max=meta["hi_open"])
    drawn = st.one_of(inner, st.sampled_from(ends)) if ends else inner
    return drawn.filter(lambda v: _inside(meta, v))


def _value(meta):
    if meta["parts"]:                                   # a table (a grading): each key across its range
        return st.fixed_dictionaries({k: field_values(m) for k, m in meta["parts"].items()})
    if isinstance(meta["_default"], tuple):            # the load list
        return st.lists(field_values(meta), min_size=1, max_size=3)
    values = field_values(meta)
    return st.one_of(values, st.just("auto")) if meta.get("auto") else values


@st.composite
def section_dicts(draw, cls) -> dict:
    """{key: value} of one section: each key left at its default or drawn (module doc)."""
    out = {}
    for name, meta in fields_of(cls).items():
        if meta["kind"] is SiteTable:       # a file of sites: tests/studies/test_sites.py draws its own
            continue
        value = draw(st.one_of(st.none(), _value(meta)))
        if value is not None:
            out[name] = value
    return out


@st.composite
def scene_dicts(draw, sections=None, fixed=None) -> dict:
    """A scene as {section: {key: value}} over ``sections`` (default: every section of the
    schema), with the keys of ``fixed`` ({section: {key: value}}) set as given."""
    out = {}
    for name in sections or SECTIONS:
        sec = draw(section_dicts(SECTIONS[name]))
        sec.update((fixed or {}).get(name, {}))
        if sec:
            out[name] = sec
    return out
