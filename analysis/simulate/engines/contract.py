"""What the workflow needs of an engine: the adapter contract, as a typed Protocol.

An adapter is a module (``analysis/simulate/engines/<engine>.py``) that renders the
templates of ``templates/<engine>/``, runs the engine, and turns what the engine writes
into the store's inputs: dumps the store reads through the column maps below, contact
samples as contact records (``analysis.common.dumps``), the scene's data file in the
one format every engine reads (``analysis.common.data_file``), and the figures of its
logs (loop time, CPU time, version). After the store, nothing reads an engine file or
knows which engine ran. Adding an engine is an adapter module that satisfies
``EngineAdapter``, its templates and a scene file (``engine: <name>``).

``adapter(name)`` (the package's ``__init__``) checks a module against the Protocol
when it is loaded and names what is missing or has the wrong parameters.
"""

import inspect
from collections.abc import Callable, Mapping
from types import ModuleType, SimpleNamespace
from typing import Protocol

from analysis.simulate.protocol import RunSpec


class EngineAdapter(Protocol):
    """The names every engine adapter module defines (a module satisfies a Protocol
    structurally: its functions are the methods, without ``self``)."""

    BINARY: str  # the executable run (its default or an environment override)
    EngineError: type[Exception]  # raised with the engine's own error lines
    CONTACT_READING: str  # how contact forces are read, recorded in the store's files
    # {common name: the engine's dump column}, for the store: the preparation's static
    # dump, the per-cycle strobe frames, the quarter-cycle frames and the per-cycle
    # contact dumps (which may be contact records, read by their own field names).
    STATIC_COLUMNS: Mapping[str, str]
    STROBE_COLUMNS: Mapping[str, str]
    QUARTER_COLUMNS: Mapping[str, str]
    CYCLE_CONTACT_COLUMNS: Mapping[str, str]

    def check_installation(self) -> list[str]:
        """Raise EngineError if the engine cannot run the templates; else warnings."""

    def run_preparation(self, workdir, spec: RunSpec, template_dir, names: dict) -> dict:
        """Write the scene's data file, render and run the preparation; the geometry."""

    def run_chunk(self, workdir, spec: RunSpec, template_dir, chunk: int, geometry: dict,
                  names: dict, *, bare: bool = False,
                  on_step: Callable[[int], None] | None = None) -> None:
        """Render and run shear chunk ``chunk``; its contact samples end as records."""

    def engine_version(self, log_text: str) -> str:
        """The version banner of a log."""

    def loop_times(self, log_text: str) -> tuple[float, int]:
        """(loop seconds, atom-steps) summed over a log's runs."""

    def cpu_seconds(self, log_text: str) -> float:
        """CPU seconds of the same loops; NaN when the log does not say."""

    # The two-disk probe of the engine tests (templates/<engine>/probe.in.j2).
    def probe_params(self, mode: str, mu: float, files: dict) -> SimpleNamespace:
        """Parameters of the probe: mode collision, slide or spin."""

    def render(self, template_dir, name: str, params: SimpleNamespace) -> str:
        """A template of ``template_dir`` rendered with ``params``."""

    def run(self, input_file, log_file, ranks: int = 1, cwd=None, on_step=None) -> None:
        """Run the engine on an input; raise EngineError with its errors."""


def _members() -> tuple[list[str], dict[str, inspect.Signature]]:
    """The Protocol's attributes and its methods' signatures without ``self``."""
    attributes = list(EngineAdapter.__annotations__)
    methods = {}
    for name, value in vars(EngineAdapter).items():
        if inspect.isfunction(value) and not name.startswith("_"):
            signature = inspect.signature(value)
            methods[name] = signature.replace(parameters=list(signature.parameters.values())[1:])
    return attributes, methods


def _accepts(found: inspect.Signature, wanted: inspect.Signature) -> list[str]:
    """What of ``wanted``'s parameters a function of signature ``found`` cannot take,
    and what it requires that ``wanted`` does not give."""
    have = found.parameters
    extra_keywords = any(p.kind is p.VAR_KEYWORD for p in have.values())
    problems = []
    for name, p in wanted.parameters.items():
        if name in have:
            continue
        if not (extra_keywords and p.default is not p.empty):
            problems.append(f"takes no parameter {name!r}")
    for name, p in have.items():
        required = p.default is p.empty and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
        if required and name not in wanted.parameters:
            problems.append(f"requires {name!r}, which the contract does not give")
    return problems


def conformance_problems(module: ModuleType) -> list[str]:
    """Every way ``module`` falls short of EngineAdapter (empty: it conforms)."""
    attributes, methods = _members()
    problems = [f"no {name}" for name in attributes if not hasattr(module, name)]
    for name, wanted in methods.items():
        function = getattr(module, name, None)
        if not callable(function):
            problems.append(f"no function {name}")
            continue
        problems += [f"{name} {p}" for p in _accepts(inspect.signature(function), wanted)]
    return problems
