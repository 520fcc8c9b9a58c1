"""``centroid-fe export`` of a run: XDMF and VTU/PVD read back with meshio, fields, bad input."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest

import discrete
from comparisons.cli import main
from comparisons.export import (
    NEVER,
    bond_break_steps,
    bond_cells,
    element_dee,
    intact_at,
    read_run,
    write_run_export,
)
from discrete.fracture import bonds_of, intact_table

# 5x4 strip: left frame held, right edge pulled until bonds break (at steps 7, 8 and 13 with
# this code), one defect; the trajectory is recorded every 4 steps: frames 0, 4, ..., 28, 31
# (frame 8 is a step at which bonds broke: they are already broken in it).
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
defects = [[[1, 0], [2, 0]]]

[run]
steps = 31
record = {record}
every = 4
"""


def _run(tmp_path: Path, record: str = '["final", "energy", "trajectory"]') -> Path:
    scene = tmp_path / "strip.toml"
    scene.write_text(STRIP.format(record=record))
    out = tmp_path / "run"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    return _run(tmp_path_factory.mktemp("strip"))


def _result(run_dir: Path) -> dict:
    with np.load(run_dir / "result.npz") as z:
        return {k: z[k] for k in z.files}


def _check_steps(run_dir, points, cells, steps):
    """Every exported step against result.npz: positions, displacement, intact, DEE."""
    r = _result(run_dir)
    frames = read_run(run_dir)
    lat = frames.lattice
    ref = lat.spacing * lat.true_indices
    assert points.shape == (lat.n_true, 3)  # one point per element, padded to 3D
    np.testing.assert_array_equal(points[:, :2], ref)
    np.testing.assert_array_equal(points[:, 2], 0.0)
    assert cells.shape == (bonds_of(lat).m, 2)
    np.testing.assert_array_equal(cells, bond_cells(lat))
    expected_steps = list(range(0, 31, 4)) + [31]
    assert [s for s, _, _ in steps] == expected_steps
    np.testing.assert_array_equal(r["trajectory_steps"], expected_steps)
    # the bond each broken pair is, by its end points
    rank = {tuple(k): i for i, k in enumerate(lat.true_indices.tolist())}
    cell_of = {frozenset(c): b for b, c in enumerate(cells.tolist())}
    broken_cell = [cell_of[frozenset((rank[tuple(a)], rank[tuple(b)]))] for a, b in r["broken"]]
    assert sorted(set(r["broken_step"].tolist())) == [0, 7, 8, 13]
    for i, (step, pdata, cdata) in enumerate(steps):
        u = pdata["displacement"]
        assert u.shape == (lat.n_true, 3)
        np.testing.assert_allclose(u[:, :2], r["trajectory"][i].reshape(-1, 2) - ref, atol=0)
        np.testing.assert_array_equal(u[:, 2], 0.0)
        intact = np.asarray(cdata["intact"]).reshape(-1)
        assert intact.shape == (len(cells),)
        for b, s in zip(broken_cell, r["broken_step"].tolist(), strict=True):
            assert intact[b] == (0 if step >= s else 1), (step, b, s)
        assert intact.sum() == len(cells) - np.count_nonzero(r["broken_step"] <= step)
        if step == 8:  # the bonds that broke at this very step are already 0 in it
            at_8 = np.asarray(broken_cell)[r["broken_step"] == 8]
            assert at_8.size and np.all(intact[at_8] == 0)
        # DEE per element sums to the DEE the run recorded at that step
        assert pdata["dee"].shape == (lat.n_true,)
        assert np.all(pdata["dee"] >= 0)
        assert pdata["dee"].sum() == pytest.approx(r["energy"][step], rel=1e-12, abs=1e-15)


