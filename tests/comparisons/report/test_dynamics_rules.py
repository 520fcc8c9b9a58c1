"""Fig 6, 7 and 9-12: the rules can fail, the rigid motion is removed, one fit window serves all."""

from __future__ import annotations

import numpy as np
import pytest

from comparisons.engine import (
    DEE_FIT_FLOOR,
    MetricError,
    fit_stretched_exponential,
    rigid_fit,
    rigid_residual,
)
from comparisons.report import _rules as R


def _grid(n: int = 12) -> np.ndarray:
    i, j = np.meshgrid(np.arange(n, dtype=float), np.arange(n, dtype=float), indexing="ij")
    return np.stack([i, j], axis=-1)


def _rotate(x: np.ndarray, angle: float, shift: tuple[float, float]) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return x @ np.array([[c, -s], [s, c]]).T + np.array(shift)


# ------------------------------------------------------------------ Fig 7
def test_rigidly_moved_copy_has_no_shape_difference_and_fails_the_rate_rule() -> None:
    x = _grid()
    y = _rotate(x, 0.7, (9.6, -3.2))
    gap = rigid_residual(x, y)
    assert gap.shape == (144,) and gap.max() < 1e-12
    R_, c = rigid_fit(x, y)
    assert np.linalg.det(R_) == pytest.approx(1.0) and c.shape == (2,)
    assert not R.rate_rule(float(gap.max()), 10.0).holds
    # the raw difference of the same two configurations is large: only the rigid fit tells
    assert np.linalg.norm(x - y, axis=-1).max() > 5.0


def test_deformed_copy_holds_the_rate_rule() -> None:
    x = _grid()
    y = _rotate(x, -0.3, (2.0, 1.0))
    y[11, 11] += [0.6, 0.6]  # one corner pulled out by 0.85 a after a rigid motion
    gap = rigid_residual(x, y)
    v = R.rate_rule(float(gap.max()), 10.0)
    assert v.holds and v["relative"] > 0.05 and v["threshold"] == pytest.approx(0.5)
    # a small dent stays below 0.05 U: the rule does not call every wiggle rate dependence
    z = _rotate(x, -0.3, (2.0, 1.0))
    z[11, 11] += [0.1, 0.1]
    assert not R.rate_rule(float(rigid_residual(x, z).max()), 10.0).holds


def test_a_reflection_is_not_a_rigid_motion() -> None:
    x = _grid(5)
    mirrored = x * np.array([-1.0, 1.0])
    assert rigid_residual(x, mirrored).max() > 1.0


def test_rate_rule_needs_a_displacement_and_bad_point_sets_are_refused() -> None:
    assert not R.rate_rule(1.0, 0.0).holds
    with pytest.raises(MetricError):
        rigid_residual(np.zeros((4, 2)), np.zeros((5, 2)))
    with pytest.raises(MetricError):
        rigid_residual(np.full((4, 2), np.nan), np.zeros((4, 2)))


# --------------------------------------------------------- Fig 9-12: the fit
def _head_and_tail() -> tuple[np.ndarray, np.ndarray]:
    """A stretched-exponential head down to 1e-6, then a slow geometric tail to 1e-15."""
    t = np.arange(0, 600, dtype=float)
    head = np.exp(-1.5 * t**0.4)
    t1 = float(np.argmax(head < DEE_FIT_FLOOR))
    tail = head[int(t1)] * np.exp(-0.06 * (t - t1))
    return t, np.where(t < t1, head, tail)


def test_the_default_window_keeps_the_transient_and_leaves_the_geometric_tail_out() -> None:
    t, e = _head_and_tail()
    fit = fit_stretched_exponential(t, e)
    assert fit.a == pytest.approx(-1.5, rel=1e-3) and fit.b == pytest.approx(0.4, rel=1e-3)
    assert fit.t_end < np.argmax(e < DEE_FIT_FLOOR)
    # a window down to round-off would let the tail decide (b pulled towards 1)
    deep = fit_stretched_exponential(t, e, floor=1e-15)
    assert abs(deep.b - 0.4) > 0.05 and deep.residual > 10 * fit.residual


