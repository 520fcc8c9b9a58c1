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

__all__ = [
    "Verdict",
    "CONVEXITY_FACTOR",
    "DEFECT_FLOOR",
    "RELAXED",
    "NOT_INSTANT_STEPS",
    "DIFFERENT",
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
    "convexity_rule",
    "one_side_rule",
    "vertex_pull_rule",
    "static_pull_rule",
    "release_rule",
    "rate_rule",
    "overlay_rule",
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
#: Energy ratio below which a relaxation counts as complete (DEE -> 0).
RELAXED = 1e-8
#: "Not instantly": the DEE needs more than this many steps after release to drop to 1 %.
NOT_INSTANT_STEPS = 5
#: Fig 6: the final shape equals the reference up to a translation within this (units of a).
RETURNED = 1e-3
#: Fig 7: configurations differ if some element differs by more than this (units of a).
DIFFERENT = 1e-3
#: Fig 8: the matching continuum reproduces the discrete shape if rms / U is below this.
SHAPE_RMS_OK = 0.1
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


def convexity_rule(first: float, second: float) -> Verdict:
    """The paper's convexity claim: the first-order shape loses convexity, the other much less.

    Holds when ``first > DEFECT_FLOOR`` and ``first >= CONVEXITY_FACTOR * second``
    (defects in units of a). Numbers: ``first``, ``second``, ``ratio``.
    """
    holds = bool(first > DEFECT_FLOOR and first >= CONVEXITY_FACTOR * second)
    return Verdict(holds, {"first": first, "second": second, "ratio": ratio(first, second)})


def one_side_rule(ratios: Sequence[float]) -> Verdict:
    """Whether defect ratios over several times stay on one side of :data:`CONVEXITY_FACTOR`.

    Holds when they all do (the verdict does not hinge on the time chosen).
    Numbers: ``lo``, ``hi``.
    """
    lo, hi = min(ratios), max(ratios)
    return Verdict(bool(hi < CONVEXITY_FACTOR or lo >= CONVEXITY_FACTOR), {"lo": lo, "hi": hi})


def vertex_pull_rule(pull: tuple[float, float], push: tuple[float, float]) -> Verdict:
    """Fig 4 (a): :func:`convexity_rule` for the pulled and the pushed vertex, ``(FNI, SNI)``.

    Numbers: ``pull`` and ``push``, the two :class:`Verdict` s.
    """
    vp, vq = convexity_rule(*pull), convexity_rule(*push)
    return Verdict(vp.holds and vq.holds, {"pull": vp, "push": vq})


def static_pull_rule(
    fni: float, sni: float, cauchy: float | None, second_gradient: float | None
) -> Verdict:
    """Fig 4/5 (b): the convexity rule for the lattices and for the continua.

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


def rate_rule(max_difference: float) -> Verdict:
    """Fig 7: some element of the fast and the slow run differs by more than :data:`DIFFERENT`.

    Numbers: ``max`` (units of a).
    """
    return Verdict(bool(max_difference > DIFFERENT), {"max": max_difference})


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
