"""The report engine: sections, a valid PDF with the expected titles, atomic writes, caches."""

from __future__ import annotations

import numpy as np
import pypdf
import pytest

import comparisons.report as R
from comparisons.cli import main
from comparisons.engine import _runcache as runcache
from comparisons.report import _build as report_build
from comparisons.report import _context as report_context

#: The deformation rows of the catalogue, from the report's per-figure section modules.
EXPECTED = [
    "Fig 4 (a): vertex pulled and pushed, FNI vs SNI",
    "Fig 4/5 (b): static vertex pull vs Cauchy and second gradient",
    "Fig 6: released vertex, return to the undeformed shape",
    "Fig 7: same displacement, fast vs slow (rate dependence)",
    "Fig 8: opposed corners pulled apart, lattice over FE",
    "Fig 9-12: spontaneous evolution, DEE decay and its fit",
    "Appendix: 1D monotone DEE and pseudo-leader independence",
]


def _pdf_info(path) -> tuple[int, str]:
    """Page count and the Keywords entry, read from the file itself."""
    data = path.read_bytes()
    assert data.startswith(b"%PDF-") and data.rstrip().endswith(b"%%EOF")
    reader = pypdf.PdfReader(path)
    return len(reader.pages), (reader.metadata or {}).get("/Keywords", "")


def _pdftotext(path) -> str:
    pages = pypdf.PdfReader(path).pages
    return "\n".join(page.extract_text().replace("\xa0", " ") for page in pages)


@pytest.fixture
def registry(monkeypatch):
    """An empty section registry, restored afterwards."""
    R.load_extensions()  # import extensions now so they do not register into the fake one
    reg: list = []
    monkeypatch.setattr(report_context, "_REGISTRY", reg)
    return reg


def _fake_builder(ctx: R.ReportContext) -> R.Section:
    from comparisons import figures as P

    t = np.arange(50, dtype=float)
    fig = P.energy_figure([P.Series("decay", t, np.exp(-0.1 * t))])
    return R.Section(
        title="",
        claim="A constructed claim.",
        figures=[R.Figure(fig, "a constructed decay", gallery="fake-decay")],
        tables=[R.Table("numbers", ["name", "value"], [["x", 1.2345678], ["y", None]])],
        verdict=True,
        verdict_text="Rule: constructed. Holds.",
        parameters="[fake]\n  lattice.shape = [3, 3]",
        summary={"x": 1.2345678},
    )


def test_section_titles_list_the_catalogue_rows_in_order() -> None:
    titles = R.section_titles()
    assert [t for t in titles if t in EXPECTED] == EXPECTED
    orders = [o for o, _, _ in R.registered_sections()]
    assert orders == sorted(orders)


def test_register_section_orders_and_replaces(registry) -> None:
    R.register_section(20, "B")(_fake_builder)
    R.register_section(10, "A")(_fake_builder)
    R.register_section(30, "A")(_fake_builder)  # same title again: replaced and moved
    assert [t for _, t, _ in registry] == ["B", "A"]


def test_report_builds_a_valid_pdf_with_titles_tables_and_gallery(registry, tmp_path) -> None:
    R.register_section(10, "Constructed section")(_fake_builder)
    out = tmp_path / "sub" / "report.pdf"
    build = R.build_report(out, R.ReportConfig(progress=False), gallery=tmp_path / "docs")
    assert build.path == out and out.exists()
    assert build.titles == ["Constructed section"] and build.failed == []
    pages, keywords = _pdf_info(out)
    assert pages == build.pages >= 3  # title, contents, the section and its figure
    assert keywords == "Constructed section"
    text = _pdftotext(out)
    assert "1. Constructed section" in text and "Rule and verdict: holds" in text
    assert "1.23" in text and "Figure 1: a constructed decay" in text
    assert "git revision" in text and "numba" in text
    assert "Constructed section" in build.source
    png = tmp_path / "docs" / "fake-decay.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size < 150_000
    # no temp file left; the metrics table beside the PDF
    assert sorted(p.name for p in out.parent.iterdir()) == ["report-metrics.csv", "report.pdf"]
    assert build.metrics.read_text().splitlines()[1].startswith("1. Constructed section,")


def _titled_builder(name: str, built: list):
    """A section whose one figure carries ``name`` in its title; records when it is built."""

    def build(ctx: R.ReportContext) -> R.Section:
        from matplotlib.figure import Figure

        built.append(name)
        fig = Figure(figsize=(3, 2))
        fig.add_subplot().set_title(f"figure of {name}")
        return R.Section(title="", claim=f"claim {name}", figures=[R.Figure(fig, f"cap {name}")])

    return build


def test_a_late_section_is_built_last_and_keeps_its_place_and_its_figure(
    registry, tmp_path, monkeypatch
) -> None:
    built: list = []
    R.register_section(10, "First")(_titled_builder("first", built))
    R.register_section(20, "Late")(R.build_late(_titled_builder("late", built)))
    R.register_section(30, "Last")(_titled_builder("last", built))
    svgs = {}
    compile_pdf = report_build._compile

    def keep_figures(source, folder):
        svgs.update({p.name: p.read_text() for p in folder.glob("figure-*.svg")})
        return compile_pdf(source, folder)

    monkeypatch.setattr(report_build, "_compile", keep_figures)
    build = R.build_report(tmp_path / "r.pdf", R.ReportConfig(progress=False, workers=1))
    assert built == ["first", "last", "late"]  # built out of order
    assert build.titles == ["First", "Late", "Last"]  # placed in order
    # every section's figure file is its own figure, numbered in document order
    for n, name in enumerate(("first", "late", "last"), start=1):
        assert f"figure of {name}" in svgs[f"figure-{n}.svg"]
        assert build.source.index(f"claim {name}") < build.source.index(f"figure-{n}.svg")


