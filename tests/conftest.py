"""Fixtures shared by the whole suite."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def shared_fe_cache(tmp_path_factory) -> Path:
    """One FE cache folder for the session, for tests that need FE numbers, not cache behaviour.

    A solve's key holds everything that determines it (problem, material,
    model, mesh level, probe points, code version), and a cached solve reads
    back bit for bit, so a test that finds its solve here gets the numbers it
    would have computed; tests of hits, misses and damaged entries keep a
    folder of their own.
    """
    return tmp_path_factory.mktemp("shared-fe-cache")
