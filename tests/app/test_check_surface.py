"""The REST and studio checks on a scenario's source surface (issue 16), as ``legstudio check
--surface auto``: one function finds the file (``sim.check.load_surface``); the REST check
looks it up by name and SHA-256 among the files posted to ``POST /terrain`` and the bundled
examples, and the check document's ``surface`` says what the terrain was."""

from __future__ import annotations

import base64
import copy
import hashlib
import io
import time
from types import SimpleNamespace

import numpy as np
import pytest
from fastapi.testclient import TestClient

import robots
from app.jobs import CheckRequest, JobRunner
from app.server import SurfaceFiles, create_app
from planner.plan import Plan
from planner.scenario import Scenario, TerrainRef
from sim.check import load_surface
from terrains.convert import scenario_from_surface
from terrains.data import DATA_DIR, EXAMPLES, path

STAIRS = EXAMPLES["stairs_landing"]
SHA = hashlib.sha256(path("stairs_landing").read_bytes()).hexdigest()


def ref(file: str, sha256: str | None = SHA) -> SimpleNamespace:
    """What load_surface reads of a plan: its scenario's terrain reference."""
    t = TerrainRef(file=file, kind="heightmap", resolution=STAIRS["resolution"],
                   origin=list(STAIRS["origin"]), sha256=sha256)  # fmt: skip
    return SimpleNamespace(scenario=SimpleNamespace(terrain=t))


def test_by_name_looks_up_only_the_files_own_name(tmp_path):
    hm, note = load_surface(ref("some/where/else/stairs_landing.npy"), DATA_DIR, by_name=True)
    assert hm is not None and note == "heightmap stairs_landing.npy"  # no server path shown
    assert hm.shape == np.load(path("stairs_landing")).shape
    # an absolute path or a way out of the folders is not followed: only the name is
    (tmp_path / "sub").mkdir()
    for file in (str(path("stairs_landing")), "../stairs_landing.npy"):
        hm, note = load_surface(ref(file), tmp_path / "sub", by_name=True)
        assert hm is None and note == f"regions: the terrain file {file!r} was not found"
    # without by_name (the command line) the same absolute path is read
    hm, note = load_surface(ref(str(path("stairs_landing"))), tmp_path / "sub")
    assert hm is not None and note == f"heightmap {path('stairs_landing')}"


@pytest.mark.parametrize("file", ["x" * 300 + ".npy", "a\x00b.npy", ".", "/", "\\"])
def test_names_the_file_system_refuses_are_not_found(tmp_path, file):
    for by_name in (True, False):
        hm, note = load_surface(ref(file), tmp_path, by_name=by_name)
        assert hm is None and note == f"regions: the terrain file {file!r} was not found"


def test_a_file_of_that_name_with_other_bytes_is_not_the_surface(tmp_path):
    np.save(tmp_path / "stairs_landing.npy", np.zeros((10, 10), np.float32))
    hm, note = load_surface(ref("stairs_landing.npy"), tmp_path, DATA_DIR, by_name=True)
    assert hm is None
    assert note == "regions: stairs_landing.npy is not the surface the regions were made from " \
        "(sha256)"  # fmt: skip


def test_surface_files_keep_posted_files_by_digest_and_drop_the_oldest(tmp_path):
    files = SurfaceFiles([tmp_path], keep=2)
    blobs = [np.full((4, 4), k, np.float32).tobytes() for k in range(3)]
    for k, b in enumerate(blobs):
        files.add(f"upload/{k}.npy", b)
    plans = [ref(f"{k}.npy", hashlib.sha256(b).hexdigest()) for k, b in enumerate(blobs)]
    reqs = [files.request(p) for p in plans]
    assert all(r.by_name and r.surface_folders[-1] == str(tmp_path) for r in reqs)
    kept = [any((f"{k}.npy" in str(p)) for p in _files(r)) for k, r in enumerate(reqs)]
    assert kept == [False, True, True]  # at most 2 kept, the oldest dropped
    files.add("a\x00b.npy", b"x")  # a name the file system refuses: not kept, no error
    assert files.request(ref("x.npy", None)).surface_folders == (str(tmp_path),)


def _files(req: CheckRequest):
    from pathlib import Path

    return [p for f in req.surface_folders for p in Path(f).glob("*")]


# ------------------------------------------------------------------ REST


