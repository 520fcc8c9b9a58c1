"""The console script ends promptly with main's exit code, and loses no output doing so."""

from __future__ import annotations

import os
import subprocess
import sys
import threading

import pytest

import comparisons.cli as cli


class _Exited(Exception):
    def __init__(self, code: int):
        self.code = code


def _record_exit(monkeypatch) -> None:
    def fake_exit(code: int) -> None:
        raise _Exited(code)

    monkeypatch.setattr(cli.os, "_exit", fake_exit)


def test_alone_it_ends_at_once_with_mains_code(monkeypatch) -> None:
    _record_exit(monkeypatch)
    monkeypatch.setattr(cli, "main", lambda: 2)
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    with pytest.raises(_Exited) as got:
        cli.entry()
    assert got.value.code == 2


def test_with_another_thread_or_a_child_process_it_exits_the_normal_way(monkeypatch) -> None:
    import multiprocessing

    _record_exit(monkeypatch)
    monkeypatch.setattr(cli, "main", lambda: 3)
    monkeypatch.setattr(threading, "active_count", lambda: 2)
    with pytest.raises(SystemExit) as got:  # not os._exit: the thread is not cut off
        cli.entry()
    assert got.value.code == 3
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    monkeypatch.setattr(multiprocessing, "active_children", lambda: ["a child"])
    with pytest.raises(SystemExit) as got:
        cli.entry()
    assert got.value.code == 3


SNIPPET = """
import sys
sys.argv = ["centroid-fe"] + sys.argv[1:]
from comparisons.cli import entry
entry()
"""


def test_a_piped_listing_is_complete_and_a_bad_input_keeps_its_line_and_code(tmp_path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # buffered, as piped
    listing = subprocess.run(
        [sys.executable, "-c", SNIPPET, "scenes"],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert listing.returncode == 0
    want = subprocess.run(
        [sys.executable, "-c", "import sys; from comparisons.cli import main; sys.exit(main())",
         "scenes"],
        capture_output=True,
        text=True,
        timeout=120,
    )  # fmt: skip
    assert listing.stdout == want.stdout and "fig8-sni" in listing.stdout
    bad = tmp_path / "bad.toml"
    bad.write_text("[lattice]\nshape = 'x'\n")
    proc = subprocess.run(
        [sys.executable, "-c", SNIPPET, "run", str(bad), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert proc.returncode == 2
    assert proc.stderr.startswith("centroid-fe: error: ") and str(bad) in proc.stderr
    assert not (tmp_path / "out").exists()
