"""Regression check against tests/data/baseline (the committed regression metrics)."""

from __future__ import annotations

import json

import pytest

from comparisons.cli import main
from comparisons.engine._cache import FECache
from comparisons.studies._check import default_baseline_path, run_check, update_baseline
from comparisons.studies._noise import (
    FLOORS,
    PERTURBATIONS,
    SAFETY,
    perturb_scene_document,
    tolerance,
)


@pytest.fixture(scope="module")
def fe_dir(shared_fe_cache):
    """The session's FE cache: a check solves what no earlier test did, later ones read it."""
    return shared_fe_cache


@pytest.fixture(scope="module")
def fast_report(fe_dir):
    return run_check(subset="fast", cache=FECache(fe_dir))


def fast_copy(tmp_path):
    """The fast cases of the committed baseline in a temporary file."""
    doc = json.loads(default_baseline_path().read_text())
    doc["cases"] = [c for c in doc["cases"] if "fast" in c["case"]["subsets"]]
    path = tmp_path / "baseline.json"
    path.write_text(json.dumps(doc))
    return path, doc


def test_baseline_says_how_it_was_generated():
    doc = json.loads(default_baseline_path().read_text())
    assert "centroid-fe check --update" in doc["generated"]["command"]
    assert "centroid-fe check --update" in doc["about"]
    assert doc["generated"]["provenance"]["code"]["continuum"]
    names = {c["case"]["name"] for c in doc["cases"]}
    assert {"fig5-static-fni", "fig8-fni", "appendix-1d-chain", "fig14-crack-stable"} <= names


def test_baseline_tolerances_follow_the_rules():
    doc = json.loads(default_baseline_path().read_text())
    for p in PERTURBATIONS:
        assert p.name in doc["about"]
    for case in doc["cases"]:
        for name, m in case["metrics"].items():
            assert m["spread"] is not None, f"{case['case']['name']} {name}: spread not measured"
            assert m["tol"] == tolerance(name, m["kind"], m["value"], m["spread"], m["unit"])
            assert m["tol"] >= SAFETY * m["spread"]
            if m["kind"] == "fe":
                # reproducibility, not accuracy: a change of 1e-6 U is caught
                assert m["tol"] < 1e-6 * m["unit"], name
            elif name.rsplit(".", 1)[-1].startswith("fit_"):
                assert m["tol"] >= 1e-6 * abs(m["value"]), name


def test_tolerance_rules():
    # the floor of each kind, relative to max(|value|, unit)
    assert tolerance("cauchy.rms", "fe", 0.05, 0.0, 1.0) == FLOORS["fe"]
    assert tolerance("cauchy.area", "fe", 130.0, 0.0, 2.4) == FLOORS["fe"] * 130.0
    assert tolerance("fit_a", "discrete", -2.0, 1e-9) == FLOORS["fit"] * 2.0
    assert tolerance("discrete.residual", "discrete", 3e-15, 0.0) == FLOORS["residual"]
    assert tolerance("dee", "discrete", 4.0, 0.0) == FLOORS["discrete"] * 4.0
    # a measured spread above the floor wins, times the safety factor
    assert tolerance("dee", "discrete", 4.0, 1e-9) == SAFETY * 1e-9


def test_ulp_perturbation_moves_only_real_inputs():
    doc = {
        "lattice": {"shape": [4, 4], "spacing": 1.0},
        "initial": {"kind": "random", "amplitude": 0.1, "seed": 3},
        "leaders": [{"at": [[0, 0]], "motion": {"velocity": [0.01, -0.02], "until": 10}}],
    }
    out = perturb_scene_document(doc, seed=1)
    assert out["lattice"] == doc["lattice"]
    assert out["initial"]["seed"] == 3 and out["leaders"][0]["at"] == [[0, 0]]
    assert out["leaders"][0]["motion"]["until"] == 10
    for new, old in [
        (out["initial"]["amplitude"], 0.1),
        *zip(out["leaders"][0]["motion"]["velocity"], [0.01, -0.02], strict=True),
    ]:
        assert new != old and abs(new - old) <= 2 * abs(old) * 2.3e-16


def test_fresh_metrics_pass_their_own_tolerances_and_fail_beyond(tmp_path):
    """The tolerance rule on freshly computed metrics, not only on the committed JSON."""
    from comparisons.studies._check import Case, case_metrics, with_tolerances

    case = Case("fig16-notch", "fig16-notch", ("tiny",))
    fresh = case_metrics(case, cache=False)
    assert fresh and all("tol" not in m for m in fresh.values())
    spreads = {k: {"spread": 0.0} for k in fresh}
    entry = with_tolerances(fresh, spreads)
    again = case_metrics(case, cache=False)
    for k, m in entry.items():
        assert abs(again[k]["value"] - m["value"]) <= m["tol"], k
        assert m["tol"] < 1e-6 * max(abs(m["value"]), 1.0), k


