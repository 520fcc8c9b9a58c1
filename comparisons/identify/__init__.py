"""Which continuum is the lattice: fit continuum parameters to a scene's discrete equilibrium.

:func:`identify` fits any subset of ``poisson``, ``length``, ``patch`` and
``offset`` of one continuum model (``cauchy``, ``second_gradient``,
``homogenized``) to the direct equilibrium of a static scene, minimising
``rms / U`` of ``u_D - u_C`` at the lattice nodes (see :mod:`._fit` for the
grid, the local least squares, the profiles and the intervals).
:func:`write_identification` writes ``identify.json`` and the profile figure.
"""

from __future__ import annotations

from ._fit import GRID, GRID_LEVEL, Identification, describe, fit, poisson_2d
from ._objective import PARAMETERS, IdentifyError, Objective, Parameter, parameters_for
from ._output import identify, identify_document, profile_figure, write_identification

__all__ = [
    "GRID",
    "GRID_LEVEL",
    "Identification",
    "describe",
    "fit",
    "poisson_2d",
    "PARAMETERS",
    "IdentifyError",
    "Objective",
    "Parameter",
    "parameters_for",
    "identify",
    "identify_document",
    "profile_figure",
    "write_identification",
]
