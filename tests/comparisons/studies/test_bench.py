"""``centroid-fe bench`` at toy sizes: the document has every field the report reads.

Times are never asserted (they depend on the machine and its load).
"""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import comparisons
from comparisons.cli import main
from comparisons.studies import (
    SECTIONS,
    BenchConfig,
    BenchError,
    load_bench,
    run_bench,
    write_bench,
)


@pytest.fixture(scope="module")
def micro() -> BenchConfig:
    tiny = BenchConfig.named("tiny")
    return dataclasses.replace(
        tiny,
        kernel_cases=((12, 1, 3000), (12, 2, 3000)),
        fe_levels=(0, 1, 2),
        fe_models=("cauchy_p1",),
        lattice_sizes=(12, 24),
        claim_levels=(0, 1, 2),
        needs_large=12,
        cache_tolerance=0.5,
    )


@pytest.fixture(scope="module")
def doc(micro) -> dict:
    return run_bench(config=micro, only="kernel,fe,lattice,claim,needs")


def test_document_fields(doc):
    assert doc["sections"] == ["kernel", "fe", "lattice", "claim", "needs"]
    assert doc["errors"] == {}
    assert {"kernel", "fe", "lattice", "claim", "needs", "total"} <= set(doc["seconds"])
    for row in doc["kernel"]["cases"]:
        assert {"L", "r", "steps", "plain_updates_per_s", "fracture_updates_per_s"} <= set(row)
        assert row["fracture_overhead"] > 0
        if doc["kernel"]["c_available"]:
            assert row["checksum_rel_diff"] < 1e-10  # same scene as the C sweep
    for key in ("opposed_corners", "vertex"):
        seq = doc["fe"]["problems"][key]["models"]["cauchy_p1"]
        assert len(seq["seconds"]) == len(seq["error_finest"]) == 3
        front = doc["fe"]["problems"][key]["pareto"]
        assert front and all(
            b["error"] < a["error"] for a, b in zip(front, front[1:], strict=False)
        )
    for rows in doc["lattice"]["orders"].values():
        assert len(rows["rms"]) == 2 and rows["rms"][1] < rows["rms"][0]  # error falls with L
        assert rows["rate_rms"] > 0
    ident = doc["lattice"]["identified"]["block"]["orders"]
    for per_fit in ident.values():  # fitted at L = 12, carried to 24
        assert per_fit["patch"]["source"] == ["identified", "carried"]
        assert per_fit["patch"]["rms"][0] < per_fit["patch"]["rms_fixed"][0]
    claim = doc["claim"]["scenes"]["fig8-fni"]
    assert claim["discrete"]["stepped_vs_direct_max"] < 1e-6
    for m in claim["models"].values():
        assert {"e_D_rms", "fe_seconds_for_e_D", "ratio_vs_direct", "error_rms"} <= set(m)
    need = doc["needs"]
    for row in need["direct_vs_stepping"].values():
        assert row["max_difference"] < 1e-9 and row["speedup"] > 0
    assert need["early_stop"]["early_steps"] < need["early_stop"]["fixed_steps"]
    assert need["fe_cache"]["identical"]
    assert all(m["warm_cached"] for m in need["fe_cache"]["refinement"].values())
    assert {"energy_overhead", "trajectory_overhead"} <= set(need["history"])
    assert "fe_cache_speedup" in doc["highlights"]


