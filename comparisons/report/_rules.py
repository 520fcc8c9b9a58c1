"""The verdict rules of the report, as pure functions of the measured numbers.

Each rule takes the numbers a section measured and returns a :class:`Verdict`:
whether the paper's claim holds by the rule, and the numbers its sentence
prints. No rule sees a figure, a scene or the report context, so each can be
checked on numbers made up to hold and to fail. The thresholds are module
constants, stated in the sections' texts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..engine import ROUNDOFF  # a local-hull defect below it is already 0

__all__ = [
    "Verdict",
    "CONVEXITY_FACTOR",
    "DEFECT_FLOOR",
    "REFLEX_DEG",
    "ROUNDOFF",
    "RELAXED",
    "NOT_INSTANT_STEPS",
    "RATE_DEPENDENT",
    "SHAPE_RMS_OK",
    "INDEPENDENT",
    "GOOD_FIT",
    "RISE",
    "MONOTONE",
    "BALANCE_TOL",
    "OPEN_DROP",
    "OPEN_WITHIN",
    "FLAT",
    "ratio",
    "reflex",
    "convexity_rule",
    "one_side_rule",
    "vertex_pull_rule",
    "static_pull_rule",
    "variants_rule",
    "matched_speed_rule",
    "release_rule",
    "rate_rule",
    "overlay_rule",
    "GRADIENT_GAIN",
    "closest_rule",
    "gradient_helps_rule",
    "stencil_sign_rule",
    "decay_rule",
    "appendix_rule",
    "uniaxial_rule",
    "GAP_MARGIN",
    "PAPER_FACTOR",
    "PAPER_SIGMA2",
    "within_factor",
    "crack_outcome_rule",
    "crack_timing_rule",
    "PAPER_STABLE_BY",
    "PAPER_SPLIT_AT",
    "notch_rule",
    "NOTCH_GROWTH",
    "plateau_rule",
]

#: "FNI loses convexity, SNI does not (or much less)": FNI defect >= this x SNI defect.
CONVEXITY_FACTOR = 2.0
#: A defect below this (units of ``a``) is "convex" whatever the ratio.
DEFECT_FLOOR = 1e-3
#: A boundary turns re-entrant near a vertex if some turning angle is below minus this (degrees).
REFLEX_DEG = 1.0
#: Energy ratio below which a relaxation counts as complete (DEE -> 0).
RELAXED = 1e-8
#: "Not instantly": the DEE needs more than this many steps after release to drop to 1 %.
NOT_INSTANT_STEPS = 5
#: Fig 6: the final shape equals the reference up to a translation within this (units of a).
RETURNED = 1e-3
#: Fig 7: the fast and the slow run differ in shape (rate dependence) if, after the best
#: rigid motion of one onto the other is removed, some element is farther than this
#: fraction of U (the leader displacement) from its counterpart. 0.05 U is half a lattice
#: step at U = 10 a: plainly visible in a drawing of the body, and ten orders of magnitude
#: above the round-off of a rigid copy.
RATE_DEPENDENT = 0.05
#: Fig 8: the matching continuum reproduces the discrete shape if rms / U is below this.
SHAPE_RMS_OK = 0.1
#: Identification: the gradient term "helps" when some l lowers rms by this fraction below l -> 0.
GRADIENT_GAIN = 0.01
#: Pseudo-leader independence: limits agree up to a translation within this (units of a).
INDEPENDENT = 1e-6
#: Fig 9-11: the stretched exponential fits if the rms misfit of log(E/E0) is below this.
GOOD_FIT = 0.5
#: Fig 12: the DEE "rises" if some step increases it by more than this fraction of E(0).
RISE = 1e-9
#: Appendix: the DEE "never increases" if no step raises it by more than this fraction of E(0).
MONOTONE = 1e-12
#: Fig 16: the energy balance holds if (E_b + E^D crack) / E^D notched is within this of 1.
BALANCE_TOL = 0.05
#: Fig 18: "abrupt": the DEE falls below this fraction of its plateau value ...
OPEN_DROP = 0.3
#: ... within this many steps of the opening.
OPEN_WITHIN = 60
#: Fig 18: "almost flat": relative DEE variation over the quiet interval below this.
FLAT = 0.01
#: Fig 18: the scene's threshold lies within this below the critical one.
BELOW_CRITICAL = 1e-6


@dataclass(frozen=True)
class Verdict:
    """What a rule decided and the numbers its sentence prints.

    Attributes
    ----------
    holds : bool
        Whether the claim holds by the rule.
    numbers : dict
        The measured and derived numbers the verdict text prints (rule-specific
        keys, documented by each rule; nested verdicts for composite rules).
    """

    holds: bool
    numbers: Mapping[str, Any] = field(default_factory=dict)

    def __getitem__(self, key: str) -> Any:
        return self.numbers[key]


def ratio(a: float, b: float) -> float:
    """``a / b``, infinite when ``b`` is not positive."""
    return float(a / b) if b > 0 else float("inf")


# ------------------------------------------------------------ Fig 4, 5


def _local(m: Mapping[str, float]) -> tuple[float, float]:
    """``(turn_min, hull_defect)`` of a mapping of local convexity measures."""
    return float(m["turn_min"]), float(m["hull_defect"])


def reflex(measures: Mapping[str, float]) -> bool:
    """Whether a boundary turns re-entrant near the vertex: ``turn_min < -REFLEX_DEG``.

    ``measures`` are the local convexity measures at a loaded vertex
    (:func:`comparisons.engine.local_convexity`: ``turn_min`` in degrees over
    the boundary nodes 1-3 along both edges, ``hull_defect`` in units of a).
    """
    return bool(_local(measures)[0] < -REFLEX_DEG)


def convexity_rule(first: Mapping[str, float], second: Mapping[str, float]) -> Verdict:
    """The paper's convexity claim on the local measures of two boundaries at one vertex.

    The first-order shape (FNI, Cauchy) loses local convexity: it turns
    re-entrant by more than :data:`REFLEX_DEG` at one of the boundary nodes 1-3
    from the vertex, and its local-hull defect exceeds :data:`DEFECT_FLOOR`. The
    second-order shape (SNI, second gradient) does not, or much less: it has no
    such re-entrant turn, or its local-hull defect is at most
    1 / :data:`CONVEXITY_FACTOR` of the first one's. Numbers: ``first_turn``,
    ``second_turn`` (degrees), ``first``, ``second`` (local-hull defects),
    ``ratio`` (first / second), ``first_reflex``, ``second_reflex``.
    """
    t1, d1 = _local(first)
    t2, d2 = _local(second)
    r1, r2 = reflex(first), reflex(second)
    q = ratio(d1, d2)
    holds = bool(r1 and d1 > DEFECT_FLOOR and (not r2 or q >= CONVEXITY_FACTOR))
    return Verdict(
        holds,
        {
            "first_turn": t1,
            "second_turn": t2,
            "first": d1,
            "second": d2,
            "ratio": q,
            "first_reflex": r1,
            "second_reflex": r2,
        },
    )


def one_side_rule(verdicts: Sequence[Verdict]) -> Verdict:
    """Whether :func:`convexity_rule` decides alike at every time of a sweep.

    Holds when all the verdicts agree (the section's verdict does not hinge on
    the time chosen). Numbers: ``lo``, ``hi`` (the extreme local-hull defect
    ratios), ``outcomes`` (the verdicts' booleans in order).
    """
    if not verdicts:
        raise ValueError("one_side_rule needs at least one verdict")
    outcomes = [bool(v.holds) for v in verdicts]
    ratios = [float(v["ratio"]) for v in verdicts]
    return Verdict(
        len(set(outcomes)) == 1, {"lo": min(ratios), "hi": max(ratios), "outcomes": outcomes}
    )


def vertex_pull_rule(
    pull: tuple[Mapping[str, float], Mapping[str, float]],
    push: tuple[Mapping[str, float], Mapping[str, float]],
) -> Verdict:
    """Fig 4 (a): :func:`convexity_rule` for the pulled and the pushed vertex, ``(FNI, SNI)``.

    Numbers: ``pull`` and ``push``, the two :class:`Verdict` s.
    """
    vp, vq = convexity_rule(*pull), convexity_rule(*push)
    return Verdict(vp.holds and vq.holds, {"pull": vp, "push": vq})


def static_pull_rule(
    fni: Mapping[str, float],
    sni: Mapping[str, float],
    cauchy: Mapping[str, float] | None,
    second_gradient: Mapping[str, float] | None,
) -> Verdict:
    """Fig 4/5 (b): :func:`convexity_rule` for the lattices and for the continua.

    Fails when a continuum was not computed. Numbers: ``discrete`` (a Verdict)
    and ``continua`` (a Verdict, or None when not computed).
    """
    disc = convexity_rule(fni, sni)
    cont = None
    if cauchy is not None and second_gradient is not None:
        cont = convexity_rule(cauchy, second_gradient)
    return Verdict(
        disc.holds and cont is not None and cont.holds, {"discrete": disc, "continua": cont}
    )


def variants_rule(fni: Mapping[str, float], readings: Mapping[str, Mapping[str, float]]) -> Verdict:
    """Does ANY reading of SNI (ball, ring, weighted rings) satisfy the convexity claim?

    :func:`convexity_rule` of FNI against each reading; holds when at least one
    does. Numbers: ``each`` (label -> Verdict), ``passing`` (labels that hold).
    """
    if not readings:
        raise ValueError("variants_rule needs at least one SNI reading")
    each = {label: convexity_rule(fni, m) for label, m in readings.items()}
    passing = [label for label, v in each.items() if v.holds]
    return Verdict(bool(passing), {"each": each, "passing": passing})


def matched_speed_rule(
    equal: tuple[Mapping[str, float], Mapping[str, float]],
    matched: tuple[Mapping[str, float], Mapping[str, float]],
) -> Verdict:
    """Does the FNI/SNI contrast seen at one speed survive at matched speeds?

    ``equal`` holds the local measures ``(FNI, SNI)`` of a pull at the same
    speed per step, ``matched`` those of the pull at speeds proportional to
    each stencil's propagation diffusivity. The contrast is FNI being less
    convex locally: a larger local-hull defect (ratio > 1) and a more negative
    smallest turn. Holds when there is a contrast at equal speed and it is still
    there at matched speed (otherwise the contrast was a speed effect).
    Numbers: ``equal_ratio``, ``matched_ratio``, ``equal_contrast``,
    ``matched_contrast``.
    """

    def contrast(pair: tuple[Mapping[str, float], Mapping[str, float]]) -> tuple[float, bool]:
        (t1, d1), (t2, d2) = _local(pair[0]), _local(pair[1])
        q = ratio(d1, d2)
        return q, bool(q > 1.0 and t1 < t2)

    qe, ce = contrast(equal)
    qm, cm = contrast(matched)
    return Verdict(
        ce and cm,
        {"equal_ratio": qe, "matched_ratio": qm, "equal_contrast": ce, "matched_contrast": cm},
    )


# ------------------------------------------------------------ Fig 6, 7, 8


def release_rule(
    energy_ratio: float, shape_deviation: float, steps_to_1pc: int | None, a: float
) -> Verdict:
    """Fig 6: the body returns to its shape, and not instantly.

    Returns: ``E(end) / E(release) < RELAXED`` and the final shape equals the
    reference up to a translation within ``RETURNED * a``. Not instantly: the
    DEE needs more than ``NOT_INSTANT_STEPS`` steps to fall to 1 % (None: never).
    Numbers: ``returns``, ``gradual`` (bools).
    """
    returns = bool(energy_ratio < RELAXED and shape_deviation < RETURNED * a)
    gradual = steps_to_1pc is not None and steps_to_1pc > NOT_INSTANT_STEPS
    return Verdict(returns and gradual, {"returns": returns, "gradual": gradual})


def rate_rule(shape_difference: float, displacement: float) -> Verdict:
    """Fig 7: the fast and the slow run end in different shapes (the model is rate dependent).

    ``shape_difference``: the largest distance of an element of one final
    configuration from its counterpart in the other, once the best rigid motion
    (rotation and translation over all elements) is removed, in units of a;
    ``displacement``: ``U``, the imposed leader displacement (units of a). Holds
    when ``shape_difference > RATE_DEPENDENT * U``; a rigidly moved copy fails.
    Numbers: ``relative`` (``shape_difference / U``), ``threshold`` (units of a).
    """
    rel = ratio(shape_difference, displacement)
    holds = bool(displacement > 0 and shape_difference > RATE_DEPENDENT * displacement)
    return Verdict(holds, {"relative": rel, "threshold": RATE_DEPENDENT * displacement})


def overlay_rule(rms: Mapping[tuple[str, str], float]) -> Verdict:
    """Fig 8: FNI vs Cauchy and SNI vs second gradient both have rms / U < :data:`SHAPE_RMS_OK`.

    ``rms`` maps ``(lattice, model)`` to rms / U; a missing pair fails.
    Numbers: ``fni`` and ``sni`` (the two rms, None if missing) and ``closest``
    (``{lattice: model}`` of the smallest rms per lattice).
    """
    f, s = rms.get(("FNI", "cauchy")), rms.get(("SNI", "second_gradient"))
    ok_f = (np.inf if f is None else f) < SHAPE_RMS_OK
    ok_s = (np.inf if s is None else s) < SHAPE_RMS_OK
    closest = {
        kind: min((v, n) for (k, n), v in rms.items() if k == kind)[1]
        for kind in ("FNI", "SNI")
        if any(k == kind for k, _ in rms)
    }
    return Verdict(bool(ok_f and ok_s), {"fni": f, "sni": s, "closest": closest})


def closest_rule(rms: Mapping[str, float], expected: str) -> Verdict:
    """Identification: ``expected`` is the continuum closest to a lattice (smallest rms / U).

    ``rms`` maps a model name to its rms / U (non-finite values are left out);
    fails when ``expected`` is missing or beaten. Numbers: ``closest`` (model),
    ``best`` (its rms), ``runner_up`` (the next model or None), ``margin``
    (runner-up rms over best, inf without a runner-up), ``expected`` (its rms or None).
    """
    finite = sorted((float(v), k) for k, v in rms.items() if v is not None and np.isfinite(v))
    if not finite:
        return Verdict(False, {"closest": None, "best": None, "runner_up": None,
                               "margin": float("inf"), "expected": None})  # fmt: skip
    best, name = finite[0]
    runner = finite[1][1] if len(finite) > 1 else None
    margin = ratio(finite[1][0], best) if len(finite) > 1 else float("inf")
    exp = rms.get(expected)
    return Verdict(
        bool(name == expected),
        {"closest": name, "best": best, "runner_up": runner, "margin": margin, "expected": exp},
    )


def gradient_helps_rule(profile: Sequence[tuple[float, float]]) -> Verdict:
    """Identification: some gradient length ``l`` beats the smallest one by :data:`GRADIENT_GAIN`.

    ``profile`` lists ``(l, rms / U)`` at the best patch; its smallest ``l`` is
    the Cauchy limit of the second-gradient model. Holds when the best rms is at
    most ``(1 - GRADIENT_GAIN)`` times the rms at the smallest ``l`` (so the
    best ``l`` is not the smallest). Fails on fewer than two points.
    Numbers: ``smallest``, ``rms_smallest``, ``best_length``, ``best_rms``,
    ``gain`` (``1 - best_rms / rms_smallest``).
    """
    pts = sorted((float(v), float(r)) for v, r in profile)
    if len(pts) < 2:
        return Verdict(False, {"smallest": None, "rms_smallest": None, "best_length": None,
                               "best_rms": None, "gain": 0.0})  # fmt: skip
    l0, r0 = pts[0]
    lb, rb = min(pts, key=lambda p: p[1])
    gain = 1.0 - rb / r0 if r0 > 0 else 0.0
    return Verdict(
        bool(rb <= (1.0 - GRADIENT_GAIN) * r0),
        {"smallest": l0, "rms_smallest": r0, "best_length": lb, "best_rms": rb, "gain": gain},
    )


def stencil_sign_rule(l2: float, helps: bool) -> Verdict:
    """Identification: the stencil's continuum limit predicts whether the gradient term helps.

    ``l2`` is the lattice's fourth-order coefficient relative to its Laplacian,
    as a squared length (units of a^2, direction-averaged); Mindlin's
    one-length model has ``+l^2``, so a real ``l`` exists only for ``l2 > 0``.
    Holds when that prediction (``l2 > 0``) agrees with the measured ``helps``.
    Numbers: ``predicted`` (bool), ``length`` (``sqrt(|l2|)``, units of a), ``sign`` (+1/-1).
    """
    predicted = bool(l2 > 0)
    return Verdict(
        predicted == bool(helps),
        {"predicted": predicted, "length": float(np.sqrt(abs(l2))), "sign": 1 if l2 > 0 else -1},
    )


# ---------------------------------------------------------- Fig 9-12, appendix


def decay_rule(final_ratios: Sequence[float], residuals: Sequence[float], rise: float) -> Verdict:
    """Fig 9-12: every DEE relaxes, the fits are good, the severe start rises.

    ``final_ratios``: ``E(end)/E(0)`` of every run, each must be ``< RELAXED``;
    ``residuals``: rms misfits of the fits, each ``< GOOD_FIT``; ``rise``: the
    severe start's largest rise over ``E(0)``, must exceed ``RISE``.
    Numbers: ``decays``, ``good_fit``, ``non_monotone`` (bools).
    """
    decays = all(r < RELAXED for r in final_ratios)
    good = all(r < GOOD_FIT for r in residuals)
    rises = bool(rise > RISE)
    return Verdict(
        decays and good and rises, {"decays": decays, "good_fit": good, "non_monotone": rises}
    )


def appendix_rule(rise: float, virtual_rise: float, spread_1d: float, spread_2d: float) -> Verdict:
    """Appendix: the 1D DEE never rises (actual and virtual steps), limits agree in 1D and 2D.

    Rises over ``E(0)`` must be ``<= MONOTONE``; spreads of the limits over
    pseudo-leaders (units of a) ``< INDEPENDENT``. Numbers: ``monotone``,
    ``independent_1d``, ``independent_2d`` (bools).
    """
    mono = bool(rise <= MONOTONE and virtual_rise <= MONOTONE)
    i1, i2 = bool(spread_1d < INDEPENDENT), bool(spread_2d < INDEPENDENT)
    return Verdict(
        mono and i1 and i2, {"monotone": mono, "independent_1d": i1, "independent_2d": i2}
    )


# ------------------------------------------------------------ fracture


#: Fig 13: the stepped equilibrium may differ from the direct solve by this many times
#: the distance the stepping's stop leaves to its fixed point (see :func:`uniaxial_rule`).
GAP_MARGIN = 2.0
#: Fig 13-15: "of the paper's order": our number within this factor of the paper's.
PAPER_FACTOR = 2.0
#: Fig 13: the paper's discrete stress, (sigma^D)^2 = 12.5 / 382 (eq. 3, alpha = 1).
PAPER_SIGMA2 = 12.5 / 382


def within_factor(ours: float, paper: float, factor: float = PAPER_FACTOR) -> bool:
    """Whether ``paper / factor <= ours <= paper * factor`` (positive numbers; NaN fails)."""
    return bool(ours > 0 and paper > 0 and paper / factor <= ours <= paper * factor)


def uniaxial_rule(reached: bool, gap: float, bound: float, stress_squared: float) -> Verdict:
    """Fig 13: an honest equilibrium, and a stress of the paper's order.

    Equilibrium: the stepping stopped by its own criterion (``reached``) and its
    positions differ from the direct sparse solve by at most ``GAP_MARGIN *
    bound``, where ``bound`` is what a stop at that per-step move leaves to the
    fixed point (the geometric tail ``move * rho / (1 - rho)`` of the slowest
    mode, measured). Order: ``(sigma^D)^2`` within :data:`PAPER_FACTOR` of
    :data:`PAPER_SIGMA2`. Numbers: ``gap``, ``bound`` (units of a),
    ``ratio`` (ours / paper), ``equilibrium``, ``paper`` (bools).
    """
    eq = bool(reached) and gap <= GAP_MARGIN * bound
    paper = within_factor(stress_squared, PAPER_SIGMA2)
    return Verdict(
        eq and paper,
        {
            "gap": gap,
            "bound": bound,
            "ratio": ratio(stress_squared, PAPER_SIGMA2),
            "equilibrium": eq,
            "paper": paper,
        },
    )


def crack_outcome_rule(stable_split: int | None, splitting_split: int | None) -> Verdict:
    """Fig 14/15: the stable run never splits, the other one splits (split steps or None).

    Numbers: ``stable``, ``split`` (bools).
    """
    stable, split = stable_split is None, splitting_split is not None
    return Verdict(stable and split, {"stable": stable, "split": split})


#: Fig 14: the paper's crack stops growing at about this step (s_f = 1.17) ...
PAPER_STABLE_BY = 160
#: ... and Fig 15's body is split at about this step (s_f = 1.12).
PAPER_SPLIT_AT = 250


def crack_timing_rule(stable_by: int | None, split_at: int | None) -> Verdict:
    """Fig 14/15: the times of the two outcomes within :data:`PAPER_FACTOR` of the paper's.

    ``stable_by``: the last break of the stable run; ``split_at``: the split step
    of the other (None fails). Numbers: ``stable_ratio``, ``split_ratio``
    (ours / paper), ``stable_ok``, ``split_ok`` (bools).
    """
    sb = float("nan") if stable_by is None else float(stable_by)
    sa = float("nan") if split_at is None else float(split_at)
    ok_b, ok_s = within_factor(sb, PAPER_STABLE_BY), within_factor(sa, PAPER_SPLIT_AT)
    return Verdict(
        ok_b and ok_s,
        {
            "stable_ratio": sb / PAPER_STABLE_BY,
            "split_ratio": sa / PAPER_SPLIT_AT,
            "stable_ok": ok_b,
            "split_ok": ok_s,
        },
    )


#: Fig 16: "the crack grows": at least this many bonds broken by the load.
NOTCH_GROWTH = 4


def notch_rule(
    split_step: int | None, last_break: int | None, steps: int, balance: float, grown: int
) -> Verdict:
    """Fig 16/17: the notch grows, the crack then stays, and the energy balance.

    Grows: ``grown`` (bonds broken by the load) ``>= NOTCH_GROWTH``. Stable: the
    body stays whole and no bond breaks in the second half of the ``steps``
    run. Balance: ``|balance - 1| < BALANCE_TOL``.
    Numbers: ``grows``, ``stable``, ``balance_ok`` (bools).
    """
    grows = grown >= NOTCH_GROWTH
    stable = split_step is None and (last_break is None or last_break < steps / 2)
    ok = bool(abs(balance - 1) < BALANCE_TOL)
    return Verdict(
        bool(grows and stable and ok),
        {"grows": bool(grows), "stable": bool(stable), "balance_ok": ok},
    )


def plateau_rule(
    *,
    t_open: int | None,
    duration: float,
    t_stop: int,
    variation: float,
    drop: float,
    threshold: float,
    splitting: float,
    stable: float,
) -> Verdict:
    """Fig 18: a long almost-flat plateau, an abrupt opening, a threshold just below critical.

    Long: an opening exists and ``duration > t_stop``; flat: ``variation <
    FLAT``; abrupt: ``drop < OPEN_DROP``; below: ``splitting - BELOW_CRITICAL <
    threshold < stable`` (the bracket of the critical threshold).
    Numbers: ``long``, ``flat``, ``abrupt``, ``below`` (bools).
    """
    long = t_open is not None and duration > t_stop
    opened = t_open is not None
    flat = opened and variation < FLAT
    abrupt = opened and drop < OPEN_DROP
    below = splitting - BELOW_CRITICAL < threshold < stable
    return Verdict(
        bool(long and flat and abrupt and below),
        {"long": long, "flat": bool(flat), "abrupt": bool(abrupt), "below": bool(below)},
    )
