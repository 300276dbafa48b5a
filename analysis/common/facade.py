"""A stage's public names, loaded on first use: what the workflow's library may take
from a stage (``analysis.<stage>.__all__``) without reaching into its modules, and
without paying every stage module's start-up where a job needs one name
(the dynamics modules compile with numba)."""

import importlib


def lazy_names(package: str, public: dict[str, str]):
    """(``__getattr__``, ``__dir__``) for ``package``'s ``__init__``: each name of
    ``public`` ({name: its module, relative to ``package``}) imported from its module
    when first asked for (PEP 562)."""

    def __getattr__(name: str):
        if name not in public:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = importlib.import_module(f"{package}.{public[name]}")
        return module if name == public[name] else getattr(module, name)

    def __dir__():
        return sorted(public)

    return __getattr__, __dir__
