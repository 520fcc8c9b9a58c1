"""The sweep files shipped with the package (``comparisons/sweep/studies/*.toml``), by name."""

from __future__ import annotations

import difflib
import tomllib
from pathlib import Path

__all__ = ["SWEEPS_DIR", "sweep_file", "shipped_sweeps"]

#: Directory of the shipped sweep files (package data).
SWEEPS_DIR = Path(__file__).resolve().parent / "studies"


def sweep_file(name_or_path: str | Path) -> Path:
    """The path of a sweep file: ``name_or_path`` itself if it is a file or looks like a
    path, else the shipped sweep of that name (e.g. ``"fig14-phase"``); close names are
    suggested when there is none."""
    p = Path(name_or_path)
    s = str(name_or_path)
    if isinstance(name_or_path, Path) or p.exists() or s.endswith(".toml") or "/" in s:
        return p
    shipped = SWEEPS_DIR / f"{s}.toml"
    if shipped.is_file():
        return shipped
    from ._errors import SweepError

    names = [q.stem for q in sorted(SWEEPS_DIR.glob("*.toml"))]
    close = difflib.get_close_matches(s, names, n=3)
    hint = f"did you mean {', '.join(repr(c) for c in close)}? " if close else ""
    raise SweepError(
        s,
        "sweep",
        f"no such file and no shipped sweep of that name; {hint}shipped: {', '.join(names)}",
    )


def shipped_sweeps() -> list[tuple[str, str]]:
    """``(name, first line of description)`` of every shipped sweep file, sorted by name."""
    out = []
    for path in sorted(SWEEPS_DIR.glob("*.toml")):
        with path.open("rb") as fh:
            desc = tomllib.load(fh).get("description", "")
        first = next((ln.strip() for ln in str(desc).splitlines() if ln.strip()), "")
        out.append((path.stem, first))
    return out
