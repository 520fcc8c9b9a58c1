"""Parameter sweeps of scenes on dask.distributed: grids, phase diagrams, resumable tables."""

from __future__ import annotations

from ._catalogue import (
    SWEEPS_DIR,
    shipped_sweeps,
    sweep_file,
)
from ._errors import (
    SweepError,
)
from ._execute import (
    SweepTerminated,
    batches_of,
    dask_client,
    run_batches,
    terminate_as_interrupt,
)
from ._figures import (
    FIGURES_DIR,
    SweepResult,
    axis_coordinate,
    line_figure,
    lines_figure,
    map_figure,
    maps_figure,
    numeric_columns,
    phase_figure,
    sweep_figure,
    sweep_result,
    write_figures,
)
from ._overhead import (
    OverheadMeasure,
    measure_overhead,
)
from ._points import (
    Point,
    build_points,
    cell_text,
    point_hash,
    set_key,
)
from ._run import (
    POINTS_DIR,
    SweepOutcome,
    prepare_sweep,
    sweep,
)
from ._spec import (
    VERB_NAMES,
    Axis,
    FigureSpec,
    SweepSpec,
    load_sweep,
    parse_sweep,
)
from ._table import (
    CSV_FILE,
    FIXED_COLUMNS,
    META_FILE,
    SweepTable,
    csv_bytes,
    parse_cell,
    read_rows,
    read_sweep,
    summary_cell,
    write_table,
)
from ._task import (
    THREAD_ENV,
    PointTask,
    one_line_error,
    run_points,
    single_threaded_env,
)
from ._verbs import (
    CRACK_COLUMNS,
    RUN_COLUMNS,
    execute_point,
    summary_columns,
)

__all__ = [
    "SWEEPS_DIR",
    "sweep_file",
    "shipped_sweeps",
    "SweepError",
    "SweepTerminated",
    "terminate_as_interrupt",
    "dask_client",
    "batches_of",
    "run_batches",
    "FIGURES_DIR",
    "SweepResult",
    "axis_coordinate",
    "numeric_columns",
    "line_figure",
    "lines_figure",
    "phase_figure",
    "map_figure",
    "maps_figure",
    "sweep_figure",
    "sweep_result",
    "write_figures",
    "OverheadMeasure",
    "measure_overhead",
    "Point",
    "set_key",
    "point_hash",
    "build_points",
    "cell_text",
    "POINTS_DIR",
    "SweepOutcome",
    "sweep",
    "prepare_sweep",
    "VERB_NAMES",
    "Axis",
    "FigureSpec",
    "SweepSpec",
    "load_sweep",
    "parse_sweep",
    "CSV_FILE",
    "META_FILE",
    "FIXED_COLUMNS",
    "SweepTable",
    "summary_cell",
    "parse_cell",
    "csv_bytes",
    "write_table",
    "read_rows",
    "read_sweep",
    "THREAD_ENV",
    "PointTask",
    "run_points",
    "single_threaded_env",
    "one_line_error",
    "RUN_COLUMNS",
    "CRACK_COLUMNS",
    "summary_columns",
    "execute_point",
]
