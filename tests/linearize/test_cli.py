"""CLI contract of ``flightsym linearize`` / ``derivatives`` / ``modes`` (JSON schema), on the bundled Navion."""

import json

import pytest

from flightsym.cli import main

ARGS = ["navion", "--condition", "level", "--set", "speed=176", "--set", "altitude=0"]


def run(argv, capsys):
    code = main(argv)
    return code, capsys.readouterr().out


def test_linearize_json(capsys):
    code, out = run(["linearize", *ARGS, "--json"], capsys)
    assert code == 0
    obj = json.loads(out)
    for key in ("states", "inputs", "outputs", "A", "B", "C", "D", "eigenvalues", "modes", "operating_point"):
        assert key in obj
    n, m = len(obj["states"]), len(obj["inputs"])
    assert len(obj["A"]) == n and all(len(r) == n for r in obj["A"]) and all(len(r) == m for r in obj["B"])
    assert all(len(e) == 2 for e in obj["eigenvalues"])
    names = {md["name"] for md in obj["modes"]}
    assert {"short period", "phugoid", "dutch roll", "roll subsidence", "spiral"} <= names
    assert all(set(md) >= {"name", "eigenvalue", "wn", "zeta"} for md in obj["modes"])


def test_derivatives_json(capsys):
    code, out = run(["derivatives", *ARGS, "--axes", "body", "--json"], capsys)
    assert code == 0
    obj = json.loads(out)
    assert obj["axes"] == "body" and "M_q" in obj["derivatives"] and obj["units"]["M_q"]
    assert "operating_point" in obj


def test_modes_table_and_bad_args(capsys):
    code, out = run(["modes", *ARGS], capsys)
    assert code == 0 and "short period" in out
    with pytest.raises(SystemExit) as exc:
        run(["derivatives", *ARGS, "--axes", "wind"], capsys)
    assert exc.value.code == 2
    code, _ = run(["linearize", "navion", "--condition", "level", "--set", "speed"], capsys)
    assert code == 2
