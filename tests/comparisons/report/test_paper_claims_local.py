"""The paper's convexity claim (Fig 4/5) on the local measures, as measured here.

Judged at the boundary nodes next to a pulled vertex, both lattices turn
re-entrant and SNI more sharply than FNI, for every SNI reading; the FNI/SNI
contrast of a slow pull (FNI less convex at v = 0.001) reverses when each lattice
is pulled at a speed proportional to its propagation diffusivity. These tests pin
those findings (the report's Fig 4/5 sections state them), so a change of the
model that alters them is noticed.
"""

from __future__ import annotations

import pytest

from comparisons.report import _rules as R
from comparisons.studies import convexity_variants


@pytest.fixture(scope="module")
def rows():
    return {r["label"]: r for r in convexity_variants(speeds=(0.001,), matched=0.001)}


def test_static_pull_every_sni_reading_fails_the_claim(rows) -> None:
    fni = rows["FNI"]["static"]
    assert fni["turn_min"] == pytest.approx(-5.17, abs=0.01)  # degrees
    assert fni["hull_defect"] == pytest.approx(0.091, abs=0.001)  # units of a
    assert rows["SNI ball"]["static"]["turn_min"] == pytest.approx(-9.76, abs=0.01)
    readings = {k: r["static"] for k, r in rows.items() if k != "FNI"}
    verdict = R.variants_rule(fni, readings)
    assert not verdict.holds
    assert all(v["second_reflex"] for v in verdict["each"].values())


def test_slow_pull_contrast_is_a_speed_effect(rows) -> None:
    fni, ball = rows["FNI"], rows["SNI ball"]
    v = R.matched_speed_rule(
        (fni["dynamic"][0.001], ball["dynamic"][0.001]), (fni["matched"], ball["matched"])
    )
    assert v["equal_contrast"] and v["equal_ratio"] == pytest.approx(1.56, abs=0.02)
    assert not v["matched_contrast"] and v["matched_ratio"] == pytest.approx(0.60, abs=0.02)
