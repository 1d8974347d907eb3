"""The command line: --help, --version, models, info, demo; exit codes; JSON is one object."""

import json
import subprocess
import sys

import pytest

import flightsym
from flightsym.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_version_and_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert flightsym.__version__ in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    assert "examples:" in capsys.readouterr().out


def test_models_and_info_json(capsys):
    code, out, _ = run(capsys, "models", "--json")
    assert code == 0
    names = [m["name"] for m in json.loads(out)["models"]]
    assert "rigid_body" in names
    code, out, _ = run(capsys, "info", "rigid_body", "--json")
    assert code == 0
    info = json.loads(out)
    assert info["states"][0]["name"] == "x" and info["states"][0]["unit"] == "m"


def test_bad_arguments_exit_2(capsys):
    code, _, err = run(capsys, "info", "no_such_model")
    assert code == 2 and "no_such_model" in err
    with pytest.raises(SystemExit) as exc:
        main(["info"])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["no-such-command"])
    assert exc.value.code == 2


def test_console_script_demo_runs():
    proc = subprocess.run(
        [sys.executable, "-m", "flightsym", "demo", "--json"], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    json.loads(proc.stdout)


def test_every_subcommand_help_has_an_example(capsys):
    from flightsym.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, p in sub.choices.items():
        text = p.format_help()
        assert "example" in text and f"flightsym {name}" in text, name
