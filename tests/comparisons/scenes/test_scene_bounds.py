"""Every bound of a scene is checked before work starts: one line naming the key, no traceback."""

from __future__ import annotations

import errno
import os
import textwrap
import tomllib
from pathlib import Path

import pytest

from comparisons.cli import main
from comparisons.scenes import SceneError, _bounds, load_scene, parse_scene

MINI = """
[lattice]
shape = [12, 12]
[[leaders]]
at = [[11, 11]]
motion = { velocity = [0.01, 0.01], until = 10 }
[run]
steps = 20
"""


def _fail(text: str) -> SceneError:
    with pytest.raises(SceneError) as info:
        parse_scene(tomllib.loads(textwrap.dedent(text)))
    assert "\n" not in str(info.value)
    return info.value


@pytest.fixture
def eight_gib(monkeypatch):
    """A machine with 8 GiB available, whatever this one has."""
    monkeypatch.setattr(_bounds, "available_memory", lambda: 8 * 2**30)


def test_available_memory_is_read_from_the_system(monkeypatch, tmp_path):
    fake = tmp_path / "meminfo"
    fake.write_text("MemTotal:  100 kB\nMemAvailable:   2048 kB\n")
    monkeypatch.setattr(_bounds, "_MEMINFO", fake)
    assert _bounds.available_memory() == 2048 * 1024
    monkeypatch.setattr(_bounds, "_MEMINFO", tmp_path / "absent")
    n = _bounds.available_memory()  # the os.sysconf fallback
    assert n is None or n > 0


@pytest.mark.parametrize(
    ("patch", "key"),
    [
        (("shape = [12, 12]", "shape = [100000, 100000]"), "lattice.shape"),
        (("shape = [12, 12]", "shape = [12, 12]\norder = 100000"), "lattice.order"),
    ],
)
def test_a_lattice_beyond_the_memory_is_refused_with_the_estimate(eight_gib, patch, key):
    e = _fail(MINI.replace(*patch))
    assert e.key == key
    assert "TiB of memory" in e.problem and "more than the 8.0 GiB available" in e.problem


def test_a_long_trajectory_is_refused_and_a_sparse_one_is_not(eight_gib):
    text = MINI.replace("[12, 12]", "[300, 300]").replace("[[11, 11]]", "[[299, 299]]")
    text = text.replace("steps = 20", "steps = 5000\nrecord = ['trajectory']")
    e = _fail(text)
    assert e.key == "run.record"
    assert "5002 frames of 90000 elements" in e.problem and "GiB of memory" in e.problem
    sc = parse_scene(tomllib.loads(text.replace("steps = 5000", "steps = 5000\nevery = 50")))
    assert sc.run.every == 50  # 102 frames: 140 MiB


def test_memory_is_not_checked_when_unknown(monkeypatch):
    monkeypatch.setattr(_bounds, "available_memory", lambda: None)
    text = MINI.replace("steps = 20", "steps = 5000\nrecord = ['trajectory']")
    assert parse_scene(tomllib.loads(text)).run.steps == 5000


def test_the_estimates_grow_like_the_arrays():
    small = sum(_bounds.lattice_bytes((100, 100), 1).values())
    big = sum(_bounds.lattice_bytes((1000, 1000), 1).values())
    assert 90 < big / small < 110  # a hundred times the elements
    assert _bounds.n_slots(2, 2, "ball") == 24 and _bounds.n_slots(2, 2, "ring") == 16
    h = _bounds.history_bytes(100, 2, 99, energy=True, trajectory=True, every=10)
    assert h == {"energy": 800, "trajectory": 2 * 11 * 100 * 2 * 8}
    assert _bounds.fe_dofs("cauchy", 2, 1) == 2 * 33**2
    assert _bounds.size_text(1536) == "1.5 KiB" and _bounds.size_text(12) == "12 bytes"


