"""Engine adapters: everything that differs between LAMMPS and LIGGGHTS outside the
input templates (run parameters, dump column names, log parsing), each module
satisfying ``contract.EngineAdapter``. After the store step nothing knows which engine
ran. Scripts pick one with ``adapter(cfg["engine"])`` and never branch on the engine
themselves."""

import importlib
from functools import cache
from types import ModuleType

ENGINES = ("lammps", "liggghts")


class EngineError(RuntimeError):
    """The engine stopped with an error; the message is the engine's own."""


@cache
def adapter(engine: str) -> ModuleType:
    """The adapter module of ``engine`` (a value of the config key ``engine``), checked
    against the contract once."""
    if engine not in ENGINES:
        raise ValueError(f"engine: unknown engine {engine!r}; known: {', '.join(ENGINES)}")
    from analysis.simulate.engines.contract import conformance_problems

    module = importlib.import_module(f"{__name__}.{engine}")
    problems = conformance_problems(module)
    if problems:
        raise TypeError(f"the {engine} adapter ({module.__file__}) does not satisfy "
                        f"analysis.simulate.engines.contract.EngineAdapter: "
                        + "; ".join(problems))
    return module