@pytest.mark.parametrize(
    ("key", "scene_name"), [("opposed_corners", "fig8-fni"), ("vertex", "fig5-static-fni")]
)
def test_fe_errors_are_those_of_the_named_levels_and_fall_at_the_p1_rate(doc, key, scene_name):
    """The P1 sequence (levels 1, 2, 3: one finer than the configured 0, 1, 2) converges.

    Its errors fall level by level at an observed order between 0.8 and 2.2 (P1 at
    the nodes: 2 at most, less with the patch corners). Its coarsest error against
    its own finest level is checked against an independent reference computed here,
    Cauchy P2 at level 2 (its error is below 5e-5 U): both must agree to within the
    finest level's own error, which two halvings make well below a quarter.
    """
    from comparisons.engine import continuum_setup
    from comparisons.scenes import load_scene
    from continuum import solve_cauchy

    seq = doc["fe"]["problems"][key]["models"]["cauchy_p1"]
    assert seq["levels"] == [1, 2, 3]
    e = seq["error_finest"]
    assert e[0] > e[1] > 0 and seq["estimate"][0] > seq["estimate"][1] > 0
    assert 0.8 <= seq["rate"] <= 2.2, seq["rate"]
    assert all(0.8 <= r <= 2.2 for r in seq["rates_finest"]), seq["rates_finest"]

    scene = load_scene(scene_name)
    setup = continuum_setup(scene.model, scene.continuum)
    probes = scene.model.lattice.reference().reshape(-1, 2)

    def at(degree: int, level: int):
        sol = solve_cauchy(setup.problem, setup.material, degree=degree, level=level,
                           condition=False)  # fmt: skip
        return sol.evaluate(probes)

    reference = at(2, 2)
    true_error = float(np.max(np.hypot(*(at(1, 1) - reference).T))) / setup.scale
    assert abs(e[0] - true_error) <= 0.25 * true_error, (e[0], true_error)


def test_write_and_load_round_trip(doc, tmp_path):
    paths = write_bench(doc, tmp_path / "b")
    names = {p.name for p in paths}
    assert {"bench.json", "kernel.png", "fe.pdf", "lattice.png", "claim.pdf"} <= names
    back = load_bench(tmp_path / "b")
    assert back["highlights"].keys() == doc["highlights"].keys()
    assert load_bench(tmp_path / "b" / "bench.json")["config"] == "tiny"


def test_load_bench_refuses_other_files(tmp_path):
    with pytest.raises(BenchError, match="no bench results"):
        load_bench(tmp_path)
    # a folder not made yet: the hint writes into that folder, not its parent
    new = tmp_path / "reports" / "bench"
    with pytest.raises(BenchError, match=f"run `centroid-fe bench --out {new}`"):
        load_bench(new)
    (tmp_path / "bench.json").write_text(json.dumps({"format": 99}))
    with pytest.raises(BenchError, match="not a bench document"):
        load_bench(tmp_path)


