"""``centroid-fe stencil``: the numbers of discrete.stencil_of, stability as the exit code."""

from __future__ import annotations

import json

import pytest

from comparisons.cli import main
from discrete import stencil_of


def test_json_matches_the_stencil(capsys):
    assert main(["stencil", "--order", "2", "--neighbourhood", "ring", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    st = stencil_of(2, 2, "ring")
    assert doc["S2"] == st.s2 == 44 and doc["S22"] == st.s22
    assert doc["c1"] == pytest.approx(-st.s22 / (4 * st.s2))
    assert doc["c2"] == pytest.approx(-(st.s4 - 3 * st.s22) / (12 * st.s2))
    assert doc["diffusivity"] == pytest.approx(44 / 32) and doc["stable"]


def test_negative_second_ring_stiffens_until_unstable(capsys):
    assert main(["stencil", "--order", "2", "--weights", "1,-0.1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["c1"] > 0  # stiffer at short wavelengths
    assert main(["stencil", "--order", "2", "--weights", "1,-0.2"]) == 1
    out = capsys.readouterr().out
    assert "UNSTABLE" in out and "-0.136364" in out


def test_bad_weights_are_one_line_exit_2(capsys):
    assert main(["stencil", "--order", "2", "--weights", "1,2,3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "weights" in err[0]
