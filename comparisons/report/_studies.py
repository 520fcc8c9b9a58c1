"""Report section: parameter studies run as sweeps (``centroid-fe sweep``).

Three studies, each a shipped sweep file: the stable/split phase diagram of the
Fig 14/15 load over ``s_f`` and the stop time, the plateau length of the Fig 18
notch against ``s_c - s_f``, and the shape error against the lattice size for
FNI and SNI. The section shows the full-size table when its own verb left it
under ``reports/sweeps/<name>/`` (with its date); otherwise the small version
of the grid, run by the report into its cache folder (a sweep resumes, so a
second build costs nothing), and it names the command for the full one. The
tiny (CI) report runs no sweep: it shows what exists and names the commands.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
from pathlib import Path

from ._context import Figure, Recipe, ReportContext, Section, Table, register_section

__all__ = ["STUDIES", "parameter_studies", "study_folder"]

#: (sweep name, caption, column drawn, what the figure shows)
STUDIES = (
    ("fig14-phase", "split", "Fig 14/15 load: split (filled) or stable over s_f and stop time"),
    ("fig18-plateau", "plateau", "Fig 18 notch: plateau length against s_c - s_f"),
    ("fig8-size-fni", "homogenized.rms", "FNI vs homogenized: rms/U against the lattice size"),
    ("fig8-size-sni", "homogenized.rms", "SNI vs homogenized: rms/U against the lattice size"),
)

SWEEPS = Path("reports/sweeps")


def study_folder(ctx: ReportContext, name: str, client=None) -> tuple[Path | None, str]:
    """The folder to read for study ``name`` and how it came to be there.

    ``client``: a dask client to run the small grid on (default: the sweep's own
    local cluster).
    """
    from ..sweep import sweep, sweep_file

    full = SWEEPS / name
    if (full / "sweep.csv").is_file():
        when = _dt.datetime.fromtimestamp((full / "sweep.csv").stat().st_mtime)
        return full, f"full grid, run {when:%Y-%m-%d %H:%M} (`centroid-fe sweep {name}`)"
    if ctx.config.tiny:
        return None, f"not run: `centroid-fe sweep {name}` fills it"
    small = _small_folder(ctx, name)
    ctx.status(f"{name}-small: sweep")
    sweep(
        sweep_file(f"{name}-small"), out=small, workers=2, client=client, quiet=True, figures=False
    )
    return small, f"small grid run by the report; the full one: `centroid-fe sweep {name}`"


def _small_folder(ctx: ReportContext, name: str) -> Path:
    return ctx.cache_dir / "sweeps" / f"{name}-small"


def _pending(ctx: ReportContext, name: str) -> bool:
    """Whether the report would have to run points of study ``name``'s small grid."""
    from ..sweep import prepare_sweep, read_rows, sweep_file

    if (SWEEPS / name / "sweep.csv").is_file() or ctx.config.tiny:
        return False
    _, points, _ = prepare_sweep(sweep_file(f"{name}-small"))
    rows = read_rows(_small_folder(ctx, name))
    return any(rows.get(p.hash, {}).get("status") != "ok" for p in points)


def _shared_client(ctx: ReportContext, stack: contextlib.ExitStack):
    """One local cluster for every study that has points to run (None when none has):
    starting a cluster costs about 2 s, once instead of once per study."""
    from ..sweep import dask_client

    if not any(_pending(ctx, name) for name, _, _ in STUDIES):
        return None
    return stack.enter_context(dask_client(workers=2))


@register_section(290, "Parameter studies: phase diagram, plateau growth, size convergence")
def parameter_studies(ctx: ReportContext) -> Section:
    from ..sweep import read_sweep, sweep_figure

    figures, rows = [], []
    with contextlib.ExitStack() as stack:
        client = _shared_client(ctx, stack)
        for name, column, caption in STUDIES:
            folder, how = study_folder(ctx, name, client)
            if folder is None:
                rows.append([name, "-", "-", how])
                continue
            table = read_sweep(folder)
            drawn = column if column in table.header else None
            ok = sum(1 for r in table.rows if r.get("status") == "ok")
            rows.append([name, len(table.rows), ok, how])
            figures.append(Figure(Recipe(sweep_figure, table, drawn), f"{caption} ({how})."))
    return Section(
        title="",
        claim=(
            "Where the crack stops stabilising as s_f falls and how that boundary moves with "
            "the stop time; how the almost-steady plateau grows as s_f approaches its critical "
            "value; how the shape error falls with the lattice size for each neighbourhood."
        ),
        figures=figures,
        tables=[Table("Sweeps", ["study", "points", "ok", "source"], rows)],
        verdict=None,
        verdict_text=(
            "These studies map parameter families; they carry no verdict of their own. The "
            "phase boundary is checked against the bisected critical threshold in the Fig 14/15 "
            "section."
        ),
    )
