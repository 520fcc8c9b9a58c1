"""Sweeps on dask.distributed: table, list-index axis, failures, resume, batches, clusters."""

from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from comparisons.cli import main
from comparisons.engine import run_scene
from comparisons.scenes import parse_scene
from comparisons.sweep import THREAD_ENV, dask_client, read_sweep, sweep, sweep_result

from .test_sweep_files import STRIP, write_sweep

ROOT = Path(__file__).resolve().parents[3]

GRID = """
verb = "run"
[[axes]]
key = "fracture.threshold"
values = [1.1, 1.3]
[[axes]]
key = "leaders.1.motion.velocity"
values = [[0.05, 0.0], [0.03, 0.01], [1e307, 0.0]]
"""  # the last velocity overflows during the run: a valid scene whose point fails


@pytest.fixture(scope="module")
def client():
    """One single-threaded worker process shared by the tests of this module."""
    from distributed import Client, LocalCluster

    cluster = LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        host="127.0.0.1",
        env=THREAD_ENV,
    )
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def rows_of(folder: Path) -> list[dict[str, str]]:
    with (folder / "sweep.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def test_sweep_table_matches_direct_runs(tmp_path, client):
    path = write_sweep(tmp_path, GRID)
    out = tmp_path / "out"
    res = sweep(path, out=out, client=client, quiet=True)
    assert (res.points, res.executed, res.tasks, res.errors) == (6, 6, 6, 2)
    rows = rows_of(out)
    assert list(rows[0]) == [
        "point",
        "fracture.threshold",
        "leaders.1.motion.velocity",
        "status",
        "error",
        "t",
        "dee",
        "broken",
        "split",
        "split_step",
    ]
    assert [(r["fracture.threshold"], r["leaders.1.motion.velocity"]) for r in rows] == [
        (t, v) for t in ("1.1", "1.3") for v in ("[0.05, 0.0]", "[0.03, 0.01]", "[1e+307, 0.0]")
    ]  # grid order, lists as JSON
    for r in rows:
        v = json.loads(r["leaders.1.motion.velocity"])
        if v[0] > 1:  # the failing point: recorded, one line, no summary, no files
            assert r["status"] == "error" and "finite" in r["error"] and "\n" not in r["error"]
            assert r["t"] == "" and not (out / "points" / r["point"]).exists()
            continue
        doc = parse_scene_doc(tmp_path, float(r["fracture.threshold"]), v)
        direct = run_scene(parse_scene(doc, source=tmp_path / "strip.toml"))
        assert r["status"] == "ok" and r["error"] == ""
        assert int(r["t"]) == direct.t and int(r["broken"]) == len(direct.broken)
        assert float(r["dee"]) == direct.final_dee
        assert r["split"] == ("true" if direct.split else "false")
        with np.load(out / "points" / r["point"] / "result.npz") as z:
            np.testing.assert_array_equal(z["positions"], direct.positions)
    assert {"timings", "created"}.isdisjoint(rows[0])  # no timings in the table
    table = read_sweep(out)
    assert table.axes == (("fracture.threshold",), ("leaders.1.motion.velocity",))
    assert table.complete and table.column("split").count(None) == 2
    assert (out / "figures" / "phase.pdf").stat().st_size > 0


def parse_scene_doc(folder: Path, threshold: float, velocity: list) -> dict:
    import tomllib

    doc = tomllib.loads((folder / "strip.toml").read_text())
    doc["fracture"]["threshold"] = threshold
    doc["leaders"][1]["motion"]["velocity"] = velocity
    return doc


def test_batches_give_the_same_table(tmp_path, client):
    path = write_sweep(tmp_path, GRID)
    one = sweep(path, out=tmp_path / "one", client=client, quiet=True, figures=False)
    four = sweep(path, out=tmp_path / "four", client=client, quiet=True, batch=4, figures=False)
    assert (one.tasks, four.tasks) == (6, 2)
    assert (tmp_path / "one" / "sweep.csv").read_bytes() == (
        tmp_path / "four" / "sweep.csv"
    ).read_bytes()


def test_a_resumed_run_never_resubmits_a_key_of_the_run_it_resumes():
    """A task of an interrupted run may still be being cancelled when the resumed run
    submits the same points; a key submitted again then can come back cancelled. Every
    call of run_batches therefore keys its tasks afresh."""
    from comparisons.sweep._execute import run_batches

    class Recording:
        def __init__(self):
            self.keys = []

        def submit(self, *args, key, **kw):
            self.keys.append(key)
            raise _Stop

    batches = [[("p1",), ("p2",)], [("p3",)]]
    seen = []
    for _ in range(2):
        c = Recording()
        with pytest.raises(_Stop):
            run_batches(c, "run", batches, None, lambda r: None)
        seen.append(c.keys)
    assert seen[0] and seen[0][0] != seen[1][0]
    assert seen[0][0].startswith("centroid-fe-sweep-")


class _Stop(Exception):
    pass


def test_interrupted_sweep_resumes_and_reruns_only_errors(tmp_path, client):
    path = write_sweep(tmp_path, GRID)
    out = tmp_path / "out"
    seen = []

    def stop_after_first(results):
        seen.extend(results)
        raise KeyboardInterrupt  # as Ctrl-C after the first finished point

    with pytest.raises(KeyboardInterrupt):
        sweep(path, out=out, client=client, quiet=True, on_results=stop_after_first)
    kept = rows_of(out)
    assert len(kept) == len(seen) >= 1  # every finished row was kept
    assert not list(out.glob(".*.tmp"))
    done_ok = sum(r["status"] == "ok" for r in kept)
    res = sweep(path, out=out, client=client, quiet=True, figures=False)
    assert res.skipped == done_ok and res.executed == 6 - done_ok and res.tasks == 6 - done_ok
    again = sweep(path, out=out, client=client, quiet=True, figures=False)
    assert (again.skipped, again.executed, again.tasks) == (4, 2, 2)  # the error rows only
    first = rows_of(out)
    fresh = sweep(path, out=tmp_path / "fresh", client=client, quiet=True, figures=False)
    assert fresh.tasks == 6 and rows_of(tmp_path / "fresh") == first


def test_csv_reads_with_pandas(tmp_path, client):
    pd = pytest.importorskip("pandas")
    path = write_sweep(tmp_path, GRID)
    sweep(path, out=tmp_path / "o", client=client, quiet=True, figures=False)
    df = pd.read_csv(tmp_path / "o" / "sweep.csv")
    assert len(df) == 6 and list(df["fracture.threshold"]) == [1.1] * 3 + [1.3] * 3


def test_report_reader_gives_table_and_figure(tmp_path, client):
    path = write_sweep(
        tmp_path, '[[axes]]\nkey = "fracture.threshold"\nvalues = [1.05, 1.2, 1.5]\n'
    )
    sweep(path, out=tmp_path / "o", client=client, quiet=True)
    result = sweep_result(tmp_path / "o", "broken", marks={"guess": 1.3})
    assert result.table.column("fracture.threshold") == [1.05, 1.2, 1.5]
    line = result.figure.axes[0].lines[0]
    assert list(line.get_xdata()) == [1.05, 1.2, 1.5]
    assert list(line.get_ydata()) == [float(b) for b in result.table.column("broken")]
    assert (tmp_path / "o" / "figures" / "lines.pdf").is_file()


def test_local_cluster_is_single_threaded_on_localhost():
    with dask_client(workers=1) as c:
        assert list(c.nthreads().values()) == [1]
        envs = c.run(lambda: {k: os.environ.get(k) for k in THREAD_ENV})
        assert all(e == THREAD_ENV for e in envs.values())
        assert all(w["host"] == "127.0.0.1" for w in c.scheduler_info()["workers"].values())


def test_cli_sweeps_and_resumes(tmp_path, capsys, monkeypatch, client):
    import contextlib

    import comparisons.sweep._run as run_module

    asked = []

    @contextlib.contextmanager
    def fixture_cluster(**kwargs):  # the CLI's cluster options arrive here
        asked.append(kwargs)
        yield client

    monkeypatch.setattr(run_module, "dask_client", fixture_cluster)
    path = write_sweep(tmp_path, '[[axes]]\nkey = "leaders.1.motion.until"\nvalues = [5, 10]\n')
    argv = ["sweep", str(path), "--out", str(tmp_path / "o"), "--workers", "3", "--batch", "2"]
    assert main(argv) == 0
    assert "2 points: 0 already done, 2 run in 1 tasks" in capsys.readouterr().out
    assert asked == [{"workers": 3, "scheduler": None, "client": None}]
    assert [r["status"] for r in rows_of(tmp_path / "o")] == ["ok", "ok"]
    assert main(argv) == 0
    assert "2 points: 2 already done, 0 run in 0 tasks" in capsys.readouterr().out
    assert len(asked) == 1  # nothing to run: no cluster started


def test_fe_cache_is_shared_by_the_workers(tmp_path, monkeypatch, client):
    scene = """
    name = "corners"
    [lattice]
    shape = [5, 5]
    [[leaders]]
    at = [[0, 0]]
    motion = { velocity = [-0.01, -0.01], until = 10 }
    [[leaders]]
    at = [[4, 4]]
    motion = { velocity = [0.01, 0.01], until = 10 }
    [run]
    until = "equilibrium"
    method = "direct"
    [continuum]
    models = ["homogenized"]
    tolerance = 3e-2
    """
    body = 'verb = "compare"\n[[axes]]\nkey = "leaders.1.motion.until"\nvalues = [10, 20]\n'
    path = write_sweep(tmp_path, body, scene=scene.replace("\n    ", "\n"))
    cache = tmp_path / "cache"
    monkeypatch.setenv("CENTROID_FE_CACHE", str(cache))  # the client's cache, sent to workers
    sweep(path, out=tmp_path / "a", client=client, quiet=True, figures=False)
    assert list(cache.rglob("*.npz"))
    sweep(path, out=tmp_path / "b", client=client, quiet=True, figures=False)
    for folder in ("a", "b"):
        for r in rows_of(tmp_path / folder):
            metrics = json.loads(
                (tmp_path / folder / "points" / r["point"] / "metrics.json").read_text()
            )
            assert metrics["models"]["homogenized"]["fe"]["cached"] is (folder == "b")
    assert rows_of(tmp_path / "a") == rows_of(tmp_path / "b")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_sweep_on_a_scheduler_started_here(tmp_path, client):
    path = write_sweep(tmp_path, GRID)
    local = sweep(path, out=tmp_path / "local", client=client, quiet=True, figures=False)
    port = _free_port()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    bin_dir = Path(sys.executable).parent
    scheduler = subprocess.Popen(
        [
            bin_dir / "dask",
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--dashboard-address",
            "127.0.0.1:0",
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    worker = subprocess.Popen(
        [
            bin_dir / "dask",
            "worker",
            f"tcp://127.0.0.1:{port}",
            "--nworkers",
            "1",
            "--nthreads",
            "1",
            "--host",
            "127.0.0.1",
            "--no-dashboard",
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        remote = sweep(
            path,
            out=tmp_path / "remote",
            scheduler=f"tcp://127.0.0.1:{port}",
            quiet=True,
            figures=False,
        )
        assert remote.tasks == local.tasks == 6
        assert rows_of(tmp_path / "remote") == rows_of(tmp_path / "local")
    finally:
        for proc in (worker, scheduler):
            proc.terminate()
        for proc in (worker, scheduler):
            proc.wait(timeout=30)
    assert worker.returncode is not None and scheduler.returncode is not None


def test_unreachable_scheduler_is_one_line(tmp_path, capsys):
    import dask

    path = write_sweep(tmp_path, GRID)
    port = _free_port()
    argv = [
        "sweep",
        str(path),
        "--out",
        str(tmp_path / "o"),
        "--scheduler",
        f"tcp://127.0.0.1:{port}",
    ]
    with dask.config.set({"distributed.comm.timeouts.connect": "2s"}):
        assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--scheduler: cannot reach" in err[0]
    assert not (tmp_path / "o").exists()


def test_sigterm_stops_the_cluster_and_keeps_finished_rows(tmp_path):
    import psutil

    slow = STRIP.replace("shape = [5, 4]", "shape = [40, 40]").replace("steps = 40", "steps = 800")
    values = ", ".join(str(round(1.1 + 0.01 * i, 2)) for i in range(40))
    path = write_sweep(
        tmp_path, f'[[axes]]\nkey = "fracture.threshold"\nvalues = [{values}]\n', scene=slow
    )
    out = tmp_path / "out"
    code = "import sys; from comparisons.cli import main; sys.exit(main(sys.argv[1:]))"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "sweep", str(path), "--out", str(out), "--workers", "1"],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 240
    while not (out / "sweep.csv").exists() and proc.poll() is None:
        assert time.monotonic() < deadline, "the sweep never finished a point"
        time.sleep(0.05)
    # sweep.csv appears at its rename, and the writer drops a signal that lands during
    # its renames; a loaded machine can keep the client there for a moment, so signal
    # a little later, with most of the 40 points still to run.
    time.sleep(0.5)
    children = psutil.Process(proc.pid).children(recursive=True)
    assert children  # the local cluster's nanny and worker processes
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err
    assert err.strip().splitlines()[-1].startswith("centroid-fe: sweep interrupted")
    rows = rows_of(out)
    assert 1 <= len(rows) < 40 and all(r["status"] == "ok" for r in rows)
    assert not list(out.rglob(".*.tmp"))
    gone, alive = psutil.wait_procs(children, timeout=30)
    assert not alive


def test_crack_verb_columns_match_the_crack_command(tmp_path, client, capsys):
    path = write_sweep(
        tmp_path, 'verb = "crack"\n[[axes]]\nkey = "fracture.threshold"\nvalues = [1.05, 1.2]\n'
    )
    sweep(path, out=tmp_path / "o", client=client, quiet=True, figures=False)
    for r in rows_of(tmp_path / "o"):
        doc = parse_scene_doc(tmp_path, float(r["fracture.threshold"]), [0.05, 0.0])
        scene = tmp_path / f"s{r['point']}.toml"
        scene.write_text(_toml(doc))
        assert (
            main(
                [
                    "crack",
                    str(scene),
                    "--out",
                    str(tmp_path / r["point"]),
                    "--quiet",
                    "--no-griffith",
                ]
            )
            == 0
        )
        want = json.loads((tmp_path / r["point"] / "crack.json").read_text())
        assert int(r["broken"]) == want["broken"] and int(r["t"]) == want["t"]
        assert float(r["crack_length"]) == want["crack_length"]
        assert r["split"] == ("true" if want["split"] else "false")
        assert r["plateau.t_open"] == (
            "" if want["plateau"]["t_open"] is None else str(want["plateau"]["t_open"])
        )
        got = json.loads((tmp_path / "o" / "points" / r["point"] / "crack.json").read_text())
        assert got["broken_by_load"] == want["broken_by_load"]


def _toml(doc: dict) -> str:
    """The small subset of TOML the strip scene needs (tables, arrays, inline motion)."""
    lines = [f'name = "{doc["name"]}"']
    for table in ("lattice", "fracture", "run"):
        lines.append(f"[{table}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in doc[table].items()]
    for g in doc["leaders"]:
        lines.append("[[leaders]]")
        for k, v in g.items():
            if isinstance(v, dict):
                inner = ", ".join(f"{a} = {json.dumps(b)}" for a, b in v.items())
                lines.append(f"{k} = {{ {inner} }}")
            else:
                lines.append(f"{k} = {json.dumps(v)}")
    return "\n".join(lines) + "\n"


def test_overhead_measurement_counts_tasks(client):
    from comparisons.sweep import measure_overhead

    m = measure_overhead(1, points=6, batch=3, client=client)
    assert (m.points, m.tasks) == (6, 2)
    assert m.wall > 0 and m.points_per_second == pytest.approx(6 / m.wall)
    assert m.compute_per_point > 0 and m.noop_per_task > 0
