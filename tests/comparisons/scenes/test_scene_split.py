"""The parser in several modules reads every shipped scene exactly as the single module did."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

from comparisons.scenes import SCENES_DIR, load_scene

REFERENCE = (
    Path(__file__).resolve().parents[2] / "data" / "scene_reprs" / "shipped_before_split.json"
)
BEFORE = json.loads(REFERENCE.read_text())


@pytest.mark.parametrize("name", sorted(BEFORE))
def test_shipped_scene_parses_to_the_same_objects(name):
    sc = load_scene(name)
    assert repr(sc.model) == BEFORE[name]["model"]
    assert repr(sc.run) == BEFORE[name]["run"]
    assert repr(sc.continuum) == BEFORE[name]["continuum"]


def test_reference_covers_the_catalogue_of_the_time():
    assert len(BEFORE) >= 21 and "fig8-sni" in BEFORE and "fig16-notch" in BEFORE


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            out.add("." * node.level + (node.module or ""))
    return out


def test_catalogue_and_spec_do_not_need_the_model():
    """Listing scenes and describing them never loads ``discrete`` (and its kernel)."""
    cat = _imports(SCENES_DIR / "_catalogue.py")
    assert not any(m.startswith("discrete") for m in cat), cat
    assert not any(m.startswith("._") for m in cat), cat  # no other scene module either
    tree = ast.parse((SCENES_DIR / "_spec.py").read_text())
    for node in tree.body:  # module level: discrete only under TYPE_CHECKING
        if isinstance(node, ast.ImportFrom | ast.Import):
            names = (
                [node.module] if isinstance(node, ast.ImportFrom) else [a.name for a in node.names]
            )
            assert not any((n or "").startswith("discrete") for n in names), names


def test_no_scene_module_is_long():
    for p in SCENES_DIR.glob("*.py"):
        assert len(p.read_text().splitlines()) <= 400, p.name
