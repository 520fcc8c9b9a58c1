"""The ``centroid-fe`` command line: one module per verb.

Each verb is a module ``comparisons.cli.<verb>`` exposing

* ``add_parser(subparsers) -> argparse.ArgumentParser``: register the verb's
  sub-parser (with ``help=`` and ``description=``) and its arguments;
* ``run(args) -> int``: do the work and return the exit code.

:data:`VERBS` lists the verbs; only those listed are imported, so a verb's
module must keep heavy imports (scikit-fem, matplotlib) inside ``run``: a
discrete-only ``centroid-fe run`` must not load them (tested).

:func:`main` is the only place that turns exceptions into exit codes: a
:class:`comparisons.errors.UserError` (e.g. a ``SceneError``) becomes one line
on stderr, ``centroid-fe: error: <file>: <key>: <problem>``, and its
``exit_code`` (2 for bad input); Ctrl-C becomes exit code 130. Warnings
(e.g. a scene key that has no effect) print as ``centroid-fe: warning: ...``.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
import warnings
from collections.abc import Sequence

from ..errors import UserError

__all__ = ["VERBS", "build_parser", "main"]

#: The verbs, in the order ``--help`` lists them.
VERBS = ("run", "scenes", "compare", "check", "report", "crack", "critical", "bench", "stress")
VERBS += ("sweep",)

PROG = "centroid-fe"


def _verb_modules() -> dict:
    return {v: importlib.import_module(f"{__name__}.{v}") for v in VERBS}


def build_parser(modules: dict | None = None) -> argparse.ArgumentParser:
    """The top-level parser with one sub-parser per verb in :data:`VERBS`."""
    modules = _verb_modules() if modules is None else modules
    parser = argparse.ArgumentParser(
        prog=PROG,
        description=(
            "Discrete centroid-based propagating lattice model (Della Corte et al. 2017) "
            "and its finite-element continuum counterparts."
        ),
    )
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="verb", metavar="VERB", required=True)
    for mod in modules.values():
        mod.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``centroid-fe`` with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    modules = _verb_modules()
    parser = build_parser(modules)
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # --help (0) or a usage error (2): argparse has printed it
        return int(e.code or 0) if not isinstance(e.code, str) else 2
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format=f"{PROG}: %(levelname)s: %(message)s",
    )
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return int(modules[args.verb].run(args))
    except UserError as e:
        print(f"{PROG}: error: {_one_line(str(e))}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; nothing was written", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `centroid-fe check | head`: the reader left, not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so the interpreter's final flush stays quiet
        return 0


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings as one line each: ``centroid-fe: warning: <message>``."""
    print(f"{PROG}: warning: {_one_line(str(message))}", file=sys.stderr if file is None else file)


def _one_line(msg: str) -> str:
    return " ".join(msg.split())