def test_unknown_section_is_a_one_line_error(tmp_path, capsys):
    assert main(["bench", "--tiny", "--only", "kernel,warp", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "warp" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
    assert set(SECTIONS) == {"kernel", "fe", "lattice", "claim", "needs", "report"}


def test_benchmark_json_goes_through_the_one_writer_with_provenance(tmp_path):
    from comparisons.provenance import provenance
    from comparisons.studies.benchmarks import save_json

    target = tmp_path / "new" / "dir" / "out.json"
    assert save_json(target, {"rate": float("nan"), "sizes": (12, 24)}) == target
    back = json.loads(target.read_text())
    assert back["provenance"] == json.loads(json.dumps(provenance()))
    assert back["rate"] is None and back["sizes"] == [12, 24]  # NaN -> null, as everywhere
    assert [p.name for p in target.parent.iterdir()] == ["out.json"]  # no temporary left


def test_benchmark_script_writes_its_json_with_provenance(tmp_path, monkeypatch, capsys):
    from comparisons.studies.benchmarks import report_time

    fake = {"cold_seconds": 2.0, "warm_seconds": 1.0, "ok": True, "runs": []}
    monkeypatch.setattr(report_time, "time_report", lambda **kw: dict(fake, tiny=kw["tiny"]))
    out = tmp_path / "r" / "report_time.json"
    assert report_time.main(["--tiny", "--json", str(out)]) == 0
    back = json.loads(out.read_text())
    assert back["tiny"] is True and back["cold_seconds"] == 2.0
    assert {"git", "packages", "code"} <= set(back["provenance"])
    assert "cold 2.0 s" in capsys.readouterr().out


# ------------------------------------------------------------------ SIGTERM
def _cli(args: list[str], tmp_path, **env) -> subprocess.Popen:
    """``centroid-fe ARGS`` in a subprocess of its own (cwd ``tmp_path``)."""
    root = Path(comparisons.__file__).resolve().parents[1]
    code = "import sys; from comparisons.cli import main; sys.exit(main())"
    return subprocess.Popen(
        [sys.executable, "-c", code, *args],
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(root), **env},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(proc: subprocess.Popen, ready, timeout: float = 120.0) -> None:
    """Poll until ``ready()``; fail with the process's stderr if it ends first."""
    deadline = time.monotonic() + timeout
    while not ready():
        if proc.poll() is not None:
            pytest.fail(f"exited {proc.returncode} before the work began: {proc.stderr.read()}")
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail("the work did not begin in time")
        time.sleep(0.05)


def test_sigterm_mid_run_leaves_nothing_and_says_so_in_one_line(tmp_path):
    """Stopped inside the report timing (its child report running): exit 143, nothing left."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    out = tmp_path / "out"
    proc = _cli(["bench", "--tiny", "--only", "report", "--quiet", "--out", str(out)], tmp_path,
                TMPDIR=str(tmp))  # fmt: skip
    _wait_for(proc, lambda: any(tmp.glob("centroid-report-bench-*/cache0")))
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert err.strip().splitlines() == ["centroid-fe: terminated (SIGTERM); nothing was written"]
    assert not out.exists()
    assert not list(tmp.glob("centroid-report-bench-*"))  # its scratch directory is gone too


def test_sigterm_during_the_write_leaves_no_file_and_no_directory(tmp_path, monkeypatch, capsys):
    import comparisons.io as cio
    import comparisons.studies as studies

    doc = {"format": 1, "config": "tiny", "sections": [], "seconds": {"total": 0.0},
           "errors": {}, "highlights": {}}  # fmt: skip
    monkeypatch.setattr(studies, "run_bench", lambda **kw: doc)
    real = cio.json_writer

    def terminated_while_writing(obj):
        write = real(obj)

        def writer(fh):
            write(fh)
            os.kill(os.getpid(), signal.SIGTERM)

        return writer

    monkeypatch.setattr(cio, "json_writer", terminated_while_writing)

    def unhandled(signum, frame):  # only reached if main installed no handler
        raise AssertionError("SIGTERM not turned into an interrupt")

    previous = signal.signal(signal.SIGTERM, unhandled)
    try:
        code = main(["bench", "--tiny", "--only", "lattice", "--no-plots", "--quiet",
                     "--out", str(tmp_path / "new" / "out")])  # fmt: skip
        assert signal.getsignal(signal.SIGTERM) is unhandled  # restored after the verb
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert code == 143
    assert capsys.readouterr().err.strip().splitlines() == [
        "centroid-fe: terminated (SIGTERM); nothing was written"
    ]
    assert list(tmp_path.iterdir()) == []  # no temporary, no directory the run created


def test_only_some_sections_keep_the_folders_other_sections(doc):
    """`bench --only X` re-measures X and keeps what the folder's bench.json had."""
    from comparisons.studies import merge_bench

    earlier = dict(doc, created="2026-01-01T00:00:00+0000")
    new = {k: v for k, v in doc.items() if k not in ("kernel", "fe", "claim", "needs")}
    new = dict(new, sections=["lattice"], seconds={"lattice": 1.0, "total": 1.0})
    merged = merge_bench(earlier, new)
    assert merged["sections"] == ["kernel", "fe", "lattice", "claim", "needs"]
    assert merged["lattice"] is new["lattice"] and merged["kernel"] == doc["kernel"]
    assert merged["kept"] == {
        n: "2026-01-01T00:00:00+0000" for n in ("kernel", "fe", "claim", "needs")
    }
    assert merged["seconds"]["lattice"] == 1.0
    assert set(merged["highlights"]) == set(doc["highlights"])
    # another configuration is never mixed in; a re-measured section is no longer "kept"
    assert merge_bench(dict(earlier, config="other"), new) is new
    again = merge_bench(merged, dict(merged, sections=["kernel"], kept=None))
    assert "kernel" not in again["kept"] and "fe" in again["kept"]