def standing_plan(scenario: dict) -> dict:
    """A consistent plan that stands still at the scenario's start for 0.1 s (the check runs
    it in a few seconds): the nominal stance, a two-knot motion and ZMP baseline."""
    robot = robots.load(scenario["robot"])
    x, y = scenario["start"]["xy"]
    feet = [(leg.name, [x + leg.nominal_foot_B[0], y + leg.nominal_foot_B[1], 0.0])
            for leg in robot.legs]  # fmt: skip
    legs = [name for name, _ in feet]
    t = [0.0, 0.1]
    com = [[x, y, robot.nominal_height]] * 2
    zero = [[0.0, 0.0, 0.0]] * 2
    weight = [0.0, 0.0, 9.81 * robot.mass / len(feet)]
    stance = [{"leg": leg, "position": p, "normal": [0.0, 0.0, 1.0], "mu": 1.0, "force": weight}
              for leg, p in feet]  # fmt: skip
    return {
        "format": "legstudio.plan/1", "status": "optimal", "robot": scenario["robot"],
        "legs": legs, "scenario": copy.deepcopy(scenario),
        "footsteps": [{"leg": leg, "position": p, "yaw": 0.0, "region": 0, "phase": 0}
                      for leg, p in feet],
        "motion": {"mass": robot.mass, "t": t, "com": com, "com_velocity": zero,
                   "com_acceleration": zero, "angular_momentum": zero, "cwc_margin": [0, 0],
                   "contacts": [stance, stance]},
        "zmp": {"t": t, "com": com, "com_acceleration": zero, "zmp": com,
                "cwc_margin": [0, 0]},
    }  # fmt: skip


@pytest.fixture(scope="module")
def stairs_scenario() -> dict:
    """The bundled stairs as a LittleDog scenario (``legstudio terrain``), its terrain file
    named as a client would (no folders)."""
    conv = scenario_from_surface(path("stairs_landing"), robot="littledog", start=STAIRS["start"],
                                 goal=STAIRS["goal"], resolution=STAIRS["resolution"],
                                 origin=STAIRS["origin"])  # fmt: skip
    doc = conv.document
    doc["terrain"]["file"] = "stairs_landing.npy"
    return doc


@pytest.fixture(scope="module")
def client():
    runner = JobRunner(max_workers=1)
    with TestClient(create_app(runner, max_job_s=120.0), raise_server_exceptions=False) as c:
        yield c
    runner.shutdown()


@pytest.mark.slow
def test_rest_check_runs_on_the_bundled_surface_and_says_so(client, stairs_scenario):
    plan = standing_plan(stairs_scenario)
    r = client.post("/check", json=plan)
    assert r.status_code == 200, r.text
    assert r.json()["surface"] == "heightmap stairs_landing.npy"
    assert not r.json()["fell"], r.json()["reason"]
    # a file the server does not have: on the prisms, and the document says why
    other = copy.deepcopy(plan)
    other["scenario"]["terrain"].update(file="mine.npy", sha256="0" * 64)
    r = client.post("/check", json=other)
    assert r.status_code == 200, r.text
    assert r.json()["surface"] == "regions: the terrain file 'mine.npy' was not found"
    other["scenario"]["terrain"]["file"] = "x" * 300 + ".npy"  # too long for the file system
    r = client.post("/check", json=other)
    assert r.status_code == 200 and r.json()["surface"].startswith("regions: "), r.text
    # a plan without a terrain reference: the prisms, as before
    del other["scenario"]["terrain"]
    assert client.post("/check", json=other).json()["surface"] == "regions"


@pytest.mark.slow
def test_rest_check_runs_on_a_file_posted_to_terrain(client, stairs_scenario):
    """``POST /terrain`` with the client's own file (the stairs 1 cm higher everywhere, so not
    a bundled file), then ``POST /check`` of a plan on its scenario: on that file."""
    H = np.load(path("stairs_landing")) + np.float32(0.01)
    buf = io.BytesIO()
    np.save(buf, H)
    body = {"filename": "C:\\scans\\mine.npy", "data": base64.b64encode(buf.getvalue()).decode(),
            "robot": "littledog", "start": {"xy": list(STAIRS["start"][:2]), "yaw": 0.0},
            "goal": {"xy": list(STAIRS["goal"][:2]), "yaw": 0.0},
            "resolution": STAIRS["resolution"], "origin": list(STAIRS["origin"])}  # fmt: skip
    r = client.post("/terrain", json=body)
    assert r.status_code == 200, r.text
    scenario = r.json()
    assert scenario["terrain"]["sha256"] == hashlib.sha256(buf.getvalue()).hexdigest()
    r = client.post("/jobs", json={"kind": "check", "document": standing_plan(scenario)})
    assert r.status_code == 202, r.text
    url = f"/jobs/{r.json()['id']}"
    end = time.monotonic() + 120
    while client.get(url).json()["state"] in ("queued", "running") and time.monotonic() < end:
        time.sleep(0.2)
    r = client.get(f"{url}/result")
    assert r.status_code == 200, r.text
    assert r.json()["surface"] == "heightmap mine.npy"


def test_bad_check_requests_still_name_the_field(client, stairs_scenario):
    plan = standing_plan(stairs_scenario)
    plan["scenario"]["terrain"]["sha256"] = "not hex"
    r = client.post("/check", json=plan)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["field"] == "scenario.terrain.sha256"
    r = client.post("/jobs", json={"kind": "check", "document": dict(plan, legs=["LF"])})
    assert r.status_code == 422, r.text
    # a leg in contact at no knot (was a 500: the check's reference has no stance to follow)
    plan = standing_plan(stairs_scenario)
    plan["motion"]["contacts"] = [[], []]
    r = client.post("/check", json=plan)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["field"] == "motion.contacts"


