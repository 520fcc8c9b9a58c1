"""``centroid-fe export`` of a compare output: the FE meshes and the lattice nodes, read back."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest

from comparisons.cli import main

# 6x6 FNI vertex pulled, left and bottom frames held; two continuum models on the coarsest mesh
VERTEX = """
name = "small-vertex"
description = "6x6 vertex pulled, left and bottom frames held (test)"
[lattice]
shape = [6, 6]
order = 1
[[leaders]]
frame = ["left", "bottom"]
motion = "still"
[[leaders]]
at = [[5, 5]]
motion = { velocity = [0.01, 0.01], until = 50 }
[run]
until = "equilibrium"
[continuum]
models = ["cauchy", "homogenized"]
refine = 0
"""

MODELS = ("cauchy", "homogenized")


@pytest.fixture(scope="module")
def compare_dir(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("cmp")
    scene = tmp / "vertex.toml"
    scene.write_text(VERTEX)
    out = tmp / "cmp"
    assert main(["compare", str(scene), "--out", str(out), "--no-figures", "--quiet"]) == 0
    return out


def _arrays(path: Path) -> dict:
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def _check(compare_dir: Path, meshes: dict) -> None:
    c = _arrays(compare_dir / "compare.npz")
    lat = meshes["lattice"]
    assert lat.points.shape == (36, 3)
    np.testing.assert_array_equal(lat.points[:, :2], c["points"])
    assert lat.cells_dict["vertex"].shape == (36, 1)
    np.testing.assert_array_equal(lat.point_data["u_discrete"][:, :2], c["u_discrete"])
    for m in MODELS:
        np.testing.assert_array_equal(lat.point_data[f"u_{m}"][:, :2], c[f"u_{m}"])
        err = lat.point_data[f"error_{m}"][:, :2]
        np.testing.assert_allclose(err, c[f"u_{m}"] - c["u_discrete"], atol=1e-15)
        fe = _arrays(compare_dir / f"fe_{m}.npz")
        mesh = meshes[f"fe_{m}"]
        np.testing.assert_array_equal(mesh.points[:, :2], fe["points"])
        np.testing.assert_array_equal(mesh.cells_dict["triangle"], fe["triangles"])
        u = mesh.point_data["displacement"]
        np.testing.assert_array_equal(u[:, :2], fe["displacement"])
        np.testing.assert_array_equal(u[:, 2], 0.0)
        assert np.abs(fe["displacement"]).max() > 0.1  # a real field: the vertex moved 0.5
        assert len(fe["triangles"]) > 10


def test_compare_export_xdmf(compare_dir, tmp_path):
    out = tmp_path / "x"
    assert main(["export", str(compare_dir), "--out", str(out), "--quiet"]) == 0
    names = ["lattice", *(f"fe_{m}" for m in MODELS)]
    assert sorted(p.name for p in out.iterdir()) == sorted(
        f"{n}.{e}" for n in names for e in ("xdmf", "h5")
    )
    _check(compare_dir, {n: meshio.read(out / f"{n}.xdmf") for n in names})


def test_compare_export_vtu_with_pvd(compare_dir, tmp_path, capsys):
    out = tmp_path / "v"
    assert main(["export", str(compare_dir), "--format", "vtu", "--out", str(out)]) == 0
    assert "lattice and 2 FE meshes" in capsys.readouterr().out
    entries = ET.parse(out / "compare.pvd").getroot().find("Collection").findall("DataSet")
    assert [e.get("part") for e in entries] == ["0", "1", "2"]
    meshes = {Path(e.get("file")).stem: meshio.read(out / e.get("file")) for e in entries}
    assert set(meshes) == {"lattice", "fe_cauchy", "fe_homogenized"}
    _check(compare_dir, meshes)


def test_compare_export_needs_the_fe_meshes(compare_dir, tmp_path, capsys):
    import shutil

    d = tmp_path / "old"
    shutil.copytree(compare_dir, d)
    (d / "fe_cauchy.npz").unlink()
    arrays = {k: v for k, v in _arrays(d / "compare.npz").items() if "mesh_" not in k}
    np.savez(d / "compare.npz", **arrays)
    assert main(["export", str(d), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "fe_cauchy.npz" in err[0] and "not found" in err[0]
    assert not (tmp_path / "x").exists()
    # a .xdmf file is no place for several meshes
    assert main(["export", str(compare_dir), "--out", str(tmp_path / "c.xdmf")]) == 2
    assert "must be a folder" in capsys.readouterr().err
