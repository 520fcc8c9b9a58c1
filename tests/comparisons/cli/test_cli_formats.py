"""``--format table|csv|json`` of ``compare`` and ``check``: each parses back to the numbers."""

from __future__ import annotations

import csv
import io
import json

import pytest

from comparisons.cli import main
from comparisons.studies._check import default_baseline_path


@pytest.fixture(scope="module")
def fig8(tmp_path_factory, shared_fe_cache):
    """One fig8-fni comparison per format (the FE cache makes the later ones cheap)."""
    return tmp_path_factory.mktemp("fmt"), shared_fe_cache


def _compare(fig8, fmt, capsys, monkeypatch):
    root, cache = fig8
    monkeypatch.setenv("CENTROID_FE_CACHE", str(cache))
    out = root / fmt
    code = main(["compare", "fig8-fni", "--out", str(out), "--no-figures", "--format", fmt])
    assert code == 0
    captured = capsys.readouterr()
    metrics = json.loads((out / "metrics.json").read_text())
    return captured, metrics


def test_compare_csv_is_every_metric_exactly(fig8, capsys, monkeypatch):
    cap, metrics = _compare(fig8, "csv", capsys, monkeypatch)
    rows = list(csv.DictReader(io.StringIO(cap.out)))
    assert list(rows[0]) == ["metric", "value", "fe_error"]
    got = {r["metric"]: r for r in rows}
    for model, m in metrics["models"].items():
        assert float(got[f"{model}.rms"]["value"]) == m["rms"]  # repr round-trips exactly
        assert float(got[f"{model}.rms"]["fe_error"]) == m["error"]["rms"]
        # nested measures flatten to dotted names, e.g. the local convexity at a vertex
        assert (
            float(got[f"{model}.local.11,11.hull_defect"]["value"])
            == (m["local"]["11,11"]["hull_defect"])
        )
    assert (
        float(got["discrete.convexity_defect"]["value"])
        == (metrics["discrete"]["convexity_defect"])
    )
    assert got["discrete.dee"]["fe_error"] == ""  # the discrete numbers have no FE error
    assert "compare.npz" in cap.err and "compare.npz" not in cap.out  # stdout: the table only


def test_compare_json_is_the_metrics_document(fig8, capsys, monkeypatch):
    cap, metrics = _compare(fig8, "json", capsys, monkeypatch)
    doc = json.loads(cap.out)
    assert doc == metrics and doc["provenance"] and doc["models"]["cauchy"]["rms"] > 0


def test_compare_table_is_for_people(fig8, capsys, monkeypatch):
    cap, metrics = _compare(fig8, "table", capsys, monkeypatch)
    lines = cap.out.splitlines()
    assert lines[1].split()[:3] == ["model", "rms/U", "max/U"]
    row = {ln.split()[0]: ln.split() for ln in lines[2:-1]}
    for model, m in metrics["models"].items():
        assert float(row[model][1]) == pytest.approx(m["rms"], rel=1e-3)
    assert lines[-1].startswith("-> ")


@pytest.fixture(scope="module")
def small_baseline(tmp_path_factory):
    """The committed 1D chain case, with one metric moved far beyond its tolerance."""
    doc = json.loads(default_baseline_path().read_text())
    doc["cases"] = [c for c in doc["cases"] if c["case"]["name"] == "appendix-1d-chain"]
    assert len(doc["cases"]) == 1
    m = doc["cases"][0]["metrics"]["dee"]
    m["value"] = m["value"] + 1000 * m["tol"] + 1.0
    path = tmp_path_factory.mktemp("base") / "baseline.json"
    path.write_text(json.dumps(doc))
    return path, doc


@pytest.mark.parametrize("fmt", ["csv", "json", "table"])
def test_check_formats_report_the_regression(small_baseline, fmt, capsys):
    path, doc = small_baseline
    code = main(["check", "--baseline", str(path), "--no-cache", "--format", fmt])
    assert code == 1
    out = capsys.readouterr().out
    names = set(doc["cases"][0]["metrics"])
    if fmt == "csv":
        rows = list(csv.DictReader(io.StringIO(out)))
        assert list(rows[0]) == [
            "case", "metric", "baseline", "now", "diff", "tol", "status", "message"
        ]  # fmt: skip
        assert {r["metric"] for r in rows} == names  # every metric, not only those that moved
        status = {r["metric"]: r["status"] for r in rows}
        assert status["dee"] == "FAIL" and status["t"] == "ok"
        dee = next(r for r in rows if r["metric"] == "dee")
        assert float(dee["baseline"]) == doc["cases"][0]["metrics"]["dee"]["value"]
        assert float(dee["diff"]) == pytest.approx(abs(float(dee["now"]) - float(dee["baseline"])))
    elif fmt == "json":
        rep = json.loads(out)
        assert rep["ok"] is False and rep["regressions"] == 1 and rep["metrics"] == len(names)
        bad = [r for r in rep["rows"] if r["status"] == "FAIL"]
        assert [r["metric"] for r in bad] == ["dee"] and bad[0]["case"] == "appendix-1d-chain"
    else:
        assert "FAIL" in out and "1 regression(s)" in out.splitlines()[-1]


def test_check_csv_lists_a_case_that_does_not_run(tmp_path, capsys):
    doc = json.loads(default_baseline_path().read_text())
    case = next(c for c in doc["cases"] if c["case"]["name"] == "appendix-1d-chain")
    case["case"]["scene"] = "no-such-scene"
    doc["cases"] = [case]
    path = tmp_path / "baseline.json"
    path.write_text(json.dumps(doc))
    assert main(["check", "--baseline", str(path), "--format", "csv"]) == 1
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    err = [r for r in rows if r["status"] == "ERROR"]
    assert len(err) == 1 and err[0]["case"] == "appendix-1d-chain" and err[0]["message"]


def test_unknown_format_is_refused(capsys):
    assert main(["compare", "fig8-fni", "--format", "xml"]) == 2
    assert "invalid choice: 'xml'" in capsys.readouterr().err
