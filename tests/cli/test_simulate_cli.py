"""``flightsym simulate``: from a trim point, from a given initial state, files, exit codes.

Oracles: a trim point is an equilibrium, so the state stays put (within 1e-6 of the trim values, the
integrator tolerance being 1e-10); a torque-free, force-free rigid body moves in a straight line,
``x(t) = x0 + v t`` (closed form, 1e-8).
"""

import csv
import json

import numpy as np
import pytest

from flightsym.cli import main

NAVION = ["simulate", "navion", "--condition", "level", "--set", "speed=176"]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def rigid_body_initial(**over):
    x0 = dict(
        x=1.0, y=2.0, z=3.0, vx=0.5, vy=-0.25, vz=2.0, P=0.0, Q=0.0, R=0.0, q1=0.0, q2=0.0, q3=0.0, q4=1.0
    )
    x0.update(over)
    return [a for k, v in x0.items() for a in ("--initial", f"{k}={v}")]


def test_trim_start_is_an_equilibrium(capsys):
    code, out, _ = run(capsys, *NAVION, "--t-final", "10", "--steps", "20", "--json")
    assert code == 0
    obj = json.loads(out)
    assert {"t", "states", "outputs", "inputs", "units", "model", "success"} <= set(obj)
    assert len(obj["t"]) == 21 and obj["t"][-1] == pytest.approx(10.0)
    for name in ("VT", "alpha", "theta", "Q"):
        np.testing.assert_allclose(obj["states"][name], obj["states"][name][0], atol=1e-6)
    assert obj["states"]["VT"][0] == pytest.approx(176.0)
    np.testing.assert_allclose(obj["states"]["north"][-1], 1760.0, rtol=1e-6)  # level: north = V t
    assert obj["units"]["states"]["VT"] == "ft/s" and obj["units"]["t"] == "s"


def test_perturbation_and_input_step_change_the_motion(capsys):
    code, out, _ = run(capsys, *NAVION, "--initial", "Q=0.05", "--t-final", "5", "--json")
    q = json.loads(out)["states"]["Q"]
    assert code == 0 and q[0] == pytest.approx(0.05) and abs(q[-1]) < 0.05  # short period damps it
    code, out, _ = run(capsys, *NAVION, "--input", "elevator=-0.02", "--t-final", "5", "--json")
    obj = json.loads(out)
    assert code == 0 and set(obj["inputs"]["elevator"]) == {-0.02}
    assert obj["states"]["theta"][-1] > obj["states"]["theta"][0]  # nose up for negative (TE up) elevator


def test_given_initial_state_straight_line(capsys):
    code, out, _ = run(
        capsys, "simulate", "rigid_body", *rigid_body_initial(), "--t-final", "4", "--steps", "8", "--json"
    )
    assert code == 0
    obj = json.loads(out)
    t = np.array(obj["t"])
    for pos, vel, x0, v in (("x", "vx", 1.0, 0.5), ("y", "vy", 2.0, -0.25), ("z", "vz", 3.0, 2.0)):
        np.testing.assert_allclose(obj["states"][pos], x0 + v * t, atol=1e-8)
        np.testing.assert_allclose(obj["states"][vel], v, atol=1e-12)


def test_table_and_output_files(tmp_path, capsys):
    csv_path, json_path = tmp_path / "run.csv", tmp_path / "run.json"
    code, out, _ = run(capsys, *NAVION, "--t-final", "2", "--steps", "4", "--output", csv_path)
    assert code == 0 and "t [s]" in out and "VT [ft/s]" in out and f"wrote {csv_path}" in out
    rows = list(csv.reader(csv_path.open()))
    assert (
        rows[0][:2] == ["t [s]", "x.VT [ft/s]"] and "u.elevator [rad]" in rows[0] and "y.VT [ft/s]" in rows[0]
    )
    assert len(rows) == 6 and float(rows[-1][0]) == pytest.approx(2.0)
    code, out, _ = run(capsys, *NAVION, "--t-final", "2", "--steps", "4", "--output", json_path, "--json")
    stdout_obj = json.loads(out)
    file_obj = json.loads(json_path.read_text())
    assert file_obj["states"] == stdout_obj["states"] and stdout_obj["output"] == str(json_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv", "run.json"]  # no temp files left


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "navion", "--t-final", "1"],  # neither --condition nor --initial
        [*NAVION, "--t-final", "0"],
        [*NAVION, "--t-final", "nan"],
        [*NAVION, "--t-final", "1", "--steps", "0"],
        [*NAVION, "--t-final", "1", "--output", "run.txt"],
        [*NAVION, "--t-final", "1", "--initial", "nope=1"],
        [*NAVION, "--t-final", "1", "--input", "nope=1"],
        [*NAVION, "--t-final", "1", "--param", "nope=1"],
        [*NAVION, "--t-final", "1", "--input", "elevator"],
        ["simulate", "navion", "--set", "speed=176", "--t-final", "1"],
        ["simulate", "navion", "--condition", "hover", "--t-final", "1"],
        ["simulate", "rigid_body", "--initial", "x=1", "--t-final", "1"],  # incomplete initial state
        ["simulate", "no_such_model", "--initial", "x=1", "--t-final", "1"],
        ["simulate", "navion", "--condition", "level"],  # --t-final is required
    ],
)
def test_bad_arguments_exit_2(capsys, argv):
    try:
        code, out, err = run(capsys, *argv)
    except SystemExit as exc:  # argparse's own errors
        code, out = exc.code, capsys.readouterr().out
    assert code == 2 and out == ""


def test_failed_trim_exits_1(capsys):
    code, out, _ = run(
        capsys,
        "simulate",
        "f16",
        "--condition",
        "level",
        "--set",
        "speed=80",
        "--set",
        "altitude=0",
        "--t-final",
        "1",
        "--json",
    )
    assert code == 1 and json.loads(out)["success"] is False
