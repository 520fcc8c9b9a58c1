"""Opposed corners pulled apart: the lattice against all three continua, with an error map.

The fig8-fni scene (12 x 12 FNI lattice, corners (0, 0) and (11, 11) pulled
apart along the diagonal and held) solved to equilibrium and compared with the
Cauchy, homogenized and second-gradient continua. The error map shows
``|u_D - u_C| / U`` at every lattice node for each model.

    python examples/opposed_corners.py [OUT_DIR]

``CENTROID_FE_EXAMPLE_SMALL=1`` runs a 6 x 6 lattice with a looser FE tolerance and
leaves out the second-gradient model (its Argyris mesh, graded towards the patch
corners, costs about a minute whatever the lattice size).
"""

import os
import sys
import tomllib
from pathlib import Path

import numpy as np

import comparisons as cf
from comparisons.scenes import scene_path

small = os.environ.get("CENTROID_FE_EXAMPLE_SMALL") == "1"
out = Path(sys.argv[1] if len(sys.argv) > 1 else "reports/examples/opposed_corners")

doc = tomllib.loads(scene_path("fig8-fni").read_text())
doc["continuum"]["models"] = ["cauchy", "homogenized", "second_gradient"]
if small:  # the same load on a 6 x 6 lattice: corner (5, 5) instead of (11, 11)
    doc["lattice"]["shape"] = [6, 6]
    doc["leaders"][1]["at"] = [[5, 5]]
    doc["continuum"]["tolerance"] = 1e-2
    doc["continuum"]["models"] = ["cauchy", "homogenized"]
scene = cf.parse_scene(doc, source="fig8-fni (all models)")

cmp = cf.compare_scene(scene)
print(cmp)
U = cmp.metrics["U"]

with cf.figure_style():
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(cmp.u_models), figsize=(9, 3.2), layout="constrained")
    for ax, (name, u) in zip(axes, cmp.u_models.items(), strict=True):
        err = np.linalg.norm(cmp.u_discrete - u, axis=1) / U  # |u_D - u_C| / U per node
        sc = ax.scatter(*cmp.points.T, c=err, cmap="magma", s=40)
        ax.set(title=f"{name}: rms {cmp.metrics['models'][name]['rms']:.3g} U", aspect="equal")
        fig.colorbar(sc, ax=ax, shrink=0.8, label="|u_D - u_C| / U")
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "error_map.png", dpi=120)

for name, m in cmp.metrics["models"].items():
    print(f"{name:16s} rms/U = {m['rms']:.6g}  max/U = {m['max']:.6g}")
print(f"rms_homogenized = {cmp.metrics['models']['homogenized']['rms']:.10g}")
