"""Which continuum is the lattice? Fit the load patch of the homogenized continuum.

The FE counterpart of a pulled lattice node is a rigid patch of half-width
``patch`` (units of ``a``) around it; the scene's default is 0.5 a (the node's
cell). ``identify`` fits it (and any other of ``poisson``, ``length``,
``offset`` a model has) by minimising ``rms(u_D - u_C) / U`` at the lattice
nodes, and reports the misfit at the default and at the optimum, an
uncertainty interval from the misfit profile, and the profile itself.

    python examples/identify_patch.py [OUT_DIR]

``CENTROID_FE_EXAMPLE_SMALL=1`` uses an 8 x 8 lattice and a looser FE tolerance.
"""

import os
import sys
import tomllib
from pathlib import Path

import comparisons as cf
from comparisons.scenes import scene_path

small = os.environ.get("CENTROID_FE_EXAMPLE_SMALL") == "1"
out = Path(sys.argv[1] if len(sys.argv) > 1 else "reports/examples/identify")

doc = tomllib.loads(scene_path("fig8-fni").read_text())
if small:
    doc["lattice"]["shape"] = [8, 8]
    doc["leaders"][1]["at"] = [[7, 7]]
scene = cf.parse_scene(doc, source="fig8-fni")

found = cf.identify(scene, "homogenized", ["patch"], tolerance=1e-2 if small else None)
lo, hi = found.interval["patch"]
print(
    f"homogenized patch: {found.parameters['patch']:.4f} a (interval {lo:.4f} .. {hi:.4f}), "
    f"rms/U {found.rms:.4g} against {found.rms_default:.4g} at the default "
    f"{found.defaults['patch']:g} a, {found.evaluations} FE solves"
)
cf.write_identification(found, scene, out)  # identify.json and the profile figure
print(f"patch = {found.parameters['patch']:.10g}")
