"""Running scenes and comparing them with continua.

Run, mapping, compare, metrics, Griffith and the caches.
"""

from __future__ import annotations

from ._cache import (
    CACHE_ENV,
    FECache,
    FEValues,
    solve_key,
)
from ._compare import (
    MAX_LEVEL,
    RADIUS,
    START_LEVEL,
    Comparison,
    compare_scene,
    flatten,
)
from ._discrete import (
    EQUILIBRIUM_RTOL,
    DiscreteState,
    EquilibriumWarning,
    SplitBodyWarning,
    discrete_metrics,
    run_discrete,
)
from ._fe import (
    fe_values,
    solve_model,
)
from ._griffith import (
    GriffithError,
    GriffithTable,
    bond_count,
    deformed_area,
    discrete_stress_squared,
    griffith_beta,
    griffith_for_model,
    griffith_table,
    paper_breaking_energy,
)
from ._local import (
    NODES,
    local_convexity,
    local_polygon,
    turning_angles,
)
from ._mapping import (
    MIN_LOAD,
    ComparisonError,
    ContinuumSetup,
    comparison_time,
    continuum_domain,
    continuum_setup,
    leader_displacement,
)
from ._metrics import (
    DEE_FIT_FLOOR,
    ConvexityDefect,
    MetricError,
    StretchedExponentialFit,
    boundary_loop,
    convexity_defect,
    convexity_witness,
    directed_hausdorff,
    fit_stretched_exponential,
    hausdorff,
    max_error,
    polygon_area,
    rms_error,
)
from ._output import (
    comparison_arrays,
    comparison_files,
    write_comparison,
)
from ._rigid import rigid_fit, rigid_residual
from ._run import (
    RESULT_FILE,
    SUMMARY_FILE,
    RunOutcome,
    held_time,
    result_arrays,
    run_scene,
    summary,
    with_steps,
    write_run,
)
from ._runcache import (
    RunRecord,
    cache_root,
    cached_run,
    model_key,
)
from ._store import (
    DamagedEntry,
    Store,
    content_key,
    entry_checksum,
)

__all__ = [
    "CACHE_ENV",
    "FEValues",
    "FECache",
    "solve_key",
    "RADIUS",
    "MAX_LEVEL",
    "START_LEVEL",
    "Comparison",
    "compare_scene",
    "flatten",
    "EQUILIBRIUM_RTOL",
    "EquilibriumWarning",
    "SplitBodyWarning",
    "DiscreteState",
    "run_discrete",
    "discrete_metrics",
    "solve_model",
    "fe_values",
    "GriffithError",
    "GriffithTable",
    "discrete_stress_squared",
    "paper_breaking_energy",
    "griffith_beta",
    "deformed_area",
    "bond_count",
    "griffith_table",
    "griffith_for_model",
    "NODES",
    "turning_angles",
    "local_convexity",
    "local_polygon",
    "MIN_LOAD",
    "ComparisonError",
    "ContinuumSetup",
    "continuum_domain",
    "leader_displacement",
    "continuum_setup",
    "comparison_time",
    "MetricError",
    "rms_error",
    "max_error",
    "boundary_loop",
    "hausdorff",
    "directed_hausdorff",
    "convexity_defect",
    "ConvexityDefect",
    "convexity_witness",
    "polygon_area",
    "DEE_FIT_FLOOR",
    "StretchedExponentialFit",
    "fit_stretched_exponential",
    "rigid_fit",
    "rigid_residual",
    "comparison_arrays",
    "comparison_files",
    "write_comparison",
    "RunOutcome",
    "held_time",
    "run_scene",
    "with_steps",
    "result_arrays",
    "summary",
    "write_run",
    "RESULT_FILE",
    "SUMMARY_FILE",
    "RunRecord",
    "cache_root",
    "model_key",
    "cached_run",
    "DamagedEntry",
    "Store",
    "content_key",
    "entry_checksum",
]
