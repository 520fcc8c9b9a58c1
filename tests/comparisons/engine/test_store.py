"""The one cache: keys, checksums, atomic writes, and every fault turned into a recomputation."""

from __future__ import annotations

import errno
import logging

import numpy as np
import pytest

import comparisons.io as io
from comparisons.engine import _runcache as runcache
from comparisons.engine import _store
from comparisons.engine._cache import FECache, FEValues, solve_key
from comparisons.engine._store import Store, content_key, entry_checksum
from discrete import Lattice, LeaderGroup, Model, Velocity

STORE_LOG = "comparisons.engine._store"


def _warnings(caplog) -> list[str]:
    return [
        r.getMessage()
        for r in caplog.records
        if r.name == STORE_LOG and r.levelno == logging.WARNING
    ]


def _fe(n=5, value=0.25) -> FEValues:
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    return FEValues(
        model="cauchy",
        level=1,
        values=np.full((n, 2), value),
        ndofs=18,
        energy=0.125,
        timings={"solve": 0.5},
        info={"solver": "splu"},
        mesh_points=pts,
        mesh_triangles=np.array([[0, 1, 2], [1, 3, 2]], dtype=np.int64),
        mesh_u=pts * 0.1,
        extra={"boundary": np.ones((3, 2))},
    )


def _model(shape=(4, 4)) -> Model:
    return Model(Lattice(shape), leaders=(LeaderGroup(((3, 3),), Velocity((0.1, 0.1))),))


def _record(calls: list, shape=(4, 4)) -> runcache.RunRecord:
    calls.append(1)
    return runcache.RunRecord(
        positions=np.full((*shape, 2), float(len(calls))),
        t=5,
        energy=np.arange(6.0),
        broken=np.zeros((0, 2, 2), dtype=np.int64),
        broken_step=np.zeros(0, dtype=np.int64),
        broken_energy=np.zeros(0),
        seconds=0.5,
    )


