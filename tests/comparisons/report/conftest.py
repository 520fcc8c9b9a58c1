"""Checks shared by the report's section tests."""

from __future__ import annotations

import pytest


@pytest.fixture
def same_recipe_keys():
    """``check(cold, warm)``: every figure of the ``{name: Section}`` built on a warm cache
    is a recipe keyed as the one built on a cold cache was.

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
