"""Scenes, the comparison engine, identification, figures and exports: the public Python API.

The names below are what a script or a notebook needs; the wings
(:mod:`comparisons.scenes`, :mod:`comparisons.engine`, :mod:`comparisons.identify`,
:mod:`comparisons.sweep`, :mod:`comparisons.figures`, :mod:`comparisons.export`) hold
the rest::

    import comparisons as cf

    scene = cf.load_scene("fig8-fni")       # a shipped name or a path to a .toml file
    run = cf.run_scene(scene)               # the discrete model, as the scene's [run] says
    cmp = cf.compare_scene(scene)           # discrete equilibrium vs the scene's continua
    print(cmp.metrics["models"]["cauchy"]["rms"])

Every name is imported on first use (module ``__getattr__``), so ``import
comparisons`` is cheap and loads neither scikit-fem nor matplotlib: a
discrete-only run never pays for the continuum or the plotting code, and the
figure helpers import matplotlib only when they draw.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import Any

#: public name -> the wing that defines it
_HOME = {
    # scene files
    "load_scene": "scenes",
    "parse_scene": "scenes",
    "shipped_scenes": "scenes",
    "Scene": "scenes",
    # running and comparing
    "run_scene": "engine",
    "with_steps": "engine",
    "write_run": "engine",
    "RunOutcome": "engine",
    "compare_scene": "engine",
    "write_comparison": "engine",
    "Comparison": "engine",
    "continuum_setup": "engine",
    "fit_stretched_exponential": "engine",
    # parameter sweeps on dask.distributed
    "sweep": "sweep",
    "load_sweep": "sweep",
    "read_sweep": "sweep",
    # which continuum is the lattice
    "identify": "identify",
    "write_identification": "identify",
    # figures
    "overlay_figure": "figures",
    "vertex_zoom_figure": "figures",
    "energy_figure": "figures",
    "snapshots_figure": "figures",
    "broken_lattice_figure": "figures",
    "figure_style": "figures",
    "FEField": "figures",
    "Series": "figures",
    "ZoomPanel": "figures",
    # ParaView export and animations
    "write_run_export": "export",
    "write_compare_export": "export",
    "animate_run": "export",
    # errors a caller can act on
    "UserError": "errors",
    "SceneError": "errors",
    "RunFailed": "errors",
    # where a result came from
    "version": "provenance",
}

__all__ = sorted(_HOME)

#: public functions named like their wing (``identify``, ``sweep``): the wing is callable
_CALLABLE_WINGS = frozenset(n for n, home in _HOME.items() if n == home)


class _CallableWing(types.ModuleType):
    """A wing that can be called as the function it is named after.

    ``comparisons.identify`` is the wing ``comparisons.identify`` (so ``import
    comparisons.identify._fit as m`` and ``from comparisons.identify import fit``
    work as always) and ``comparisons.identify(scene, ...)`` calls the function
    ``comparisons.identify.identify``: one object whether or not the wing was
    imported before.
    """

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return getattr(self, self.__name__.rsplit(".", 1)[1])(*args, **kwargs)

    @property
    def __signature__(self) -> Any:
        import inspect

        return inspect.signature(getattr(self, self.__name__.rsplit(".", 1)[1]))


def _make_callable(module: types.ModuleType) -> types.ModuleType:
    if type(module) is types.ModuleType:
        module.__class__ = _CallableWing
    return module


def __getattr__(name: str) -> Any:
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'comparisons' has no attribute {name!r}")
    wing = importlib.import_module(f".{home}", __name__)
    value = _make_callable(wing) if name in _CALLABLE_WINGS else getattr(wing, name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


class _Package(types.ModuleType):
    """This package: a wing named like a public function becomes callable when it is bound.

    Importing a submodule binds it as an attribute of its package; for the
    names in :data:`_CALLABLE_WINGS` the wing is made callable at that moment,
    so ``comparisons.identify(...)`` works however the wing was first imported.
    """

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _CALLABLE_WINGS and isinstance(value, types.ModuleType):
            _make_callable(value)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
