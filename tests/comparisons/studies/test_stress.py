"""Numerical stress tests at the fast sizes; `centroid-fe stress` runs them large."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import comparisons
from comparisons.cli import main
from comparisons.studies import StressError, load_stress
from comparisons.studies import _stress_discrete as sd
from comparisons.studies import _stress_fe as sfe


def test_unloaded_lattice_stays_fixed_over_1e5_steps():
    out = sd.unloaded_fixed("fast")
    assert out["steps"] == 100_000
    assert len(out["runs"]) == 4  # r = 1, 2 and spacing 1, 0.1
    assert out["max_deviation"] <= 1e-12, out["runs"]
    assert out["ok"]


def test_displacement_of_1e3_steps_is_exactly_linear():
    out = sd.large_displacement("fast")
    for row in out["runs"]:
        assert row["finite"]
        assert row["linearity_error_over_U"] <= 1e-8
    assert out["ok"]


def test_velocity_1e_minus_6_per_step_is_exactly_linear():
    out = sd.tiny_velocity("fast")
    assert all(row["relative_error"] <= 1e-8 for row in out["runs"]), out["runs"]
    assert all(row["max_displacement"] > 0 for row in out["runs"])


def test_threshold_around_one_gives_no_nan_and_disintegrates_below_one():
    out = sd.threshold_near_one("fast")
    below = [r for r in out["runs"] if r["threshold"] < 1 and not r["loaded"]]
    assert below and all(r["broken_at_step_1"] == r["bonds"] for r in below)
    assert all(r["finite"] for r in out["runs"])
    assert out["ok"]


def test_rho_zero_and_every_bond_broken_stay_finite():
    a = sd.rho_zero("fast")
    b = sd.every_bond_broken("fast")
    assert a["ok"] and all(r["broken"] > 0 for r in a["runs"])
    assert b["ok"] and all(r["inner_max_move"] <= 1e-12 for r in b["runs"])


def test_lattices_smaller_than_the_range_and_strips_match_the_oracle():
    out = sd.small_lattices("fast")
    shapes = {(tuple(r["shape"]), r["r"]) for r in out["runs"]}
    assert ((2, 2), 2) in shapes and ((1, 12), 1) in shapes and ((12, 1), 2) in shapes
    assert max(r["kernel_vs_oracle"] for r in out["runs"]) <= 1e-12
    assert out["ok"]


def test_long_fracture_runs_are_bitwise_reproducible():
    out = sd.reproducible("fast")
    assert out["broken"] > 0
    assert out["identical"] == {"again": True, "chunk_997": True, "chunk_1": True}


def test_overflow_names_the_step_and_element_and_the_oracle_agrees():
    from discrete import Initial, LeaderGroup, Still
    from discrete.oracle import oracle_run

    start = Initial(kind="scaled", factor=1.6e308 / 2.5)  # 6 x 6: |X - c| <= 2.5
    for r in (1, 2):
        m = sd._model((6, 6), r, [LeaderGroup(((0, 0),), Still())], initial=start)
        got = sd.nonfinite_run(m, 10)
        assert got["ok"], got
        assert got["step"] == 1 and got["previous_step_finite"]
        with np.errstate(all="ignore"):
            ref = oracle_run(m, got["step"])["positions"]
        i, j = got["element"]
        assert not np.all(np.isfinite(ref[i, j])), "the named element is finite in the oracle"


def test_overflow_from_a_fast_leader_names_an_element():
    from discrete import Velocity

    for r in (1, 2):
        m = sd._model((6, 6), r, [sd._vertex((6, 6), Velocity((1e306, 1e306)))])
        got = sd.nonfinite_run(m, 170)
        assert got["step"] is not None and got["previous_step_finite"], got["message"]


def _verified(row: dict) -> bool:
    """A solve that returned (no ContinuumError) a finite solution with a small residual."""
    if "raised" in row:
        return False
    return row["finite"] and row["residual"] <= 1e-8 and row["condition"] > 0


def test_fe_limits_report_residual_and_condition():
    """At the fast sizes every solve is well inside double precision: each must be verified.

    (The large study may legitimately raise near the round-off floor; here a raise is a
    failure, so a study in which the solves raise cannot pass.)
    """
    lim = sfe.gradient_length_limits("fast")
    assert lim["tends_to_cauchy"], [
        (r["length"], r.get("difference_to_cauchy_over_U")) for r in lim["runs"]
    ]
    inc = sfe.nearly_incompressible("fast")
    assert inc["poisson_half_refused"]
    rows = [lim["cauchy"], *lim["runs"]] + [r[f"p{d}"] for r in inc["runs"] for d in (1, 2)]
    assert len(rows) == 1 + 4 + 3 * 2
    assert all(_verified(row) for row in rows), [row for row in rows if not _verified(row)]
    # P1 locks as nu -> 0.5: its distance to P2 grows
    gaps = [r["p1_vs_p2_over_U"] for r in inc["runs"]]
    assert gaps[-1] > gaps[0]
    assert lim["ok"] and inc["ok"]


def test_a_fe_study_whose_every_solve_raised_is_not_ok(monkeypatch):
    """Raising is an allowed answer for one solve, never for a whole study."""
    import continuum
    import continuum.gradient
    from continuum import ContinuumError

    def refuse(*args, **kwargs):
        raise ContinuumError("refused by the test")

    monkeypatch.setattr(continuum, "solve_cauchy", refuse)
    monkeypatch.setattr(continuum.gradient, "solve_gradient", refuse)
    for case in (sfe.gradient_length_limits, sfe.nearly_incompressible, sfe.argyris_floor):
        out = case("fast")
        assert not out["ok"], case.__name__


def test_argyris_refinement_reports_condition_growth():
    out = sfe.argyris_floor("fast")
    conds = [r["condition"] for r in out["runs"]]
    assert len(out["runs"]) == 4 and all(_verified(r) for r in out["runs"])
    assert conds == sorted(conds)  # the condition estimate grows with refinement
    assert out["ok"]


def test_solve_report_flags_garbage(monkeypatch):
    """A solution that does not reproduce its patch displacement is not ok."""
    from continuum import solve_cauchy

    prob, Material = sfe._corner_problem("fast")
    kw = sfe._mesh_kw(prob, "fast", 0)
    sol = solve_cauchy(prob, Material(), degree=1, **kw)
    sol.u = sol.u * 1.5  # wrong by construction
    assert not sfe.solve_report(lambda: sol, prob)["ok"]


def test_stress_cli_writes_json(tmp_path):
    out = tmp_path / "st"
    assert (
        main(["stress", "--fast", "--only", "rho_zero,reproducible", "--out", str(out), "--quiet"])
        == 0
    )
    doc = json.loads((out / "stress.json").read_text())
    assert set(doc["cases"]) == {"rho_zero", "reproducible"} and doc["ok"] is True
    assert doc["provenance"]["packages"]["numpy"] == np.__version__  # where it came from
    assert load_stress(out) == doc
    with pytest.raises(StressError, match="no stress results"):
        load_stress(tmp_path)
    assert main(["stress", "--fast", "--only", "nope", "--out", str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()


def test_sigterm_mid_study_keeps_the_finished_cases_and_nothing_else(tmp_path):
    """Stopped in the second case: exit 143, one line, stress.json holds the first case only."""
    root = Path(comparisons.__file__).resolve().parents[1]
    out = tmp_path / "out"
    code = "import sys; from comparisons.cli import main; sys.exit(main())"
    args = ["stress", "--fast", "--only", "rho_zero,small_lattices", "--quiet", "--out", str(out)]
    proc = subprocess.Popen([sys.executable, "-c", code, *args], cwd=tmp_path,
                            env={**os.environ, "PYTHONPATH": str(root)},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    deadline = time.monotonic() + 120
    while not (out / "stress.json").exists():  # written when the first case is done
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() < deadline, "the first case did not finish in time"
        time.sleep(0.05)
    # The file appears at its rename, and the writer drops a signal that lands during
    # its renames (the write it would stop is complete); a loaded machine can keep the
    # child there for a moment. The second case runs for seconds: signal inside it.
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("centroid-fe: terminated (SIGTERM); kept "), err
    assert "1 finished case" in lines[0]
    assert [p.name for p in out.iterdir()] == ["stress.json"]  # no temporary beside it
    doc = load_stress(out)
    assert list(doc["cases"]) == ["rho_zero"] and doc["complete"] is False
