"""A reader that closes the pipe early (`centroid-fe check | head`) is not an error."""

from __future__ import annotations

import subprocess
import sys

SNIPPET = """
import comparisons.cli as cli
import comparisons.cli.scenes as verb

def closed_pipe(args):
    raise BrokenPipeError(32, "Broken pipe")

verb.run = closed_pipe
raise SystemExit(cli.main(["scenes"]))
"""


def test_broken_pipe_exits_quietly() -> None:
    proc = subprocess.run([sys.executable, "-c", SNIPPET], capture_output=True, text=True)
    assert proc.returncode == 0
    assert "Traceback" not in proc.stderr and proc.stderr == ""
