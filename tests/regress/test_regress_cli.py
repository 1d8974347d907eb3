"""``flightsym regress save|check``: files, appending, updating, exit codes 0/1/2, the table and --json."""

import json
import shutil
from pathlib import Path

import pytest

from flightsym.cli import main

NAVION = Path(__file__).parent / "baselines" / "navion_level.json"
SAVE_NAVION = ["navion", "--condition", "level", "--set", "speed=176"]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture
def copy_(tmp_path):
    dst = tmp_path / "navion.json"
    shutil.copy(NAVION, dst)
    return dst


def test_save_creates_appends_and_replaces(tmp_path, capsys):
    f = tmp_path / "b.json"
    code, out, _ = run(
        capsys,
        "regress",
        "save",
        f,
        *SAVE_NAVION,
        "--quantities",
        "derivatives,eigenvalues",
        "--rtol",
        "derivatives=1e-5",
        "--atol",
        "derivatives[M_q]=0.01",
    )
    assert code == 0 and "saved point navion/level/speed=176" in out
    p = json.loads(f.read_text())["points"][0]
    assert set(p["quantities"]) == {"derivatives", "eigenvalues"}
    assert p["tolerances"] == {"derivatives": {"rtol": 1e-5}, "derivatives[M_q]": {"atol": 0.01}}
    code, out, _ = run(
        capsys, "regress", "save", f, "navion", "--condition", "level", "--set", "speed=200", "--json"
    )
    assert code == 0 and json.loads(out)["points"] == ["navion/level/speed=176", "navion/level/speed=200"]
    code, _, _ = run(capsys, "regress", "save", f, *SAVE_NAVION, "--quantities", "A")  # same id: replaced
    data = json.loads(f.read_text())
    assert [q for q in data["points"][0]["quantities"]] == ["A"] and len(data["points"]) == 2
    assert data["points"][0]["tolerances"]["derivatives"] == {"rtol": 1e-5}  # kept on replacement
    code, out, _ = run(capsys, "regress", "check", f)
    assert code == 0 and "result: PASS" in out


def test_check_passes_on_checked_in_baseline_and_prints_the_table(copy_, capsys):
    code, out, err = run(capsys, "regress", "check", copy_)
    assert code == 0, err
    for word in ("quantity", "old", "new", "difference", "verdict", "derivatives", "eigenvalues", "modes"):
        assert word in out
    code, out, _ = run(capsys, "regress", "check", copy_, "--all")
    assert "derivatives[M_q]" in out and "A[VT,VT]" in out


def test_drift_exits_1_and_names_the_entry(copy_, capsys):
    data = json.loads(copy_.read_text())
    data["points"][0]["quantities"]["derivatives"]["values"]["M_q"] *= 1.01
    copy_.write_text(json.dumps(data))
    code, out, _ = run(capsys, "regress", "check", copy_)
    assert code == 1
    assert "derivatives[M_q]" in out and "DRIFT" in out and "unchanged model hash" in out
    code, out, _ = run(capsys, "regress", "check", copy_, "--json")
    obj = json.loads(out)
    assert code == 1 and obj["success"] is False
    failed = obj["points"][0]["quantities"]["derivatives"]["details"]
    assert [e["label"] for e in failed] == ["derivatives[M_q]"] and failed[0]["verdict"] == "DRIFT"
    # accepting the change deliberately: re-save every stored point
    code, out, _ = run(capsys, "regress", "save", copy_)
    assert code == 0 and run(capsys, "regress", "check", copy_)[0] == 0


def test_changed_hash_with_same_numbers_is_a_warning(copy_, capsys):
    data = json.loads(copy_.read_text())
    data["points"][0]["model_hash"] = "sha256:" + "1" * 64
    copy_.write_text(json.dumps(data))
    code, out, err = run(capsys, "regress", "check", copy_)
    assert code == 0 and "MODEL HASH CHANGED" in out and "warning" in err
    code, out, _ = run(capsys, "regress", "check", copy_, "--json")
    obj = json.loads(out)
    assert code == 0 and obj["points"][0]["hash_changed"] is True and obj["warnings"]
    assert run(capsys, "regress", "check", copy_, "--strict-hash")[0] == 1


@pytest.mark.parametrize(
    "argv",
    [
        ["regress"],
        ["regress", "check", "missing.json"],
        ["regress", "save", "{dir}/b.json", "navion"],
        ["regress", "save", "{dir}/b.json", "--condition", "level"],
        ["regress", "save", "{dir}/b.json", *SAVE_NAVION, "--quantities", "derivatives,X"],
        ["regress", "save", "{dir}/b.json", *SAVE_NAVION, "--rtol", "nope=1"],
        ["regress", "save", "{dir}/b.json", *SAVE_NAVION, "--atol", "A=-1"],
        ["regress", "save", "{dir}/b.json", *SAVE_NAVION, "--param", "no_such=1"],
        ["regress", "save", "{dir}/b.json", "navion", "--condition", "hover"],
        ["regress", "save", "{dir}/b.json", "no_such_model", "--condition", "level"],
        ["regress", "save", "{dir}/b.json"],
        ["regress", "save", "{dir}/nodir/b.json", *SAVE_NAVION],
        ["regress", "check", "{dir}/bad.json"],
    ],
)
def test_bad_arguments_exit_2(tmp_path, capsys, argv):
    (tmp_path / "bad.json").write_text('{"format": "nope"}')
    argv = [a.format(dir=tmp_path) for a in argv]
    code, out, err = run(capsys, *argv)
    assert code == 2 and err and out == ""
    assert not (tmp_path / "b.json").exists()


def test_failed_trim_exits_1_and_writes_nothing(tmp_path, capsys):
    f = tmp_path / "b.json"
    # 80 ft/s is far below the F-16's level-flight speed range: the trim saturates and fails
    code, out, err = run(
        capsys,
        "regress",
        "save",
        f,
        "f16",
        "--condition",
        "level",
        "--set",
        "speed=80",
        "--set",
        "altitude=0",
        "--json",
    )
    assert code == 1 and not f.exists() and "trim" in err
    assert json.loads(out)["success"] is False
