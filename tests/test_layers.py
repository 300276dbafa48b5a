"""The stages import one way (analysis/__init__.py, docs/code-layout.md):
report -> dynamics, constraints -> store -> common; simulate -> common; common imports no
stage. Every import statement counts, those inside functions included, because a lazy
import is a dependency all the same."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LIBRARY = ROOT / "analysis"

# What each stage may import besides itself.
MAY_IMPORT = {
    "common": set(),
    "simulate": {"common"},
    "store": {"common"},
    "dynamics": {"store", "common"},
    "constraints": {"store", "common"},
    "report": {"dynamics", "constraints", "store", "common"},
}


def module_name(path: Path, root: Path) -> str:
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path, root: Path) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in the file, nested ones included;
    ``from package import name`` counts as package.name (it may be a module)."""
    name = module_name(path, root)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([node.module] if node.module else [])])
            found += [(node.lineno, f"{base}.{alias.name}") for alias in node.names]
    return found


def stage_of(module: str) -> str | None:
    """The stage an ``analysis.<stage>...`` module belongs to; None outside the library,
    "" for the package's own facade (``analysis`` and its ``__all__`` names)."""
    parts = module.split(".")
    if parts[0] != "analysis":
        return None
    if len(parts) == 1 or parts[1] not in MAY_IMPORT:
        return ""
    return parts[1]


def violations(paths, root: Path = ROOT) -> list[str]:
    found = []
    for path in paths:
        own = stage_of(module_name(path, root))
        if own not in MAY_IMPORT:
            continue
        for line, module in imported_modules(path, root):
            target = stage_of(module)
            if target is None or target == own:
                continue
            if target == "" or target not in MAY_IMPORT[own]:
                found.append(f"{path.relative_to(root)}:{line}: {own} imports {module}")
    return found


def test_every_stage_imports_only_the_stages_below_it():
    paths = sorted(LIBRARY.rglob("*.py"))
    assert len(paths) > 50  # the walk found the library
    assert violations(paths) == []


@pytest.mark.parametrize("stage, source, wrong", [
    ("store", "from analysis.simulate.scene import SMALL\n", True),
    ("dynamics", "def f():\n    from analysis.constraints import structure\n", True),  # lazy
    ("simulate", "from analysis import open_traj\n", True),  # the facade reaches the store
    ("common", "from ..store import netcdf\n", True),  # relative
    ("report", "from analysis.dynamics.outputs import TAUS\n", False),
    ("dynamics", "from analysis.common import statistics\nimport numpy\n", False),
])
def test_the_check_catches_what_it_should(tmp_path, stage, source, wrong):
    path = tmp_path / "analysis" / stage / "module.py"
    path.parent.mkdir(parents=True)
    path.write_text(source)
    assert bool(violations([path], tmp_path)) == wrong
