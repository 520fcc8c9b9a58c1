"""The sentences and cells of the identification section, from the rules' numbers only."""

from __future__ import annotations

from typing import Any

from ..figures import MODEL_LABELS
from ._context import fmt
from ._identified_fits import Fit
from ._rules import GRADIENT_GAIN

__all__ = [
    "values_cell",
    "small",
    "source_cell",
    "word",
    "verdict_text",
    "closest_text",
    "gradient_text",
    "why_text",
]


def values_cell(f: Fit) -> str:
    parts = []
    for name in (*f.fitted, *f.held):
        v = f.values.get(name)
        iv = f.interval.get(name)
        s = f"{name} {small(v)}"
        if iv is not None:
            s += f" [{small(iv[0])}, {small(iv[1])}]"
        if name in f.held:
            s += " (held)"
        parts.append(s)
    if f.poisson_2d is not None:
        parts.append(f"2D ratio {fmt(f.poisson_2d)}")
    return "; ".join(parts)


def small(v: float | None) -> str:
    """A fitted value; below 1e-6 a it is the bound 0 up to the optimiser's step."""
    return "0" if v is not None and abs(v) < 1e-6 else fmt(v)


def source_cell(f: Fit) -> str:
    if f.source == "full":
        return f"full, {f.date}, FE level {f.level}"
    return f"reduced, FE level {f.level}"


def word(v: Any) -> str:
    return "holds" if v.holds else "fails"


def verdict_text(pull_scene, pull_id, d_scene, d_id, over_scene, over_id) -> str:
    return (
        f"Rule: the Fig 4/5 (b) and Fig 8 rules of those sections, applied to the identified "
        f"continua, and Mindlin's term helps SNI (some l lowers rms / U by at least "
        f"{100 * GRADIENT_GAIN:g} % below its Cauchy limit l -> 0). Fig 4/5 (b): Cauchy "
        f"{fmt(d_scene['cauchy'])} a vs second gradient {fmt(d_scene['sg'])} a at the scene's "
        f"parameters ({word(pull_scene)}), {fmt(d_id['cauchy'])} a vs {fmt(d_id['sg'])} a at the "
        f"identified ones ({word(pull_id)}). Fig 8: FNI vs Cauchy rms / U "
        f"{fmt(over_scene['fni'])} -> {fmt(over_id['fni'])}, SNI vs second gradient "
        f"{fmt(over_scene['sni'])} -> {fmt(over_id['sni'])} ({word(over_scene)} -> "
        f"{word(over_id)})."
    )


def closest_text(closest: dict) -> str:
    parts = []
    for kind, v in closest.items():
        runner = v["runner_up"]
        tail = (
            f", {fmt(v['margin'])} x closer than {MODEL_LABELS.get(runner, runner)}"
            if runner is not None
            else ""
        )
        parts.append(
            f"{kind} is closest to {MODEL_LABELS[v['closest']]} (rms / U {fmt(v['best'])}{tail})"
        )
    return "; ".join(parts) + "."


def gradient_text(fits, helps, sign, stencil) -> str:
    parts = []
    for kind, h in helps.items():
        f = fits[kind]["second_gradient"]
        n, s = stencil[kind], sign[kind]
        where = f"at patch {small(f.values.get('patch'))} a"
        verb = "helps" if h.holds else "does not help"
        pts = sorted(f.profile)
        if h["best_length"] == h["smallest"]:
            found = (
                f"rms / U is smallest at the smallest l, the Cauchy limit ({fmt(h['best_rms'])} "
                f"at l = {fmt(h['smallest'])} a, {fmt(pts[-1][1])} at l = {fmt(pts[-1][0])} a)"
            )
        else:
            found = (
                f"rms / U is smallest at l = {fmt(h['best_length'])} a ({fmt(h['best_rms'])}, "
                f"{fmt(100 * h['gain'], 2)} % below {fmt(h['rms_smallest'])} at l = "
                f"{fmt(h['smallest'])} a)"
            )
        parts.append(
            f"Mindlin's gradient term {verb} {kind}: over l = {fmt(pts[0][0])} .. "
            f"{fmt(pts[-1][0])} a {where} {found}; the stencil's fourth-order coefficient is "
            f"l^2 = {fmt(n['l2'])} a^2 ({fmt(n['l2_diagonal'])} .. {fmt(n['l2_axis'])} over "
            f"directions), "
            + (
                f"positive, an implied l = {fmt(s['length'])} a"
                if s["sign"] > 0
                else "negative: the lattice softens at short waves where Mindlin stiffens, "
                "so no real l matches"
            )
            + f"; prediction {'agrees' if s.holds else 'disagrees'} with the measurement."
        )
    return " ".join(parts)


def why_text(closest: dict, helps: dict, sign: dict) -> str:
    """What the closest models and the stencil signs say together (only what the numbers show)."""
    out = ""
    if closest and all(v["closest"] == "homogenized" for v in closest.values()):
        margins = [v["margin"] for v in closest.values()]
        out += (
            f" Every lattice is closest to the homogenized continuum (each displacement component "
            f"harmonic, the lattice's own free edges), {fmt(min(margins))} to "
            f"{fmt(max(margins))} x closer than the next model: the gap to Cauchy and Mindlin "
            f"lies in the second-order part (coupled components, traction-free edges), which "
            f"no gradient length changes."
        )
    against = [k for k, s in sign.items() if s["predicted"] and not helps[k].holds]
    if against:
        out += (
            f" Where the stencil's l^2 is positive and the gradient term still does not help "
            f"({', '.join(against)}), the fourth-order term is not what limits the fit."
        )
    return out
