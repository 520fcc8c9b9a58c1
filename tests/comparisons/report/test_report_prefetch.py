"""Cold builds do slow FE work in a helper process; nothing but the caches is shared."""

from __future__ import annotations

import logging
import threading
import time
from concurrent.futures import Future

import numpy as np

import comparisons.report as R
from comparisons.report import _identified as I
from comparisons.report import _identified_fits as F
from comparisons.report import _prefetch
from comparisons.report._prefetch import Job, Prefetcher, compare_job

IDENTIFIED = "Identified continua: which continuum is each lattice, claims re-judged"


R.load_extensions()  # the section modules register what they queue for the helper


def _ctx(tmp_path, **kw):
    return R.ReportContext(R.ReportConfig(tiny=True, cache_dir=tmp_path / "cache", **kw))


class _Recorder:
    """A stand-in for the helper's pool: records what it is given, runs nothing."""

    def __init__(self, log: list, futures: list | None = None):
        self.log = log
        self.futures = futures if futures is not None else []

    def submit(self, fn, *args):
        self.log.append(args[0].name if fn is _prefetch._warm else args[1])
        fut = Future()
        fut.set_running_or_notify_cancel()
        self.futures.append(fut)
        return fut

    def shutdown(self, **kw):
        pass


def _job(name: str) -> Job:
    return Job(name, _noop, (None, name), key=f"key-{name}")


def _noop(*args) -> None:
    pass


def test_a_finished_job_is_marked_and_not_queued_again(tmp_path, monkeypatch):
    ctx = _ctx(tmp_path)
    job = compare_job(ctx.scene("fig5-static-fni"))
    pre = Prefetcher(ctx.cache_dir)
    assert not pre.finished_before(job)
    pre.done(job)
    assert Prefetcher(ctx.cache_dir).finished_before(job)
    submitted = []
    monkeypatch.setattr(_prefetch, "ProcessPoolExecutor", lambda **kw: _Recorder(submitted))
    assert Prefetcher(ctx.cache_dir).start([job]) == []  # marked: no helper started
    assert submitted == []
    other = compare_job(ctx.scene("fig8-fni"))
    assert Prefetcher(ctx.cache_dir).start([job, other]) == ["fig8-fni"]
    assert submitted == ["fig8-fni"]


def test_the_helper_takes_one_job_at_a_time_from_the_front(tmp_path, monkeypatch):
    submitted, futures = [], []
    monkeypatch.setattr(
        _prefetch, "ProcessPoolExecutor", lambda **kw: _Recorder(submitted, futures)
    )
    pre = Prefetcher(tmp_path / "cache")
    assert pre.start([_job("a"), _job("b"), _job("c"), _job("d")]) == ["a", "b", "c", "d"]
    assert submitted == ["a"] and pre.queued() == ["b", "c", "d"]
    pre.wait("d")  # not started: the caller takes it and does it itself
    assert pre.queued() == ["b", "c"] and submitted == ["a"]
    futures[0].set_result(None)  # the helper is free: the next from the front
    assert submitted == ["a", "b"] and pre.queued() == ["c"]
    threading.Timer(0.2, futures[1].set_result, (None,)).start()
    pre.wait("b")  # started: waits for the helper's work
    assert futures[1].done()
    for _ in range(100):  # the done-callback hands over the next job in the helper's thread
        if len(submitted) == 3:
            break
        time.sleep(0.01)
    assert submitted == ["a", "b", "c"] and pre.queued() == []
    pre.wait("unknown")  # a job never queued: nothing to wait for
    pre.close()
    assert pre.queued() == []


def test_no_cache_or_one_worker_prefetches_nothing(tmp_path):
    for kw in ({"use_cache": False}, {"workers": 1}):
        ctx = _ctx(tmp_path, **kw)
        pre = Prefetcher.for_build(ctx, ["Fig 8: opposed corners", IDENTIFIED])
        assert not pre.enabled and pre._pool is None and pre.queued() == []


