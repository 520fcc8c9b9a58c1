"""Cold builds solve the slow comparisons in a helper process; nothing but the caches is shared."""

from __future__ import annotations

import logging
from concurrent.futures import Future

import numpy as np

import comparisons.report as R
from comparisons.report import _prefetch
from comparisons.report._prefetch import PREFETCH, Prefetcher


def _ctx(tmp_path, **kw):
    return R.ReportContext(R.ReportConfig(tiny=True, cache_dir=tmp_path / "cache", **kw))


def test_a_finished_comparison_is_marked_and_not_prefetched_again(tmp_path, monkeypatch):
    ctx = _ctx(tmp_path)
    scene = ctx.scene("fig5-static-fni")
    pre = Prefetcher(ctx.cache_dir)
    assert not pre.finished_before(scene)
    pre.done(scene)
    assert Prefetcher(ctx.cache_dir).finished_before(scene)
    submitted = []
    monkeypatch.setattr(_prefetch, "ProcessPoolExecutor", lambda **kw: _Recorder(submitted))
    assert Prefetcher(ctx.cache_dir).start([scene]) == []  # marked: no helper started
    assert submitted == []
    other = ctx.scene("fig8-fni")
    assert Prefetcher(ctx.cache_dir).start([scene, other]) == ["fig8-fni"]
    assert submitted == ["fig8-fni"]


class _Recorder:
    def __init__(self, names):
        self.names = names

    def submit(self, fn, scene):
        self.names.append(scene.name)
        return Future()

    def shutdown(self, **kw):
        pass


def test_no_cache_or_one_worker_prefetches_nothing(tmp_path):
    for kw in ({"use_cache": False}, {"workers": 1}):
        ctx = _ctx(tmp_path, **kw)
        pre = Prefetcher.for_build(ctx, ["Fig 8: opposed corners"])
        assert not pre.enabled and pre._pool is None


def test_only_the_comparisons_of_the_sections_built_are_prefetched(tmp_path, monkeypatch):
    got = []
    monkeypatch.setattr(
        Prefetcher, "start", lambda self, scenes: got.extend(s.name for s in scenes)
    )
    ctx = _ctx(tmp_path, workers=2)
    Prefetcher.for_build(ctx, ["Fig 8: opposed corners pulled apart", "Fig 13: uniaxial"])
    assert got == [n for n, sec in PREFETCH if sec == "Fig 8"] and got
    got.clear()
    Prefetcher.for_build(ctx, ["Fig 13: uniaxial"])
    assert got == []


def test_waiting_cancels_what_has_not_started_and_survives_a_failed_helper(tmp_path, caplog):
    ctx = _ctx(tmp_path)
    scene = ctx.scene("fig5-static-fni")
    pre = Prefetcher(ctx.cache_dir)
    queued = Future()
    pre._futures[scene.name] = queued
    pre.wait(scene)
    assert queued.cancelled()
    failed = Future()
    failed.set_running_or_notify_cancel()
    failed.set_exception(RuntimeError("helper died"))
    pre._futures[scene.name] = failed
    with caplog.at_level(logging.INFO, logger=_prefetch.__name__):
        pre.wait(scene)  # the section's own comparison will report any real error
    assert "helper died" in caplog.text


def test_a_prefetched_comparison_gives_the_numbers_of_an_unprefetched_one(tmp_path, monkeypatch):
    monkeypatch.setenv("CENTROID_FE_CACHE", str(tmp_path / "fe"))
    alone = _ctx(tmp_path).compare(_ctx(tmp_path).scene("fig5-static-fni"))
    monkeypatch.setenv("CENTROID_FE_CACHE", str(tmp_path / "fe2"))
    ctx = _ctx(tmp_path / "second")
    ctx.prefetch = Prefetcher(ctx.cache_dir)
    scene = ctx.scene("fig5-static-fni")
    try:
        assert ctx.prefetch.start([scene]) == ["fig5-static-fni"]
        got = ctx.compare(scene)
    finally:
        ctx.prefetch.close()
    assert ctx.prefetch.finished_before(scene)
    assert any((tmp_path / "fe2").rglob("*.npz"))  # the helper (or the section) filled the cache
    np.testing.assert_array_equal(got.u_discrete, alone.u_discrete)
    assert got.u_models.keys() == alone.u_models.keys()
    for m, u in alone.u_models.items():
        np.testing.assert_array_equal(got.u_models[m], u)


def test_a_warm_build_does_not_rewrite_the_mark(tmp_path):
    ctx = _ctx(tmp_path)
    scene = ctx.scene("fig5-static-fni")
    pre = Prefetcher(ctx.cache_dir)
    pre.done(scene)
    path = pre.store.path(pre._key(scene))
    before = path.stat().st_mtime_ns
    path.touch()  # a rewrite would give a new modification time
    touched = path.stat().st_mtime_ns
    Prefetcher(ctx.cache_dir).done(scene)
    assert path.stat().st_mtime_ns == touched and touched >= before
