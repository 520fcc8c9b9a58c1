"""ParaView export and animations of run and compare outputs."""

from __future__ import annotations

from ._animate import (
    ANIMATION_FORMATS,
    animate_run,
    ffmpeg_available,
    frame_dee,
)
from ._fields import (
    NEVER,
    bond_break_steps,
    bond_cells,
    element_dee,
    intact_at,
    pad3,
    reference_points,
)
from ._load import (
    CompareData,
    ExportError,
    FEMesh,
    RunFrames,
    output_kind,
    read_compare,
    read_run,
)
from ._write import (
    FORMATS,
    pvd_text,
    run_steps,
    write_compare_export,
    write_run_export,
)

__all__ = [
    "ANIMATION_FORMATS",
    "animate_run",
    "ffmpeg_available",
    "frame_dee",
    "NEVER",
    "bond_cells",
    "bond_break_steps",
    "intact_at",
    "pad3",
    "reference_points",
    "element_dee",
    "ExportError",
    "RunFrames",
    "FEMesh",
    "CompareData",
    "output_kind",
    "read_run",
    "read_compare",
    "FORMATS",
    "run_steps",
    "pvd_text",
    "write_run_export",
    "write_compare_export",
]
