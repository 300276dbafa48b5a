"""Engine adapters: everything that differs between LAMMPS and LIGGGHTS outside the
input templates (data-file layout, dump column names, log parsing). After the store
step nothing knows which engine ran.

Every adapter module offers the same names: ``run_preparation``, ``run_chunk``,
``CHUNK_OUTPUTS``, the dump column maps ``STATIC_COLUMNS``, ``STROBE_COLUMNS``,
``QUARTER_COLUMNS``, ``CONTACT_COLUMNS``, and the readers ``atom_types``,
``atom_count``, ``loop_times``, ``engine_version``. Scripts pick one with
``adapter(cfg["engine"])`` and never branch on the engine themselves."""

import importlib
from types import ModuleType

ENGINES = ("lammps", "liggghts")


class EngineError(RuntimeError):
    """The engine stopped with an error; the message is the engine's own."""


def adapter(engine: str) -> ModuleType:
    """The adapter module of ``engine`` (a value of the config key ``engine``)."""
    if engine not in ENGINES:
        raise ValueError(f"engine: unknown engine {engine!r}; known: {', '.join(ENGINES)}")
    return importlib.import_module(f"{__name__}.{engine}")
