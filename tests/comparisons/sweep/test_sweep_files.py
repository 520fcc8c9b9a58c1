"""Sweep files and points: dotted keys, zipped axes, linspace, hashes, refusals (no cluster)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from comparisons.cli import main
from comparisons.scenes import parse_scene
from comparisons.sweep import (
    SweepError,
    build_points,
    load_sweep,
    point_hash,
    prepare_sweep,
    set_key,
    shipped_sweeps,
)

STRIP = """
name = "strip"
description = "A 5x4 FNI strip: left frame held, right edge pulled along x."

[lattice]
shape = [5, 4]
order = 1

[[leaders]]
frame = "left"
motion = "still"

[[leaders]]
edge = "right"
motion = { velocity = [0.05, 0.0], until = 20 }

[fracture]
threshold = 1.15

[run]
steps = 40
record = ["final", "broken"]
"""


def write_sweep(folder: Path, body: str, scene: str = STRIP) -> Path:
    (folder / "strip.toml").write_text(scene)
    path = folder / "study.toml"
    path.write_text('scene = "strip.toml"\n' + textwrap.dedent(body))
    return path


def test_set_key_walks_tables_and_arrays_by_index():
    doc = {"leaders": [{"motion": {"velocity": [1, 0]}}, {"at": [[0, 0]]}], "run": {}}
    set_key(doc, "leaders.0.motion.velocity", [0.2, 0.1])
    set_key(doc, "leaders.1.at.0", [3, 3])
    set_key(doc, "fracture.threshold", 1.3)  # a missing table is created
    assert doc["leaders"][0]["motion"]["velocity"] == [0.2, 0.1]
    assert doc["leaders"][1]["at"] == [[3, 3]]
    assert doc["fracture"] == {"threshold": 1.3}
    with pytest.raises(ValueError, match="index 5 is out of range"):
        set_key(doc, "leaders.5.at", [[1, 1]])
    with pytest.raises(ValueError, match="by index"):
        set_key(doc, "leaders.first.at", [[1, 1]])
    doc["leaders"][0]["motion"] = "still"
    with pytest.raises(ValueError, match="leaders.0.motion is a string"):
        set_key(doc, "leaders.0.motion.velocity", [1, 0])


def test_points_in_grid_order_with_the_keys_set(tmp_path):
    path = write_sweep(
        tmp_path,
        """
        verb = "run"
        [[axes]]
        key = "fracture.threshold"
        linspace = [1.1, 1.2, 3]
        [[axes]]
        key = "leaders.1.motion.velocity"
        values = [[0.05, 0.0], [0.02, 0.01]]
        """,
    )
    spec = load_sweep(path)
    points = build_points(spec)
    assert spec.keys == ("fracture.threshold", "leaders.1.motion.velocity")
    assert [p.values for p in points] == [
        (t, v) for t in (1.1, 1.15, 1.2) for v in ([0.05, 0.0], [0.02, 0.01])
    ]  # linspace rounded to 12 digits: 1.15, not 1.1500000000000001
    scene = parse_scene(points[3].document, source=spec.scene_source)
    assert scene.model.fracture.threshold == 1.15
    assert scene.model.leaders[1].motion.velocity == (0.02, 0.01)
    assert len({p.hash for p in points}) == len(points)


def test_zipped_axis_moves_keys_together_and_integer_linspace(tmp_path):
    path = write_sweep(
        tmp_path,
        """
        [[axes]]
        key = ["lattice.shape", "run.steps"]
        values = [[[5, 4], 10], [[7, 4], 30]]
        [[axes]]
        key = "leaders.1.motion.until"
        linspace = [10, 30, 3]
        """,
    )
    spec, points, columns = prepare_sweep(path)
    assert spec.keys == ("lattice.shape", "run.steps", "leaders.1.motion.until")
    assert [p.values[:2] for p in points[::3]] == [([5, 4], 10), ([7, 4], 30)]
    assert [p.values[2] for p in points[:3]] == [10, 20, 30]  # whole numbers stay integers
    assert all(isinstance(p.values[2], int) for p in points)
    assert columns == ("t", "dee", "broken", "split", "split_step")


def test_hash_follows_content_and_verb_only():
    doc = {"lattice": {"shape": [5, 4]}, "run": {"steps": 3}}
    same = {"run": {"steps": 3}, "lattice": {"shape": [5, 4]}}
    assert point_hash(doc, "run") == point_hash(same, "run")
    assert point_hash(doc, "run") != point_hash(doc, "crack")
    assert point_hash(doc, "run") != point_hash({**doc, "run": {"steps": 4}}, "run")


def test_every_shipped_sweep_builds():
    names = [n for n, _ in shipped_sweeps()]
    assert {"fig14-phase", "fig18-plateau", "fig8-size-fni", "fig8-size-sni"} <= set(names)
    for name in names:
        spec, points, _ = prepare_sweep(name)
        assert points and spec.description
    spec, points, _ = prepare_sweep("fig14-phase")
    assert len(spec.axes[0].values) >= 12 and len(spec.axes[1].values) >= 5
    thresholds = [v[0] for v in spec.axes[0].values]
    assert min(thresholds) < 1.1594 < max(thresholds)  # around the critical threshold


BAD = [
    ("[[axes]]\nkey = 'fracture.threshold'\nvalues = [1.1, 'high']\n", "fracture.threshold"),
    ("[[axes]]\nkey = 'leaders.7.motion.until'\nvalues = [10]\n", "leaders.7.motion.until"),
    ("[[axes]]\nkey = 'lattice.colour'\nvalues = [1]\n", "lattice.colour"),
    ("[[axes]]\nkey = 'lattice.shape'\nvalues = [[5, -4]]\n", "lattice.shape"),
    ("[[axes]]\nkey = 'fracture.threshold'\nlinspace = [1.1, 1.2]\n", "axes[0].linspace"),
    ("[[axes]]\nkey = ['lattice.shape', 'run.steps']\nvalues = [[[5, 4]]]\n", "axes[0].values[0]"),
    ("[[axes]]\nkey = 'run.steps'\nvalues = [5, 5]\n", "axes[0].values"),
    ("verb = 'animate'\n[[axes]]\nkey = 'run.steps'\nvalues = [5]\n", "verb"),
    ("verb = 'compare'\n[[axes]]\nkey = 'run.steps'\nvalues = [5]\n", "verb"),
    ("[[axes]]\nkey = 'run..steps'\nvalues = [5]\n", "axes[0].key"),
    ("colour = 1\n[[axes]]\nkey = 'run.steps'\nvalues = [5]\n", "colour"),
    ("[[axes]]\nkey = 'run.steps'\nvalues = [5\n", "syntax"),
    ("", "axes"),
]


@pytest.mark.parametrize(("body", "key"), BAD)
def test_bad_sweep_is_one_line_exit_2_nothing_written(tmp_path, capsys, body, key):
    path = write_sweep(tmp_path, body)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"centroid-fe: error: {path}: ")
    assert f": {key}" in err[0] or f"{key} = " in err[0], err[0]
    assert not out.exists()


def test_missing_scene_and_missing_sweep(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("scene = 'nowhere.toml'\n[[axes]]\nkey = 'run.steps'\nvalues = [1]\n")
    with pytest.raises(SweepError, match="scene: 'nowhere.toml': file not found"):
        load_sweep(path)
    with pytest.raises(SweepError, match="no shipped sweep of that name; did you mean"):
        load_sweep("fig14-phse")
