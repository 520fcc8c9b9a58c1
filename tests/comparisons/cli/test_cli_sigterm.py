"""SIGTERM unwinds a verb like Ctrl-C: the handler ``main`` installs while a verb runs.

The verbs' own SIGTERM tests (a subprocess stopped mid-run) live with their studies
(``test_bench.py``, ``test_stress.py``).
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

import comparisons.io as cio
from comparisons.cli import Terminated, _sigterm_as_interrupt


class Unhandled(Exception):
    """SIGTERM reached the test's own handler: nobody else took it."""


@pytest.fixture
def guard():
    """A SIGTERM handler of the test's, so a missing handler fails the test, not pytest."""

    def on_sigterm(signum, frame):
        raise Unhandled

    previous = signal.signal(signal.SIGTERM, on_sigterm)
    yield on_sigterm
    signal.signal(signal.SIGTERM, previous)


def test_sigterm_raises_terminated_and_the_handler_is_restored(guard):
    with pytest.raises(Terminated), _sigterm_as_interrupt():
        os.kill(os.getpid(), signal.SIGTERM)
    assert issubclass(Terminated, KeyboardInterrupt)  # every Ctrl-C clean-up applies
    assert signal.getsignal(signal.SIGTERM) is guard
    with pytest.raises(Unhandled):
        os.kill(os.getpid(), signal.SIGTERM)


def test_sigterm_between_the_renames_is_held_back_like_ctrl_c(guard, tmp_path, monkeypatch):
    real = os.replace
    calls = []

    def replace_then_terminate(src, dst):
        real(src, dst)
        calls.append(Path(dst).name)
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGTERM)  # would split the pair if it raised here

    monkeypatch.setattr(cio.os, "replace", replace_then_terminate)
    files = {"a.bin": cio.bytes_writer(b"a"), "b.bin": cio.bytes_writer(b"b")}
    with _sigterm_as_interrupt():
        try:
            cio.write_outputs(tmp_path / "d", files)
        except KeyboardInterrupt:  # (pytest would take it for the user's Ctrl-C)
            pytest.fail("SIGTERM interrupted the renames")
    assert calls == ["a.bin", "b.bin"]
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == ["a.bin", "b.bin"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
