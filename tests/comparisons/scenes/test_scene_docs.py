"""docs/scenes.md documents exactly the keys the parser accepts, with type, default, meaning."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

from comparisons.scenes import SCENE_KEYS
from comparisons.scenes._model import _notch_function

DOC = Path(__file__).resolve().parents[3] / "docs" / "scenes.md"
_ROW = re.compile(r"^\|\s*`([^`]+)`\s*\|(.*)\|\s*$")


def parser_keys() -> set[str]:
    """Every key path the parser knows: the key constants, plus the notch helper's arguments."""
    keys = {k if not table else f"{table}.{k}" for table, ks in SCENE_KEYS.items() for k in ks}
    notch = _notch_function()
    assert notch is not None
    keys |= {f"fracture.notch.{p}" for p in inspect.signature(notch).parameters if p != "lattice"}
    return keys


def doc_rows() -> dict[str, list[str]]:
    """The key tables of the doc: key -> its other cells (type, default, meaning)."""
    rows: dict[str, list[str]] = {}
    for line in DOC.read_text().splitlines():
        m = _ROW.match(line)
        if m:
            key = m.group(1)
            assert key not in rows, f"{key} documented twice"
            rows[key] = [c.strip() for c in m.group(2).split("|")]
    return rows


def test_every_parser_key_is_documented_and_every_documented_key_exists():
    documented, known = set(doc_rows()), parser_keys()
    assert known - documented == set(), "keys the parser accepts but docs/scenes.md omits"
    assert documented - known == set(), "keys docs/scenes.md lists but the parser refuses"


def test_every_row_has_a_type_a_default_and_a_meaning():
    for key, cells in doc_rows().items():
        assert len(cells) == 3 and all(cells), (key, cells)
        assert len(cells[2]) > 20, key  # a meaning, not a placeholder


def test_the_doc_has_one_section_per_table():
    text = DOC.read_text()
    for table in ("lattice", "initial", "fracture", "run", "continuum"):
        assert f"## `[{table}]`" in text, table
    assert "## `[[leaders]]`" in text and "## Top level" in text


def test_the_doc_reads_without_outside_references():
    text = DOC.read_text()
    assert not re.search(r"SP" r"EC|sha" r"red/|/work|issue", text)


def test_the_parser_refuses_what_the_doc_does_not_list(tmp_path):
    """The vice-versa direction is real: a key absent from the tables is refused by name."""
    import pytest

    from comparisons.scenes import SceneError, load_scene

    p = tmp_path / "s.toml"
    p.write_text(
        "[lattice]\nshape = [4, 4]\nneighborhood = 'ring'\n"
        "[[leaders]]\nat = [[3, 3]]\nmotion = 'still'\n[run]\nsteps = 1\n"
    )
    assert "lattice.neighborhood" not in doc_rows()
    with pytest.raises(SceneError, match=r"lattice\.neighborhood: unknown key; did you mean"):
        load_scene(p)