def test_a_failing_section_is_reported_and_the_cli_exits_1(registry, tmp_path, capsys) -> None:
    def broken(ctx):
        raise RuntimeError("constructed failure")

    R.register_section(10, "Good")(_fake_builder)
    R.register_section(20, "Broken")(broken)
    out = tmp_path / "r.pdf"
    code = main(["report", "--out", str(out), "--quiet"])
    assert code == 1
    cap = capsys.readouterr()
    assert "Broken: ERROR RuntimeError: constructed failure" in cap.out
    assert "1 section(s) failed" in cap.err
    pages, keywords = _pdf_info(out)
    assert keywords == "Good; Broken" and pages >= 3
    text = _pdftotext(out)
    assert "could not be built" in text and "constructed failure" in text


def test_the_pdf_is_written_atomically(registry, tmp_path, monkeypatch) -> None:
    R.register_section(10, "Constructed section")(_fake_builder)
    out = tmp_path / "report.pdf"
    out.write_bytes(b"old")

    def fail(*args, **kwargs):
        raise OSError("disk full (constructed)")

    monkeypatch.setattr(report_build, "_compile", fail)
    with pytest.raises(OSError, match="constructed"):
        R.build_report(out, R.ReportConfig(progress=False))
    assert out.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.pdf"]


def test_output_that_is_a_folder_is_one_clear_error(tmp_path, capsys) -> None:
    assert main(["report", "--out", str(tmp_path), "--quiet", "--only", "nothing"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is a folder" in err[0]


def test_only_that_matches_nothing_is_an_error(tmp_path, capsys) -> None:
    code = main(["report", "--out", str(tmp_path / "r.pdf"), "--only", "no such section"])
    assert code == 2 and "nothing to report" in capsys.readouterr().err
    assert not (tmp_path / "r.pdf").exists()


# -------------------------------------------------------------------- caches


def test_run_cache_hits_and_misses(tmp_path) -> None:
    from discrete import Lattice, LeaderGroup, Model, Velocity

    model = Model(Lattice((4, 4)), leaders=(LeaderGroup(((3, 3),), Velocity((0.1, 0.1))),))
    calls = []

    def compute():
        calls.append(1)
        return runcache.RunRecord(
            positions=np.full((4, 4, 2), float(len(calls))), t=5, energy=np.arange(6.0), seconds=0.5
        )

    a = runcache.cached_run(model, compute, root=tmp_path, steps=5)
    b = runcache.cached_run(model, compute, root=tmp_path, steps=5)
    assert len(calls) == 1 and not a.cached and b.cached
    assert np.array_equal(a.positions, b.positions) and np.array_equal(b.energy, np.arange(6.0))
    assert b.trajectory is None and b.t == 5 and b.seconds == 0.5
    runcache.cached_run(model, compute, root=tmp_path, steps=6)  # other arguments
    other = Model(Lattice((4, 4), order=2), leaders=model.leaders)
    runcache.cached_run(other, compute, root=tmp_path, steps=5)  # other model
    runcache.cached_run(model, compute, root=tmp_path, steps=5, use_cache=False)
    assert len(calls) == 4
    assert runcache.model_key(model, steps=5) != runcache.model_key(other, steps=5)


def test_context_run_uses_the_scene_settings_and_the_cache(tmp_path) -> None:
    ctx = R.ReportContext(R.ReportConfig(cache_dir=tmp_path))
    scene = ctx.scene("fig7a-fast")
    rec = ctx.run(scene)
    assert rec.t == scene.run.steps and rec.energy is not None and not rec.cached
    again = R.ReportContext(R.ReportConfig(cache_dir=tmp_path)).run(scene)
    assert again.cached and np.array_equal(again.positions, rec.positions)
    import discrete

    direct = discrete.simulate(scene.model, steps=scene.run.steps)
    assert np.allclose(rec.positions, direct.positions, atol=0, rtol=0)


def test_tiny_config_forces_a_coarse_fe_level() -> None:
    ctx = R.ReportContext(R.ReportConfig(tiny=True))
    scene = ctx.scene("fig8-fni")
    assert scene.continuum.refine == 0 and scene.continuum.tolerance is None
    assert "tiny report" in ctx.parameters(scene)


# ------------------------------------------------------------ real sections


def test_progress_bar_path_builds_the_same_report(registry, tmp_path, capsys) -> None:
    R.register_section(10, "Constructed section")(_fake_builder)
    build = R.build_report(tmp_path / "r.pdf", R.ReportConfig(progress=True))
    assert build.titles == ["Constructed section"] and build.failed == []
    assert "report" in capsys.readouterr().err  # the tqdm bar went to stderr