def test_xdmf_export_reads_back_one_step_per_frame(run_dir, tmp_path, monkeypatch, capsys):
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the .h5 goes beside the .xdmf, not into the working folder
    out = tmp_path / "x" / "strip.xdmf"
    assert main(["export", str(run_dir), "--out", str(out)]) == 0
    assert "9 steps" in capsys.readouterr().out
    assert sorted(p.name for p in out.parent.iterdir()) == ["strip.h5", "strip.xdmf"]
    assert list(elsewhere.iterdir()) == []
    with meshio.xdmf.TimeSeriesReader(out) as reader:
        points, cells = reader.read_points_cells()
        assert len(cells) == 1 and cells[0].type == "line"  # one mesh
        steps = []
        for k in range(reader.num_steps):
            t, pdata, cdata = reader.read_data(k)
            steps.append((int(t), pdata, {"intact": cdata["intact"][0]}))
    _check_steps(run_dir, points, cells[0].data, steps)


def test_vtu_export_reads_back_through_the_pvd(run_dir, tmp_path):
    out = tmp_path / "v"
    assert main(["export", str(run_dir), "--format", "vtu", "--out", str(out), "--quiet"]) == 0
    pvd = ET.parse(out / "lattice.pvd").getroot()
    assert pvd.get("type") == "Collection"
    entries = pvd.find("Collection").findall("DataSet")
    assert len(entries) == 9
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["lattice.pvd", *(e.get("file") for e in entries)]
    )
    steps, points, cells = [], None, None
    for e in entries:
        mesh = meshio.read(out / e.get("file"))
        if points is None:
            points, cells = mesh.points, mesh.cells_dict["line"]
        np.testing.assert_array_equal(mesh.points, points)  # the same mesh in every file
        cdata = {"intact": mesh.cell_data["intact"][0]}
        steps.append((int(float(e.get("timestep"))), mesh.point_data, cdata))
    _check_steps(run_dir, points, cells, steps)


def test_default_output_folder_and_progress(run_dir, tmp_path):
    import shutil

    d = tmp_path / "copy"
    shutil.copytree(run_dir, d)
    assert main(["export", str(d), "--quiet"]) == 0
    assert sorted(p.name for p in (d / "export").iterdir()) == ["lattice.h5", "lattice.xdmf"]
    calls = []
    write_run_export(read_run(d), tmp_path / "p", "vtu", progress=lambda i, n: calls.append((i, n)))
    assert calls == [(i, 9) for i in range(1, 10)]


def test_a_run_without_trajectory_exports_its_final_state(tmp_path):
    run_dir = _run(tmp_path, record='["final"]')
    out = tmp_path / "x.xdmf"
    assert main(["export", str(run_dir), "--out", str(out), "--quiet"]) == 0
    r = _result(run_dir)
    with meshio.xdmf.TimeSeriesReader(out) as reader:
        points, _ = reader.read_points_cells()
        assert reader.num_steps == 1
        t, pdata, cdata = reader.read_data(0)
    assert t == 31
    np.testing.assert_allclose(
        pdata["displacement"][:, :2] + points[:, :2], r["positions"].reshape(-1, 2)
    )
    assert cdata["intact"][0].sum() == len(cdata["intact"][0]) - len(r["broken"])


def test_element_dee_sums_to_the_dee_with_broken_bonds_and_rings():
    rng = np.random.default_rng(3)
    for lat in (
        discrete.Lattice((6, 5), order=1),
        discrete.Lattice((6, 5), order=2, boundary_distance=1.1),
        discrete.Lattice((6, 5), order=2, neighbourhood="ring"),  # first neighbours: no bonds
        discrete.Lattice((9,), order=2),
    ):
        x = lat.reference() + rng.uniform(-0.2, 0.2, (*lat.shape, lat.dim))
        m = bonds_of(lat).m
        breaks = np.where(rng.random(m) < 0.3, rng.integers(0, 5, m), NEVER)
        for step in (0, 2, 10):
            live = intact_at(breaks, step)
            e = element_dee(lat, x, live)
            assert e.shape == (lat.n_true,) and np.all(e >= 0)
            ref = discrete.dee(lat, x, intact_table(lat, live.astype(bool)))
            assert e.sum() == pytest.approx(ref, rel=1e-12)


