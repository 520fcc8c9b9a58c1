"""The ``crack`` and ``critical`` verbs, called as ``main([...])`` with ``tmp_path``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from comparisons.cli import main


def test_crack_verb_writes_measures_and_griffith(tmp_path, capsys):
    out = tmp_path / "f16"
    assert main(["crack", "fig16-notch", "--out", str(out)]) == 0
    doc = json.loads((out / "crack.json").read_text())
    assert doc["broken"] == 13 and doc["defects"] == 6 and doc["broken_by_load"] == 7
    assert doc["crack_length"] == 5.5 and doc["tip"] == [4.5, 5.0] and doc["side"] == "bottom"
    assert doc["split"] is False and doc["last_break"] == 527 and doc["leaders_stop"] == 480
    g = doc["griffith"]
    assert g["l"] == 7 and g["beta"] == pytest.approx(0.510826, rel=1e-4)
    with np.load(out / "crack.npz") as z:
        t = doc["t"]
        assert z["steps"].shape == (t + 1,) and z["length"].shape == (t + 1,)
        assert z["tip"].shape == (t + 1, 2) and z["energy"].shape == (t + 1,)
        assert z["broken"].shape == (13, 2, 2) and z["components"].max() == 1
    assert "fig16-notch" in capsys.readouterr().out


def test_crack_verb_figures_and_split_scene(tmp_path):
    out = tmp_path / "f15"
    assert main(["crack", "fig15-crack-split", "--out", str(out), "--figures", "--quiet"]) == 0
    doc = json.loads((out / "crack.json").read_text())
    assert doc["split"] is True and doc["split_step"] == 200
    for name in ("crack_energy.pdf", "crack_lattice.pdf", "crack_snapshots.pdf"):
        assert (out / name).read_bytes()[:5] == b"%PDF-"


def test_crack_verb_refuses_a_scene_without_fracture(tmp_path, capsys):
    out = tmp_path / "x"
    assert main(["crack", "fig8-fni", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "fracture" in err[0]
    assert not out.exists()


def test_critical_verb_brackets_the_threshold(tmp_path):
    out = tmp_path / "crit"
    args = ["critical", "fig16-notch", "--stable", "1.18", "--splitting", "1.1761"]
    assert main([*args, "--steps", "1500", "--tol", "1e-5", "--out", str(out), "--quiet"]) == 0
    doc = json.loads((out / "critical.json").read_text())
    assert doc["width"] <= 1e-5
    assert doc["splitting"] < 1.17620893711 < doc["stable"]
    assert all(e["split"] == (e["threshold"] <= doc["splitting"]) for e in doc["evaluations"])


def test_critical_verb_rejects_a_wrong_bracket(tmp_path, capsys):
    out = tmp_path / "bad"
    args = ["critical", "fig16-notch", "--stable", "1.1761", "--splitting", "1.18"]
    args += ["--steps", "1500"]
    assert main([*args, "--out", str(out)]) == 2
    assert "stable" in capsys.readouterr().err
    assert not out.exists()


def test_small_plateau_study_prefers_the_logarithmic_law(tmp_path):
    out = tmp_path / "study"
    args = ["critical", "fig16-notch", "--stable", "1.18", "--splitting", "1.1761"]
    args += ["--steps", "1500"]
    args += ["--study", "--deltas", "1e-4,1e-6,1e-8", "--fine-tol", "1e-9", "--quiet"]
    assert main([*args, "--out", str(out)]) == 0
    study = json.loads((out / "critical.json").read_text())["study"]
    assert study["fit"]["best"] == "logarithmic"
    # about 59 steps per decade of s_c - s_f (full study: 59.2)
    assert study["fit"]["steps_per_decade"] == pytest.approx(59.2, abs=3)
    assert all(d is not None for d in study["duration"])


@pytest.mark.slow
def test_full_plateau_study(tmp_path):
    out = tmp_path / "full"
    args = ["critical", "fig16-notch", "--stable", "1.18", "--splitting", "1.1761"]
    args += ["--steps", "3000"]
    # from 1e-4 down: farther from s_c the body splits while the load still rises
    args += ["--deltas", ",".join(f"1e-{k}" for k in range(4, 12))]
    assert main([*args, "--study", "--figures", "--quiet", "--out", str(out)]) == 0
    study = json.loads((out / "critical.json").read_text())["study"]
    fit = study["fit"]
    assert fit["best"] == "logarithmic" and fit["logarithmic"]["rms"] < 0.01
    assert fit["power"]["rms"] > 10 * fit["logarithmic"]["rms"]
    assert (out / "plateau.pdf").exists()


def test_crack_verb_with_a_leader_that_never_stops(tmp_path):
    scene = tmp_path / "pull.toml"
    scene.write_text(
        'name = "pull"\ndescription = "x"\n[lattice]\nshape = [6, 6]\n'
        '[[leaders]]\nframe = "left"\nmotion = "still"\n'
        '[[leaders]]\nedge = "right"\nmotion = { velocity = [0.05, 0.0] }\n'
        "[fracture]\nthreshold = 1.3\n[run]\nsteps = 120\n"
    )
    out = tmp_path / "o"
    assert main(["crack", str(scene), "--out", str(out), "--quiet", "--no-griffith"]) == 0
    doc = json.loads((out / "crack.json").read_text())
    assert doc["leaders_stop"] is None and doc["plateau"]["t_open"] is None
    assert doc["broken"] > 0
