"""Plug your own continuum model in through the registry, without editing the package.

A model is any solver ``solve(problem, material, *, level, mesh=None, ...) ->
continuum.Solution`` registered under a name with what it honours. Here: a
Cauchy solid in plane stress with Poisson's ratio 1/3, whatever the scene says
(a stand-in for your own constitutive law). Once registered, a scene names it
in ``[continuum] models`` like a built-in model, and ``compare_scene`` maps the
leaders onto it, refines it to the tolerance, caches it and measures it exactly
as the others; here it is compared next to the built-in Cauchy model.

    python examples/custom_model.py

``CENTROID_FE_EXAMPLE_SMALL=1`` runs a 6 x 6 lattice with a looser FE tolerance.
"""

import dataclasses
import os
import tomllib

import comparisons as cf
import continuum
from comparisons.scenes import scene_path

small = os.environ.get("CENTROID_FE_EXAMPLE_SMALL") == "1"


def solve_third(problem, material, *, level=2, mesh=None, degree=2):
    """Plane-stress Cauchy elasticity with nu = 1/3."""
    mine = dataclasses.replace(material, poisson=1 / 3, plane="stress")
    sol = continuum.solve_cauchy(problem, mine, level=level, mesh=mesh, degree=degree)
    return dataclasses.replace(sol, model="cauchy_third")


continuum.register_model(  # before the scene is parsed: the parser checks the names
    "cauchy_third",
    solve_third,
    options=("young", "degree"),
    loads=("patch", "edge"),
    keywords=("degree",),
    summary="Cauchy, plane stress, nu = 1/3",
    replace=True,  # running the script twice in one session re-registers it
)

doc = tomllib.loads(scene_path("fig8-fni").read_text())
doc["continuum"]["models"] = ["cauchy", "cauchy_third"]
if small:
    doc["lattice"]["shape"] = [6, 6]
    doc["leaders"][1]["at"] = [[5, 5]]
    doc["continuum"]["tolerance"] = 1e-2
scene = cf.parse_scene(doc, source="fig8-fni with a user model")

cmp = cf.compare_scene(scene)
print(cmp)
for name, m in cmp.metrics["models"].items():
    fe = m["fe"]
    print(
        f"{name:13s} rms/U {m['rms']:.4g}  max/U {m['max']:.4g}  level {fe['level']}, "
        f"{fe['ndofs']} DOFs, FE error {fe['error_estimate']:.2g} U"
    )
print(f"rms_cauchy_third = {cmp.metrics['models']['cauchy_third']['rms']:.10g}")
