"""The same pull at two fracture thresholds: a crack that stops (1.17) and one that splits (1.12).

Two bottom-edge elements of a 12 x 12 FNI lattice are pulled apart and up for
80 steps and then held (scenes fig14-crack-stable and fig15-crack-split); a
bond breaks for good when it is stretched beyond ``threshold`` times its rest
length. With 1.17 the crack stops inside the body; with 1.12 it runs through
and the intact-bond graph falls apart (``split``). The DEE history shows the
breaks as steps.

    python examples/crack_stable_vs_split.py [OUT_DIR]

``CENTROID_FE_EXAMPLE_SMALL=1`` runs 300 steps instead of 1000 (the split
happens before step 300).
"""

import os
import sys
from pathlib import Path

import numpy as np

import comparisons as cf

small = os.environ.get("CENTROID_FE_EXAMPLE_SMALL") == "1"
out = Path(sys.argv[1] if len(sys.argv) > 1 else "reports/examples/crack")
out.mkdir(parents=True, exist_ok=True)

runs = {}
for name in ("fig14-crack-stable", "fig15-crack-split"):
    scene = cf.load_scene(name)
    if small:
        scene = cf.with_steps(scene, 300)
    runs[name] = run = cf.run_scene(scene)
    last = int(run.broken_step.max()) if len(run.broken) else None
    print(
        f"{name}: threshold {scene.model.fracture.threshold}, {len(run.broken)} bonds broken, "
        f"last break at step {last}, {'SPLIT' if run.split else 'one piece'}"
    )

with cf.figure_style():
    for name, run in runs.items():
        run.figure().savefig(out / f"{name}.png", dpi=120)
    series = [
        cf.Series(label=n, t=np.arange(len(r.energy)), energy=r.energy, events=r.broken_step)
        for n, r in runs.items()
    ]
    cf.energy_figure(series, log=False, title="DEE with bond breaks").savefig(out / "dee.png")

assert not runs["fig14-crack-stable"].split and runs["fig15-crack-split"].split
print(f"broken_split = {len(runs['fig15-crack-split'].broken)}")
