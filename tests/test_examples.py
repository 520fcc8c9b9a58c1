"""Every script in examples/ runs at reduced size and prints the number it is about.

Each script is run as a user runs it (a fresh interpreter, the working
directory elsewhere, an empty FE cache) with ``CENTROID_FE_EXAMPLE_SMALL=1``;
its last line is ``name = value``, checked against the value the script
printed when it was written (the pattern of scikit-fem's example tests), and
the figures it promises must exist.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

#: script -> (printed name, expected value, relative tolerance, files written into OUT_DIR)
CASES = {
    "opposed_corners.py": ("rms_homogenized", 0.1069607749, 1e-6, ("error_map.png",)),
    "vertex_pull.py": ("turn_min_fni", -5.872075087, 1e-8, ("vertex_zoom.png",)),
    "crack_stable_vs_split.py": (
        "broken_split",
        84,
        0,
        ("fig14-crack-stable.png", "fig15-crack-split.png", "dee.png"),
    ),
    "identify_patch.py": ("patch", 0.05137970984, 1e-3, ("identify.json",)),
    "custom_model.py": ("rms_cauchy_third", 0.1887039692, 1e-6, ()),
    "chain_1d.py": ("fit_b", 0.2467036994, 1e-6, ("dee.png",)),  # fit window E/E0 > 1e-6
}


def _run(script: str, tmp_path: Path, small: bool = True) -> tuple[str, Path]:
    out = tmp_path / "out"
    env = {
        **os.environ,
        "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
        "CENTROID_FE_CACHE": str(tmp_path / "cache"),
        "MPLBACKEND": "Agg",
    }
    env.pop("CENTROID_FE_EXAMPLE_SMALL", None)
    if small:
        env["CENTROID_FE_EXAMPLE_SMALL"] = "1"
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / script), str(out)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout, out


def _last_number(stdout: str, name: str) -> float:
    last = stdout.strip().splitlines()[-1]
    m = re.fullmatch(rf"{re.escape(name)} = (\S+)", last)
    assert m, f"last line {last!r} is not '{name} = <number>'"
    return float(m.group(1))


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(CASES)


@pytest.mark.parametrize("script", sorted(CASES))
def test_example(script, tmp_path):
    name, expected, rel, files = CASES[script]
    stdout, out = _run(script, tmp_path)
    assert _last_number(stdout, name) == pytest.approx(expected, rel=rel, abs=0)
    for f in files:
        assert (out / f).stat().st_size > 0, f
    assert not (tmp_path / "reports").exists()  # OUT_DIR is honoured


@pytest.mark.slow
def test_opposed_corners_full_size_has_all_three_models(tmp_path):
    stdout, out = _run("opposed_corners.py", tmp_path, small=False)
    for model in ("cauchy", "homogenized", "second_gradient"):
        assert re.search(rf"^{model} +rms/U = ", stdout, re.M), model
    assert (out / "error_map.png").exists()
