"""The ``centroid-fe`` command line: one module per verb.

Each verb is a module ``comparisons.cli.<verb>`` exposing

* ``add_parser(subparsers) -> argparse.ArgumentParser``: register the verb's
  sub-parser (with ``help=`` and ``description=``) and its arguments;
* ``run(args) -> int``: do the work and return the exit code.

:data:`VERBS` lists the verbs; only those listed are imported, so a verb's
module must keep heavy imports (scikit-fem, matplotlib) inside ``run``: a
discrete-only ``centroid-fe run`` must not load them (tested).

``centroid-fe --version`` prints ``centroid-fe <version>`` (the installed
distribution's version) and exits 0.

:func:`main` is the only place that turns exceptions into exit codes (the
console script, :func:`entry`, only exits with them): a
:class:`comparisons.errors.UserError` (e.g. a ``SceneError``) becomes one line
on stderr, ``centroid-fe: error: <file>: <key>: <problem>``, and its
``exit_code`` (2 for bad input); Ctrl-C becomes exit code 130. SIGTERM (what
``timeout``, CI and schedulers send) unwinds the same way, as :class:`Terminated`
raised in the main thread, and becomes exit code 143: atomic writes clean up
after both. A verb that keeps partial results says so in the interrupt's
message (e.g. ``stress``); otherwise the line reads "nothing was written".
Warnings (e.g. a scene key that has no effect) print as ``centroid-fe: warning: ...``.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import os
import signal
import sys
import warnings
from collections.abc import Iterator, Sequence

from ..errors import UserError
from ..provenance import version

__all__ = ["VERBS", "Terminated", "build_parser", "entry", "main"]

#: The verbs, in the order ``--help`` lists them.
VERBS = (
    "run",
    "scenes",
    "compare",
    "identify",
    "sweep",
    "check",
    "report",
    "crack",
    "critical",
    "bench",
    "stress",
    "stencil",
    "export",
    "animate",
)

PROG = "centroid-fe"


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that the run unwinds exactly as on Ctrl-C."""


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
    parser.add_argument(
        "--version", action="version", version=f"{PROG} {version()}", help="print the version"
    )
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
        with warnings.catch_warnings(), _sigterm_as_interrupt():
            warnings.showwarning = _show_warning
            return int(modules[args.verb].run(args))
    except UserError as e:
        print(f"{PROG}: error: {_one_line(str(e))}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt as e:
        what = _one_line(str(e)) or "nothing was written"
        if isinstance(e, Terminated):
            print(f"{PROG}: terminated (SIGTERM); {what}", file=sys.stderr)
            return 143
        print(f"{PROG}: interrupted; {what}", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `centroid-fe check | head`: the reader left, not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so the interpreter's final flush stays quiet
        return 0


def entry() -> None:
    """The ``centroid-fe`` console script: :func:`main`, then a prompt exit with its code.

    When a verb has returned, everything it wrote is closed; what is left is the
    interpreter's teardown of the scientific stack it loaded (about a second
    after a warm report). When no other thread and no child process is alive,
    the logs and streams are flushed and the process ends at once; otherwise it
    exits the normal way, so that nothing still running is cut off.
    """
    import multiprocessing
    import threading

    code = main()
    if threading.active_count() > 1 or multiprocessing.active_children():
        sys.exit(code)
    logging.shutdown()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe or stream: nothing left to say there
            pass
    os._exit(code)


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """While a verb runs, SIGTERM does what SIGINT would do; the old handler is restored after.

    With Python's own SIGINT handler in place that is raising :class:`Terminated`.
    When SIGINT has been redirected for a moment (the atomic writer holds it back
    while it renames finished files into place), SIGTERM follows the same redirect.
    """

    def on_sigterm(signum, frame) -> None:
        on_sigint = signal.getsignal(signal.SIGINT)
        if on_sigint is signal.SIG_IGN:
            return
        if callable(on_sigint) and on_sigint is not signal.default_int_handler:
            on_sigint(signum, frame)
            return
        raise Terminated

    try:
        previous = signal.signal(signal.SIGTERM, on_sigterm)
    except ValueError:  # not the main thread: signals stay with whoever owns them
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings as one line each: ``centroid-fe: warning: <message>``."""
    print(f"{PROG}: warning: {_one_line(str(message))}", file=sys.stderr if file is None else file)


def _one_line(msg: str) -> str:
    return " ".join(msg.split())
