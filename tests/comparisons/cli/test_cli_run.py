"""``centroid-fe run`` / ``scenes`` / ``--help``: outputs, atomicity, imports, progress."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import comparisons.io as cio
import discrete
from comparisons.cli import VERBS, main
from comparisons.engine import comparison_time
from comparisons.progress import progress, progress_wanted
from comparisons.scenes import load_scene, shipped_scenes

TINY = """
name = "tiny"
description = "A 5x4 FNI strip pulled on the right until its first bonds break."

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
defects = [[[1, 0], [2, 0]]]

[run]
steps = 30
record = ["final", "energy", "trajectory", "broken"]
every = 7
"""


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    p = tmp_path / "tiny.toml"
    p.write_text(TINY)
    return p


def _files(d: Path) -> set[str]:
    return {p.name for p in d.iterdir()}


def test_run_writes_exactly_the_spec_outputs(tiny, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(tiny), "--out", str(out)]) == 0
    assert "tiny: t = 30" in capsys.readouterr().out
    assert _files(out) == {"result.npz", "summary.json"}
    sc = load_scene(tiny)
    ref = discrete.simulate(sc.model, steps=30, record=sc.run.record, every=7)
    with np.load(out / "result.npz", allow_pickle=False) as z:
        assert set(z.files) == {
            "positions",
            "t",
            "energy",
            "broken",
            "broken_step",
            "broken_energy",
            "trajectory",
            "trajectory_steps",
        }
        assert z["positions"].dtype == np.float64 and z["positions"].shape == (5, 4, 2)
        np.testing.assert_array_equal(z["positions"], ref.positions)
        assert int(z["t"]) == 30
        assert z["energy"].shape == (31,)
        np.testing.assert_array_equal(z["energy"], ref.energy)
        m = len(ref.broken)
        assert m > 1  # the defect plus bonds broken by the pull
        assert z["broken"].shape == (m, 2, 2) and z["broken"].dtype.kind == "i"
        assert z["broken_step"].shape == (m,) and z["broken_step"][0] == 0
        assert z["broken_step"].dtype.kind == "i"
        assert z["broken_energy"].shape == (m,)
        np.testing.assert_array_equal(z["trajectory_steps"], [0, 7, 14, 21, 28, 30])
        assert z["trajectory"].shape == (6, 5, 4, 2)
    s = json.loads((out / "summary.json").read_text())
    assert s["scene"]["name"] == "tiny" and s["scene"]["toml"]["lattice"]["shape"] == [5, 4]
    assert s["t"] == 30 and s["broken_count"] == m and s["broken_in_run"] == m - 1
    assert s["final_dee"] == pytest.approx(
        discrete.dee(sc.model.lattice, ref.positions, ref.intact)
    )
    assert isinstance(s["split"], bool) and s["equilibrium_reached"] is None
    assert s["run"]["steps"] == 30 and s["run"]["steps_override"] is None
    prov = s["provenance"]
    assert {"python", "numpy", "numba"} <= set(prov["packages"]) and prov["centroid-fe"]
    assert set(prov["code"]) == {"discrete", "continuum"} and len(prov["scene"]) == 64
    assert "simulate" in s["timings"]
    assert "git" in prov


def test_minimal_record_has_no_history(tiny, tmp_path):
    p = tmp_path / "m.toml"
    p.write_text(
        TINY.replace('record = ["final", "energy", "trajectory", "broken"]\nevery = 7', "")
    )
    out = tmp_path / "o"
    assert main(["run", str(p), "--out", str(out), "--quiet"]) == 0
    with np.load(out / "result.npz") as z:
        assert set(z.files) == {"positions", "t", "broken", "broken_step", "broken_energy"}


def test_steps_override_and_default_out_dir(tiny, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(tiny), "--steps", "3", "--quiet"]) == 0
    out = tmp_path / "reports" / "runs" / "tiny"
    with np.load(out / "result.npz") as z:
        assert int(z["t"]) == 3 and z["energy"].shape == (4,)
    assert json.loads((out / "summary.json").read_text())["run"]["steps_override"] == 3
    assert main(["run", str(tiny), "--steps", "0"]) == 2  # argparse rejects it


def test_direct_method_is_the_equilibrium(tmp_path):
    out = tmp_path / "o"
    assert main(["run", "fig8-fni", "--out", str(out), "--quiet"]) == 0
    sc = load_scene("fig8-fni")
    with np.load(out / "result.npz") as z:
        np.testing.assert_allclose(z["positions"], discrete.equilibrium(sc.model), atol=1e-13)
        assert int(z["t"]) == 100 and z["broken"].shape == (0, 2, 2)
    s = json.loads((out / "summary.json").read_text())
    assert s["method"] == "direct" and s["t"] == 100 and s["equilibrium_reached"] is True
    # the time written is the comparison time of `compare`: when every leader is held
    assert comparison_time(sc.model) == 100.0


def test_direct_time_is_the_first_step_every_leader_is_held(tmp_path):
    p = tmp_path / "held.toml"
    p.write_text(
        'name = "held"\n[lattice]\nshape = [5, 5]\n'
        "[[leaders]]\nat = [[0, 0]]\nmotion = { velocity = [-0.01, 0.0], until = 12 }\n"
        "[[leaders]]\nat = [[4, 4]]\nmotion = { path = [[0, 0, 0], [37.5, 0.2, 0.1]] }\n"
        '[run]\nuntil = "equilibrium"\nmethod = "direct"\n'
    )
    out = tmp_path / "o"
    assert main(["run", str(p), "--out", str(out), "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["method"] == "direct" and s["t"] == 38  # the path ends at 37.5: held from step 38
    with np.load(out / "result.npz") as z:
        assert int(z["t"]) == 38
    model = load_scene(p).model
    x37, x38, x39 = (discrete.simulate(model, steps=n).positions[4, 4] for n in (37, 38, 39))
    assert not np.array_equal(x37, x38)  # still moving at 37
    np.testing.assert_array_equal(x38, x39)  # held from 38 on


def test_until_equilibrium_stepping(tmp_path):
    p = tmp_path / "eq.toml"
    p.write_text(
        textwrap.dedent(
            """
            [lattice]
            shape = [4, 4]
            [[leaders]]
            frame = "left"
            motion = "still"
            [[leaders]]
            at = [[3, 3]]
            motion = { velocity = [0.01, 0.0], until = 10 }
            [run]
            until = "equilibrium"
            tol = 1e-12
            """
        )
    )
    out = tmp_path / "o"
    assert main(["run", str(p), "--out", str(out), "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["equilibrium_reached"] is True and s["t"] > 10
    with np.load(out / "result.npz") as z:
        np.testing.assert_allclose(
            z["positions"], discrete.equilibrium(load_scene(p).model), atol=1e-9
        )


# ---------------------------------------------------------------- atomicity
def test_failure_while_writing_leaves_nothing(tiny, tmp_path, monkeypatch, capsys):
    def broken_savez(fh, **arrays):
        fh.write(b"PK partial")  # half an archive, then the disk fills up
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", broken_savez)
    out = tmp_path / "deep" / "out"
    assert main(["run", str(tiny), "--out", str(out), "--quiet"]) == 1
    (line,) = capsys.readouterr().err.splitlines()
    assert "--out: cannot write the results (No space left on device)" in line
    assert list(tmp_path.iterdir()) == [tiny]  # no DIR, no parent, no temp file


def test_failure_keeps_previous_results_intact(tiny, tmp_path, monkeypatch):
    out = tmp_path / "out"
    assert main(["run", str(tiny), "--out", str(out), "--quiet", "--steps", "2"]) == 0
    before = {n: (out / n).read_bytes() for n in _files(out)}
    real = cio._write_temp
    calls = []

    def second_fails(directory, name, writer):
        calls.append(name)
        if len(calls) == 2:
            raise KeyboardInterrupt  # Ctrl-C after the first temp file is complete
        return real(directory, name, writer)

    monkeypatch.setattr(cio, "_write_temp", second_fails)
    assert main(["run", str(tiny), "--out", str(out), "--quiet"]) == 130
    assert calls == ["result.npz", "summary.json"]
    assert {n: (out / n).read_bytes() for n in _files(out)} == before  # old files, no temps


def test_ctrl_c_between_the_renames_is_held_back(tmp_path, monkeypatch):
    import signal

    real = os.replace
    calls = []

    def replace_then_interrupt(src, dst):
        real(src, dst)
        calls.append(Path(dst).name)
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGINT)  # would split the pair without the guard

    monkeypatch.setattr(cio.os, "replace", replace_then_interrupt)
    files = {"a.bin": cio.bytes_writer(b"a"), "b.bin": cio.bytes_writer(b"b")}
    cio.write_outputs(tmp_path / "d", files)
    assert calls == ["a.bin", "b.bin"]
    assert _files(tmp_path / "d") == {"a.bin", "b.bin"}
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_interrupt_during_run_writes_nothing(tiny, tmp_path, monkeypatch, capsys):
    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(discrete, "simulate", interrupted)
    out = tmp_path / "out"
    assert main(["run", str(tiny), "--out", str(out)]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert not out.exists()


def test_numerical_failure_is_one_line_exit_1(tiny, tmp_path, monkeypatch, capsys):
    def nan(*a, **k):
        raise discrete.NumericalError("step 12: element [3, 1] is nan")

    monkeypatch.setattr(discrete, "simulate", nan)
    out = tmp_path / "out"
    assert main(["run", str(tiny), "--out", str(out)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "step 12: element [3, 1] is nan" in err[0]
    assert not out.exists()


def test_out_is_a_file(tiny, tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["run", str(tiny), "--out", str(f / "sub")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "--out: exists and is not a directory" in err[0]
    assert f.read_text() == "x"


def test_unknown_scene_name(capsys, tmp_path):
    assert main(["run", "fig8-fnii", "--out", str(tmp_path / "o")]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("centroid-fe: error: fig8-fnii: scene: ") and "fig8-fni" in line


def test_warnings_are_one_line(tiny, tmp_path, capsys):
    p = tmp_path / "w.toml"
    p.write_text(TINY.replace("steps = 30", "steps = 3\ntol = 1e-6"))
    assert main(["run", str(p), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    (line,) = capsys.readouterr().err.splitlines()
    assert (
        line == f"centroid-fe: warning: {p}: run.tol: ignored: only used with until = 'equilibrium'"
    )


def test_write_outputs_rejects_paths(tmp_path):
    with pytest.raises(ValueError):
        cio.write_outputs(tmp_path, {"../x": cio.bytes_writer(b"")})


# ------------------------------------------------------------- other verbs
def test_scenes_lists_every_shipped_scene(capsys):
    assert main(["scenes"]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = shipped_scenes()
    assert len(lines) == len(rows)
    for line, (name, first) in zip(lines, rows, strict=True):
        assert line.split()[0] == name and line.endswith(first)


@pytest.mark.parametrize("verb", [None, *VERBS])
def test_help(verb, capsys):
    argv = ["--help"] if verb is None else [verb, "--help"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: centroid-fe")
    if verb == "run":
        assert "--out DIR" in out and "--steps N" in out


def test_no_verb_is_a_usage_error(capsys):
    assert main([]) == 2


def test_discrete_run_imports_no_fe_or_plotting(tiny, tmp_path):
    code = textwrap.dedent(
        f"""
        import sys
        from comparisons.cli import main
        assert main(["run", {str(tiny)!r}, "--out", {str(tmp_path / "o")!r}, "--quiet"]) == 0
        heavy = sorted(m for m in sys.modules if m.split(".")[0] in ("skfem", "matplotlib"))
        print(heavy)
        """
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    assert res.stdout.strip() == "[]", res.stdout + res.stderr


# ----------------------------------------------------------------- progress
class _FakeTTY(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_only_on_a_terminal_outside_ci(monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    assert not progress_wanted(io.StringIO())
    assert progress_wanted(_FakeTTY())
    monkeypatch.setenv("CI", "true")
    assert not progress_wanted(_FakeTTY())
    with progress("x", 10, stream=_FakeTTY()) as bar:
        assert bar is None


def test_progress_bar_draws_on_a_tty(monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    tty = _FakeTTY()
    with progress("demo", 100, stream=tty) as bar:
        assert callable(bar)
        bar(50, 100)
        bar(100, 100)
    assert "demo" in tty.getvalue() and "100/100" in tty.getvalue()
    with progress("demo", 100, stream=tty, quiet=True) as bar:
        assert bar is None


def test_run_passes_progress_to_simulate(tiny, tmp_path, monkeypatch):
    seen = {}
    real = discrete.simulate

    def spy(model, **kw):
        seen["progress"] = kw["progress"]
        return real(model, **kw)

    monkeypatch.setattr(discrete, "simulate", spy)
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setattr(sys, "stderr", _FakeTTY())
    assert main(["run", str(tiny), "--out", str(tmp_path / "a"), "--quiet"]) == 0
    assert seen["progress"] is None  # --quiet
    assert main(["run", str(tiny), "--out", str(tmp_path / "b")]) == 0
    assert callable(seen["progress"])
    assert os.path.exists(tmp_path / "b" / "result.npz")
