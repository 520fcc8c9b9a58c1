"""The shipped fracture scenes (Fig 13-18) show their phenomenon with the real kernel.

Every scene runs at its shipped size (each run well under a second); the stored
numbers come from runs of this code (see each scene's description) and carry
explicit tolerances.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import discrete
from comparisons.engine._griffith import griffith_for_model
from comparisons.scenes import load_scene
from discrete.crack import crack_history, leaders_stop, notch, plateau

FRACTURE_SCENES = (
    "fig13-uniaxial",
    "fig14-crack-stable",
    "fig15-crack-split",
    "fig16-notch",
    "fig18-almost-steady",
)


def _run(scene, **over):
    rs = scene.run
    kw = dict(steps=rs.steps) if rs.steps else dict(until_equilibrium=True, tol=rs.tol)
    kw.update(over)
    return discrete.simulate(scene.model, record=("final", "energy", "broken"), **kw)


@pytest.fixture(scope="module")
def runs():
    return {name: (load_scene(name), _run(load_scene(name))) for name in FRACTURE_SCENES}


def _pairs(broken):
    return {tuple(sorted(map(tuple, b))) for b in np.asarray(broken).tolist()}


def test_fig13_reaches_equilibrium_with_its_direct_solution(runs):
    scene, res = runs["fig13-uniaxial"]
    assert res.equilibrium_reached
    x = discrete.equilibrium(scene.model)
    assert np.max(np.abs(res.positions - x)) < 1e-7
    # the energy rises while the leaders move, then relaxes a little to equilibrium
    e = res.energy
    assert np.argmax(e) == pytest.approx(leaders_stop(scene.model), abs=3)
    assert e[-1] == pytest.approx(4.4277581, rel=1e-6)
    # a moderate pull: (sigma^D)^2 = E^D / A of the paper's order (12.5 / 382)
    g = griffith_for_model(load_scene("fig16-notch").model, res)
    assert g.sigma2 == pytest.approx(0.0318200, rel=1e-5)


def test_fig13_is_the_unnotched_twin_of_fig16_and_fig18():
    base = load_scene("fig13-uniaxial").model
    for name in ("fig16-notch", "fig18-almost-steady"):
        m = load_scene(name).model
        assert dataclasses.replace(m, fracture=None) == base
        assert set(m.fracture.defects) == set(notch(m.lattice, at=4.5, depth=2))


def test_fig14_crack_stabilises_and_is_mirror_symmetric(runs):
    scene, res = runs["fig14-crack-stable"]
    h = crack_history(scene.model.lattice, res)
    assert not res.split and h.split_step is None
    assert h.growth_stopped() == 372  # breaks after the stop at 80, then nothing
    assert len(res.broken) == 42 and h.final_length == 4.5
    # leaders at i = 4 and 7 are mirror images about x = 5.5: so are the cracks,
    # bond for bond and step for step
    nx = scene.model.lattice.shape[0]
    when = {
        tuple(sorted(map(tuple, b))): s
        for b, s in zip(res.broken.tolist(), res.broken_step, strict=True)
    }
    for pair, s in when.items():
        mirror = tuple(sorted((nx - 1 - k[0], k[1]) for k in pair))
        assert when.get(mirror) == s


def test_fig14_stays_whole_long_after(runs):
    scene, _ = runs["fig14-crack-stable"]
    res = discrete.simulate(scene.model, steps=4000)
    assert not res.split and len(res.broken) == 42


def test_fig15_splits_the_body(runs):
    scene, res = runs["fig15-crack-split"]
    h = crack_history(scene.model.lattice, res)
    assert res.split and h.split_step == 200
    assert h.final_length == 11.5  # bottom to top row
    count, _ = discrete.components(scene.model.lattice, res.intact)
    assert count >= 2


def test_fig15_runs_are_bit_identical(runs):
    scene, res = runs["fig15-crack-split"]
    again = _run(scene)
    assert np.array_equal(res.positions, again.positions)
    assert np.array_equal(res.broken, again.broken)
    assert np.array_equal(res.broken_step, again.broken_step)
    assert np.array_equal(res.energy, again.energy)


def test_fig16_notch_grows_by_seven_bonds_then_stays(runs):
    scene, res = runs["fig16-notch"]
    assert not res.split
    # the six defects are broken at t = 0 with no energy; the load breaks the tip
    # horizontal, the next one, the two diagonals between them and three bonds of row 4
    assert np.sum(res.broken_step == 0) == 6
    assert np.all(res.broken_energy[res.broken_step == 0] == 0)
    load = res.broken[res.broken_step > 0]
    assert _pairs(load) == {
        ((4, 2), (5, 2)),
        ((4, 3), (5, 3)),
        ((4, 2), (5, 3)),
        ((4, 3), (5, 2)),
        ((5, 4), (6, 4)),
        ((3, 4), (4, 4)),
        ((4, 5), (5, 5)),
    }
    steps = np.sort(res.broken_step[res.broken_step > 0])
    assert steps[0] == 315 and steps[-1] == 527 < res.t / 2
    # the run is long past equilibrium: stepping on changes nothing
    again = discrete.simulate(scene.model, until_equilibrium=True, tol=1e-10, max_steps=5000)
    assert again.equilibrium_reached and again.t < res.t
    assert np.max(np.abs(again.positions - res.positions)) < 1e-8
    g = griffith_for_model(scene.model, res)
    assert g.l == 7 and g.n_defects == 6 and g.n_bonds == 506
    assert g.beta == pytest.approx(0.510826, rel=1e-4)
    assert g.breaking_paper == pytest.approx(7 * 0.1755**2)
    assert g.breaking_paper < g.breaking_sum < 1.03 * g.breaking_paper  # overshoot of one step
    assert g.balance_notched == pytest.approx(0.91984, abs=1e-4)


def test_fig16_threshold_sits_inside_a_band_of_seven_bond_cracks(runs):
    scene, _ = runs["fig16-notch"]

    def outcome(s_f):
        m = dataclasses.replace(
            scene.model, fracture=dataclasses.replace(scene.model.fracture, threshold=s_f)
        )
        r = discrete.simulate(m, steps=scene.run.steps, record=("final", "broken"))
        return "split" if r.split else int(np.sum(r.broken_step > 0))

    assert [outcome(s) for s in (1.18, 1.1758, 1.1752, 1.1745)] == [2, 7, 7, "split"]


def test_defects_are_honoured(runs):
    scene, res = runs["fig16-notch"]
    lat = scene.model.lattice
    # the bond table of the end state has every defect broken, both directions
    k, s = lat.bond_slots
    pairs = lat.true_indices[k], lat.true_indices[k] + lat.offsets[s]
    defects = set(scene.model.fracture.defects)
    for r, (a, b) in enumerate(zip(*pairs, strict=True)):
        if (tuple(a), tuple(b)) in defects:
            assert not res.intact[k[r], s[r]]
            assert not res.intact[lat.true_rank[lat.flat(tuple(b))], lat.opposite(s[r])]
    # without the notch the same load breaks nothing at the scene's threshold
    plain = dataclasses.replace(
        scene.model, fracture=dataclasses.replace(scene.model.fracture, defects=())
    )
    res2 = discrete.simulate(plain, steps=res.t)
    assert len(res2.broken) == 0


def test_fig18_long_plateau_then_abrupt_opening(runs):
    scene, res = runs["fig18-almost-steady"]
    t_stop = leaders_stop(scene.model)
    h = crack_history(scene.model.lattice, res)
    p = plateau(res.broken_step, t_stop, h.split_step)
    assert p.t_open == 999 and h.split_step == 1049
    assert p.duration > t_stop  # the body looks at rest for longer than the loading took
    e = res.energy
    # almost flat: over the quiet interval the DEE changes by < 1 %, ...
    quiet = e[t_stop + 100 : p.t_open]
    assert (quiet.max() - quiet.min()) / quiet.mean() < 0.01
    # ... then the opening releases most of it within ~50 steps
    assert e[p.t_open + 60] < 0.3 * e[p.t_open - 1]


def test_fig18_threshold_is_just_below_the_critical_one(runs):
    scene, _ = runs["fig18-almost-steady"]
    s_f = scene.model.fracture.threshold
    fig16 = load_scene("fig16-notch").model
    above = dataclasses.replace(
        fig16, fracture=dataclasses.replace(fig16.fracture, threshold=s_f + 2e-11)
    )
    assert not discrete.simulate(above, steps=1400).split


def test_griffith_takes_the_notched_twin_run_it_is_given(runs) -> None:
    """A caller's cached run of :func:`notched_twin` gives the table of stepping it here,
    and that run is the one used."""
    from comparisons.engine import NOTCHED_MAX_STEPS, NOTCHED_TOL, notched_twin

    scene, res = runs["fig16-notch"]
    twin = notched_twin(scene.model)
    assert twin.fracture.threshold == 1e100
    assert twin.fracture.defects == scene.model.fracture.defects
    run = discrete.simulate(
        twin, until_equilibrium=True, tol=NOTCHED_TOL, max_steps=NOTCHED_MAX_STEPS
    )
    here = griffith_for_model(scene.model, res)
    given = griffith_for_model(scene.model, res, notched=run)
    assert given.energy_notched == here.energy_notched
    assert given.balance_notched == here.balance_notched
    moved = dataclasses.replace(run, positions=run.positions * 1.01)
    assert griffith_for_model(scene.model, res, notched=moved).energy_notched != (
        here.energy_notched
    )
