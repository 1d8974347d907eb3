"""The seven reproducers of the reliability issue, as tests (exit codes 0/1/2/130, one JSON object, no traceback).

1. concurrent ``regress save`` into one baseline keeps every point (real processes);
2. NaN during a trim ends as a flightsym error with exit 1 and one JSON object;
3. file-system errors are clear messages with exit 2, found before the work is done;
4. silent wrong answers: inputs outside their bounds are refused (or clipped with ``--saturate``), booleans
   and strings are not numbers, a baseline with zero points does not pass;
5. every file the CLI writes honours the umask (the sweep's was 0600);
6. Ctrl-C during a sweep: exit 130, one line, no partial file, workers stopped (a real SIGINT);
7. a directory given to ``regress check`` is reported as a directory.

Oracles: the exit status and the captured streams (``json.loads`` of the whole of stdout with NaN refused), the
file system (listings, ``os.stat`` modes), and the process table (``/proc``) for the sweep workers.
"""

import gc
import json
import multiprocessing
import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import flightsym
from flightsym import library
from flightsym.cli import main
from flightsym.errors import OutOfRangeError, ShapeError

ROOT = Path(__file__).resolve().parents[2]
NAVION = ["navion", "--condition", "level", "--set", "speed=176"]
SWEEP_NAVION = ["sweep", "navion", "--condition", "level", "--grid", "speed=150,160"]
NAVION_BASELINE = ROOT / "tests" / "regress" / "baselines" / "navion_level.json"


