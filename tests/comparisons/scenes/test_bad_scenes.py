"""The malformed-scene corpus (tests/data/bad_scenes/): every file is rejected cleanly.

Rejected means: exit code 2, exactly one line on stderr naming the file and the
key given by the file's ``# expect: <key>`` header, nothing on stdout, nothing
written (the output directory is not even created).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from comparisons.cli import main

CORPUS = Path(__file__).resolve().parents[2] / "data" / "bad_scenes"
FILES = sorted(CORPUS.glob("*.toml"))
_EXPECT = re.compile(rb"^# expect: (\S+)")


def _expected_key(path: Path) -> str:
    m = _EXPECT.match(path.read_bytes())
    assert m, f"{path.name} must start with '# expect: <key>'"
    return m.group(1).decode()


def test_corpus_is_large_and_documented():
    assert len(FILES) >= 130
    assert (CORPUS / "README.md").is_file()
    keys = {_expected_key(f) for f in FILES}
    # the categories the corpus must cover are all present: syntax, unknown keys, types,
    # sizes, inputs files, leaders; bounds (memory, step clock, FE level and tolerance,
    # nesting); semantic traps (threshold, conflicting leaders); neighbourhoods
    for k in (
        "syntax",
        "lattice.shap",
        "lattice.spacing",
        "run.steps",
        "initial.path",
        "leaders",
        "lattice.shape",
        "lattice.order",
        "run.record",
        "leaders[0].release",
        "leaders[0].motion.path[1][0]",
        "continuum.refine",
        "continuum.tolerance",
        "fracture.threshold",
        "leaders[1].frame",
        "lattice.weights",
        "lattice.neighbourhood",
        "initial.exponent",
    ):
        assert k in keys, k


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_bad_scene_rejected(path: Path, tmp_path: Path, capsys):
    key = _expected_key(path)
    out = tmp_path / "out"
    code = main(["run", str(path), "--out", str(out), "--quiet"])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    line = lines[0]
    assert line.startswith("centroid-fe: error: ")
    assert f"{path}: {key}: " in line, line
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []
