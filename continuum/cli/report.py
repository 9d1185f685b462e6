"""superlub report DIR [--title TEXT]

Turns any results directory (superlub dem / mesh / fe / compare / refine outputs, in DIR
or below it) into DIR/report.html, self-contained with its images embedded, and
DIR/report.md: scenes, tables, plots, 3D views, verdicts, versions, machine, commands.
"""
from pathlib import Path


def add_arguments(p):
    p.add_argument("directory", type=Path, help="results directory")
    p.add_argument("--title", help="report title (default: the directory's name)")


def run(args):
    from continuum.report.page import build_report
    page, md = build_report(args.directory, args.title)
    print(f"superlub report: {page} and {md}")
    return 0
