"""docs/cli.md lists every verb and every option the parser knows, and no other."""

from __future__ import annotations

import re
from pathlib import Path

from comparisons.cli import VERBS, build_parser

DOC = Path(__file__).resolve().parents[3] / "docs" / "cli.md"


def _sections() -> dict[str, str]:
    parts = re.split(r"^## `(\w+)`\n", DOC.read_text(), flags=re.M)
    return dict(zip(parts[1::2], parts[2::2], strict=True))


def _subparsers():
    parser = build_parser()
    (action,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    return parser, action.choices


def test_every_verb_has_a_section_in_order():
    assert list(_sections()) == list(VERBS)


def test_every_option_is_documented_and_nothing_else():
    sections = _sections()
    _, verbs = _subparsers()
    for verb, sub in verbs.items():
        known = {s for a in sub._actions for s in a.option_strings if s.startswith("--")}
        known.discard("--help")
        documented = set(re.findall(r"^\| `(--[\w-]+)", sections[verb], flags=re.M))
        assert documented == known, verb
        usage = re.search(r"```\n(.*?)\n```", sections[verb], flags=re.S).group(1)
        assert usage == " ".join(sub.format_usage().replace("usage: ", "").split()), verb


def test_global_options_are_documented():
    parser, _ = _subparsers()
    text = DOC.read_text()
    for a in parser._actions:
        for s in a.option_strings:
            assert f"`{s}`" in text, s


def test_no_help_text_prints_a_format_escape():
    """A description is printed as it is written: '1%%' would reach the user as '1%%'."""
    _, verbs = _subparsers()
    for name, sub in verbs.items():
        text = sub.format_help()
        assert "%%" not in text and "%(" not in text, name
