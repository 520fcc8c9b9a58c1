"""The repository speaks for itself: no pointer to a file, note or machine a user cannot open.

Code, docstrings, docs, scenes and benchmark paths explain things in the
project's own words (or link to docs/ in the repository), never by a section
number of a design document kept elsewhere, a ticket number, a folder beside
the checkout or a path on the machine the project was written on.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: what must not appear (spelled in pieces so that this file does not match itself)
PATTERNS = {
    "design-document section": re.compile(r"\b" + "SP" + r"EC\b"),
    "folder beside the checkout": re.compile("sha" + r"red/"),
    "ticket number": re.compile(r"\b[Ii]" + r"ssue #?[0-9]"),
    "machine path": re.compile(r"(?<![\w.])/(?:wo" + r"rk|ho" + r"me|Us" + r"ers)/"),
}

TEXT_SUFFIXES = {".py", ".md", ".toml", ".c", ".txt", ".cfg", ".yml", ".yaml", ".json", ""}


def _tracked() -> list[Path]:
    git = shutil.which("git")
    if git is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: the tracked files are unknown")
    out = subprocess.run(
        [git, "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True
    ).stdout.decode()
    return [ROOT / p for p in out.split("\0") if p]


def test_patterns_catch_what_they_are_for():
    bad = {
        "design-document section": "see " + "SP" + "EC 2.4",
        "folder beside the checkout": "../" + "sha" + "red/bench/sweep.c",
        "ticket number": "(" + "is" + "sue 6 item 2)",
        "machine path": "/" + "wo" + "rk/data/x",
    }
    for what, text in bad.items():
        assert PATTERNS[what].search(text), what
    ok = "specification: see docs/model.md, fracture issues; cache under ~/.cache/centroid-fe"
    assert not any(p.search(ok) for p in PATTERNS.values())


def test_no_tracked_file_points_outside_the_repository():
    hits = []
    for path in _tracked():
        rel = path.relative_to(ROOT).as_posix()
        if path.suffix not in TEXT_SUFFIXES or not path.is_file():
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue  # binary data
        for n, line in enumerate(text.splitlines(), 1):
            for what, pat in PATTERNS.items():
                if pat.search(line):
                    hits.append(f"{rel}:{n}: {what}: {line.strip()[:90]}")
    assert not hits, "\n".join(hits)
