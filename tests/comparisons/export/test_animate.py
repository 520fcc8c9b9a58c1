"""``centroid-fe animate``: GIF frames of recorded runs (a strip, Fig 6 release, Fig 14 crack)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from comparisons.cli import main
from comparisons.export import animate_run, ffmpeg_available, frame_dee, read_run

STRIP = """
name = "strip"
description = "5x4 FNI strip pulled on the right until bonds break (test)."
[lattice]
shape = [5, 4]
order = 1
[[leaders]]
frame = "left"
motion = "still"
[[leaders]]
edge = "right"
motion = {{ velocity = [0.05, 0.0], until = 20 }}
[fracture]
threshold = 1.15
[run]
steps = 25
record = {record}
every = 4
"""


def _run(tmp_path: Path, scene: str, *extra: str) -> Path:
    if "\n" in scene:
        path = tmp_path / "scene.toml"
        path.write_text(scene)
        scene = str(path)
    out = tmp_path / "run"
    assert main(["run", scene, "--out", str(out), "--quiet", *extra]) == 0
    return out


def _frames(path: Path) -> list[np.ndarray]:
    with Image.open(path) as im:
        assert im.format == "GIF"
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB")))
        return out


def test_gif_of_a_small_recorded_run(tmp_path, capsys):
    run_dir = _run(tmp_path, STRIP.format(record='["trajectory"]'))
    out = tmp_path / "a" / "strip.gif"
    assert main(["animate", str(run_dir), "--out", str(out), "--fps", "5", "--dpi", "40"]) == 0
    assert "8 frames" in capsys.readouterr().out
    frames = _frames(out)
    assert len(frames) == 8  # steps 0, 4, ..., 24 and the last, 25
    assert frames[0].shape == (192, 256, 3)  # 6.4 x 4.8 inches at 40 dpi
    assert not np.array_equal(frames[0], frames[-1])
    with Image.open(out) as im:
        assert im.info["duration"] == 200 and im.info["loop"] == 0
    assert sorted(p.name for p in out.parent.iterdir()) == ["strip.gif"]  # no scratch left


def test_frame_dee_is_the_recorded_energy(tmp_path):
    run_dir = _run(tmp_path, STRIP.format(record='["energy", "trajectory"]'))
    fr = read_run(run_dir)
    np.testing.assert_allclose(frame_dee(fr), fr.energy[fr.steps], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize(
    ("scene", "steps", "n_frames"),
    [("fig6-release", None, 61), ("fig14-crack-stable", "200", 21)],
)
def test_paper_scenes_animate(tmp_path, scene, steps, n_frames):
    run_dir = _run(tmp_path, scene, *(["--steps", steps] if steps else []))
    out = tmp_path / f"{scene}.gif"
    assert main(["animate", str(run_dir), "--out", str(out), "--dpi", "30", "--quiet"]) == 0
    frames = _frames(out)
    assert len(frames) == n_frames
    # the lattice moves: the first and the last frame differ
    assert not np.array_equal(frames[0], frames[-1])


def test_default_output_and_refusals(tmp_path, capsys, monkeypatch):
    run_dir = _run(tmp_path, STRIP.format(record='["trajectory"]'))
    assert main(["animate", str(run_dir), "--dpi", "30", "--quiet"]) == 0
    assert (run_dir / "animation.gif").is_file()
    assert main(["animate", str(run_dir), "--out", str(tmp_path / "x.avi")]) == 2
    assert "end the name in .gif or .mp4" in capsys.readouterr().err
    import comparisons.export._sinks as S

    monkeypatch.setattr(S, "ffmpeg_available", lambda: False)
    assert main(["animate", str(run_dir), "--out", str(tmp_path / "x.mp4")]) == 2
    assert "needs ffmpeg" in capsys.readouterr().err
    assert not (tmp_path / "x.mp4").exists() and not (tmp_path / "x.avi").exists()


def test_a_run_without_trajectory_is_refused(tmp_path, capsys):
    run_dir = _run(tmp_path, STRIP.format(record='["final"]'))
    capsys.readouterr()  # the run's own warning (every without a trajectory)
    assert main(["animate", str(run_dir)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "result.npz" in err[0] and "no trajectory" in err[0]
    assert not (run_dir / "animation.gif").exists()


def test_an_interrupted_animation_leaves_nothing(tmp_path, monkeypatch):
    run_dir = _run(tmp_path, STRIP.format(record='["trajectory"]'))
    import comparisons.export._animate as A

    real = A._Scene.show

    def show(self, i):
        if i == 3:
            raise KeyboardInterrupt
        real(self, i)

    monkeypatch.setattr(A._Scene, "show", show)
    out = tmp_path / "new" / "a.gif"
    assert main(["animate", str(run_dir), "--out", str(out), "--dpi", "30", "--quiet"]) == 130
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run", "scene.toml"]


@pytest.mark.skipif(not ffmpeg_available(), reason="ffmpeg is not installed")
def test_mp4_when_ffmpeg_is_there(tmp_path):
    run_dir = _run(tmp_path, STRIP.format(record='["trajectory"]'))
    out = animate_run(read_run(run_dir), tmp_path / "strip.mp4", dpi=33)  # odd size: padded
    data = out.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000
    if shutil.which("ffprobe"):
        probe = subprocess.run(
            ["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
             "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", str(out)],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        assert probe.stdout.strip() == "8"
