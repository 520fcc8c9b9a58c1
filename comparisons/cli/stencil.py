"""``centroid-fe stencil``: moments, continuum limit and stability of a neighbourhood."""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["add_parser", "run"]


def _weights(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(w) for w in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be comma-separated numbers (got {text!r})"
        ) from None


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "stencil",
        help="moments, continuum limit and stability of a lattice neighbourhood",
        description=(
            "For an interaction range, neighbourhood and ring weights: the moments S2, S4, S22, "
            "the continuum limit -lap u + c1 a^2 lap^2 u + c2 a^2 (dx^4 + dy^4) u = 0 per "
            "displacement component, the per-step propagation diffusivity D = S2 / (2 sum w), "
            "the minimum of the Fourier symbol and, when weights are negative, the most "
            "negative stable outer-ring weight. Positive weights always give c1 < 0: a "
            "softening correction, not a strain-gradient stiffening."
        ),
    )
    p.add_argument("--order", type=int, default=1, metavar="R", help="interaction range r")
    p.add_argument(
        "--neighbourhood", choices=("ball", "ring"), default="ball", help="slot set (default ball)"
    )
    p.add_argument(
        "--weights", type=_weights, default=None, metavar="W1,W2,...", help="per-ring weights"
    )
    p.add_argument("--dim", type=int, default=2, choices=(1, 2, 3), help="dimension (default 2)")
    p.add_argument("--json", action="store_true", help="print the numbers as JSON")
    return p


def run(args: argparse.Namespace) -> int:
    from discrete import ModelError, stencil_of

    from ..errors import UserError
    from ..io import json_bytes

    try:
        st = stencil_of(args.dim, args.order, args.neighbourhood, args.weights)
    except ModelError as e:
        raise UserError(f"stencil: --{(e.key or 'weights').split('.')[-1]}: {e}") from None
    if args.json:
        doc = {
            "dim": st.dim,
            "order": st.order,
            "neighbourhood": st.neighbourhood,
            "weights": list(st.weights),
            "S2": st.s2,
            "S4": st.s4,
            "S22": st.s22,
            "c1": st.c1,
            "c2": st.c2,
            "diffusivity": st.diffusivity,
            "symbol_min": st.symbol_min,
            "stable": st.problem is None,
            "problem": st.problem,
            "outer_bound": st.outer_bound,
        }
        sys.stdout.write(json.dumps(json.loads(json_bytes(doc))) + "\n")
        return 0
    for line in st.describe():
        print(line, file=sys.stdout)
    return 0 if st.problem is None else 1
