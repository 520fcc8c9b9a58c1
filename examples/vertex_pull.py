"""A vertex pulled out of a clamped corner: convexity at the vertex, FNI against SNI.

The fig5-static scenes: the left and bottom frames are held, vertex (11, 11)
is pulled along the diagonal and held; the equilibrium is compared with the
Cauchy continuum. The local convexity measures of every comparison
(``metrics[...]["local"]["i,j"]``: turning angles of the boundary at the first
nodes next to the vertex, ``turn_min`` the most negative, and the defect of the
local hull in units of ``a``) say whether the boundary stays convex there; the
zoom draws both boundaries with their hulls.

    python examples/vertex_pull.py [OUT_DIR]

``CENTROID_FE_EXAMPLE_SMALL=1`` runs 6 x 6 lattices (vertex (5, 5)).
"""

import os
import sys
import tomllib
from pathlib import Path

import comparisons as cf
from comparisons.scenes import scene_path

small = os.environ.get("CENTROID_FE_EXAMPLE_SMALL") == "1"
out = Path(sys.argv[1] if len(sys.argv) > 1 else "reports/examples/vertex_pull")


def pulled(order: int) -> cf.Scene:
    doc = tomllib.loads(scene_path("fig5-static-fni").read_text())
    doc["lattice"]["order"] = order  # 1: first neighbours (FNI), 2: second (SNI)
    if small:
        doc["lattice"]["shape"] = [6, 6]
        doc["leaders"][1]["at"] = [[5, 5]]
        doc["continuum"]["tolerance"] = 1e-2
    return cf.parse_scene(doc, source=f"vertex pull, r = {order}")


panels, rows = [], {}
for label, order in (("FNI", 1), ("SNI", 2)):
    scene = pulled(order)
    cmp = cf.compare_scene(scene)
    (key,) = cmp.metrics["discrete"]["local"]  # the one loaded corner, e.g. "11,11"
    rows[label] = {
        "discrete": cmp.metrics["discrete"]["local"][key],
        "cauchy": cmp.metrics["models"]["cauchy"]["local"][key],
    }
    i, j = (int(n) for n in key.split(","))
    rank = i * scene.model.lattice.shape[1] + j  # nodes are in C order
    for who, u in (("lattice", cmp.u_discrete), ("Cauchy", cmp.u_models["cauchy"])):
        loop = cmp.points[cmp.loop] + u[cmp.loop]
        vertex = cmp.points[rank] + u[rank]
        panels.append(cf.ZoomPanel(title=f"{label} {who}", loop=loop, vertex=vertex, radius=3.0))

print(f"{'':4s} {'':9s} {'turn_min (deg)':>15s} {'local hull defect (a)':>22s}")
for label, r in rows.items():
    for who, m in r.items():
        print(f"{label:4s} {who:9s} {m['turn_min']:15.4f} {m['hull_defect']:22.4g}")

with cf.figure_style():
    fig = cf.vertex_zoom_figure(panels, ncols=4, suptitle="convexity at the pulled vertex")
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "vertex_zoom.png", dpi=120)
print(f"turn_min_fni = {rows['FNI']['discrete']['turn_min']:.10g}")