def test_only_the_jobs_of_the_sections_built_are_queued(tmp_path, monkeypatch):
    got = []
    monkeypatch.setattr(Prefetcher, "start", lambda self, jobs: got.extend(j.name for j in jobs))
    ctx = _ctx(tmp_path, workers=2)
    Prefetcher.for_build(ctx, ["Fig 8: opposed corners pulled apart", "Fig 13: uniaxial"])
    assert got == ["fig8-sni"]  # the second-gradient comparison of Fig 8, not fig8-fni
    got.clear()
    Prefetcher.for_build(ctx, ["Fig 13: uniaxial"])
    assert got == []
    Prefetcher.for_build(ctx, [IDENTIFIED])
    fits = [I._job_name(s, m) for s, m in I._jobs(ctx)]
    assert fits == [
        "identify fig8-fni: homogenized",
        "identify fig8-sni: homogenized, second_gradient",
        "identify fig5-static-sni: homogenized, second_gradient",
        "identify fig8-fni: cauchy",
        "identify fig8-sni: cauchy",
        "identify fig5-static-fni: cauchy",
    ]  # the long jobs first: the section takes the short ones from the back
    full = R.ReportContext(R.ReportConfig(cache_dir=tmp_path / "cache", workers=2))
    scenes = [sc for sc, _ in I.LATTICES.values()]
    assert {(s, m) for s, m in I._jobs(full)} == {
        *((sc, ("homogenized", "second_gradient")) for sc in scenes),
        *((sc, ("cauchy",)) for sc in scenes),
        ("fig5-static-fni", ("cauchy",)),
        ("fig5-static-sni", ("homogenized", "second_gradient")),
    }
    assert got == list(I.COMPARED) + fits  # the comparisons it reads first


def test_a_job_two_sections_ask_for_is_queued_once(tmp_path, monkeypatch):
    submitted = []
    monkeypatch.setattr(_prefetch, "ProcessPoolExecutor", lambda **kw: _Recorder(submitted))
    ctx = _ctx(tmp_path, workers=2)
    titles = ["Fig 4/5 (b): static", "Fig 8: opposed corners", IDENTIFIED]
    pre = Prefetcher.for_build(ctx, titles)
    names = submitted + pre.queued()
    assert len(names) == len(set(names))
    assert names[:2] == ["fig5-static-sni", "fig8-sni"] and names[2].startswith("identify ")
    assert pre.start([_job("x"), _job("x")]) == ["x"]


def test_waiting_survives_a_failed_helper(tmp_path, caplog):
    pre = Prefetcher(tmp_path / "cache")
    failed = Future()
    failed.set_running_or_notify_cancel()
    failed.set_exception(RuntimeError("helper died"))
    pre._running = (_job("a"), failed)
    with caplog.at_level(logging.INFO, logger=_prefetch.__name__):
        pre.wait("a")  # the section's own computation will report any real error
    assert "helper died" in caplog.text


def test_a_pool_that_cannot_start_leaves_every_job_to_the_sections(tmp_path, monkeypatch):
    def broken(**kw):
        raise OSError("no processes here")

    monkeypatch.setattr(_prefetch, "ProcessPoolExecutor", broken)
    pre = Prefetcher(tmp_path / "cache")
    assert pre.start([_job("a"), _job("b")]) == []
    assert not pre.enabled and pre.queued() == []
    pre.wait("a")  # returns at once: the section does it


def test_a_prefetched_comparison_gives_the_numbers_of_an_unprefetched_one(tmp_path, monkeypatch):
    monkeypatch.setenv("CENTROID_FE_CACHE", str(tmp_path / "fe"))
    alone = _ctx(tmp_path).compare(_ctx(tmp_path).scene("fig5-static-fni"))
    monkeypatch.setenv("CENTROID_FE_CACHE", str(tmp_path / "fe2"))
    ctx = _ctx(tmp_path / "second")
    ctx.prefetch = Prefetcher(ctx.cache_dir)
    scene = ctx.scene("fig5-static-fni")
    job = compare_job(scene)
    try:
        assert ctx.prefetch.start([job]) == ["fig5-static-fni"]
        got = ctx.compare(scene)
    finally:
        ctx.prefetch.close()
    assert ctx.prefetch.finished_before(job)
    assert any((tmp_path / "fe2").rglob("*.npz"))  # the helper (or the section) filled the cache
    np.testing.assert_array_equal(got.u_discrete, alone.u_discrete)
    assert got.u_models.keys() == alone.u_models.keys()
    for m, u in alone.u_models.items():
        np.testing.assert_array_equal(got.u_models[m], u)


