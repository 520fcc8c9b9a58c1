"""The report's performance section reads what `bench` and `stress` last wrote."""

from __future__ import annotations

import json

import comparisons.report as R
from comparisons.report import _performance as P


def _stress_doc(ok: bool) -> dict:
    cases = {
        "unloaded_fixed": {"steps": 1000, "max_deviation": 1e-15, "limit": 1e-12, "ok": True},
        "rho_zero": {"steps": 50, "ok": ok},
    }
    failed = [] if ok else ["rho_zero"]
    return {"size": "fast", "cases": cases, "seconds": 1.0, "ok": ok, "failed": failed,
            "complete": True}  # fmt: skip


def test_section_says_when_nothing_was_run(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("CENTROID_FE_BENCH", str(tmp_path / "no-bench"))
    monkeypatch.setenv("CENTROID_FE_STRESS", str(tmp_path / "no-stress"))
    s = P.performance(R.ReportContext(R.ReportConfig(cache_dir=tmp_path)))
    assert s.verdict is None and not s.tables and not s.figures
    assert "centroid-fe bench" in s.verdict_text and "centroid-fe stress" in s.verdict_text


def test_stress_results_decide_the_verdict(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("CENTROID_FE_BENCH", str(tmp_path / "no-bench"))
    monkeypatch.setenv("CENTROID_FE_STRESS", str(tmp_path))
    for ok in (True, False):
        (tmp_path / "stress.json").write_text(json.dumps(_stress_doc(ok)))
        s = P.performance(R.ReportContext(R.ReportConfig(cache_dir=tmp_path)))
        assert s.verdict is ok
        rows = {r[0]: r for r in s.tables[0].rows}
        assert rows["rho_zero"][1] == ("ok" if ok else "FAILED")
        assert "max_deviation=1e-15" in rows["unloaded_fixed"][2]


def test_section_is_registered_after_the_catalogue() -> None:
    assert R.section_titles()[-1] == P.TITLE
