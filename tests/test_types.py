"""The type hints that mypy checks (pyproject.toml [tool.mypy], run by `make lint`) are there:
every public function of dem_ref, meshes and continuum.api, and the studies' run and analyse
entry points, annotates each argument and its return.

mypy checks only the functions that carry hints (its default), so a public function left
without them would pass `make lint` unchecked; this test is what keeps the coverage.
"""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("dem_ref", "meshes", "continuum/api.py")
# the studies' entry points: (module path, qualified name)
STUDY_ENTRY_POINTS = (
    ("continuum/studies/dem.py", "run_dem"),
    ("continuum/studies/dem.py", "run_variant"),
    ("continuum/studies/fe.py", "run_fe"),
    ("continuum/studies/fe.py", "fe_variant"),
    ("continuum/studies/compare.py", "run_compare"),
    ("continuum/studies/compare.py", "analyse"),
    ("continuum/studies/refine.py", "run_refine"),
    ("continuum/studies/refine.py", "analyse_levels"),
    ("continuum/studies/convergence.py", "analyse"),
    ("continuum/studies/transition.py", "reanalyse"),
    ("continuum/studies/transition.py", "TransitionStudy.__init__"),
    ("continuum/studies/transition.py", "TransitionStudy.run"),
    ("continuum/studies/design/run.py", "run"),
    ("continuum/studies/design/study.py", "run_design"),
    ("continuum/studies/design/inverse.py", "inverse_design"),
    ("continuum/studies/design/check.py", "check_design"),
    ("continuum/studies/speed.py", "reduction_entries"),
    ("continuum/studies/speed.py", "write"),
    ("continuum/studies/distributed.py", "run_under_mpi"),
    ("continuum/studies/distributed.py", "Engine.__init__"),
    ("continuum/studies/distributed.py", "Engine.map"),
)


def functions(tree, public_only=True):
    """(qualified name, def node) of the functions of a module: module level and in classes,
    public ones only (no leading underscore, in a public class; __init__ and __call__ count)."""
    def walk(node, prefix, public):
        for n in ast.iter_child_nodes(node):
            if isinstance(n, ast.ClassDef):
                yield from walk(n, f"{prefix}{n.name}.", public and not n.name.startswith("_"))
            elif isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)):
                pub = public and (not n.name.startswith("_") or n.name in ("__init__", "__call__"))
                if pub or not public_only:
                    yield prefix + n.name, n
    yield from walk(tree, "", True)


def missing_hints(node):
    """The arguments of a def without an annotation (not self or cls), and "return" when it
    has no return annotation (not needed on __init__)."""
    a = node.args
    args = a.posonlyargs + a.args + a.kwonlyargs + [x for x in (a.vararg, a.kwarg) if x is not None]
    out = [x.arg for x in args if x.annotation is None and x.arg not in ("self", "cls")]
    if node.returns is None and node.name != "__init__":
        out.append("return")
    return out


def sources():
    for p in PACKAGES:
        path = ROOT / p
        yield from ([path] if path.is_file() else sorted(path.rglob("*.py")))


def test_the_check_finds_a_missing_hint():
    """The check itself, on source written here: what it must flag and what it must pass."""
    tree = ast.parse(
        "def ok(x: float, *a: int, k: str = '', **kw: bool) -> float: ...\n"
        "def bare(x, y: int): ...\n"
        "def _private(x): ...\n"
        "class C:\n"
        "    def __init__(self, n: int): ...\n"
        "    def m(self, v) -> None: ...\n"
        "class _Hidden:\n"
        "    def m(self, v): ...\n")
    found = {name: missing_hints(node) for name, node in functions(tree)}
    assert found == {"ok": [], "bare": ["x", "return"], "C.__init__": [], "C.m": ["v"]}


def test_public_functions_carry_hints():
    bare = [f"{path.relative_to(ROOT)}:{node.lineno} {name}: {', '.join(missing)}"
            for path in sources()
            for name, node in functions(ast.parse(path.read_text(encoding="utf-8")))
            if (missing := missing_hints(node))]
    assert not bare, "public functions without type hints:\n" + "\n".join(bare)


def test_study_entry_points_carry_hints():
    bare = []
    for rel, qualname in STUDY_ENTRY_POINTS:
        found = dict(functions(ast.parse((ROOT / rel).read_text(encoding="utf-8"))))
        assert qualname in found, f"{rel}: no {qualname} (renamed? update STUDY_ENTRY_POINTS)"
        if missing := missing_hints(found[qualname]):
            bare.append(f"{rel} {qualname}: {', '.join(missing)}")
    assert not bare, "study entry points without type hints:\n" + "\n".join(bare)