def test_a_check_request_is_validated_like_a_plan(stairs_scenario):
    """The runner takes a CheckRequest as it takes a plan: validated once (a ScenarioError
    naming the field), the worker given the model."""
    from planner.errors import ScenarioError

    runner = JobRunner(max_workers=1)
    try:
        bad = standing_plan(stairs_scenario)
        bad["footsteps"][0]["region"] = 99
        with pytest.raises(ScenarioError) as e:
            runner.submit("check", CheckRequest(bad, (str(DATA_DIR),)))
        assert e.value.field == "footsteps[0].region"
        payload = runner._validate("check", CheckRequest(standing_plan(stairs_scenario)))
        assert isinstance(payload, CheckRequest) and isinstance(payload.plan, Plan)
    finally:
        runner.shutdown()


# ------------------------------------------------------------------ studio


@pytest.fixture
def studio():
    import viser

    from app.studio import Studio
    from tests.app.studio_fixtures import FakeRunner
    from tests.app.test_studio import free_port

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    st = Studio(server, FakeRunner(), "flat-littledog")
    yield st
    st.close()
    server.stop()


def test_studio_check_of_an_uploaded_terrain_reads_its_bytes(studio):
    from tests.app.test_studio import wait_for
    from tests.app.test_studio_terrain import upload_stones

    assert studio.request_plan() is not None  # a built-in scenario: the plan document as is
    assert wait_for(lambda: studio.plan is not None)
    studio.request_check()
    assert wait_for(lambda: studio.job_id is None)
    assert isinstance(studio.runner.payloads[-1], dict)
    assert upload_stones(studio)
    assert studio.request_plan() is not None
    assert wait_for(lambda: studio.plan is not None and "terrain" in studio.plan["scenario"])
    assert wait_for(lambda: studio.job_id is None)
    assert studio.request_check() is not None
    req = studio.runner.payloads[-1]
    assert isinstance(req, CheckRequest) and not req.by_name
    plan = Plan.model_validate(req.plan)
    hm, note = load_surface(plan, *req.surface_folders)  # what the check job runs
    assert hm is not None and note.startswith("heightmap ") and note.endswith("stones_course.npy")
    assert hm.shape == np.load(path("stones_course")).shape
    assert wait_for(lambda: studio.job_id is None)


def test_the_studio_says_what_a_check_ran_on():
    from app.studio.jobs import surface_label

    assert surface_label("heightmap /tmp/x/stones_course.npy") == (
        "the source heightmap stones_course.npy"
    )
    assert surface_label("mesh room.stl") == "the source mesh room.stl"
    assert surface_label("regions") == "the regions' prisms"
    assert surface_label("regions: the terrain file 'a.npy' was not found") == (
        "the regions' prisms (the terrain file 'a.npy' was not found)"
    )


def test_serve_takes_terrain_folders(monkeypatch, tmp_path):
    import app.server
    from app.cli import main

    got = {}
    monkeypatch.setattr(app.server, "run_server", lambda **kw: got.update(kw))
    assert main(["serve", "--terrain-dir", str(tmp_path), "--terrain-dir", "scans"]) == 0
    assert got["terrain_dirs"] == [str(tmp_path), "scans"]
    files = SurfaceFiles([DATA_DIR, *got["terrain_dirs"]])
    assert files.request(ref("x.npy")).surface_folders[-2:] == (str(tmp_path), "scans")


# ------------------------------------------------------------------ sweeps


def test_a_sweep_of_a_terrain_scenario_checks_on_its_surface(stairs_scenario, tmp_path):
    """A scenario file entry's ``terrain.file`` (relative to the scenario file) is made
    absolute by expand, so each case's check (app/sweep/engine.py) finds the surface."""
    import json
    import shutil

    from app.sweep.spec import expand, parse_sweep

    (tmp_path / "course").mkdir()
    shutil.copy(path("stairs_landing"), tmp_path / "course" / "stairs_landing.npy")
    (tmp_path / "course" / "stairs.json").write_text(json.dumps(stairs_scenario))
    doc = {"format": "legstudio.sweep/1", "name": "t", "seed": 1, "robots": ["littledog"],
           "scenarios": [{"scenario": "course/stairs.json", "count": 2}]}  # fmt: skip
    cases = expand(parse_sweep(doc), tmp_path)
    assert len(cases) == 2
    for case in cases:
        file = case.scenario["terrain"]["file"]
        assert file == str((tmp_path / "course" / "stairs_landing.npy").resolve())
        hm, note = load_surface(SimpleNamespace(scenario=Scenario.model_validate(case.scenario)))
        assert hm is not None and note == f"heightmap {file}"