@pytest.mark.parametrize(
    ("patch", "key"),
    [
        (("until = 10 }", "until = 10 }\nrelease = 1e23"), "leaders[0].release"),
        (
            ("until = 10 }", "until = 10 }\nrelease = 100000000000000000000000"),
            "leaders[0].release",
        ),
        (("until = 10", "until = 1e300"), "leaders[0].motion.until"),
        (
            ("velocity = [0.01, 0.01], until = 10", "path = [[0, 0, 0], [1e300, 1, 1]]"),
            "leaders[0].motion.path[1][0]",
        ),
        (("steps = 20", "steps = 9007199254740993"), "run.steps"),
        (("steps = 20", "until = 'equilibrium'\nmax_steps = 1e30"), "run.max_steps"),
        (
            ("steps = 20", "steps = 20\nevery = 99999999999999999999\nrecord = ['trajectory']"),
            "run.every",
        ),
    ],
)
def test_step_counts_and_times_beyond_the_kernel_clock_are_refused(patch, key):
    e = _fail(MINI.replace(*patch))
    assert e.key == key and "2**53" in e.problem


def test_the_largest_step_count_is_accepted():
    sc = parse_scene(tomllib.loads(MINI.replace("steps = 20", f"steps = {2**53}")))
    assert sc.run.steps == 2**53


CONTINUUM = MINI + "[continuum]\nmodels = ['second_gradient', 'cauchy']\n"


@pytest.mark.parametrize("refine", [12, 50, 10**6])
def test_refine_beyond_the_memory_is_refused(eight_gib, refine):
    e = _fail(CONTINUUM + f"refine = {refine}\n")
    assert e.key == "continuum.refine"
    assert "memory" in e.problem or "unknowns" in e.problem


def test_a_moderate_refine_is_accepted(eight_gib):
    sc = parse_scene(tomllib.loads(CONTINUUM + "refine = 3\n"))
    assert sc.continuum.refine == 3


def test_a_tolerance_below_double_precision_is_refused():
    e = _fail(CONTINUUM + "tolerance = 1e-300\n")
    assert e.key == "continuum.tolerance" and "1e-12" in e.problem
    assert (
        parse_scene(tomllib.loads(CONTINUUM + "tolerance = 1e-12\n")).continuum.tolerance == 1e-12
    )


def test_run_validates_the_continuum_table(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(CONTINUUM + "tolerance = 1e-300\n")
    assert main(["run", str(p), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert not (tmp_path / "out").exists()


def test_deep_nesting_is_one_line(tmp_path, capsys):
    p = tmp_path / "deep.toml"
    p.write_text(MINI + "[fracture]\ndefects = " + "[" * 3000 + "]" * 3000 + "\n")
    assert main(["run", str(p), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and ": syntax: " in err and "nested" in err
    # depth the TOML reader can follow, but no scene key needs
    e = _fail(MINI + "[fracture]\ndefects = " + "[" * 200 + "]" * 200 + "\n")
    assert e.key == "fracture.defects" and "nested more than 32 levels" in e.problem


def test_a_long_value_is_cut_short_in_the_message():
    e = _fail(MINI.replace("steps = 20", "steps = [" + ", ".join(["1"] * 5000) + "]"))
    assert e.key == "run.steps" and len(str(e)) < 200


def test_a_file_name_too_long_is_one_line(tmp_path):
    name = tmp_path / ("x" * 5000 + ".toml")
    with pytest.raises(SceneError) as info:
        load_scene(name)
    assert info.value.key == "scene" and len(str(info.value)) < 300
    assert (
        os.strerror(errno.ENAMETOOLONG) in str(info.value)
        and f"({len(str(name))} chars)" in info.value.file
    )
    for name in ("y" * 5000, str(Path(tmp_path) / ("z" * 300) / "s.toml")):  # a name, a part
        with pytest.raises(SceneError, match=os.strerror(errno.ENAMETOOLONG)):
            load_scene(name)


def test_a_file_name_too_long_through_the_cli(tmp_path, capsys):
    assert main(["run", "q" * 5000 + ".toml", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and ": scene: " in err
    assert not (tmp_path / "o").exists()
