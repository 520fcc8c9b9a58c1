"""The fracture sections of the report build (tiny configuration) and hold."""

from __future__ import annotations

import pytest

from comparisons.report import ReportConfig, ReportContext, registered_sections, section_titles

FRACTURE_TITLES = ("Fig 13:", "Fig 14/15:", "Fig 16/17:", "Fig 18:")


def test_fracture_sections_are_registered_in_catalogue_order():
    titles = section_titles()
    pos = [next(i for i, t in enumerate(titles) if t.startswith(p)) for p in FRACTURE_TITLES]
    assert pos == sorted(pos)
    orders = {t: o for o, t, _ in registered_sections()}
    assert all(130 <= orders[titles[i]] < 190 for i in pos)


@pytest.fixture(scope="module")
def config(tmp_path_factory):
    return ReportConfig(tiny=True, cache_dir=tmp_path_factory.mktemp("cache"), progress=False)


FRACTURE = tuple(t.rstrip(":") for t in FRACTURE_TITLES)


@pytest.fixture(scope="module")
def sections(config, build_sections):
    return build_sections(config, FRACTURE)


def test_a_warm_build_keys_every_fracture_figure_as_the_cold_one_did(
    sections, config, build_sections, same_recipe_keys
):
    assert same_recipe_keys(sections, build_sections(config, FRACTURE)) >= 11


#: The verdicts as measured, and what decides the two that fail: fig14's crack
#: stops growing at 372 (2.3 x the paper's ~160); the notched crack's energy
#: balance is 0.92 (5 % allowed).
VERDICTS = {"Fig 13": True, "Fig 14/15": False, "Fig 16/17": False, "Fig 18": True}


@pytest.mark.parametrize("name", [t.rstrip(":") for t in FRACTURE_TITLES])
def test_fracture_section_builds_with_its_measured_verdict(sections, name):
    s = sections[name]
    assert s.error is None
    assert s.verdict is VERDICTS[name], s.verdict_text
    assert s.figures and s.tables and s.claim and s.parameters
    for f in s.figures:
        assert f.fig.axes  # something was drawn


def test_failing_verdicts_fail_for_the_stated_reason(sections):
    t14 = sections["Fig 14/15"].verdict_text
    assert "outcomes as the paper" in t14 and "2.33 x the paper's (outside" in t14
    t16 = sections["Fig 16/17"].verdict_text
    assert "7 bonds broken by the load" in t16 and "outside the tolerance" in t16
    assert "the last at step 527 of 2000" in t16 and "at step 944;" in t16


def test_griffith_table_in_the_fig16_section(sections):
    s = sections["Fig 16/17"]
    rows = {r[0]: r[1] for r in s.tables[1].rows}
    assert rows["l"] == 7 and rows["defects"] == 6
    assert rows["beta"] == pytest.approx(0.510826, rel=1e-4)
    paper = {r[0]: (r[1], r[2]) for r in s.tables[2].rows}
    assert paper["beta (eq. 6)"][1] == 25.7
    assert paper["(E_b paper + E^D crack) / E^D unbroken"][1] == pytest.approx(1.0144)
    search = s.tables[0].rows
    assert any("(scene)" in r[0] and r[1] == 7 and r[3] == "whole" for r in search)
    assert any(r[3] == "split" for r in search) and any(r[1] == 2 for r in search)


def test_fig13_section_puts_the_papers_stress_beside_ours(sections):
    s = sections["Fig 13"]
    row = s.tables[0].rows[0]
    assert row[3] == pytest.approx(0.03182, rel=1e-3) and "12.5 / 382" in row[4]
    gap, bound = s.summary["gap"], s.summary["gap bound"]
    assert 0 < gap <= 2 * bound < 1e-8  # the model's own stop, not a looser one


def test_fig18_section_finds_the_logarithmic_law(sections):
    s = sections["Fig 18"]
    assert s.summary["growth law"] == "logarithmic"
    assert float(s.summary["s_c"]) == pytest.approx(1.17620893711, abs=1e-8)