def test_check_passes_on_the_fast_subset(fast_report):
    assert fast_report.errors == {}
    assert fast_report.ok, fast_report.table(only_moved=True)
    cases = {r.case for r in fast_report.rows}
    assert {"fig5-static-fni", "fig8-fni", "appendix-1d-chain"} <= cases
    assert "fig8-sni" not in cases  # not in the fast subset
    assert len(fast_report.rows) > 40
    assert all(r.status == "ok" for r in fast_report.rows)


def test_perturbed_baseline_fails(tmp_path, fe_dir, monkeypatch, capsys):
    path, doc = fast_copy(tmp_path)
    fig8 = next(c for c in doc["cases"] if c["case"]["name"] == "fig8-fni")
    fe = fig8["metrics"]["cauchy.convexity_defect_near.11,11"]
    fe["value"] += 1e-6 * fe["unit"]  # a real change of 1e-6 U is caught
    chain = next(c for c in doc["cases"] if c["case"]["name"] == "appendix-1d-chain")
    disc = chain["metrics"]["fit_b"]
    disc["value"] *= 1 + 1e-5  # far below any plotting precision, far above the optimiser's noise
    path.write_text(json.dumps(doc))
    monkeypatch.setenv("CENTROID_FE_CACHE", str(fe_dir))

    assert main(["check", "--baseline", str(path)]) == 1
    captured = capsys.readouterr()
    failed = [line for line in captured.out.splitlines() if line.rstrip().endswith("FAIL")]
    assert len(failed) == 2
    assert any("cauchy.convexity_defect_near.11,11" in line for line in failed)
    assert any("appendix-1d-chain" in line and "fit_b" in line for line in failed)
    assert "2 regression(s)" in captured.out
    assert "REGRESSION" in captured.err


def test_vanished_metric_fails_and_new_metric_does_not(tmp_path, fe_dir):
    path, doc = fast_copy(tmp_path)
    case = next(c for c in doc["cases"] if c["case"]["name"] == "fig16-notch")
    del case["metrics"]["broken"]
    case["metrics"]["no_longer_computed"] = {"value": 1.0, "tol": 1.0, "kind": "discrete"}
    doc["cases"] = [case]
    path.write_text(json.dumps(doc))
    report = run_check(path, cache=FECache(fe_dir))
    status = {r.metric: r.status for r in report.rows}
    assert status["broken"] == "new"
    assert status["no_longer_computed"] == "missing"
    assert not report.ok and len(report.failed) == 1


def test_update_rewrites_the_baseline(tmp_path, fe_dir, monkeypatch, capsys):
    doc = json.loads(default_baseline_path().read_text())
    fig5 = next(c for c in doc["cases"] if c["case"]["name"] == "fig5-static-fni")
    fig5["metrics"]["cauchy.rms"]["value"] = 123.0
    path = tmp_path / "baseline.json"
    path.write_text(json.dumps(doc))
    monkeypatch.setenv("CENTROID_FE_CACHE", str(fe_dir))
    assert main(["check", "--baseline", str(path), "--subset", "fast"]) == 1
    assert main(["check", "--baseline", str(path), "--update", "--subset", "fast"]) == 0
    new = json.loads(path.read_text())
    assert new["generated"]["command"] == "centroid-fe check --update --subset fast"
    fig5 = next(c for c in new["cases"] if c["case"]["name"] == "fig5-static-fni")
    assert fig5["metrics"]["cauchy.rms"]["value"] < 1.0
    # cases outside the subset are kept as they were, not recomputed
    old_sni = next(c for c in doc["cases"] if c["case"]["name"] == "fig8-sni")
    new_sni = next(c for c in new["cases"] if c["case"]["name"] == "fig8-sni")
    assert new_sni == old_sni
    capsys.readouterr()
    assert main(["check", "--baseline", str(path), "--subset", "fast"]) == 0
    assert "0 regression(s)" in capsys.readouterr().out


def test_update_of_a_missing_file_and_bad_subset(tmp_path, capsys):
    from comparisons.studies._check import Case

    path = tmp_path / "sub" / "b.json"
    update_baseline(path, cases=(Case("fig16-notch", "fig16-notch", ("tiny",)),), cache=False)
    assert run_check(path, "tiny", cache=False).ok
    assert main(["check", "--baseline", str(path), "--subset", "nonsense"]) == 2
    err = capsys.readouterr().err
    assert "nonsense" in err and len(err.strip().splitlines()) == 1
    assert main(["check", "--baseline", str(tmp_path / "absent.json")]) == 2


def test_nan_now_fails():
    from comparisons.studies._check import _compare_case

    base = {"dee": {"value": 1.0, "tol": 1e-9, "kind": "discrete"}}
    rows = _compare_case("c", base, {"dee": {"value": float("nan"), "kind": "discrete"}})
    assert [r.status for r in rows] == ["FAIL"]


def test_case_whose_scene_vanished_fails(tmp_path):
    path, doc = fast_copy(tmp_path)
    case = next(c for c in doc["cases"] if c["case"]["name"] == "appendix-1d-chain")
    case["case"]["scene"] = "no-such-scene"
    doc["cases"] = [case]
    path.write_text(json.dumps(doc))
    report = run_check(path, cache=False)
    assert not report.ok and "appendix-1d-chain" in report.errors
