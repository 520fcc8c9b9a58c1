"""Helpers shared by the report's section tests."""

from __future__ import annotations

import contextlib

import pytest


def _build(config, names, styled: bool) -> dict:
    """``{name: Section}`` of the sections whose title before its colon is in ``names``,
    built in a new context of ``config`` (under the report's figure style if ``styled``)."""
    from comparisons.figures import figure_style
    from comparisons.report import ReportContext, registered_sections

    ctx = ReportContext(config)
    out = {}
    with figure_style() if styled else contextlib.nullcontext():
        for _, title, build in registered_sections():
            name = title.split(":")[0]
            if name in names:
                out[name] = build(ctx)
    return out


@pytest.fixture(scope="session")
def build_sections():
    """``build(config, names, styled=False)``: see :func:`_build`."""
    return lambda config, names, styled=False: _build(config, names, styled)


@pytest.fixture
def same_recipe_keys():
    """``check(cold, warm)``: every figure of the ``{name: Section}`` built on a warm cache
    is a recipe keyed as the one built on a cold cache was; returns how many.

    What a cache gives back must be the values and types computed fresh, or the first
    warm build draws the figure again.
    """
    from comparisons.report import Recipe
    from comparisons.report._figcache import recipe_key

    def check(cold: dict, warm: dict) -> int:
        assert cold.keys() == warm.keys()
        n = 0
        for name, s in cold.items():
            assert all(isinstance(f.source, Recipe) for f in s.figures), name
            cold_keys = [recipe_key(f.source) for f in s.figures]
            warm_keys = [recipe_key(f.source) for f in warm[name].figures]
            assert None not in cold_keys and warm_keys == cold_keys, name
            n += len(cold_keys)
        return n

    return check