def test_a_warm_build_does_not_rewrite_the_mark(tmp_path):
    ctx = _ctx(tmp_path)
    job = compare_job(ctx.scene("fig5-static-fni"))
    pre = Prefetcher(ctx.cache_dir)
    pre.done(job)
    path = pre.store.path(job.key)
    before = path.stat().st_mtime_ns
    path.touch()  # a rewrite would give a new modification time
    touched = path.stat().st_mtime_ns
    Prefetcher(ctx.cache_dir).done(job)
    assert path.stat().st_mtime_ns == touched and touched >= before


# ---------------------------------------------------------------- identification jobs


def test_the_section_takes_its_jobs_from_the_back_and_marks_each(tmp_path, monkeypatch):
    ctx = _ctx(tmp_path)
    calls = []

    class Spy:
        def wait(self, name):
            calls.append(("wait", name))

        def done(self, job):
            calls.append(("done", job.name, job.key))

    ctx.prefetch = Spy()
    monkeypatch.setattr(
        I, "_fits", lambda ctx, scene, plan, caches, *, models: {m: (scene.name, m) for m in models}
    )
    got = I._fit_all(ctx)
    jobs = [j for j in I._section_jobs(ctx) if j.name.startswith("identify ")]
    want = []
    for job in reversed(jobs):
        want += [("wait", job.name), ("done", job.name, job.key)]
    assert calls == want
    want_fits: dict = {}
    for s, models in I._jobs(ctx):
        want_fits.setdefault(s, {}).update({m: (s, m) for m in models})
    assert got == want_fits
    for per in got.values():  # every scene's fits in the order the tables list them
        assert list(per) == [m for m in ("homogenized", "cauchy", "second_gradient") if m in per]


def test_a_jobs_mark_changes_with_what_the_fits_depend_on(tmp_path):
    tiny = {j.name: j.key for j in I._section_jobs(_ctx(tmp_path))}
    full = {
        j.name: j.key
        for j in I._section_jobs(R.ReportContext(R.ReportConfig(cache_dir=tmp_path / "cache")))
    }
    common = tiny.keys() & full.keys()
    assert len(common) >= len(tiny) - 1  # FNI's scan is in the full plan only
    assert all(tiny[n] != full[n] for n in common)  # another plan (lengths, fitted names)
    assert len(set(full.values())) == len(full)  # every scene its own mark


def test_fits_done_in_the_helper_are_read_by_the_section_without_refitting(
    tmp_path, monkeypatch, caplog
):
    monkeypatch.setattr(F, "RESULTS_ROOT", tmp_path / "no-results")
    alone_ctx = _ctx(tmp_path / "alone")
    alone = I._fits(
        alone_ctx,
        alone_ctx.scene("fig5-static-fni"),
        I._plan(alone_ctx),
        I._caches(alone_ctx),
        models=("cauchy",),
    )
    ctx = _ctx(tmp_path / "helped", workers=2)
    job = next(j for j in I._section_jobs(ctx) if j.name == "identify fig5-static-fni: cauchy")
    pre = Prefetcher(ctx.cache_dir)
    try:
        assert pre.start([job]) == [job.name]
        with caplog.at_level(logging.INFO, logger=_prefetch.__name__):
            pre.wait(job.name)  # the helper started it at once: this waits for it
    finally:
        pre.close()
    assert "failed" not in caplog.text  # the helper's own error, if it had one

    def refit(*args, **kw):
        raise AssertionError("a fit the helper stored was recomputed")

    monkeypatch.setattr(F, "identify", refit)
    got = I._fits(
        ctx, ctx.scene("fig5-static-fni"), I._plan(ctx), I._caches(ctx), models=("cauchy",)
    )
    assert got.keys() == alone.keys() and got
    for m, f in alone.items():
        assert got[m].values == f.values and got[m].rms == f.rms
        np.testing.assert_array_equal(got[m].u, f.u)
