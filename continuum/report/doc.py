"""The report page's building blocks: the HTML and Markdown written side by side (Doc), a
table cell's text (fmt, computed), and what a study kind registers to draw its section
(Renderer, continuum.report.page.RENDERERS)."""
from __future__ import annotations

import base64
import html
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np


class Doc:
    """Builds the HTML and the Markdown side by side."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.html: list[str] = []
        self.md: list[str] = []

    def heading(self, text: str, level: int = 2) -> None:
        self.html.append(f"<h{level}>{html.escape(text)}</h{level}>")
        self.md.append("#" * level + " " + text + "\n")

    def para(self, text: str) -> None:
        self.html.append(f"<p>{html.escape(text)}</p>")
        self.md.append(text + "\n")

    def code(self, lines: Sequence[str]) -> None:
        self.html.append("<pre>" + html.escape("\n".join(lines)) + "</pre>")
        self.md.append("```\n" + "\n".join(lines) + "\n```\n")

    def table(self, header: Sequence[Any], rows: Sequence[Sequence[Any]]) -> None:
        if not rows:
            return
        h = "".join(f"<th>{html.escape(str(c))}</th>" for c in header)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
                       for r in rows)
        self.html.append(f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>")
        lines = ["| " + " | ".join(str(c) for c in r) + " |" for r in (header, *rows)]
        self.md.extend([lines[0], "|" + "---|" * len(header), *lines[1:], ""])

    def image(self, path: str | Path, caption: str) -> None:
        data = base64.b64encode(Path(path).read_bytes()).decode()
        self.html.append(f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(caption)}">'
                         f"<figcaption>{html.escape(caption)}</figcaption></figure>")
        self.md.append(f"![{caption}]({self.rel(path)})\n")

    def rel(self, path: str | Path) -> str:
        """``path`` relative to the report's root, '/'-separated ('.' for the root)."""
        return Path(path).resolve().relative_to(self.root.resolve()).as_posix()

    def page(self, title: str) -> tuple[str, str]:
        style = ("body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
                 "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;"
                 "padding:2px 6px;text-align:right}img{max-width:100%}pre{background:#f4f4f4;"
                 "padding:0.5em;overflow-x:auto}.fail{color:#b00}.pass{color:#070}")
        return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
                f"<title>{html.escape(title)}</title><style>{style}</style></head><body>"
                f"<h1>{html.escape(title)}</h1>" + "\n".join(self.html) + "</body></html>\n",
                f"# {title}\n\n" + "\n".join(self.md) + "\n")


def fmt(v: Any) -> str:
    """A table cell: numbers to 4 significant digits, dicts as k=v."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.4g}"
    if isinstance(v, dict):
        return " ".join(f"{k.split('.')[-1]}={fmt(x)}" for k, x in v.items()) or "-"
    return str(v)


def computed(point: dict, key: str) -> bool:
    """True when ``point`` has a computed value for ``key``: present, not NaN, not an empty
    variant (an unswept scene). A continuum point's COF is None or NaN where it has none
    (a normal point of bodies that couple, beta != 0, continuum/bem/moduli.fe_coupling)."""
    v = point.get(key)
    return not (v is None or v == {} or (isinstance(v, float) and math.isnan(v)))


class Renderer(NamedTuple):
    """What a study kind registers in continuum.report.page.RENDERERS: its section's
    ``title``; ``render(doc, path, data)``, which draws its tables (and the figures the
    report makes itself) for the results ``data`` read from ``path``; and the PNGs of its
    directory the section leaves out (``skip_images``: shown elsewhere, or drawn by
    ``render``). The page adds the directory's other PNGs, the points' field pictures and
    the command."""

    title: str
    render: Callable[[Doc, Path, dict], None]
    skip_images: frozenset[str] = frozenset()
