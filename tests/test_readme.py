"""The README's Python API snippet runs as written and prints what its comments say."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _snippet() -> str:
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## Python API\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1, "the Python API section has one snippet"
    return blocks[0]


def test_readme_snippet_runs(tmp_path):
    code = _snippet()
    env = {
        **os.environ,
        "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
        "CENTROID_FE_CACHE": str(tmp_path / "cache"),
        "MPLBACKEND": "Agg",
    }
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
        timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    # the comment after print(run) shows the start of the line it prints
    shown = re.search(r"print\(run\)\s+# (.*?)\.\.\.", code).group(1)
    assert lines[0].startswith(shown), (lines[0], shown)
    rms = dict(re.findall(r"^(\w+): rms/U = ([0-9.]+) \(FE error", proc.stdout, flags=re.M))
    assert set(rms) == {"cauchy", "homogenized"}
    assert all(0 < float(v) < 1 for v in rms.values())
    assert (tmp_path / "fig8-overlay.png").stat().st_size > 10_000
