"""Ctrl-C stops a quiet ``run`` promptly: exit 130, one line, nothing written.

Without a progress bar (stderr is a pipe here) the time loop still returns to
Python after every short compiled call, which is where the interrupt is raised.
The child marks when its first stepping call starts, so the signal surely
lands mid-run; the old behaviour (a 50,000-step call that ignores Ctrl-C to the
end) would keep it busy for tens of seconds.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import comparisons

CHILD = """
import sys
from pathlib import Path

import discrete.kernel as kernel
from comparisons.cli import main

marker, real = Path(sys.argv[1]), kernel.run_segment


def marked(*args):
    if args[2] > 0 and not marker.exists():  # the first call that steps
        marker.write_text("stepping")
    return real(*args)


kernel.run_segment = marked
sys.exit(main(sys.argv[2:]))
"""

SCENE = """
name = "long-quiet"
description = "A run far too long to finish in a test: 150x150, a vertex pulled for 10^6 steps."

[lattice]
shape = [150, 150]
order = 1

[[leaders]]
at = [[149, 149]]
motion = { velocity = [1e-6, 1e-6] }

[run]
steps = 1000000
"""


def test_sigint_stops_a_quiet_run_mid_call_and_writes_nothing(tmp_path):
    root = Path(comparisons.__file__).resolve().parents[1]
    scene = tmp_path / "long.toml"
    scene.write_text(SCENE)
    marker, out = tmp_path / "stepping", tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(root), "CENTROID_FE_CACHE": str(tmp_path / "cache")}
    env.pop("CI", None)
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(marker), "run", str(scene), "--out", str(out)],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 120
    while not marker.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the run did not start stepping in time"
        time.sleep(0.02)
    time.sleep(0.3)  # well inside the stepping, past the first few calls
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=10)  # a 50,000-step call would hold it far longer
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise AssertionError("Ctrl-C was not honoured within 10 s of a quiet run") from None
    assert proc.returncode == 130, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted" in lines[0], err
    assert not out.exists()
    left = sorted(p.name for p in tmp_path.rglob("*") if p.suffix == ".tmp" or ".tmp" in p.name)
    assert left == []
