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


def _lattice_doc() -> dict:
    """A bench document with the lattice section only (identified rows included)."""
    fit = {
        "identify_sizes": [12], "L": [12, 24], "source": ["identified", "carried"],
        "parameters": {"patch": [0.05, 0.04]}, "interval": {"patch": [[0.04, 0.06], None]},
        "at_bound": {"patch": [False, None]}, "rms": [1.7e-3, None], "rms_finer": [1.6e-3, None],
        "rms_fixed": [6.5e-2, 3.3e-2], "max": [1e-2, None], "level": [2, None],
        "estimate": [8e-5, None], "seconds": [1.0, 1.0], "notes": {}, "errors": {"24": "stall"},
        "rate_rms": None, "rate_rms_finer": None, "rate_rms_fixed": 0.98,
    }  # fmt: skip
    lattice = {
        "sizes": [12, 24],
        "orders": {"1": {"rms": [0.06, 0.03], "max": [0.1, 0.05], "seconds": [0.01, 0.02],
                         "elements": [144, 576], "rate_rms": 1.0, "rate_max": 1.0}},
        "identified": {"block": {"model": "homogenized", "geometry": "block",
                                 "orders": {"1": {"patch": fit}}}},
    }  # fmt: skip
    return {"format": 1, "config": "full", "sections": ["lattice"], "created": "today",
            "seconds": {}, "errors": {}, "lattice": lattice}  # fmt: skip


def test_the_hint_names_the_folder_the_section_reads(tmp_path, monkeypatch) -> None:
    """Running the command the section names fills exactly what the section reads."""
    import re

    from comparisons.cli import build_parser
    from comparisons.studies import write_bench

    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("CENTROID_FE_BENCH", raising=False)
    monkeypatch.setenv("CENTROID_FE_STRESS", str(tmp_path / "no-stress"))
    ctx = R.ReportContext(R.ReportConfig(cache_dir=tmp_path / "cache"))
    text = P.performance(ctx).verdict_text
    command = re.search(r"`centroid-fe (bench --out \S+)`", text)
    assert command, text
    args = build_parser().parse_args(command.group(1).split())
    assert args.out == P.bench_dir() and build_parser().parse_args(["bench"]).out == args.out
    write_bench(_lattice_doc(), tmp_path / args.out, plots=False)
    s = P.performance(ctx)
    assert "Benchmarks: not run here" not in s.verdict_text and "(today)" in s.verdict_text
    assert "Not in this run: kernel, fe, claim, needs, report" in s.verdict_text
    [lattice] = [t for t in s.tables if t.title.startswith("Lattice size")]
    cells = [c for row in lattice.rows for c in row]
    assert "patch 0.05" in cells and "0.0017" in cells and "—" in cells
    assert "None" not in str(lattice.rows) and "nan" not in str(lattice.rows)
    assert s.figures  # the lattice figure, drawn from the file


def test_a_folder_named_by_the_environment_is_the_one_hinted(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("CENTROID_FE_BENCH", str(tmp_path / "elsewhere"))
    monkeypatch.setenv("CENTROID_FE_STRESS", str(tmp_path / "no-stress"))
    s = P.performance(R.ReportContext(R.ReportConfig(cache_dir=tmp_path)))
    assert f"centroid-fe bench --out {tmp_path / 'elsewhere'}`" in s.verdict_text