def _strict(text):
    def refuse(name):
        raise ValueError(f"non-JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def run(capsys, *argv):
    """(exit status, stdout, stderr) of the CLI in-process; argparse's SystemExit counts as a status."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def one_error(capsys, *argv, code):
    status, out, err = run(capsys, *argv, "--json")
    assert status == code, (argv, status, err)
    obj = _strict(out)
    assert out.count("\n") == 1 and obj["success"] is False, out
    assert set(obj["error"]) == {"type", "message"} and obj["error"]["message"], obj
    assert "Traceback" not in err
    return obj["error"]


# 1 -------------------------------------------------------------------------------------------------------
def _save(path, speed, barrier):
    barrier.wait()
    code = main(["regress", "save", str(path), *NAVION[:-1], f"speed={speed}", "--quantities", "derivatives"])
    sys.exit(code)


def test_1_concurrent_saves_keep_every_point(tmp_path):
    ctx = multiprocessing.get_context("fork")
    base = tmp_path / "b.json"
    speeds = (150, 160, 170, 180)
    barrier = ctx.Barrier(len(speeds))
    procs = [ctx.Process(target=_save, args=(base, s, barrier)) for s in speeds]
    for p in procs:
        p.start()
    for p in procs:
        p.join(120)
    assert [p.exitcode for p in procs] == [0] * len(speeds)
    ids = sorted(p["id"] for p in json.loads(base.read_text())["points"])
    assert ids == [f"navion/level/speed={s}" for s in speeds]
    assert sorted(os.listdir(tmp_path)) == ["b.json"]  # no temporary or lock file left behind


# 2 -------------------------------------------------------------------------------------------------------
def test_2_nan_during_trim_is_a_trim_error_with_one_json_object(capsys):
    argv = ["trim", "f16", "--condition", "level", "--set", "speed=502", "--set", "altitude=1e7"]
    code, out, err = run(capsys, *argv, "--json")
    obj = _strict(out)
    assert out.count("\n") == 1 and obj["success"] is False and code == 1
    assert "Traceback" not in err and "InternalError" not in out
    assert "diagnostics" in obj  # the failed trim's own JSON, naming what became non-finite


def test_2_whatever_escapes_a_command_is_one_json_object_and_one_line(capsys, monkeypatch):
    """The last line of defence: an unexpected exception is reported (exit 1), never a traceback."""

    def broken(*args, **kwargs):
        raise np.linalg.LinAlgError("SVD did not converge")

    monkeypatch.setattr(library, "load_model", broken)
    error = one_error(capsys, "trim", *NAVION, code=1)
    assert error["type"] == "InternalError" and "LinAlgError: SVD did not converge" in error["message"]
    code, out, err = run(capsys, "trim", *NAVION)
    assert code == 1 and out == "" and err.count("\n") == 1 and "internal error" in err


def test_2_a_failed_trim_inside_another_command_reports_its_diagnostics(capsys):
    slow = ["f16", "--condition", "level", "--set", "speed=80", "--set", "altitude=0"]
    for command in ("linearize", "modes", "simulate"):
        extra = ["--t-final", "1"] if command == "simulate" else []
        code, out, err = run(capsys, command, *slow, *extra, "--json")
        obj = _strict(out)
        assert code == 1 and obj["success"] is False and obj["error"]["type"] == "TrimError", command
        assert obj["trim"]["success"] is False and obj["trim"]["diagnostics"], command
        assert "Traceback" not in err and "failed: " in err.strip().splitlines()[-1]


# 3 -------------------------------------------------------------------------------------------------------
def _no_work(monkeypatch):
    def work(*args, **kwargs):
        raise AssertionError("the work started before the output path was checked")

    monkeypatch.setattr(library, "load_model", work)


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            [*SWEEP_NAVION, "--output", "{d}/no/x.json"],
            "does not exist",
        ),
        (
            [*SWEEP_NAVION, "--output", "{d}/dir.json"],
            "is a directory",
        ),
        (["simulate", *NAVION, "--t-final", "1", "--output", "/proc/flightsym.csv"], "not writable"),
        (["simulate", *NAVION, "--t-final", "1", "--output", "{d}/no/x.json"], "does not exist"),
        (["regress", "save", "/proc/flightsym.json", *NAVION], "not writable"),
        (["regress", "save", "{d}/dir.json", *NAVION], "is a directory"),
        (["regress", "save", "{d}/binary.json", *NAVION], "binary"),
        (["regress", "check", "{d}/binary.json"], "binary"),
        (["regress", "check", "{d}/list.json"], "must be a JSON object"),
        (["regress", "check", "{d}/typed.json"], "'id' must be a non-empty string"),
        (["regress", "check", "{d}/latin1.json"], "not UTF-8"),
    ],
)
def test_3_file_system_errors_exit_2_before_the_work(tmp_path, capsys, monkeypatch, argv, message):
    (tmp_path / "dir.json").mkdir()
    (tmp_path / "binary.json").write_bytes(bytes(range(256)))
    (tmp_path / "list.json").write_text("[1, 2, 3]")
    (tmp_path / "latin1.json").write_bytes('{"a": "caf\xe9"}'.encode("latin-1"))
    typed = json.loads(NAVION_BASELINE.read_text())
    typed["points"][0]["id"] = ["not", "a", "string"]
    (tmp_path / "typed.json").write_text(json.dumps(typed))
    _no_work(monkeypatch)
    argv = [a.format(d=tmp_path) for a in argv]
    error = one_error(capsys, *argv, code=2)
    assert message in error["message"]
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and message in err and "Traceback" not in err
    assert sorted(os.listdir(tmp_path)) == sorted(
        ["dir.json", "binary.json", "list.json", "latin1.json", "typed.json"]
    )


# 4 -------------------------------------------------------------------------------------------------------
def test_4_inputs_outside_their_bounds_are_refused_unless_saturated(capsys):
    argv = ["simulate", *NAVION, "--input", "throttle=-3", "--t-final", "1", "--steps", "4"]
    error = one_error(capsys, *argv, code=2)
    assert error["type"] == "OutOfRangeError"
    assert "'throttle'" in error["message"] and "[0, 1]" in error["message"] and "-3" in error["message"]
    code, out, _ = run(capsys, *argv, "--saturate", "--json")
    assert code == 0 and _strict(out)["inputs"]["throttle"] == [0.0] * 5  # clipped to the lower bound


def test_4_python_simulate_bounds_and_types():
    model = flightsym.load_model("navion")
    op = flightsym.trim(model, "level", speed=176.0)
    u = {**op.inputs, "throttle": 1.5}
    t = np.linspace(0.0, 0.5, 3)
    with pytest.raises(OutOfRangeError, match=r"'throttle' = 1.5 .* bounds \[0, 1\]"):
        flightsym.simulate(model, op, u, t)
    traj = flightsym.simulate(model, op, u, t, saturate=True)
    assert np.all(traj["throttle"] == 1.0)

    def law(t, x):  # a feedback law that leaves the bounds after 0.2 s
        return {**op.inputs, "throttle": 0.5 + 5.0 * t}

    with pytest.raises(OutOfRangeError, match="'throttle'"):
        flightsym.simulate(model, op, law, t)
    x0 = dict(op.states)
    for bad in (True, "176"):
        with pytest.raises(ShapeError, match="not|real number"):
            flightsym.simulate(model, {**x0, "VT": bad}, op.inputs, t)
        with pytest.raises(ShapeError, match="real number"):
            flightsym.simulate(model, op, op.inputs, t, p={"mass": bad})
    with pytest.raises(flightsym.errors.SpecificationError, match="booleans and strings"):
        flightsym.simulate(model, op, op.inputs, [0.0, "1"])
    with pytest.raises(flightsym.errors.SpecificationError, match="saturate"):
        flightsym.simulate(model, op, op.inputs, t, saturate="yes")


def test_4_non_finite_derivatives_are_named_with_the_time():
    """At zero airspeed the Navion's wind-axis equations divide by VT: 0/0 -> NaN, named, not integrated."""
    model = flightsym.load_model("navion")
    op = flightsym.trim(model, "level", speed=176.0)
    x0 = {**op.states, "VT": 0.0}
    for method in ("cvodes", "scipy"):
        with pytest.raises(
            flightsym.errors.SimulationError, match=r"non-finite at t = 0 s: dVT/dt = nan"
        ) as exc:
            flightsym.simulate(model, x0, op.inputs, [0.0, 1.0], method=method)
        assert "VT = 0" in str(exc.value)
    code = main(["simulate", *NAVION, "--initial", "VT=0", "--t-final", "1", "--json"])
    assert code == 1


def test_4_a_baseline_without_points_does_not_pass(tmp_path, capsys):
    empty = tmp_path / "empty.json"
    empty.write_text(json.dumps({"format": "flightsym-baseline", "format_version": 1, "points": []}))
    code, out, _ = run(capsys, "regress", "check", empty)
    assert code == 1 and "PASS" not in out and "no points" in out
    code, out, _ = run(capsys, "regress", "check", empty, "--json")
    obj = _strict(out)
    assert code == 1 and obj["success"] is False and "no points" in obj["message"]


# 5 -------------------------------------------------------------------------------------------------------
def test_5_every_written_file_honours_the_umask(tmp_path, capsys):
    saved = os.umask(0o027)
    try:
        outputs = {
            "sweep.json": ["sweep", "navion", "--condition", "level", "--grid", "speed=150,176"],
            "sweep.csv": ["sweep", "navion", "--condition", "level", "--grid", "speed=150,176"],
            "sim.csv": ["simulate", *NAVION, "--t-final", "0.5", "--steps", "2"],
            "base.json": None,
        }
        for name, argv in outputs.items():
            if argv is None:
                code, _, err = run(capsys, "regress", "save", tmp_path / name, *NAVION, "--quantities", "A")
            else:
                code, _, err = run(capsys, *argv, "--output", tmp_path / name)
            assert code == 0, err
            assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o640, name
    finally:
        os.umask(saved)
    assert sorted(os.listdir(tmp_path)) == sorted(outputs)


# 6 -------------------------------------------------------------------------------------------------------
def _children(pid):
    kids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                kids.append(int(entry))
    return kids


def _alive(pid):
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


LONG_SWEEP = ["sweep", "navion", "--condition", "level", "--grid", "speed=120:250:num=300000"]


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process table from /proc")
def test_6_sigint_during_a_parallel_sweep(tmp_path):
    out = tmp_path / "env.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        [sys.executable, "-m", "flightsym", *LONG_SWEEP, "--output", str(out), "--jobs", "2"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    while len(_children(proc.pid)) < 2 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)
    workers = _children(proc.pid)
    assert len(workers) >= 2, "the sweep workers never started"
    time.sleep(0.5)  # let them work on their chunks
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert stdout == "" and stderr == "flightsym sweep: interrupted\n"
    assert os.listdir(tmp_path) == []  # no partial file, no temporary file
    assert not [w for w in workers if _alive(w)], "sweep workers outlived the interrupted sweep"


def test_6_sigint_during_a_serial_sweep_in_process(tmp_path, capsys):
    out = tmp_path / "env.json"
    # Python code that runs inside the garbage collector (hypothesis registers a gc callback once its
    # tests have run) swallows a KeyboardInterrupt that lands there ("Exception ignored in ...
    # gc_callback"): without callbacks the interrupt always reaches the sweep
    callbacks = gc.callbacks[:]
    gc.callbacks.clear()
    timer = threading.Timer(2.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        code, stdout, stderr = run(capsys, *LONG_SWEEP, "--output", out, "--json")
    finally:
        timer.cancel()
        gc.callbacks[:] = callbacks
    assert code == 130
    assert _strict(stdout)["error"]["type"] == "KeyboardInterrupt"
    assert stderr.endswith("flightsym sweep: interrupted\n") and "Traceback" not in stderr
    assert os.listdir(tmp_path) == []


# 7 -------------------------------------------------------------------------------------------------------
def test_7_a_directory_is_reported_as_a_directory(tmp_path, capsys):
    error = one_error(capsys, "regress", "check", tmp_path, code=2)
    assert "is a directory" in error["message"] and "does not exist" not in error["message"]
    error = one_error(capsys, "regress", "check", tmp_path / "missing.json", code=2)
    assert "does not exist" in error["message"]


# CLI contract (issue "what engineers read") ----------------------------------------------------------------
EVALUATING = {
    "trim": [],
    "linearize": [],
    "derivatives": [],
    "modes": [],
    "simulate": ["--t-final", "0.5", "--steps", "2"],
    "sweep": ["--grid", "altitude=0,100"],
    "regress save": None,
}


@pytest.mark.parametrize("command", sorted(EVALUATING))
def test_every_evaluating_command_takes_set_param_and_role(tmp_path, capsys, command):
    """The Navion's speed role names its airspeed state VT: an explicit --role speed=VT changes nothing."""
    extra = EVALUATING[command]
    head = command.split()
    if command == "regress save":
        head, extra = [*head, tmp_path / "b.json"], ["--quantities", "derivatives"]
    if command == "sweep":
        extra = [*extra, "--output", tmp_path / "s.json"]
    argv = [*head, *NAVION, "--param", "mass=85", "--role", "speed=VT", *extra, "--json"]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    _strict(out)
    code, out, err = run(capsys, *[a if a != "speed=VT" else "speed=nope" for a in argv])
    assert code == 2 and "nope" in _strict(out)["error"]["message"]
    if command == "regress save":
        point = json.loads((tmp_path / "b.json").read_text())["points"][0]
        assert point["roles"] == {"speed": "VT"} and point["id"].endswith("/roles=speed:VT")
        assert point["parameters"] == {"mass": 85.0}


@pytest.mark.parametrize(
    "argv",
    [
        ["trim", "navion", "--condition", "level", "--bogus", "1"],
        ["simulate", "navion", "--t-final", "x"],
        ["regress", "save"],
        ["regress", "check", "a.json", "--nope"],
        ["sweep", "navion", "--condition", "level", "--grid", "speed=1", "--output", "x.json", "--jobs", "0"],
    ],
)
def test_usage_errors_show_the_subcommands_usage(capsys, argv):
    code, out, err = run(capsys, *argv)
    name = " ".join(a for a in argv[:2] if a in ("trim", "simulate", "regress", "save", "check", "sweep"))
    assert code == 2 and out == "" and err.startswith(f"usage: flightsym {name} ")
    error = one_error(capsys, *argv, code=2)
    assert error["type"] in ("UsageError", "BadArguments")


def test_a_reader_that_closes_stdout_ends_the_command_quietly():
    """``flightsym ... | head``: the write fails with EPIPE; status 1, nothing on stderr (no traceback)."""
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone before the first byte
    proc = subprocess.run(
        [sys.executable, "-m", "flightsym", "models", "--json"],
        stdout=write_end,
        stderr=subprocess.PIPE,
        text=True,
        timeout=300,
        env=dict(os.environ, PYTHONPATH=str(ROOT)),
    )
    os.close(write_end)
    assert proc.returncode == 1 and proc.stderr == ""
