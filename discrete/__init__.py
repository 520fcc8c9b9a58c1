"""The centroid-based propagating interaction lattice (Della Corte et al. 2017).

``import discrete`` pulls in numpy, scipy and numba only (no scikit-fem, no
matplotlib).
"""

from __future__ import annotations

from .energy import bond_energies, dee
from .equilibrium import centroids, equilibrium
from .fracture import components
from .lattice import Lattice, LatticeError
from .leaders import LeaderGroup, MotionError, Path, Still, Velocity
from .model import Fracture, Initial, Model, ModelError
from .rules import (
    direct_possible,
    equilibrium_residual,
    load_scale,
    padded_with_leaders,
    prescribed_at,
)
from .simulate import NumericalError, Result, simulate
from .spectral import spectral_field
from .stencil import Stencil, box_coefficients, stencil_of

__all__ = [
    "Lattice",
    "Velocity",
    "Path",
    "Still",
    "LeaderGroup",
    "Initial",
    "Fracture",
    "Model",
    "Result",
    "simulate",
    "equilibrium",
    "centroids",
    "dee",
    "bond_energies",
    "components",
    "Stencil",
    "stencil_of",
    "box_coefficients",
    "spectral_field",
    "NumericalError",
    "ModelError",
    "LatticeError",
    "MotionError",
    "prescribed_at",
    "direct_possible",
    "padded_with_leaders",
    "equilibrium_residual",
    "load_scale",
]