def test_bond_break_steps_maps_pairs_in_either_order():
    lat = discrete.Lattice((4, 3), order=2)
    cells = bond_cells(lat)
    ti = lat.true_indices
    pick = [0, 5, len(cells) - 1]
    broken = np.stack([ti[cells[pick, 1]], ti[cells[pick, 0]]], axis=1)  # reversed ends
    steps = bond_break_steps(lat, broken, np.array([0, 4, 9]))
    assert steps[pick].tolist() == [0, 4, 9]
    assert np.all(np.delete(steps, pick) == NEVER)
    with pytest.raises(ValueError, match="not a bond"):
        bond_break_steps(lat, np.array([[[0, 0], [3, 2]]]), np.array([1]))


# ---------------------------------------------------------------- bad input
def _one_error_line(capsys, *fragments):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    for f in fragments:
        assert f in err[0], err[0]


def test_a_folder_that_is_no_output_is_refused(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["export", str(empty)]) == 2
    _one_error_line(capsys, str(empty), "not a run or compare output")
    assert list(empty.iterdir()) == []
    assert main(["export", str(tmp_path / "missing")]) == 2
    _one_error_line(capsys, "missing", "no such folder")


@pytest.mark.parametrize(
    ("drop", "message"),
    [("positions", "missing array 'positions'"), ("trajectory_steps", "'trajectory_steps'")],
)
def test_missing_arrays_are_refused(run_dir, tmp_path, capsys, drop, message):
    import shutil

    d = tmp_path / "bad"
    shutil.copytree(run_dir, d)
    arrays = {k: v for k, v in _result(d).items() if k != drop}
    np.savez(d / "result.npz", **arrays)
    before = sorted(p.name for p in d.iterdir())
    assert main(["export", str(d)]) == 2
    _one_error_line(capsys, str(d / "result.npz"), message)
    assert sorted(p.name for p in d.iterdir()) == before


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"positions": np.zeros((4, 5, 2))}, "positions has shape [4, 5, 2]"),
        ({"broken": np.array([[[0, 0], [3, 3]]]), "broken_step": np.array([1])}, "not a bond"),
        ({"trajectory_steps": np.arange(9)[::-1]}, "trajectory_steps must increase"),
    ],
)
def test_inconsistent_arrays_are_refused(run_dir, tmp_path, capsys, change, message):
    import shutil

    d = tmp_path / "bad"
    shutil.copytree(run_dir, d)
    np.savez(d / "result.npz", **{**_result(d), **change})
    assert main(["export", str(d), "--format", "vtu"]) == 2
    _one_error_line(capsys, str(d / "result.npz"), message)
    assert not (d / "export").exists()


def test_unreadable_archive_and_summary_are_refused(run_dir, tmp_path, capsys):
    import shutil

    d = tmp_path / "bad"
    shutil.copytree(run_dir, d)
    (d / "result.npz").write_bytes(b"not a zip")
    assert main(["export", str(d)]) == 2
    _one_error_line(capsys, "result.npz", "not a readable .npz")
    shutil.copy(run_dir / "result.npz", d / "result.npz")
    (d / "summary.json").unlink()
    assert main(["export", str(d)]) == 2
    _one_error_line(capsys, "summary.json", "no summary.json")
    assert not (d / "export").exists()


def test_unwritable_out_is_refused_before_any_work(run_dir, tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["export", str(run_dir), "--out", str(blocker / "sub")]) == 2
    _one_error_line(capsys, str(blocker), "--out")
    assert main(["export", str(run_dir), "--format", "vtu", "--out", str(tmp_path / "a.xdmf")]) == 2
    _one_error_line(capsys, "a.xdmf", "must be a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


@pytest.mark.parametrize("fmt", ["xdmf", "vtu"])
def test_an_interrupted_export_leaves_nothing(run_dir, tmp_path, monkeypatch, fmt):
    import comparisons.export._write as W

    calls = {"n": 0}
    real = W.element_dee

    def interrupt(*a, **k):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(W, "element_dee", interrupt)
    out = tmp_path / "new" / "out"
    assert main(["export", str(run_dir), "--format", fmt, "--out", str(out), "--quiet"]) == 130
    assert calls["n"] == 4
    assert list(tmp_path.iterdir()) == []  # no output, no scratch folder, no new parent
