"""The report's figure cache: deterministic keys, hits, misses, damaged entries, workers."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from comparisons import figures as P
from comparisons.report import _figcache as FC


def _decay(rate: float = 0.1):
    t = np.arange(50, dtype=float)
    return P.energy_figure([P.Series("decay", t, np.exp(-rate * t))])


def _mesh_figure():
    """A figure holding a triangulation that has been searched (its compiled helper made)."""
    from matplotlib.figure import Figure
    from matplotlib.tri import Triangulation

    x, y = np.meshgrid(np.linspace(0, 1, 5), np.linspace(0, 1, 5))
    tri = Triangulation(x.ravel(), y.ravel())
    tri.get_cpp_triangulation()
    fig = Figure(figsize=(3, 3))
    fig.add_subplot().tripcolor(tri, x.ravel())
    return fig


def _printed_with_hash_seeds(script: str, seeds) -> set[str]:
    """What ``script`` prints in a fresh process under each hash seed."""
    out = set()
    for seed in seeds:
        env = {**os.environ, "PYTHONHASHSEED": seed, "PYTHONPATH": os.getcwd()}
        run = subprocess.run(
            [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
        )
        out.add(run.stdout.strip())
    return out


def test_the_same_figure_built_twice_has_one_key_a_changed_one_another() -> None:
    with P.figure_style():
        a, b, c = _decay(), _decay(), _decay(0.2)
        assert FC.figure_key(a) == FC.figure_key(b) == FC.figure_key(a)  # pickling leaves no trace
        assert FC.figure_key(c) != FC.figure_key(a)
        key = FC.figure_key(a)
    assert FC.figure_key(a) != key  # other rc parameters in force: another SVG


def test_keys_agree_between_processes_with_other_hash_seeds(tmp_path) -> None:
    script = textwrap.dedent(
        """
        import numpy as np
        from comparisons import figures as P
        from comparisons.report._figcache import figure_key
        with P.figure_style():
            t = np.arange(50, dtype=float)
            fig = P.energy_figure([P.Series("decay", t, np.exp(-0.1 * t))])
            fig.tags = {f"tag {k}" for k in range(20)}  # a set's order follows the hash seed
            print(figure_key(fig))
        """
    )
    keys = _printed_with_hash_seeds(script, ("1", "2"))
    with P.figure_style():
        fig = _decay()
        fig.tags = {f"tag {k}" for k in range(20)}
        keys.add(FC.figure_key(fig))
    assert len(keys) == 1


def test_a_stored_figure_is_not_rendered_again_and_a_changed_one_is(tmp_path, monkeypatch) -> None:
    calls = []
    real = FC.svg_bytes
    monkeypatch.setattr(FC, "svg_bytes", lambda fig: calls.append(fig) or real(fig))
    with P.figure_style():
        svgs, stats = FC.render_svgs([_decay(), _decay()], root=tmp_path, workers=1)
        assert (stats.hits, stats.rendered) == (0, 2) and len(calls) == 1  # same content once
        assert svgs[0] == svgs[1] and svgs[0].lstrip().startswith(b"<?xml")
        again, stats = FC.render_svgs([_decay(), _decay(0.3)], root=tmp_path, workers=1)
    assert (stats.hits, stats.rendered) == (1, 1) and len(calls) == 2
    assert again[0] == svgs[0] and again[1] != svgs[0]


def test_a_damaged_entry_is_rendered_again(tmp_path) -> None:
    with P.figure_style():
        fig = _decay()
        first, _ = FC.render_svgs([fig], root=tmp_path, workers=1)
        (entry,) = (tmp_path / FC.FIGURE_NAMESPACE).iterdir()
        data = bytearray(entry.read_bytes())
        data[len(data) // 2] ^= 0xFF
        entry.write_bytes(bytes(data))
        again, stats = FC.render_svgs([fig], root=tmp_path, workers=1)
        assert stats.rendered == 1 and stats.hits == 0
        assert b"<svg" in again[0]
        _, stats = FC.render_svgs([fig], root=tmp_path, workers=1)  # the entry was replaced
    assert stats.hits == 1


def test_caches_off_renders_everything_and_stores_nothing(tmp_path) -> None:
    with P.figure_style():
        FC.render_svgs([_decay()], root=tmp_path, use_cache=False, workers=1)
        _, stats = FC.render_svgs([_decay()], root=tmp_path, use_cache=False, workers=1)
    assert stats.rendered == 1 and not (tmp_path / FC.FIGURE_NAMESPACE).exists()


def test_a_searched_triangulation_is_keyed_and_travels_to_a_worker() -> None:
    import pickle

    fig = _mesh_figure()
    assert FC.figure_key(fig) == FC.figure_key(_mesh_figure())
    back = pickle.loads(FC.figure_bytes(fig))
    assert b"<svg" in FC.svg_bytes(back)


@pytest.mark.slow
def test_misses_render_in_worker_processes_like_here(tmp_path) -> None:
    with P.figure_style():
        figs = [_decay(0.1), _decay(0.2), _mesh_figure()]
        pooled, stats = FC.render_svgs(figs, root=tmp_path / "a", workers=2)
        assert stats.workers == 2 and stats.rendered == 3
        here, _ = FC.render_svgs(figs, root=tmp_path / "b", workers=1)
    for a, b in zip(pooled, here, strict=True):
        # the same drawing: the same number of paths and glyph uses (ids and dates differ)
        assert a.count(b"<path") == b.count(b"<path") and a.count(b"<use") == b.count(b"<use")


def test_one_miss_alone_is_rendered_here_without_a_pool(tmp_path) -> None:
    with P.figure_style():
        r = FC.FigureRenderer(root=tmp_path, workers=2)
        r.add([_decay()])
        assert r._pool is None  # no process started for a single figure
        svgs, stats = r.finish()
    assert stats.workers == 1 and stats.rendered == 1 and b"<svg" in svgs[0]


@pytest.mark.slow
def test_figures_added_section_by_section_render_while_the_next_are_built(tmp_path) -> None:
    with P.figure_style():
        r = FC.FigureRenderer(root=tmp_path, workers=2)
        r.add([_decay(0.1)])
        r.add([_decay(0.2), _decay(0.1)])  # a second miss starts the pool; a repeat waits
        assert r._pool is not None and len(r._futures) == 2
        svgs, stats = r.finish()
        assert stats.workers == 2 and (stats.rendered, stats.hits) == (3, 0)
        assert svgs[0] == svgs[2] and r._pool is None
        again = FC.FigureRenderer(root=tmp_path, workers=2)
        again.add([_decay(0.2), _decay(0.1)])
        _, stats = again.finish()
    assert (stats.hits, stats.rendered, stats.workers) == (2, 0, 1)


def test_the_cli_passes_its_worker_count_to_the_renderer(tmp_path, monkeypatch) -> None:
    import comparisons.report as R
    from comparisons.cli import main
    from comparisons.report import _build
    from comparisons.report import _context as report_context

    R.load_extensions()
    monkeypatch.setattr(report_context, "_REGISTRY", [])
    seen = []

    class Recording(FC.FigureRenderer):
        def __init__(self, **kw):
            seen.append(kw["workers"])
            super().__init__(**kw)

    monkeypatch.setattr(_build, "FigureRenderer", Recording)

    @R.register_section(10, "Two figures")
    def two(ctx):
        return R.Section(title="", figures=[R.Figure(_decay(0.1), "a"), R.Figure(_decay(0.2), "b")])

    monkeypatch.setenv("CENTROID_FE_CACHE", str(tmp_path / "cache"))
    assert main(["report", "--out", str(tmp_path / "r.pdf"), "--quiet", "--workers", "1"]) == 0
    assert seen == [1]


# ----------------------------------------------------------------- recipes


def _series(rate: float = 0.1) -> list:
    t = np.arange(50, dtype=float)
    return [P.Series("decay", t, np.exp(-rate * t))]


def test_reading_the_rc_parameters_does_not_import_pyplot() -> None:
    """Reading ``backend`` resolves it, which imports pyplot (most of a second)."""
    script = (
        "import sys\nfrom comparisons.report._figcache import rc_in_force\n"
        "rc_in_force()\nprint('matplotlib.pyplot' in sys.modules)"
    )
    assert _printed_with_hash_seeds(script, ("0",)) == {"False"}


def test_a_stored_recipe_is_never_built_and_keeps_its_size(tmp_path) -> None:
    with P.figure_style():
        first = FC.Recipe(P.energy_figure, _series(), title="t")
        svgs, stats = FC.render_svgs([first], root=tmp_path, workers=1)
        assert first.built and stats.rendered == 1
        size = tuple(float(v) for v in first.figure().get_size_inches())
        again = FC.Recipe(P.energy_figure, _series(), title="t")
        r = FC.FigureRenderer(root=tmp_path, workers=1)
        r.add([again])
        back, stats = r.finish()
    assert not again.built and (stats.hits, stats.rendered) == (1, 0)
    assert back == svgs and r.sizes == [size]


def test_a_recipe_key_follows_its_builder_inputs_and_rc() -> None:
    with P.figure_style():
        key = FC.recipe_key(FC.Recipe(P.energy_figure, _series(), title="t"))
        assert key == FC.recipe_key(FC.Recipe(P.energy_figure, _series(), title="t"))
        assert key != FC.recipe_key(FC.Recipe(P.energy_figure, _series(0.2), title="t"))
        assert key != FC.recipe_key(FC.Recipe(P.energy_figure, _series(), title="u"))
        assert key != FC.recipe_key(FC.Recipe(P.crack_energy_figure, _series(), title="t"))
    assert key != FC.recipe_key(FC.Recipe(P.energy_figure, _series(), title="t"))  # other rc


def test_a_recipe_key_agrees_between_processes_with_other_hash_seeds() -> None:
    script = textwrap.dedent(
        """
        import numpy as np
        from comparisons import figures as P
        from comparisons.report._figcache import Recipe, recipe_key
        with P.figure_style():
            t = np.arange(50, dtype=float)
            s = [P.Series("decay", t, np.exp(-0.1 * t))]
            print(recipe_key(Recipe(P.energy_figure, s, extra={f"t{k}" for k in range(20)})))
        """
    )
    keys = _printed_with_hash_seeds(script, ("1", "2"))
    assert len(keys) == 1 and len(keys.pop()) == 64


def _local_builder(rate):  # a test module's builder: not the toolkit's code
    return _decay(rate)


def test_a_recipe_the_key_cannot_see_through_is_built_and_keyed_by_content(tmp_path) -> None:
    """A closure, a lambda or a builder outside the toolkit may read what its inputs do not
    show: such a recipe has no recipe key, is built at once and cached by its content."""
    with P.figure_style():
        for r in (
            FC.Recipe(_local_builder, 0.1),
            FC.Recipe(lambda: _decay(0.1)),
            FC.Recipe(P.energy_figure, _series(), title=lambda: "not picklable"),
        ):
            assert FC.recipe_key(r) is None
        a = FC.Recipe(_local_builder, 0.1)
        _, stats = FC.render_svgs([a], root=tmp_path, workers=1)
        assert a.built and stats.rendered == 1
        b = FC.Recipe(_local_builder, 0.1)
        _, stats = FC.render_svgs([b], root=tmp_path, workers=1)
    assert b.built and stats.hits == 1  # the same content: found under its figure key


def test_an_entry_without_a_size_is_a_miss(tmp_path) -> None:
    from comparisons.engine._store import Store

    with P.figure_style():
        r = FC.Recipe(P.energy_figure, _series())
        key = FC.recipe_key(r)
        svg = FC.svg_bytes(_decay())
        store = Store(FC.FIGURE_NAMESPACE, tmp_path, compressed=True)
        store.put(key, {"svg": np.frombuffer(svg, dtype=np.uint8)}, {"bytes": len(svg)})
        _, stats = FC.render_svgs([r], root=tmp_path, workers=1)
    assert r.built and (stats.hits, stats.rendered, stats.damaged) == (0, 1, 1)


def test_a_section_figure_of_a_recipe_is_built_on_first_use() -> None:
    import comparisons.report as R

    with P.figure_style():
        r = FC.Recipe(P.energy_figure, _series())
    f = R.Figure(r, "caption")
    assert not r.built
    fig = f.fig
    assert r.built and f.fig is fig and fig.get_size_inches()[0] > 0


def test_a_warm_report_builds_none_of_its_recipes(tmp_path, monkeypatch) -> None:
    import comparisons.report as R
    from comparisons.report import _context as report_context

    R.load_extensions()
    monkeypatch.setattr(report_context, "_REGISTRY", [])
    made = []

    @R.register_section(10, "Recipes")
    def recipes(ctx):
        rs = [R.Recipe(P.energy_figure, _series(r)) for r in (0.1, 0.2)]
        made.append(rs)
        return R.Section(title="", figures=[R.Figure(rs[0], "a"), R.Figure(rs[1], "b")])

    config = R.ReportConfig(cache_dir=tmp_path / "cache", progress=False, workers=1)
    cold = R.build_report(tmp_path / "cold.pdf", config)
    warm = R.build_report(tmp_path / "warm.pdf", config)
    assert [r.built for r in made[0]] == [True, True]
    assert [r.built for r in made[1]] == [False, False]
    assert warm.timings["figures cached"] == 2 and warm.pages == cold.pages
    assert warm.source.count("figure-") == cold.source.count("figure-") > 0
    # the Typst source places each figure at the size it was drawn, from the cache too
    placed = [[ln for ln in b.source.splitlines() if "image(" in ln] for b in (cold, warm)]
    assert len(placed[0]) == 2 and placed[0] == placed[1]