def test_fig14_section_places_the_critical_threshold_between_the_papers(sections):
    s_c = float(sections["Fig 14/15"].summary["fig14 s_c"])
    assert 1.12 < s_c < 1.17
    assert s_c == pytest.approx(1.1594, abs=2e-4)


def test_every_cracked_lattice_marks_its_leaders_and_legends_clear_the_labels(sections):
    from comparisons.figures import LEADER_GID

    seen = 0
    for name, s in sections.items():
        for f in s.figures:
            f.fig.canvas.draw()
            for ax in f.fig.axes:
                if ax.get_xlabel() != "x / a":
                    continue  # histories
                marks = [c for c in ax.collections if c.get_gid() == LEADER_GID]
                assert marks and len(marks[0].get_offsets()), f"{name}: {ax.get_title()!r}"
                seen += 1
                label = ax.xaxis.label.get_window_extent()
                for leg in f.fig.legends:
                    assert not leg.get_window_extent().overlaps(label), name
    assert seen >= 10


def test_no_legend_of_a_fracture_figure_sits_on_data_or_labels(sections):
    seen = 0
    for name, s in sections.items():
        for f in s.figures:
            f.fig.canvas.draw()
            r = f.fig.canvas.get_renderer()
            assert not any(ax.get_legend() for ax in f.fig.axes), name
            for leg in f.fig.legends:
                lb = leg.get_window_extent(r)
                for ax in f.fig.axes:
                    if not ax.get_visible():
                        continue
                    boxes = [ax.get_window_extent(r), ax.xaxis.label.get_window_extent(r)]
                    boxes += [t.get_window_extent(r) for t in ax.get_xticklabels() if t.get_text()]
                    assert not any(lb.overlaps(b) for b in boxes), (name, ax.get_title())
                seen += 1
    assert seen >= 11  # every figure of the four sections has its legend below


def test_the_fig14_critical_search_is_cached_by_content_and_survives_a_damaged_entry(
    tmp_path, monkeypatch
):
    from comparisons.report import _critical
    from discrete import crack_study

    ctx = ReportContext(ReportConfig(tiny=True, cache_dir=tmp_path / "c", progress=False))
    model = ctx.scene("fig14-crack-stable").model
    kw = {"stable": 1.17, "splitting": 1.12, "steps": 400, "tol": 1e-2}
    runs = []
    real = crack_study.critical_threshold

    def counted(*a, **k):
        runs.append(k)
        return real(*a, **k)

    monkeypatch.setattr(crack_study, "critical_threshold", counted)
    first = _critical.critical_search(ctx, model, **kw)
    again = _critical.critical_search(ctx, model, **kw)
    assert len(runs) == 1 and again == first  # the second one is read, field for field
    assert first.evaluations and isinstance(first.evaluations, tuple)
    _critical.critical_search(ctx, model, **{**kw, "tol": 5e-3})  # other settings: other entry
    assert len(runs) == 2
    assert len(list((tmp_path / "c" / "fracture").glob("*.json"))) == 2
    for p in (tmp_path / "c" / "fracture").iterdir():
        p.write_text("{not json")  # damaged: recomputed, never an error
    assert _critical.critical_search(ctx, model, **kw) == first and len(runs) == 3
    off = ReportContext(ReportConfig(tiny=True, cache_dir=tmp_path / "c", use_cache=False))
    assert _critical.critical_search(off, model, **kw) == first and len(runs) == 4
    (tmp_path / "ro").mkdir()
    (tmp_path / "ro" / "fracture").write_text("a file where the cache folder would be")
    blocked = ReportContext(ReportConfig(tiny=True, cache_dir=tmp_path / "ro", progress=False))
    assert _critical.critical_search(blocked, model, **kw) == first  # uncached, not an error
    assert len(runs) == 5 and (tmp_path / "ro" / "fracture").is_file()
