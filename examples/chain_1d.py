"""A 1D chain relaxing on its own: the DEE history and its stretched-exponential fit.

The appendix-1d-chain scene: 21 FNI elements start from random positions
(amplitude 0.3 a) with no leader; the middle element is the pseudo-leader, the
one every time step propagates from. The DEE never increases and the chain
ends uniform with step ``a_b``. The fit ``E(t)/E(0) = exp(a t^b)`` is the one
the comparison metrics use (``b = 1`` is a plain exponential decay).

    python examples/chain_1d.py [OUT_DIR]

``CENTROID_FE_EXAMPLE_SMALL=1`` runs 200 steps instead of 1000.
"""

import os
import sys
from pathlib import Path

import numpy as np

import comparisons as cf

small = os.environ.get("CENTROID_FE_EXAMPLE_SMALL") == "1"
out = Path(sys.argv[1] if len(sys.argv) > 1 else "reports/examples/chain")

scene = cf.load_scene("appendix-1d-chain")
if small:
    scene = cf.with_steps(scene, 200)
run = cf.run_scene(scene)
print(run)

e = run.energy  # DEE of C^0 .. C^t
t = np.arange(len(e))
assert np.all(np.diff(e) <= 1e-15 * e[0]), "the DEE increased"
fit = cf.fit_stretched_exponential(t, e)
steps = np.diff(run.positions[:, 0])
print(
    f"E(t)/E(0) = exp({fit.a:.4g} t^{fit.b:.4f}), log misfit {fit.residual:.3g}, "
    f"{fit.n_points} points; final steps {steps.min():.6f} .. {steps.max():.6f} a"
)

with cf.figure_style():
    fit_drawn = cf.Series(
        label="chain of 21", t=t, energy=e, fit=(fit.a, fit.b), fit_range=(0.0, fit.t_end)
    )
    fig = cf.energy_figure([fit_drawn])
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "dee.png", dpi=120)
print(f"fit_b = {fit.b:.10g}")
