"""Modules imported on first use.

scipy is most of what ``import facecore`` costs (scipy.spatial about a second on a loaded
2-core machine, scipy.sparse half of that), and the editor's window waits for that import
although it needs scipy only once a face is worked on. A module named here is imported the
first time it is used, by whichever call needs it first (the import system's own lock makes a
first use from two threads at once safe); after that a use costs an attribute look-up more.

``tests/core/test_boundaries.py`` checks in a fresh process that ``import facecore`` and
``import app.mainwindow`` load no scipy.
"""
from __future__ import annotations

import importlib
from types import ModuleType


class LazyModule:
    """Stands for the module ``name`` (``"scipy.sparse"``): reading an attribute imports the
    module once and returns the module's attribute."""

    __slots__ = ("_name", "_module")

    def __init__(self, name: str):
        self._name = name
        self._module: ModuleType | None = None

    def __getattr__(self, attribute: str):
        # only called for what the stand-in lacks itself: the module's own names
        module = self._module
        if module is None:
            module = self._module = importlib.import_module(self._name)
        return getattr(module, attribute)

    def __repr__(self) -> str:
        state = "imported" if self._module is not None else "not imported yet"
        return f"<lazy module {self._name!r}, {state}>"


def lazy_module(name: str) -> LazyModule:
    """A stand-in for ``import name`` that imports it on first use (see the module docstring)."""
    return LazyModule(name)


def lazy_callable(module: str, name: str):
    """A stand-in for ``from module import name`` where ``name`` is a function or a class that
    is only called (``cKDTree(points)``): the first call imports ``module``."""

    def call(*args, **kwargs):
        return getattr(importlib.import_module(module), name)(*args, **kwargs)

    call.__name__ = call.__qualname__ = name
    call.__doc__ = f"``{module}.{name}``, imported on its first call."
    return call


def lazy_exports(package: str, exports: dict[str, tuple[str, ...]]):
    """``(__getattr__, __dir__)`` for a package whose public names are imported on first use.

    ``exports`` maps each submodule (relative, ``".actor"``) to the names the package re-exports
    from it: ``fc.Actor`` imports ``facecore.actor`` the first time it is read and then is an
    ordinary attribute of the package. A name that is none of these but a submodule's
    (``fc.transforms``) imports that submodule, as an eager ``from . import`` used to provide
    it. ``from facecore import Actor`` works through the same hook. A name may be renamed as an
    import renames it: ``"SUFFIX as PROJECT_SUFFIX"``.
    """
    where = {}   # exported name -> (module, its name there)
    for module, names in exports.items():
        for entry in names:
            own, _, exported = entry.partition(" as ")
            where[exported or own] = (module, own)

    def __getattr__(name: str):
        if name not in where:
            if name.startswith("__"):
                raise AttributeError(f"module {package!r} has no attribute {name!r}")
            try:
                return importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as exc:
                if exc.name != f"{package}.{name}":
                    raise   # the submodule exists but something it imports does not
                raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        module, own = where[name]
        value = getattr(importlib.import_module(module, package), own)
        setattr(importlib.import_module(package), name, value)   # later reads skip this hook
        return value

    def __dir__() -> list[str]:
        return sorted(set(importlib.import_module(package).__dict__) | set(where))

    return __getattr__, __dir__
