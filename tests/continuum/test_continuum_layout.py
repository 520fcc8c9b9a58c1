"""The continuum package: small modules with one job, a stable public surface, no upward imports."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import continuum
import continuum.gradient

PACKAGE = Path(continuum.__file__).parent


def test_every_module_is_under_400_lines():
    sizes = {p.name: len(p.read_text().splitlines()) for p in PACKAGE.glob("*.py")}
    assert sizes and max(sizes.values()) < 400, sizes


def test_public_names_stay_importable():
    for name in continuum.__all__:
        assert hasattr(continuum, name), name
    for name in (
        "solve_gradient",
        "singular_points",
        "refine_towards",
        "one_length_constants",
        "gradient_stiffness",
        "mindlin_matrix",
        "RESIDUAL_LIMIT",
    ):
        assert name in continuum.gradient.__all__ and hasattr(continuum.gradient, name), name


def test_continuum_imports_neither_discrete_nor_comparisons():
    code = (
        "import sys, continuum; "
        "bad = [m for m in sys.modules if m.split('.')[0] in ('discrete', 'comparisons')]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    root = PACKAGE.parent
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=root)
    assert proc.returncode == 0, proc.stdout + proc.stderr
