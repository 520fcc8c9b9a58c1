"""The parameter-studies section reads a finished sweep and names the command otherwise."""

from __future__ import annotations

import comparisons.report as R
from comparisons.report import _studies


def test_tiny_report_names_the_commands_when_nothing_was_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ctx = R.ReportContext(R.ReportConfig(tiny=True, cache_dir=tmp_path / "cache"))
    sec = _studies.parameter_studies(ctx)
    rows = sec.tables[0].rows
    assert [r[0] for r in rows] == [s[0] for s in _studies.STUDIES]
    assert all("centroid-fe sweep" in r[3] for r in rows) and not sec.figures


def test_a_finished_sweep_is_shown_with_its_date(tmp_path, monkeypatch):
    from comparisons.sweep import sweep

    monkeypatch.chdir(tmp_path)
    sweep_toml = tmp_path / "s.toml"
    sweep_toml.write_text(
        'scene = "fig14-crack-stable"\nverb = "run"\n'
        '[[axes]]\nkey = "fracture.threshold"\nvalues = [1.12, 1.17]\n'
        '[set]\n"run.steps" = 120\n'
    )
    sweep(
        sweep_toml,
        out=tmp_path / "reports/sweeps/fig14-phase",
        workers=1,
        quiet=True,
        figures=False,
    )
    ctx = R.ReportContext(R.ReportConfig(tiny=True, cache_dir=tmp_path / "cache"))
    sec = _studies.parameter_studies(ctx)
    row = sec.tables[0].rows[0]
    assert row[0] == "fig14-phase" and row[1] == 2 and row[2] == 2 and "full grid, run" in row[3]
    assert len(sec.figures) == 1


def test_a_study_is_pending_until_every_point_of_its_small_grid_is_ok(tmp_path, monkeypatch):
    """The section opens one shared cluster only when some small grid has points to run."""
    import csv

    from comparisons.sweep import prepare_sweep, sweep_file

    monkeypatch.chdir(tmp_path)
    ctx = R.ReportContext(R.ReportConfig(cache_dir=tmp_path / "cache"))
    name = "fig8-size-fni"
    assert _studies._pending(ctx, name)  # nothing run yet
    _, points, _ = prepare_sweep(sweep_file(f"{name}-small"))
    folder = _studies._small_folder(ctx, name)
    folder.mkdir(parents=True)

    def table(statuses):
        with open(folder / "sweep.csv", "w", newline="") as f:
            w = csv.DictWriter(f, ["point", "status"])
            w.writeheader()
            for p, s in zip(points, statuses, strict=True):
                w.writerow({"point": p.hash, "status": s})

    table(["ok"] * len(points))
    assert not _studies._pending(ctx, name)
    table(["ok"] * (len(points) - 1) + ["error"])
    assert _studies._pending(ctx, name)
    tiny = R.ReportContext(R.ReportConfig(tiny=True, cache_dir=tmp_path / "cache2"))
    assert not _studies._pending(tiny, name)  # the tiny report runs no sweep