def test_compare_check_and_report_share_the_fit_window() -> None:
    """``discrete_metrics`` (behind ``compare`` and ``check``) and the report fit alike."""
    from comparisons.engine import discrete_metrics, run_discrete
    from comparisons.report._fig9_12 import decay_fit
    from comparisons.scenes import load_scene

    scene = load_scene("fig9-spontaneous")
    state = run_discrete(scene, prefer_direct=False)
    metrics = discrete_metrics(scene, state)
    fit = decay_fit(state.result.energy)
    assert metrics["fit_a"] == fit.a and metrics["fit_b"] == fit.b
    assert fit.t_end < np.argmax(state.result.energy < DEE_FIT_FLOOR * state.result.energy[0])
    # measured on this scene: a = -4.61, b = 0.257 (the window down to 1e-12 gave -2.39, 0.42)
    assert fit.a == pytest.approx(-4.611, abs=0.01) and fit.b == pytest.approx(0.2569, abs=0.01)


# ------------------------------------------------------- Fig 6, 9-12: rules
def test_decay_rule_fails_on_each_of_its_three_parts() -> None:
    assert R.decay_rule([1e-14, 1e-13], [0.31, 0.21], 6e-3).holds  # as measured
    assert not R.decay_rule([1e-14, 1e-7], [0.31, 0.21], 6e-3).holds  # one run not relaxed
    v = R.decay_rule([1e-14, 1e-13], [0.9, 0.21], 6e-3)  # the misfit of a 1e-12 window
    assert not v.holds and not v["good_fit"] and v["decays"]
    v = R.decay_rule([1e-14, 1e-13], [0.31, 0.21], 1e-12)  # a severe start that never rises
    assert not v.holds and not v["non_monotone"]


def test_release_rule_fails_when_instant_or_not_back() -> None:
    assert R.release_rule(1e-12, 1e-6, 30, 1.0).holds
    assert not R.release_rule(1e-12, 1e-6, 3, 1.0).holds  # instantaneous
    assert not R.release_rule(1e-12, 0.1, 30, 1.0).holds  # not back to the reference
    assert not R.release_rule(1e-5, 1e-6, 30, 1.0).holds  # DEE not relaxed


# ------------------------------------------------------------ the sections
@pytest.fixture(scope="module")
def ctx():
    from comparisons.report import ReportConfig, ReportContext

    return ReportContext(ReportConfig(tiny=True))


def test_fig7_section_calls_the_step_affine_and_removes_the_rigid_motion(ctx) -> None:
    from comparisons.report._fig6_7 import fig7_rate

    sec = fig7_rate(ctx)
    text = sec.claim + " " + sec.verdict_text
    assert "rate dependence" in text and "affine" in text and "rigid motion" in text
    assert "Nonlinearity of the system" in sec.claim  # the paper's own word, quoted
    assert "None" not in text and "nan" not in text
    # measured: 0.931 U after the rigid fit (9.31 a of U = 10 a)
    assert sec.verdict is True
    assert sec.summary["shape difference / U"] == pytest.approx(0.931, abs=0.005)


def test_fig9_section_shows_one_window_its_sensitivity_and_the_paper(ctx) -> None:
    from comparisons.report._fig9_12 import WINDOWS, fig9_12

    sec = fig9_12(ctx)
    text = sec.verdict_text
    assert "down to 1e-6" in text and "-0.5912" in text and "0.5155" in text
    assert "None" not in text and "nan" not in text
    sens = sec.tables[1]
    assert len(sens.rows) == 5 and len(sens.columns) == 2 + len(WINDOWS) + 2
    assert sec.summary["fig9 a"] == pytest.approx(-4.611, abs=0.01)
    assert sec.summary["fig9 b"] == pytest.approx(0.2569, abs=0.01)
    sizes = sec.tables[2]
    assert [r[0] for r in sizes.rows] == ["13x13", "13x13", "25x25", "25x25", "49x49", "49x49"]
    assert sizes.rows[0][4] == pytest.approx(sec.summary["fig9 a"])  # 13x13 uniform is fig9
    fig10 = sec.tables[0].rows[1]
    assert fig10[0] == "fig10-spontaneous-stressed" and abs(fig10[5] - sec.summary["fig9 b"]) > 0.01


def test_tail_gap_tells_a_geometric_tail_from_a_decay_still_stretching() -> None:
    from comparisons.report._fig9_12 import _tail_gap

    t, e = _head_and_tail()  # geometric from the floor on
    assert _tail_gap(e) < 1e-9
    stretched = np.exp(-1.5 * np.arange(0, 4000, dtype=float) ** 0.4)  # never geometric
    assert _tail_gap(stretched) > 0.5
