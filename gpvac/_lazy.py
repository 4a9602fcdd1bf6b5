"""Package names that load on first use (PEP 562), so importing a package stays cheap."""

from __future__ import annotations

import importlib


def lazy_names(package: str, modules: dict):
    """``(__getattr__, __dir__, __all__)`` for a package whose ``modules`` map each module
    (absolute, or relative to ``package``) to the public names it defines, each module named
    once: ``{"run.checkpoint": ("latest_checkpoint", "save_checkpoint"), ...}``."""
    names: dict[str, str] = {}
    for left, right in modules.items():
        if isinstance(right, str):
            raise TypeError(f"{package}: {left!r}: map each module to a tuple of its names, not a name to a module")
        for name in right:
            if name in names:
                raise ValueError(f"{package}: {name!r} is exported from both {names[name]!r} and {left!r}")
            names[name] = left
    namespace = importlib.import_module(package).__dict__
    public = sorted(names)

    def __getattr__(name: str):
        module = names.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        full = module if module.startswith("gpvac.") else f"{package}.{module}"
        value = getattr(importlib.import_module(full), name)
        namespace[name] = value
        return value

    def __dir__():
        return public

    return __getattr__, __dir__, public