def _forge(path, key, arrays, meta_text) -> None:
    """An internally consistent entry (valid checksum) with whatever content is given."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as fh:
        np.savez(
            fh,
            **arrays,
            **{
                _store._META: np.array(meta_text),
                _store._CHECKSUM: np.array(entry_checksum(key, arrays, meta_text)),
            },
        )


def _damage(path, kind: str) -> None:
    """Damage the entry at ``path`` the way ``kind`` says."""
    data = path.read_bytes()
    if kind == "truncated":
        path.write_bytes(data[: len(data) // 2])
    elif kind == "zero-byte":
        path.write_bytes(b"")
    elif kind == "flipped-byte":
        flipped = bytearray(data)
        flipped[len(data) // 2] ^= 0x01
        path.write_bytes(bytes(flipped))
    elif kind == "pk-garbage":
        path.write_bytes(b"PK\x03\x04" + bytes(range(256)) * 4)
    elif kind == "directory":
        path.unlink()
        (path / "inside").mkdir(parents=True)
        (path / "inside" / "file.txt").write_text("not an entry")
    else:  # pragma: no cover
        raise AssertionError(kind)


FILE_FAULTS = ["truncated", "zero-byte", "flipped-byte", "pk-garbage", "directory"]


# ---------------------------------------------------------------------- keys
def test_one_key_function_covers_parts_package_code_and_types(monkeypatch):
    base = {"level": 1, "probes": np.arange(6.0).reshape(3, 2), "name": "cauchy"}
    k0 = content_key("continuum", **base)
    assert k0 == content_key("continuum", **dict(reversed(list(base.items()))))
    assert content_key("discrete", **base) != k0  # the other package's code version
    assert content_key("continuum", **{**base, "level": 2}) != k0
    assert content_key("continuum", **{**base, "probes": base["probes"] + 1e-12}) != k0
    assert content_key("continuum", **{**base, "probes": base["probes"].astype(np.float32)}) != k0
    assert content_key("continuum", **{**base, "level": 1.0}) != k0  # 1 and 1.0 differ
    with pytest.raises(TypeError, match="cannot key"):
        content_key("continuum", thing=object())
    monkeypatch.setattr(_store, "code_version", lambda package: "9.9+edited")
    assert content_key("continuum", **base) != k0
    assert solve_key(**base) == content_key("continuum", **base)


def test_model_key_sees_fields_and_start_positions_but_not_lattice_caches():
    m = _model()
    k = runcache.model_key(m, steps=5)
    from discrete.fracture import bonds_of

    bonds_of(m.lattice)  # fills the lattice's private memo of its bonds
    assert m.lattice._cache
    assert runcache.model_key(m, steps=5) == k
    assert runcache.model_key(m, steps=6) != k
    assert runcache.model_key(_model((4, 5)), steps=5) != k
    import dataclasses

    from discrete import Initial

    pos = Lattice((4, 4)).reference().copy()
    a = dataclasses.replace(m, initial=Initial(kind="file", positions=pos))
    pos2 = pos.copy()
    pos2[1, 1, 0] += 1e-9
    b = dataclasses.replace(m, initial=Initial(kind="file", positions=pos2))
    assert runcache.model_key(a, steps=5) != runcache.model_key(b, steps=5)


# --------------------------------------------------------------- round trip
def test_fe_entry_round_trips_exactly_with_a_checksum(tmp_path):
    cache = FECache(tmp_path)
    assert cache.get("k" * 64) is None and cache.misses == 1
    assert cache.put("k" * 64, _fe())
    path = cache.path("k" * 64)
    assert path.parent == tmp_path / "fe" and path.is_file()
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # no temporary left
    got = cache.get("k" * 64, n_values=5)
    assert got.cached and cache.hits == 1
    want = _fe()
    for name in ("values", "mesh_points", "mesh_triangles", "mesh_u"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
    np.testing.assert_array_equal(got.extra["boundary"], want.extra["boundary"])
    assert (got.model, got.level, got.ndofs, got.energy) == ("cauchy", 1, 18, 0.125)
    assert got.info == {"solver": "splu"} and got.timings == {"solve": 0.5}
    with np.load(path) as z:
        assert len(str(z[_store._CHECKSUM])) == 64


def test_the_write_is_atomic_through_the_one_writer(tmp_path, monkeypatch):
    calls = []
    real = io._write_temp

    def spy(directory, name, writer):
        calls.append((directory, name))
        return real(directory, name, writer)

    monkeypatch.setattr(io, "_write_temp", spy)
    fsyncs = []
    real_fsync = io.os.fsync
    monkeypatch.setattr(io.os, "fsync", lambda fd: (fsyncs.append(fd), real_fsync(fd))[1])
    assert Store("fe", tmp_path).put("a" * 64, {"x": np.ones(3)}, {"n": 1})
    assert calls == [(tmp_path / "fe", "a" * 64 + ".npz")] and fsyncs


# ------------------------------------------------------------ damaged files
@pytest.mark.parametrize("kind", FILE_FAULTS)
def test_damaged_fe_entry_warns_once_is_a_miss_and_is_replaced(tmp_path, caplog, kind):
    cache = FECache(tmp_path)
    key = solve_key(kind=kind)
    cache.put(key, _fe())
    _damage(cache.path(key), kind)
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        assert cache.get(key, n_values=5) is None
    (msg,) = _warnings(caplog)
    assert "damaged fe cache entry" in msg and "\n" not in msg
    assert not cache.path(key).exists()  # removed, so the recomputed entry can take its place
    assert cache.put(key, _fe(value=0.5))
    assert cache.get(key, n_values=5).values[0, 0] == 0.5


def _fe_arrays(values) -> dict:
    fe = _fe()
    return {
        "values": values,
        "mesh_points": fe.mesh_points,
        "mesh_triangles": fe.mesh_triangles,
        "mesh_u": fe.mesh_u,
        "extra_boundary": fe.extra["boundary"],
    }


@pytest.mark.parametrize(
    ("values", "what"),
    [
        (np.zeros((4, 2)), "shape (4, 2), expected (5, 2)"),  # another probe count
        (np.zeros((5, 3)), "shape (5, 3)"),
        (np.zeros(10), "shape (10,)"),
        (np.array([[0.0, 1.0]] * 4 + [[np.nan, 0.0]]), "not finite"),
        (np.array([[0.0, 1.0]] * 4 + [[np.inf, 0.0]]), "not finite"),
    ],
)
def test_consistent_but_wrong_fe_content_is_rejected(tmp_path, caplog, values, what):
    import json

    cache = FECache(tmp_path)
    key = solve_key(case=what)
    meta = json.dumps(_fe().meta(), sort_keys=True)
    _forge(cache.path(key), key, _fe_arrays(values), meta)
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        assert cache.get(key, n_values=5) is None
    (msg,) = _warnings(caplog)
    assert what in msg


def test_an_entry_under_another_key_or_with_a_bad_mesh_is_rejected(tmp_path, caplog):
    import json

    cache = FECache(tmp_path)
    cache.put("a" * 64, _fe())
    cache.path("a" * 64).rename(cache.path("b" * 64))  # the checksum covers the key
    bad_tri = _fe_arrays(np.zeros((5, 2)))
    bad_tri["mesh_triangles"] = np.array([[0, 1, 7]])
    _forge(cache.path("c" * 64), "c" * 64, bad_tri, json.dumps(_fe().meta()))
    nan_energy = json.dumps({**_fe().meta(), "energy": None})
    _forge(cache.path("d" * 64), "d" * 64, _fe_arrays(np.zeros((5, 2))), nan_energy)
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        for key in ("b", "c", "d"):
            assert cache.get(key * 64, n_values=5) is None
    msgs = _warnings(caplog)
    assert len(msgs) == 3
    assert "checksum" in msgs[0] and "vertex indices" in msgs[1] and "energy" in msgs[2]


def test_non_finite_results_are_not_stored(tmp_path):
    cache = FECache(tmp_path)
    assert not cache.put("n" * 64, _fe(value=np.nan))
    assert not cache.path("n" * 64).exists()
    assert not cache.put("e" * 64, FEValues("cauchy", 0, np.zeros((2, 2)), 3, float("nan")))


@pytest.mark.parametrize("kind", FILE_FAULTS)
def test_damaged_run_entry_is_recomputed_and_replaced(tmp_path, caplog, kind):
    model, calls = _model(), []
    first = runcache.cached_run(model, lambda: _record(calls), root=tmp_path, steps=5)
    path = runcache._store(tmp_path).path(runcache.model_key(model, steps=5))
    assert path.parent == tmp_path / "discrete" and path.is_file()
    _damage(path, kind)
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        again = runcache.cached_run(model, lambda: _record(calls), root=tmp_path, steps=5)
    (msg,) = _warnings(caplog)
    assert "damaged discrete cache entry" in msg
    assert len(calls) == 2 and not again.cached and not first.cached
    third = runcache.cached_run(model, lambda: _record(calls), root=tmp_path, steps=5)
    assert third.cached and len(calls) == 2
    np.testing.assert_array_equal(third.positions, again.positions)


@pytest.mark.parametrize(
    ("name", "array", "what"),
    [
        ("positions", np.zeros((4, 5, 2)), "'positions' has shape (4, 5, 2)"),
        ("positions", np.full((4, 4, 2), np.nan), "not finite"),
        ("energy", np.zeros((6, 1)), "'energy' has shape"),
        ("broken_step", np.zeros(3, dtype=np.int64), "'broken_step' has shape (3,)"),
        ("intact", np.ones((16, 3), dtype=bool), "'intact' has shape (16, 3)"),
    ],
)
def test_consistent_but_wrong_run_content_is_rejected(tmp_path, caplog, name, array, what):
    import json

    model, calls = _model(), []
    rec = _record([])
    key = runcache.model_key(model, steps=5)
    arrays = {**rec.arrays(), name: array}
    _forge(runcache._store(tmp_path).path(key), key, arrays, json.dumps(rec.meta()))
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        out = runcache.cached_run(model, lambda: _record(calls), root=tmp_path, steps=5)
    assert not out.cached and len(calls) == 1
    (msg,) = _warnings(caplog)
    assert what in msg


# -------------------------------------------------------- unwritable caches
@pytest.mark.parametrize("code", [errno.EROFS, errno.ENOSPC, errno.EACCES])
def test_unwritable_cache_warns_once_and_the_run_continues(tmp_path, caplog, monkeypatch, code):
    def refuse(directory, name, writer):
        raise OSError(code, errno.errorcode[code], str(directory / name))

    monkeypatch.setattr(io, "_write_temp", refuse)
    cache = FECache(tmp_path)
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        for i in range(3):
            assert not cache.put(f"{i}" * 64, _fe())
    (msg,) = _warnings(caplog)
    assert "cannot write the fe cache" in msg and errno.errorcode[code] in msg
    assert not list((tmp_path / "fe").iterdir())  # nothing half-written
    # the run cache: results come back, uncached, with one warning for the root
    caplog.clear()
    model, calls = _model(), []
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        for steps in (5, 6, 5):
            rec = runcache.cached_run(model, lambda: _record(calls), root=tmp_path, steps=steps)
            assert not rec.cached and rec.t == 5
    assert len(calls) == 3 and len(_warnings(caplog)) == 1


def test_a_root_that_is_a_file_warns_once_and_reads_miss(tmp_path, caplog):
    root = tmp_path / "cache"
    root.write_text("I am a file")
    cache = FECache(root)
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        assert cache.get("a" * 64) is None
        assert not cache.put("a" * 64, _fe())
        assert not cache.put("b" * 64, _fe())
        assert cache.get("a" * 64) is None
    assert len(_warnings(caplog)) == 1
    assert root.read_text() == "I am a file"
    # a second store on the same root (the next comparison of a report) does not warn again
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        assert not FECache(root).put("c" * 64, _fe())
    assert len(_warnings(caplog)) == 1
    # a store on another root does
    other = tmp_path / "other"
    other.write_text("")
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        assert not FECache(other).put("c" * 64, _fe())
    assert len(_warnings(caplog)) == 2


def test_a_namespace_that_is_a_file_warns_once(tmp_path, caplog):
    (tmp_path / "fe").write_text("")
    with caplog.at_level(logging.WARNING, logger=STORE_LOG):
        store = Store("fe", tmp_path)
        assert not store.put("a" * 64, {"x": np.ones(2)}, {})
        assert not store.put("b" * 64, {"x": np.ones(2)}, {})
    assert len(_warnings(caplog)) == 1


def test_disabled_store_neither_reads_nor_writes(tmp_path):
    Store("fe", tmp_path).put("a" * 64, {"x": np.ones(2)}, {})
    off = Store("fe", tmp_path, enabled=False)
    assert off.get("a" * 64) is None and not off.put("b" * 64, {"x": np.ones(2)}, {})
    assert not off.path("b" * 64).exists()
