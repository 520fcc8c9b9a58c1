"""One JSON treatment and one provenance block for every JSON output."""

from __future__ import annotations

import datetime as dt
import json
from pathlib import Path

import numpy as np
import pytest

from comparisons.cli import main
from comparisons.io import json_bytes, json_ready
from comparisons.provenance import provenance, scene_hash, source_hash


def test_json_ready_treats_every_value_one_way():
    doc = {
        1: (np.float64(np.nan), float("inf"), -float("inf"), np.int64(3), np.bool_(True)),
        "a": np.arange(3.0),
        "when": dt.date(2026, 1, 2),
        "where": Path("x/y"),
    }
    assert json_ready(doc) == {
        "1": [None, None, None, 3, True],
        "a": [0.0, 1.0, 2.0],
        "when": "2026-01-02",
        "where": "x/y",
    }
    with pytest.raises(TypeError, match="object"):
        json_ready({"x": object()})
    assert json_ready({"x": object()}, other=lambda o: "other")["x"] == "other"
    assert json.loads(json_bytes({"v": float("nan")})) == {"v": None}


def test_provenance_names_code_and_scene():
    p = provenance({"name": "x", "lattice": {"shape": [3, 3]}})
    assert p["code"] == {"discrete": source_hash("discrete"), "continuum": source_hash("continuum")}
    assert p["scene"] == scene_hash({"lattice": {"shape": [3, 3]}, "name": "x"})
    assert p["scene"] != scene_hash({"name": "x", "lattice": {"shape": [3, 4]}})
    assert {"numpy", "scipy", "numba", "scikit-fem"} <= set(p["packages"])


@pytest.mark.parametrize(
    ("argv", "name"),
    [
        (["run", "fig9-spontaneous"], "summary.json"),
        (["crack", "fig14-crack-stable"], "crack.json"),
    ],
)
def test_every_json_output_carries_provenance(tmp_path, argv, name):
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out), "--quiet"]) == 0
    doc = json.loads((out / name).read_text())
    assert doc["provenance"]["code"]["discrete"] == source_hash("discrete")
    assert len(doc["provenance"]["scene"]) == 64


def test_metrics_json_carries_provenance(tmp_path, monkeypatch, shared_fe_cache):
    monkeypatch.setenv("CENTROID_FE_CACHE", str(shared_fe_cache))
    out = tmp_path / "cmp"
    assert main(["compare", "fig5-static-fni", "--out", str(out), "--quiet", "--no-figures"]) == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["provenance"]["code"]["continuum"] == source_hash("continuum")


def test_a_folder_made_by_another_writer_meanwhile_is_used(tmp_path, monkeypatch):
    """Between "it does not exist" and mkdir another writer made the folder: no error,
    and it is not removed as ours when the write fails."""
    import pathlib

    from comparisons.io import bytes_writer, write_outputs

    target = tmp_path / "out"
    target.mkdir()
    real_exists = pathlib.Path.exists
    seen = []

    def exists(self):
        if self == target and not seen:
            seen.append(self)
            return False  # the check ran just before the other writer's mkdir
        return real_exists(self)

    monkeypatch.setattr(pathlib.Path, "exists", exists)
    write_outputs(target, {"a.txt": bytes_writer(b"x")})
    assert (target / "a.txt").read_bytes() == b"x" and seen
