"""scikit-fem continua on the rectangle: Cauchy, homogenized lattice limit, strain gradient.

Never imports ``discrete``.  Heavy imports (scikit-fem, pyamg, meshio) happen
inside the solver modules, on first use.

Every solver has the signature ``solve_<name>(problem, material, *, level,
mesh=None, ...) -> Solution`` and is registered by name with what it accepts
(:func:`register_model`, :func:`get_model`, :func:`model_names`); a user model
is registered the same way.  :func:`refine_pair` is the one refinement loop.
"""

from __future__ import annotations

from .budget import Estimate, available_memory, check_budget
from .cauchy import solve_cauchy
from .gradient import one_length_constants, refine_towards, singular_points, solve_gradient
from .homogenized import solve_homogenized
from .mesh import grid_lines, patch_box, patch_elements, patch_facets, patch_nodes, square_mesh
from .problem import (
    ContinuumError,
    EdgeLoad,
    Material,
    PatchLoad,
    PointLoad,
    Problem,
    Rectangle,
)
from .refine import (
    TOLERANCE_FLOOR,
    Refined,
    check_tolerance,
    probe_difference,
    refine_pair,
    refinement_study,
    solve_to_tolerance,
)
from .registry import ModelEntry, get_model, model_names, register_model
from .solution import Solution

__all__ = [
    "ContinuumError",
    "EdgeLoad",
    "Estimate",
    "Material",
    "ModelEntry",
    "PatchLoad",
    "PointLoad",
    "Problem",
    "Rectangle",
    "Refined",
    "Solution",
    "TOLERANCE_FLOOR",
    "available_memory",
    "check_budget",
    "check_tolerance",
    "get_model",
    "grid_lines",
    "model_names",
    "one_length_constants",
    "patch_box",
    "patch_elements",
    "patch_facets",
    "patch_nodes",
    "probe_difference",
    "refine_pair",
    "refine_towards",
    "refinement_study",
    "register_model",
    "singular_points",
    "solve_cauchy",
    "solve_gradient",
    "solve_homogenized",
    "solve_to_tolerance",
    "square_mesh",
]
