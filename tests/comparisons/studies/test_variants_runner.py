"""convexity_variants runs every scene through the runner it is given (the report's cache)."""

from __future__ import annotations

import numpy as np

from comparisons.studies import PULL, convexity_variants
from comparisons.studies._variants import _direct


def test_every_scene_goes_through_the_runner_and_gives_the_same_numbers() -> None:
    seen = []

    def runner(scene):
        seen.append((scene.name, scene.run.steps))
        return _direct(scene)

    via = convexity_variants(speeds=(0.1,), matched=0.1, run=runner)
    direct = convexity_variants(speeds=(0.1,), matched=0.1)
    assert len(seen) == 3 * len(via)  # static, one speed, matched: each through the runner
    steps = [s for name, s in seen if name.startswith("fig4")]
    want = [round(PULL / 0.1), round(PULL / 0.1)]
    assert steps[:2] == want  # FNI: equal and matched speed coincide
    for a, b in zip(via, direct, strict=True):
        assert a["static"] == b["static"]
        assert a["matched"] == b["matched"]
        assert np.isfinite(a["dynamic"][0.1]["turn_min"])
