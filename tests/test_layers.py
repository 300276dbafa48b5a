"""The stages import one way (analysis/__init__.py, docs/code-layout.md):
report -> dynamics, constraints -> store -> common; simulate -> common; common imports no
stage. Every import statement counts, those inside functions included, because a lazy
import is a dependency all the same. The workflow's library (workflow/lib) knows the
workflow only: of a stage it takes the public names of the stage's package
(``analysis.<stage>.__all__``), never a stage module, and of ``common`` what it likes."""

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LIBRARY = ROOT / "analysis"
WORKFLOW_LIB = ROOT / "workflow" / "lib"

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


def _public(stage: str, name: str) -> bool:
    return stage in MAY_IMPORT and name in importlib.import_module(f"analysis.{stage}").__all__


def package_uses(tree: ast.AST) -> list[tuple[int, str, str]]:
    """(line, stage, name) of each ``<stage>.<name>`` where the module bound a stage's
    package by ``from analysis import <stage>``."""
    bound = {alias.asname or alias.name: alias.name for node in ast.walk(tree)
             if isinstance(node, ast.ImportFrom) and node.module == "analysis"
             for alias in node.names if alias.name in MAY_IMPORT}
    return [(node.lineno, bound[node.value.id], node.attr) for node in ast.walk(tree)
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
            and node.value.id in bound]


def workflow_violations(paths, root: Path = WORKFLOW_LIB) -> list[str]:
    """Imports of workflow/lib modules that reach past a stage's public names: any
    ``analysis.<stage>.<module>``, or a name its package does not list in ``__all__``
    (imported from it, or used on the package bound by ``from analysis import
    <stage>``)."""
    found = []
    for path in paths:
        for line, module in imported_modules(path, root):
            parts = module.split(".")
            if parts[0] != "analysis" or len(parts) > 1 and parts[1] == "common":
                continue
            package = len(parts) == 2 and parts[1] in MAY_IMPORT  # its uses checked below
            if not (package or len(parts) == 3 and _public(parts[1], parts[2])):
                found.append(f"{path.relative_to(root)}:{line}: imports {module}")
        for line, stage, name in package_uses(ast.parse(path.read_text())):
            if not _public(stage, name):
                found.append(f"{path.relative_to(root)}:{line}: uses analysis.{stage}.{name}")
    return found


def test_the_workflow_library_takes_only_the_stages_public_names():
    paths = sorted(WORKFLOW_LIB.rglob("*.py"))
    assert len(paths) > 10
    assert workflow_violations(paths) == []


@pytest.mark.parametrize("source, wrong", [
    ("from analysis.dynamics.grid_store import frames_held\n", True),   # a stage module
    ("def f():\n    from analysis.store import netcdf\n", True),        # not public, lazy
    ("import analysis.simulate.protocol\n", True),
    ("from analysis import open_traj\n", True),                         # the facade
    ("from analysis.dynamics import frames_held\n", False),
    ("from analysis import dynamics\nx = dynamics.TAUS\n", False),
    ("from analysis import dynamics as d\nx = d.streaming\n", True),    # not public
    ("from analysis.common.atomic import write_json\n", False),
])
def test_the_workflow_check_catches_what_it_should(tmp_path, source, wrong):
    path = tmp_path / "shear_workflow" / "module.py"
    path.parent.mkdir(parents=True)
    path.write_text(source)
    assert bool(workflow_violations([path], tmp_path)) == wrong


@pytest.mark.parametrize("stage", ["simulate", "store", "dynamics"])
def test_every_public_name_of_a_stage_is_there(stage):
    package = importlib.import_module(f"analysis.{stage}")
    assert package.__all__ and dir(package) == sorted(package.__all__)
    for name in package.__all__:
        assert getattr(package, name) is not None
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        package.nothing
