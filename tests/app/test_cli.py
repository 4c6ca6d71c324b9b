"""The command line: documents written with exit 0; invalid input → non-zero, one line on stderr."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from app.cli import main
from app.io import SCHEMA_DIR, load_plan
from terrains import scenarios

ROOT = Path(__file__).resolve().parents[2]


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    lines = [line for line in err.splitlines() if not line.startswith("[")]  # progress lines
    assert len(lines) == 1, err
    return lines[0]


def _scenario_file(tmp_path: Path, doc: dict | str, name: str = "s.json") -> Path:
    p = tmp_path / name
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return p


def test_plan_unknown_file(tmp_path, capsys):
    rc = main(["plan", str(tmp_path / "missing.json"), "-o", str(tmp_path / "p.json")])
    assert rc != 0
    line = _one_line_error(capsys)
    assert line.startswith("legstudio plan: scenario:") and "missing.json" in line
    assert not (tmp_path / "p.json").exists()


def test_plan_invalid_json(tmp_path, capsys):
    path = _scenario_file(tmp_path, '{"robot": "littledog", ')
    rc = main(["plan", str(path), "-o", str(tmp_path / "p.json")])
    assert rc != 0
    assert "JSON" in _one_line_error(capsys)
    assert not (tmp_path / "p.json").exists()


@pytest.mark.parametrize(
    "patch, field",
    [
        ({"robot": "spot"}, "robot"),
        ({"friction": True}, "friction"),
        ({"max_footsteps": 0}, "max_footsteps"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_plan_invalid_scenario_names_the_field(tmp_path, capsys, patch, field):
    path = _scenario_file(tmp_path, {**scenarios.load("flat-littledog"), **patch})
    rc = main(["plan", str(path), "-o", str(tmp_path / "p.json")])
    assert rc != 0
    assert _one_line_error(capsys).startswith(f"legstudio plan: {field}:")
    assert not (tmp_path / "p.json").exists()


def test_check_invalid_plan(tmp_path, capsys):
    bad = _scenario_file(tmp_path, {"format": "legstudio.plan/1", "status": "great"}, "p.json")
    rc = main(["check", str(bad), "-o", str(tmp_path / "c.json")])
    assert rc != 0
    line = _one_line_error(capsys)
    assert line.startswith("legstudio check:")
    assert not (tmp_path / "c.json").exists()
    rc = main(["check", str(tmp_path / "nope.json")])
    assert rc != 0
    assert "nope.json" in _one_line_error(capsys)


def test_scenarios_lists_the_builtins(capsys):
    assert main(["scenarios"]) == 0
    assert capsys.readouterr().out.split() == scenarios.names()


def test_schemas_are_current(tmp_path, capsys):
    assert main(["schemas", "--dir", str(tmp_path)]) == 0
    for p in sorted(tmp_path.iterdir()):
        assert p.read_text() == (SCHEMA_DIR / p.name).read_text(), p.name


def test_bad_arguments_exit_non_zero(capsys):
    with pytest.raises(SystemExit) as e:
        main(["serve", "--workers", "0"])
    assert e.value.code != 0
    assert "workers" in capsys.readouterr().err


def test_plan_writes_a_document_and_exits_0(tmp_path, capsys):
    out = tmp_path / "flat.plan.json"
    assert main(["plan", "flat-littledog", "-o", str(out), "-q"]) == 0
    plan = load_plan(out)
    assert plan.scenario.name == "flat-littledog"
    assert plan.legs == ["LF", "RF", "LH", "RH"]
    assert str(out) in capsys.readouterr().out


def test_plan_short_of_the_goal_still_writes_a_document(tmp_path):
    doc = scenarios.load("flat-littledog")
    doc["goal"] = {"xy": [2.8, 0.0], "yaw": 0.0}  # on the ground, far beyond 4 footsteps
    doc["max_footsteps"] = 4
    path = _scenario_file(tmp_path, doc)
    out = tmp_path / "far.plan.json"
    assert main(["plan", str(path), "-o", str(out), "-q", "--no-motion"]) == 0
    plan = load_plan(out)
    # 2.8 m at <= 0.387 m per step (LittleDog's stance reach): RH needs 8 own steps, the
    # 32nd step of the plan order
    assert plan.status == "infeasible" and plan.footsteps == []
    assert plan.message == (
        "footsteps: max_footsteps = 4 is too small to reach the goal: at least 32 steps are "
        "needed (leg 3 must move 2.800 m and one step moves a foot at most 0.387 m (reach), so "
        "it needs >= 8 own steps)"
    )


@pytest.mark.slow
def test_check_writes_a_document_and_exits_0(tmp_path, capsys):
    plan_path = tmp_path / "flat.plan.json"
    assert main(["plan", "flat-littledog", "-o", str(plan_path), "-q"]) == 0
    out = tmp_path / "flat.check.json"
    assert main(["check", str(plan_path), "-o", str(out)]) == 0
    check = json.loads(out.read_text())
    assert check["format"] == "legstudio.check/1"
    # the planned flat walk passes in physics (tests/sim/test_sim_scenarios.py measures it)
    assert check["ok"] is True and check["fell"] is False
    # the ZMP baseline and pushed starts from the command line
    assert main(["check", str(plan_path), "-o", str(out), "--motion", "zmp", "--trials", "2"]) == 0
    assert json.loads(out.read_text())["motion"] == "zmp"
    assert "pushed starts pass" in capsys.readouterr().out
    # the stance force QP instead of the default law
    assert main(["check", str(plan_path), "-o", str(out), "--stance", "qp"]) == 0
    doc = json.loads(out.read_text())
    assert doc["settings"]["stance_control"] == "qp" and doc["stance_ticks"].get("qp", 0) > 0


def test_check_rejects_a_bad_push(capsys):
    with pytest.raises(SystemExit) as e:
        main(["check", "x.plan.json", "--push", "-1"])
    assert e.value.code != 0
    assert "--push" in capsys.readouterr().err


def test_serve_answers_and_stops_on_sigint(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen(
        [sys.executable, "-m", "app.cli", "serve", "--port", str(port), "--workers", "1"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    try:
        end = time.monotonic() + 60
        body = None
        while time.monotonic() < end:
            try:
                body = httpx.get(f"http://127.0.0.1:{port}/health", timeout=2).json()
                break
            except httpx.TransportError:
                assert proc.poll() is None, proc.stdout.read().decode()
                time.sleep(0.2)
        assert body is not None and body["status"] == "ok"
        assert body["jobs"]["workers"] == 1
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            raise
    assert proc.returncode == 0, proc.stdout.read().decode()
