"""Studies of the toolkit itself: benchmarks, stress studies and the regression check."""

from __future__ import annotations

from ._bench import (
    BENCH_FILE,
    SECTIONS,
    BenchConfig,
    BenchError,
    benchmark_module,
    load_bench,
    plot_bench,
    run_bench,
    write_bench,
)
from ._check import (
    REGRESSION_SET,
    Case,
    CheckReport,
    CheckRow,
    case_metrics,
    default_baseline_path,
    run_check,
    update_baseline,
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
    SIZES,
    STRESS_FILE,
    StressError,
    load_stress,
    nonfinite_run,
    run_stress,
    solve_report,
)

__all__ = [
    "SECTIONS",
    "BENCH_FILE",
    "BenchConfig",
    "BenchError",
    "run_bench",
    "write_bench",
    "load_bench",
    "plot_bench",
    "benchmark_module",
    "REGRESSION_SET",
    "Case",
    "CheckRow",
    "CheckReport",
    "default_baseline_path",
    "case_metrics",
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
    "SIZES",
    "STRESS_FILE",
    "StressError",
    "run_stress",
    "load_stress",
    "solve_report",
    "nonfinite_run",
]
