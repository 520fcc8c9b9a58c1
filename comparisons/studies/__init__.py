"""Studies of the toolkit itself: benchmarks, stress studies and the regression check."""

from __future__ import annotations

from ._bench import (
    BENCH_FILE,
    highlights,
    load_bench,
    merge_bench,
    plot_bench,
    run_bench,
    write_bench,
)
from ._bench_config import (
    SECTIONS,
    BenchConfig,
    BenchError,
    benchmark_module,
)
from ._bench_plots import (
    bench_figures,
)
from ._bench_sections import (
    pareto_front,
)
from ._cases import (
    REGRESSION_SET,
    Case,
    case_metrics,
    default_baseline_path,
)
from ._check import (
    CheckReport,
    CheckRow,
    run_check,
    update_baseline,
    with_tolerances,
)
from ._noise import (
    FLOORS,
    PERTURBATIONS,
    SAFETY,
    Perturbation,
    measure_case,
    perturb_scene_document,
    tolerance,
)
from ._stress import (
    CASES,
    STRESS_FILE,
    load_stress,
    run_stress,
)
from ._stress_discrete import (
    nonfinite_run,
)
from ._stress_fe import (
    solve_report,
)
from ._stress_sizes import (
    SIZES,
    StressError,
)
from ._variants import (
    PULL,
    VARIANTS,
    Variant,
    convexity_variants,
    local_at_vertex,
)

__all__ = [
    "BENCH_FILE",
    "run_bench",
    "highlights",
    "write_bench",
    "load_bench",
    "merge_bench",
    "plot_bench",
    "SECTIONS",
    "BenchConfig",
    "BenchError",
    "benchmark_module",
    "bench_figures",
    "pareto_front",
    "Case",
    "REGRESSION_SET",
    "default_baseline_path",
    "case_metrics",
    "CheckRow",
    "CheckReport",
    "with_tolerances",
    "run_check",
    "update_baseline",
    "SAFETY",
    "FLOORS",
    "Perturbation",
    "PERTURBATIONS",
    "tolerance",
    "perturb_scene_document",
    "measure_case",
    "CASES",
    "STRESS_FILE",
    "run_stress",
    "load_stress",
    "nonfinite_run",
    "solve_report",
    "SIZES",
    "StressError",
    "VARIANTS",
    "PULL",
    "Variant",
    "convexity_variants",
    "local_at_vertex",
]
