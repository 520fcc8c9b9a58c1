"""Plug your own continuum model in through the registry, without editing the package.

A model is any solver ``solve(problem, material, *, level, mesh=None, ...) ->
continuum.Solution`` registered under a name with what it honours. Here: a
Cauchy solid in plane stress with Poisson's ratio 1/3, whatever the scene says
(a stand-in for your own constitutive law). The scene's leaders become the
continuum problem (:func:`comparisons.engine.continuum_setup`), the model is
solved on two nested meshes until they agree to the tolerance
(:func:`continuum.refine_pair`) and its displacement at the lattice nodes is
compared with the lattice's equilibrium, next to the built-in Cauchy model.

    python examples/custom_model.py

``CENTROID_FE_EXAMPLE_SMALL=1`` runs a 6 x 6 lattice with a looser FE tolerance.
"""

import dataclasses
import os
import tomllib

import comparisons as cf
import continuum
from comparisons.engine import continuum_setup, rms_error
from comparisons.scenes import scene_path

small = os.environ.get("CENTROID_FE_EXAMPLE_SMALL") == "1"
tolerance = 1e-2 if small else 1e-3


def solve_third(problem, material, *, level=2, mesh=None, degree=2):
    """Plane-stress Cauchy elasticity with nu = 1/3."""
    mine = dataclasses.replace(material, poisson=1 / 3, plane="stress")
    sol = continuum.solve_cauchy(problem, mine, level=level, mesh=mesh, degree=degree)
    return dataclasses.replace(sol, model="cauchy_third")


continuum.register_model(
    "cauchy_third",
    solve_third,
    options=("young", "degree"),
    loads=("patch", "edge"),
    keywords=("degree",),
    summary="Cauchy, plane stress, nu = 1/3",
    replace=True,  # running the script twice in one session re-registers it
)

doc = tomllib.loads(scene_path("fig8-fni").read_text())
if small:
    doc["lattice"]["shape"] = [6, 6]
    doc["leaders"][1]["at"] = [[5, 5]]
doc["continuum"]["models"] = ["cauchy"]
scene = cf.parse_scene(doc, source="fig8-fni")

lattice = scene.model.lattice
points = lattice.reference().reshape(-1, 2)
run = cf.run_scene(scene)  # the direct equilibrium
u_lattice = run.positions.reshape(-1, 2) - points

setup = continuum_setup(scene.model, scene.continuum)
model = continuum.get_model("cauchy_third")
pair = continuum.refine_pair(
    lambda level: model.solve(setup.problem, setup.material, level=level),
    scale=setup.scale,
    values=lambda sol: sol.evaluate(points),
    tolerance=tolerance,
    label="cauchy_third",
)
mine = rms_error(u_lattice, pair.fine.evaluate(points), setup.scale)
builtin = cf.compare_scene(scene, tolerance=tolerance).metrics["models"]["cauchy"]["rms"]
print(pair.fine)
print(
    f"rms/U: cauchy_third {mine:.4g} (FE error {pair.error_estimate:.2g} U), cauchy {builtin:.4g}"
)
print(f"rms_cauchy_third = {mine:.10g}")
