"""Figures: lattices, fields, histories, fracture drawings and the shared style."""

from __future__ import annotations

from ._data import (
    FEField,
    Panel,
    Series,
    ZoomPanel,
)
from ._errormap import ERRORMAP_GID, ErrorMap, errormap_figure, length_profile_figure
from ._fields import (
    draw_field,
)
from ._fracture import (
    broken_lattice_figure,
    broken_ranks,
    crack_energy_figure,
    crack_history_figure,
    crack_snapshots_figure,
    draw_cracked_lattice,
    plateau_figure,
)
from ._gallery import (
    DPI,
    MAX_BYTES,
    png_bytes,
    write_gallery,
)
from ._grid import (
    PlotError,
    as_grid,
    boundary_polygon,
    finish_axes,
    grid_layout,
    grid_shape,
    grid_triangles,
    lattice_bonds,
    new_figure,
)
from ._histories import (
    energy_figure,
    mark_events,
    stretched_exponential,
)
from ._lattice import (
    LEADER_GID,
    draw_lattice,
    draw_leaders,
    lattices_figure,
)
from ._panels import (
    overlay_figure,
    panels_figure,
    share_limits,
    snapshots_figure,
)
from ._style import (
    COLORS,
    FIELD_CMAP,
    FIG_SQUARE,
    FIG_WIDE,
    MODEL_LABELS,
    PAGE_A4,
    RC,
    figure_style,
    model_color,
)
from ._zoom import (
    DEFECT_GID,
    LOCAL_HULL_GID,
    TURN_GID,
    TURN_MIN_GID,
    defect_label,
    draw_convexity,
    draw_local,
    local_label,
    vertex_overlay_figure,
    vertex_zoom_figure,
)

__all__ = [
    "FEField",
    "Panel",
    "ZoomPanel",
    "Series",
    "draw_field",
    "ErrorMap",
    "errormap_figure",
    "ERRORMAP_GID",
    "length_profile_figure",
    "broken_ranks",
    "draw_cracked_lattice",
    "broken_lattice_figure",
    "crack_snapshots_figure",
    "crack_energy_figure",
    "crack_history_figure",
    "plateau_figure",
    "MAX_BYTES",
    "DPI",
    "write_gallery",
    "png_bytes",
    "PlotError",
    "new_figure",
    "grid_shape",
    "grid_triangles",
    "lattice_bonds",
    "as_grid",
    "boundary_polygon",
    "finish_axes",
    "grid_layout",
    "energy_figure",
    "mark_events",
    "stretched_exponential",
    "LEADER_GID",
    "draw_lattice",
    "draw_leaders",
    "lattices_figure",
    "share_limits",
    "panels_figure",
    "snapshots_figure",
    "overlay_figure",
    "COLORS",
    "MODEL_LABELS",
    "RC",
    "PAGE_A4",
    "FIG_WIDE",
    "FIG_SQUARE",
    "FIELD_CMAP",
    "figure_style",
    "model_color",
    "DEFECT_GID",
    "LOCAL_HULL_GID",
    "TURN_GID",
    "TURN_MIN_GID",
    "draw_convexity",
    "draw_local",
    "defect_label",
    "local_label",
    "vertex_zoom_figure",
    "vertex_overlay_figure",
]
