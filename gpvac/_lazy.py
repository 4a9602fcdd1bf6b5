"""Package names that load on first use (PEP 562), so importing a package stays cheap."""

from __future__ import annotations

import importlib


def lazy_names(package: str, names: dict[str, str]):
    """``(__getattr__, __dir__, __all__)`` for a package whose ``names`` map each public name
    to the module (absolute, or relative to ``package``) that defines it."""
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
