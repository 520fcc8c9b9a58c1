"""Atomic output: a run that fails or is interrupted leaves nothing half-written.

Every output file is first written to a hidden temporary file in its final
directory and then moved over its final name with :func:`os.replace` (atomic
on POSIX and Windows within one file system). :func:`write_outputs` does this
for a whole set of files: all temporaries are written before the first rename,
and if anything fails (including ``KeyboardInterrupt``) the temporaries are
removed and so is every directory the call created, so no new empty directory
is left behind either. Ctrl-C is held back during the renames themselves, so a
new file is never paired with an old one.

Serialise what can fail cheaply (JSON) *before* calling these writers:
:func:`json_writer` serialises at once and raises on values JSON cannot hold.
Every JSON output goes through :func:`json_ready` (non-finite floats become
``null``).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import math
import os
import signal
import tempfile
import threading
from collections.abc import Callable, Mapping
from pathlib import Path, PurePath
from typing import BinaryIO

import numpy as np

from .errors import UserError

__all__ = [
    "OutputError",
    "Writer",
    "npz_writer",
    "bytes_writer",
    "json_ready",
    "json_bytes",
    "json_writer",
    "write_atomic",
    "write_outputs",
    "check_output_dir",
    "read_json_document",
]

#: Writes one file's content to an open binary file object.
Writer = Callable[[BinaryIO], None]


class OutputError(UserError):
    """An output location cannot be used (e.g. the output directory is a file)."""


def npz_writer(arrays: Mapping[str, np.ndarray], *, compressed: bool = False) -> Writer:
    """A :data:`Writer` for a ``.npz`` archive of ``arrays`` (no pickles)."""
    arrays = {k: np.asarray(v) for k, v in arrays.items()}
    for k, v in arrays.items():
        if v.dtype == object:
            raise TypeError(f"array {k!r} has dtype object; npz outputs hold plain arrays only")

    def write(fh: BinaryIO) -> None:
        (np.savez_compressed if compressed else np.savez)(fh, **arrays)

    return write


def bytes_writer(data: bytes) -> Writer:
    """A :data:`Writer` for ready-made bytes."""

    def write(fh: BinaryIO) -> None:
        fh.write(data)

    return write


def json_ready(obj: object, *, other: Callable[[object], object] | None = None) -> object:
    """``obj`` as plain JSON values: the one treatment every JSON output of the toolkit gets.

    Mappings get string keys, tuples and arrays become lists, numpy scalars
    Python numbers, dates and times ISO text, paths strings, and a float that is
    not finite (nan, inf) becomes ``null``. Anything else raises ``TypeError``
    unless ``other`` converts it (e.g. ``repr`` for diagnostics).
    """
    if isinstance(obj, Mapping):
        return {str(k): json_ready(v, other=other) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_ready(v, other=other) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_ready(obj.tolist(), other=other)
    if isinstance(obj, np.generic):
        obj = obj.item()
    if obj is None or isinstance(obj, bool | int | str):
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, _dt.date | _dt.time):
        return obj.isoformat()
    if isinstance(obj, PurePath):
        return str(obj)
    if other is not None:
        return other(obj)
    raise TypeError(f"{type(obj).__name__} is not a JSON value")


def json_bytes(obj: object) -> bytes:
    """:func:`json_ready` ``obj`` as indented UTF-8 JSON, newline-terminated."""
    text = json.dumps(json_ready(obj), indent=2, allow_nan=False, sort_keys=False)
    return (text + "\n").encode("utf-8")


def json_writer(obj: object) -> Writer:
    """A :data:`Writer` of ``obj`` as JSON, serialised now (a bad value fails before any file)."""
    return bytes_writer(json_bytes(obj))


def read_json_document(
    path: str | Path, filename: str, error: type[Exception], what: str, hint: str
) -> tuple[Path, dict]:
    """Read a JSON object from ``path`` (or ``path/filename`` if it is a folder).

    Raises ``error`` with one line naming the file: missing ("no ``what``", with
    ``hint``, the command that writes it), not JSON, or not a JSON object.
    """
    p = Path(path)
    if p.is_dir():
        p = p / filename
    try:
        doc = json.loads(p.read_text())
    except FileNotFoundError:
        raise error(f"{p}: no {what} (run `{hint}`)") from None
    except json.JSONDecodeError as e:
        raise error(f"{p}: not valid JSON ({e})") from None
    if not isinstance(doc, dict):
        raise error(f"{p}: not a JSON object")
    return p, doc


def check_output_dir(path: str | Path) -> Path:
    """Fail early (before any computation) if ``path`` cannot become an output directory."""
    p = Path(path)
    for q in (p, *p.parents):
        if q.exists():
            if not q.is_dir():
                raise OutputError(f"{q}: --out: exists and is not a directory")
            if not os.access(q, os.W_OK | os.X_OK):
                raise OutputError(f"{q}: --out: directory is not writable")
            break
    return p


def write_atomic(path: str | Path, writer: Writer) -> Path:
    """Write one file atomically (its directory must exist)."""
    return write_outputs(Path(path).parent, {Path(path).name: writer})[0]


def write_outputs(directory: str | Path, files: Mapping[str, Writer]) -> list[Path]:
    """Write several files into ``directory``, all or nothing.

    Parameters
    ----------
    directory : path
        Created (with missing parents) if needed; removed again on failure if
        this call created it.
    files : mapping of file name -> Writer
        Plain names (no separators).

    Returns
    -------
    list of Path
        The final paths, in the order given.
    """
    directory = Path(directory)
    for name in files:
        if Path(name).name != name or name in ("", ".", ".."):
            raise ValueError(f"output file names must be plain names (got {name!r})")
    created: list[Path] = []
    temps: dict[str, Path] = {}
    done = False
    try:
        created = _make_dirs(directory)
        for name, writer in files.items():
            temps[name] = _write_temp(directory, name, writer)
        finals = []
        with _sigint_deferred():  # the renames belong together: no Ctrl-C between them
            for name, tmp in temps.items():
                final = directory / name
                os.replace(tmp, final)
                finals.append(final)
            done = True
        return finals
    finally:
        if not done:
            for tmp in temps.values():
                with contextlib.suppress(OSError):
                    tmp.unlink()
            for d in reversed(created):
                with contextlib.suppress(OSError):
                    d.rmdir()  # only succeeds if empty: never removes others' files


@contextlib.contextmanager
def _sigint_deferred():
    """Hold back SIGINT (main thread only) while the final renames run.

    All data is on disk by then; the renames take microseconds, and an
    interrupt between two of them would pair a new file with an old one. A
    Ctrl-C that arrives meanwhile is dropped: the write it would have stopped
    is already complete.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    try:
        previous = signal.signal(signal.SIGINT, lambda *_: None)
    except ValueError:  # pragma: no cover - not the main interpreter
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _write_temp(directory: Path, name: str, writer: Writer) -> Path:
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=directory)
    tmp_path = Path(tmp)
    try:
        with os.fdopen(fd, "wb") as fh:
            writer(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp_path, 0o666 & ~_umask())
    except BaseException:
        with contextlib.suppress(OSError):
            tmp_path.unlink()
        raise
    return tmp_path


def _make_dirs(directory: Path) -> list[Path]:
    """Create ``directory`` and missing parents; return those created, outermost first."""
    missing = []
    d = directory
    while not d.exists():
        missing.append(d)
        if d.parent == d:
            break
        d = d.parent
    created = []
    try:
        for m in reversed(missing):
            try:
                m.mkdir()
            except FileExistsError:
                if not m.is_dir():
                    raise
                continue  # another writer made it meanwhile: it is not ours to remove
            created.append(m)
    except BaseException:
        for m in reversed(created):
            with contextlib.suppress(OSError):
                m.rmdir()
        raise
    if not directory.is_dir():
        raise OutputError(f"{directory}: --out: exists and is not a directory")
    return created


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
