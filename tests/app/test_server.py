"""The REST API against the live app: documents in and out, field-named 4xx for bad input,
jobs and cancel, a real uvicorn on a free port, schemathesis over the OpenAPI schema."""

from __future__ import annotations

import copy
import json
import math
import platform
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import numpy as np
import pytest
import schemathesis
import schemathesis.transport.asgi  # noqa: F401
import schemathesis.transport.requests  # noqa: F401
import schemathesis.transport.wsgi  # noqa: F401
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings
from schemathesis.checks import (
    content_type_conformance,
    not_a_server_error,
    response_schema_conformance,
    status_code_conformance,
)

import robots
from app.io import parse_scenario
from app.jobs import JobRunner, check_available
from app.server import MAX_BODY_BYTES, create_app, start_server_thread
from terrains import scenarios

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def runner():
    r = JobRunner(max_workers=2)
    yield r
    r.shutdown()


@pytest.fixture(scope="module")
def client(runner):
    with TestClient(create_app(runner, max_job_s=120.0), raise_server_exceptions=False) as c:
        yield c


def flat() -> dict:
    return copy.deepcopy(scenarios.load("flat-littledog"))


def _fields(response: httpx.Response) -> list[str]:
    body = response.json()
    assert isinstance(body["detail"], list), body
    for err in body["detail"]:
        assert set(err) >= {"loc", "field", "msg", "type"}, err
    return [e["field"] for e in body["detail"]]


# ------------------------------------------------------------------ read-only endpoints


def test_health(client):
    r = client.get("/health")
    assert r.status_code == 200
    body = r.json()
    assert body["status"] == "ok"
    assert body["check_available"] == check_available()
    assert body["jobs"]["workers"] == 2


def test_scenarios_are_the_builtin_files(client):
    r = client.get("/scenarios")
    assert r.status_code == 200
    listed = r.json()
    assert [s["name"] for s in listed] == scenarios.names()
    stones = next(s for s in listed if s["name"] == "stepping_stones-littledog")
    assert stones["regions"] == 13 and stones["robot"] == "littledog"
    doc = client.get("/scenarios/stepping_stones-littledog").json()
    file_doc = scenarios.load("stepping_stones-littledog")
    assert parse_scenario(doc) == parse_scenario(file_doc)  # the same document, defaults filled
    assert doc["goal"] == file_doc["goal"]
    r = client.get("/scenarios/moon-littledog")
    assert r.status_code == 404 and "flat-littledog" in r.json()["detail"]


def test_robots_match_the_models(client):
    listed = {r["id"]: r for r in client.get("/robots").json()}
    assert set(listed) == set(robots.available())
    for rid, info in listed.items():
        if not info["available"]:
            assert info["error"]
            continue
        model = robots.load(rid)
        assert info["legs"] == list(model.leg_names)
        assert info["mass"] == pytest.approx(model.mass)
    if listed["littledog"]["available"]:
        assert listed["littledog"]["legs"] == ["LF", "RF", "LH", "RH"]
    if listed["hexapod"]["available"]:
        assert listed["hexapod"]["legs"] == ["L1", "R1", "L2", "R2", "L3", "R3"]


def test_openapi_bodies_are_the_documents(client):
    spec = client.get("/openapi.json").json()
    plan_op = spec["paths"]["/plan"]["post"]
    ref = plan_op["requestBody"]["content"]["application/json"]["schema"]["$ref"]
    assert ref.endswith("/Scenario")
    assert plan_op["responses"]["200"]["content"]["application/json"]["schema"]["$ref"].endswith(
        "/Plan"
    )
    scenario = spec["components"]["schemas"]["Scenario"]
    assert scenario["additionalProperties"] is False
    assert scenario["properties"]["regions"]["maxItems"] == 200
    assert "/jobs/{job_id}" in spec["paths"]
    assert set(spec["paths"]["/jobs/{job_id}"]) == {"get", "delete"}


# ------------------------------------------------------------ bad input → 4xx naming the field


def _with(path: list, value) -> dict:
    doc = flat()
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return doc


@pytest.mark.parametrize(
    "doc, field",
    [
        (_with(["friction"], True), "friction"),  # a boolean is not a number
        (_with(["friction"], "0.5"), "friction"),  # nor is a string
        (_with(["max_footsteps"], 2.5), "max_footsteps"),
        (_with(["max_footsteps"], 10_000), "max_footsteps"),  # bounded horizon
        (_with(["regions", 0, "vertices", 1, 2], False), "regions[0].vertices[1][2]"),
        (_with(["regions", 0, "mu"], -0.1), "regions[0].mu"),
        (_with(["start", "xy"], [0.0]), "start.xy"),
        (_with(["goal", "heading"], 0.0), "goal.heading"),  # unknown nested field
        (_with(["colour"], "red"), "colour"),  # unknown top-level field
        (_with(["solver"], {"time_limit_s": -1}), "solver.time_limit_s"),
        (_with(["robot"], "spot"), "robot"),
        (_with(["format"], "legstudio.scenario/9"), "format"),
        (_with(["regions"], []), "regions"),
        (_with(["regions"], flat()["regions"] * 201), "regions"),  # bounded region count
        (
            _with(["regions", 0, "vertices"], [[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0]]),
            "regions[0]",
        ),  # clockwise
        # valid documents the planner refuses before solving (were 500s): checked at submit
        (_with(["start", "xy"], [50.0, 50.0]), "start"),  # a start off every region
        (_with(["goal", "xy"], [-40.0, 3.0]), "goal"),  # a goal off every region
        (_with(["solver"], {"name": "gurobi"}), "solver.name"),  # not installed here
    ],
)
def test_invalid_scenarios_get_422_naming_the_field(client, runner, doc, field):
    jobs_before = {j.id for j in runner.list()}
    r = client.post("/plan", json=doc)
    assert r.status_code == 422, r.text
    assert field in _fields(r)
    loc = next(e["loc"] for e in r.json()["detail"] if e["field"] == field)
    assert loc[0] == "body"
    r = client.post("/jobs", json={"kind": "plan", "document": doc})
    assert r.status_code == 422, r.text
    assert f"document.{field}" in _fields(r)
    assert {j.id for j in runner.list()} <= jobs_before  # refused before any job was made


def test_a_scenario_error_in_the_worker_is_a_422_too(client, monkeypatch):
    """Past the submit-time checks (switched off here), the planner's own ScenarioError in the
    worker process still answers 422 naming the field, not 500."""
    import app.jobs

    monkeypatch.setattr(app.jobs, "preflight_plan", lambda scenario: None)
    r = client.post("/plan", json=_with(["start", "xy"], [50.0, 50.0]))
    assert r.status_code == 422, r.text
    assert _fields(r) == ["start"]
    assert "off every region" in r.json()["detail"][0]["msg"]


@pytest.mark.skipif(not check_available(), reason="the MuJoCo check is not in this build")
def test_a_plan_whose_robot_is_not_its_scenarios_gets_422(client):
    plan = {"format": "legstudio.plan/1", "status": "optimal", "robot": "go2",
            "legs": ["LF", "RF", "LH", "RH"], "scenario": flat()}  # fmt: skip
    r = client.post("/check", json=plan)
    assert r.status_code == 422, r.text
    assert _fields(r) == ["robot"]
    plan["robot"] = "littledog"
    plan["legs"] = ["L1", "R1", "L2", "R2", "L3", "R3"]
    r = client.post("/check", json=plan)
    assert r.status_code == 422 and _fields(r) == ["legs"], r.text


@pytest.mark.parametrize(
    "raw",
    [
        b"{",
        b'{"robot": "littledog",}',
        b"[" * 50_000 + b"]" * 50_000,  # deeper than the parser's recursion limit
        b'{"friction": ' + b"9" * 5000 + b"}",  # integer over the digit limit
        b"\xff\xfe not utf-8",
    ],
)
def test_malformed_json_gets_422(client, raw):
    r = client.post("/plan", content=raw, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    assert _fields(r) == ["(body)"]


def test_nan_and_infinity_are_refused_naming_the_field(client):
    text = json.dumps(flat()).replace('"friction": 1.0', '"friction": NaN')
    assert "NaN" in text
    r = client.post("/plan", content=text, headers={"content-type": "application/json"})
    assert r.status_code == 422 and "friction" in _fields(r)
    doc = flat()
    doc["goal"]["xy"] = [1e400, 0.0]  # json.dumps writes Infinity
    r = client.post("/plan", content=json.dumps(doc), headers={"content-type": "application/json"})
    assert r.status_code == 422 and "goal.xy[0]" in _fields(r)


def test_wrong_top_level_types(client):
    for body in ([], "scenario", 3, True, None):
        r = client.post("/plan", json=body)
        assert r.status_code == 422, (body, r.text)
    r = client.post("/jobs", json={"kind": "dance", "document": flat()})
    assert r.status_code == 422 and "kind" in _fields(r)
    r = client.post("/jobs", json={"kind": "plan", "document": flat(), "priority": 1})
    assert r.status_code == 422 and "priority" in _fields(r)
    r = client.post("/jobs", json={"kind": "plan", "document": flat(), "time_limit_s": True})
    assert r.status_code == 422 and "time_limit_s" in _fields(r)


def test_huge_body_gets_413(client):
    pad = " " * (MAX_BODY_BYTES + 1)
    r = client.post("/plan", content=pad.encode(), headers={"content-type": "application/json"})
    assert r.status_code == 413
    assert "larger than" in r.json()["detail"]

    def chunks():  # no Content-Length: counted as it streams
        for _ in range(3):
            yield b" " * (MAX_BODY_BYTES // 2)

    r = client.post("/plan", content=chunks(), headers={"content-type": "application/json"})
    assert r.status_code == 413


def test_non_json_body_gets_415(client):
    r = client.post("/plan", content=json.dumps(flat()), headers={"content-type": "text/plain"})
    assert r.status_code == 415


def test_invalid_plan_document_for_check_names_the_field(client):
    r = client.post("/check", json={"format": "legstudio.plan/1", "status": "great"})
    assert r.status_code == 422
    fields = _fields(r)
    assert "status" in fields and "robot" in fields


@pytest.mark.slow
def test_plan_then_check_over_http(client):
    r = client.post("/plan", json=flat())
    assert r.status_code == 200, r.text
    plan = r.json()
    assert plan["motion"] is not None, plan["message"]
    r = client.post("/check", json=plan)
    assert r.status_code == 200, r.text
    check = r.json()
    assert check["format"] == "legstudio.check/1"
    # the built-in flat walk passes the check (docs/check.md: slip 13 %, foothold 18 %)
    assert check["ok"] is True and check["fell"] is False, check["reason"]
    assert (check["robot"], check["motion"]) == ("littledog", "cwc")


def _plan_doc() -> dict:
    """A consistent plan document (the initial stance, a two-knot motion and ZMP baseline,
    every foot in contact)."""
    legs = ["LF", "RF", "LH", "RH"]
    t = [0.0, 0.1]
    knots = [[0.0, 0.0, 0.2], [0.0, 0.0, 0.2]]
    stance = [{"leg": leg, "position": [0.0, 0.0, 0.0], "normal": [0, 0, 1], "mu": 1.0,
               "force": [0, 0, 6.7]} for leg in legs]  # fmt: skip
    return {
        "format": "legstudio.plan/1", "status": "optimal", "robot": "littledog", "legs": legs,
        "scenario": flat(),
        "footsteps": [{"leg": leg, "position": [0.0, 0.0, 0.0], "yaw": 0.0, "region": 0,
                       "phase": 0} for leg in legs],
        "motion": {"mass": 2.75, "t": t, "com": knots, "com_velocity": knots,
                   "com_acceleration": knots, "angular_momentum": knots, "cwc_margin": [0, 0],
                   "contacts": [stance, stance]},
        "zmp": {"t": t, "com": knots, "com_acceleration": knots, "zmp": knots,
                "cwc_margin": [0, 0]},
    }  # fmt: skip


def _plan_with(path: list, value) -> dict:
    doc = _plan_doc()
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return doc


@pytest.mark.skipif(not check_available(), reason="the MuJoCo check is not in this build")
@pytest.mark.parametrize(
    "doc, field",
    [
        (_plan_with(["motion", "t"], [0.0]), "motion.t"),  # one knot
        (_plan_with(["motion", "t"], [0.1, 0.0]), "motion.t"),  # decreasing
        (_plan_with(["motion", "com"], [[0.0, 0.0, 0.2]]), "motion.com"),  # a knot short
        (
            _plan_with(
                ["motion", "contacts"],
                [
                    [
                        {
                            "leg": "L9",
                            "position": [0, 0, 0],
                            "normal": [0, 0, 1],
                            "mu": 1.0,
                            "force": [0, 0, 9],
                        }
                    ],
                    [],
                ],
            ),
            "motion.contacts[0][0].leg",
        ),  # fmt: skip
        (_plan_with(["motion", "mass"], 0.0), "motion.mass"),
        (_plan_with(["zmp", "t"], [0.0, 0.2]), "zmp.t"),  # other knots than the motion's
        (_plan_with(["zmp", "zmp"], []), "zmp.zmp"),
        (_plan_with(["footsteps", 0, "region"], 7), "footsteps[0].region"),
        (_plan_with(["footsteps", 0, "phase"], 1), "footsteps[0].phase"),  # no initial stance
        (_plan_with(["footsteps", 3, "leg"], "LF"), "footsteps[3].phase"),  # LF twice at 0
        (_plan_with(["footsteps"], _plan_doc()["footsteps"][:3]), "footsteps"),  # RH missing
    ],
)
def test_an_inconsistent_plan_for_check_gets_422_naming_the_field(client, runner, doc, field):
    """Plan documents the MuJoCo check cannot follow (were 500s: the simulator's ValueError)
    are refused before any job, naming the field; the consistent one passes."""
    from app.jobs import preflight_check
    from planner.plan import Plan

    preflight_check(Plan.model_validate(_plan_doc()))
    jobs_before = {j.id for j in runner.list()}
    r = client.post("/check", json=doc)
    assert r.status_code == 422, r.text
    assert _fields(r) == [field]
    r = client.post("/jobs", json={"kind": "check", "document": doc})
    assert r.status_code == 422 and _fields(r) == [f"document.{field}"], r.text
    assert {j.id for j in runner.list()} <= jobs_before  # no job made


def test_a_request_document_is_validated_once(client, runner, monkeypatch):
    """POST /jobs and POST /plan validate the scenario once in the server (FastAPI's parse;
    the runner takes the model, its worker gets it pickled): the region-overlap check, which
    runs once per validation of a two-region scenario, is called once per request."""
    import terrains.region

    calls = []
    real = terrains.region.hidden_step
    monkeypatch.setattr(terrains.region, "hidden_step", lambda a, b: calls.append(1) or real(a, b))
    doc = flat()
    doc["regions"].append({"vertices": [[4, -1, 0], [5, -1, 0], [5, 1, 0], [4, 1, 0]]})
    doc["motion"] = {"enabled": False}
    r = client.post("/jobs", json={"kind": "plan", "document": doc})
    assert r.status_code == 202, r.text
    client.delete(f"/jobs/{r.json()['id']}")
    assert len(calls) == 1
    doc["start"]["xy"] = [50.0, 50.0]  # refused at submit: no worker, no solve
    r = client.post("/plan", json=doc)
    assert r.status_code == 422, r.text
    assert len(calls) == 2


def test_unknown_jobs_are_404(client):
    assert client.get("/jobs/nope").status_code == 404
    assert client.get("/jobs/nope/result").status_code == 404
    assert client.delete("/jobs/nope").status_code == 404


# ------------------------------------------------------------------ docs offline


def _local_assets(html: str) -> list[str]:
    urls = re.findall(r"""(?:src|href|spec-url)=["']([^"']+)["']""", html)
    urls += re.findall(r"""\burl: ?["']([^"']+)["']""", html)
    return urls


@pytest.mark.parametrize("page", ["/docs", "/redoc"])
def test_docs_pages_load_their_assets_from_this_server(client, page):
    """/docs and /redoc name no other host (no CDN, no fonts, no validator badge) and every
    asset they load answers 200 here: the pages work with no network."""
    r = client.get(page)
    assert r.status_code == 200 and "text/html" in r.headers["content-type"]
    html = r.text
    assert "://" not in html, re.findall(r"[a-z]+://[^\s\"']+", html)
    urls = _local_assets(html)
    assert "/openapi.json" in urls
    scripts = [u for u in urls if u.endswith(".js")]
    assert scripts, urls
    for url in urls:
        assert url.startswith("/"), url
        got = client.get(url)
        assert got.status_code == 200, url
        if url.endswith(".js"):
            assert len(got.content) > 100_000 and "javascript" in got.headers["content-type"]


# ------------------------------------------------------------------ jobs


def test_job_lifecycle_over_http(client):
    """Submit, poll (state and progress only, 304 while nothing changed), then the plan when
    asked for: ``?include=result`` or ``GET /jobs/{id}/result``."""
    doc = flat()
    doc["motion"] = {"enabled": False}
    r = client.post("/jobs", json={"kind": "plan", "document": doc, "time_limit_s": 60})
    assert r.status_code == 202, r.text
    job = r.json()
    assert r.headers["location"] == f"/jobs/{job['id']}"
    assert job["state"] in ("queued", "running") and job["name"] == "flat-littledog"
    assert job["time_limit_s"] == 60
    url = f"/jobs/{job['id']}"
    early = client.get(f"{url}/result")  # no result yet
    assert early.status_code == 409 and "no result" in early.json()["detail"]
    end = time.monotonic() + 120
    polls, codes, etag = [], [], None
    while time.monotonic() < end:  # poll as a client should: with the last ETag
        g = client.get(url, headers={"If-None-Match": etag} if etag else {})
        codes.append(g.status_code)
        if g.status_code == 304:
            assert g.content == b"" and g.headers["etag"] == etag
            time.sleep(0.02)
            continue
        assert g.status_code == 200, g.text
        polls.append(g)
        etag = g.headers["etag"]
        info = g.json()
        if info["state"] in ("done", "failed", "cancelled"):
            break
        time.sleep(0.02)
    assert info["state"] == "done", info
    # a 200 only when the job changed (a new tag, a new state / progress / message), 304 else
    assert 304 in codes and len(polls) >= 3
    assert len({p.headers["etag"] for p in polls}) == len(polls)
    seen = [
        tuple(p.json()[k] for k in ("state", "progress", "message", "has_interim", "has_result"))
        for p in polls
    ]
    assert all(a != b for a, b in zip(seen, seen[1:])), seen
    # polls carry no documents, whatever the state
    assert all(p.json()["result"] is None and p.json()["interim"] is None for p in polls)
    assert info["has_result"] is True
    assert len(polls[-1].content) < 2000  # the plan itself is ~100 kB
    again = client.get(url, headers={"If-None-Match": etag})  # nothing changed since: 304
    assert again.status_code == 304 and again.content == b"" and again.headers["etag"] == etag
    full = client.get(url, params={"include": "result"}, headers={"If-None-Match": etag})
    assert full.status_code == 200 and full.headers["etag"] != etag
    plan = full.json()["result"]
    assert plan["format"] == "legstudio.plan/1"
    assert plan["scenario"]["name"] == "flat-littledog"
    assert client.get(f"{url}/result").json() == plan
    ids = [j["id"] for j in client.get("/jobs").json()]
    assert job["id"] in ids
    assert all(j["result"] is None for j in client.get("/jobs").json())


def test_cancel_over_http_stops_the_solve(client, runner):
    doc = copy.deepcopy(scenarios.load("stepping_stones-hexapod"))
    doc["solver"] = {"time_limit_s": 120.0}
    job = client.post("/jobs", json={"kind": "plan", "document": doc}).json()
    end = time.monotonic() + 30
    while runner.get(job["id"]).state == "queued" and time.monotonic() < end:
        time.sleep(0.05)
    time.sleep(2.0)
    pid = runner.get(job["id"]).pid
    assert runner.get(job["id"]).state == "running"
    t0 = time.monotonic()
    r = client.delete(f"/jobs/{job['id']}")
    assert time.monotonic() - t0 < 1.0
    assert r.status_code == 200 and r.json()["state"] == "cancelled"
    assert not Path(f"/proc/{pid}").exists() or "Z" in Path(f"/proc/{pid}/stat").read_text()
    assert client.get(f"/jobs/{job['id']}").json()["state"] == "cancelled"


# ------------------------------------------------------------------ a real uvicorn


def _port_free(port: int) -> bool:
    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def test_live_uvicorn_serves_and_frees_its_port(runner):
    handle = start_server_thread(create_app(runner), "127.0.0.1", 0)
    try:
        with httpx.Client(base_url=handle.url, timeout=30) as http:
            assert http.get("/health").json()["status"] == "ok"
            r = http.post("/plan", json={**flat(), "colour": "red"})
            assert r.status_code == 422 and _fields(r) == ["colour"]
            r = http.post("/plan", content=b"{", headers={"content-type": "application/json"})
            assert r.status_code == 422
    finally:
        handle.stop()
    assert not handle.thread.is_alive()
    assert _port_free(handle.port)


def test_a_client_that_disconnects_cancels_its_synchronous_solve(runner):
    """POST /plan of a long solve (hexapod stones, 120 s solver limit), the client gives up
    after 4 s: the server cancels the job and its worker process is stopped."""
    doc = copy.deepcopy(scenarios.load("stepping_stones-hexapod"))
    doc["solver"] = {"time_limit_s": 120.0}
    doc["name"] = f"disconnect-{time.monotonic_ns()}"
    handle = start_server_thread(create_app(runner), "127.0.0.1", 0)
    try:
        with httpx.Client(base_url=handle.url, timeout=4.0) as http:
            with pytest.raises(httpx.ReadTimeout):
                http.post("/plan", json=doc)
        end = time.monotonic() + 30.0
        while time.monotonic() < end:
            mine = [j for j in runner.list() if j.name == doc["name"]]
            if mine and mine[0].final:
                break
            time.sleep(0.05)
        assert len(mine) == 1, mine
        info = mine[0]
        assert info.state == "cancelled", info
        assert info.started is not None and info.finished is not None
        assert info.finished - info.started < 10.0  # not the solve's 120 s
        pid = info.pid
        assert pid is not None
        assert not Path(f"/proc/{pid}").exists() or "Z" in Path(f"/proc/{pid}/stat").read_text()
    finally:
        handle.stop()


@pytest.mark.slow
def test_http_plan_equals_cli_plan(runner, tmp_path):
    """A built-in scenario planned over HTTP gives the same plan as ``legstudio plan``."""
    out = tmp_path / "cli.plan.json"
    proc = subprocess.run(
        [sys.executable, "-m", "app.cli", "plan", "flat-littledog", "-o", str(out), "-q"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    cli = json.loads(out.read_text())
    handle = start_server_thread(create_app(runner), "127.0.0.1", 0)
    try:
        with httpx.Client(base_url=handle.url, timeout=600) as http:
            r = http.post("/plan", json=scenarios.load("flat-littledog"))
    finally:
        handle.stop()
    assert r.status_code == 200, r.text
    rest = r.json()
    if platform.machine().lower() in ("x86_64", "amd64"):
        # both planned with the pinned kernels (numerics/): the job runner's fork server too
        assert rest["stats"]["numerics"]["mode"] == cli["stats"]["numerics"]["mode"] == "pinned"
    for doc in (cli, rest):
        doc.pop("stats")
    assert rest["status"] == cli["status"]
    assert rest["scenario"] == cli["scenario"]
    assert [(f["leg"], f["phase"], f["region"]) for f in rest["footsteps"]] == [
        (f["leg"], f["phase"], f["region"]) for f in cli["footsteps"]
    ]
    for a, b in zip(rest["footsteps"], cli["footsteps"], strict=True):
        assert all(math.isclose(x, y, abs_tol=1e-6) for x, y in zip(a["position"], b["position"]))
    if cli["motion"] is not None:
        assert np.allclose(rest["motion"]["t"], cli["motion"]["t"])
        assert np.allclose(rest["motion"]["com"], cli["motion"]["com"], atol=1e-5)


# ------------------------------------------------------------------ schemathesis

CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_schema_conformance,
]
#: the hook's caps on a generated scenario, so that it reaches the solver and ends quickly
FUZZ_STEPS = 8  # max_footsteps
FUZZ_SOLVER_S = 2.0  # solver.time_limit_s
FUZZ_JOB_S = 10.0  # POST /jobs time_limit_s


def _hull(pts: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Convex hull, counter-clockwise (monotone chain); a 1 m square where it is degenerate."""
    pts = sorted(set(pts))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    upper: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]
    if len(hull) < 3:
        x, y = pts[0] if pts else (0.0, 0.0)
        hull = [(x - 0.5, y - 0.5), (x + 0.5, y - 0.5), (x + 0.5, y + 0.5), (x - 0.5, y + 0.5)]
    return hull


def _number(x) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def reach_the_solver(body):
    """The fuzz hook on a generated scenario (POST /plan, or a plan job's ``document``): cap the
    horizon and the time limits, make each region a horizontal convex polygon (the convex hull
    of what was generated, at the height of its first vertex; the first at z = 0) and put the
    start and goal stances on the first, so that generated scenarios get past validation to
    the planner and end in seconds. Everything else (robot, yaws, friction, costs, motion and
    solver settings, the regions' sizes and heights) stays as generated; bodies that are not
    objects are left alone (negative cases)."""
    scenario = body
    if isinstance(body, dict) and body.get("kind") == "plan" and "document" in body:
        body["time_limit_s"] = FUZZ_JOB_S
        scenario = body["document"]
    if not isinstance(scenario, dict):
        return body
    n = scenario.get("max_footsteps")
    if _number(n) and n > FUZZ_STEPS:
        scenario["max_footsteps"] = FUZZ_STEPS
    elif n is None:
        scenario["max_footsteps"] = FUZZ_STEPS
    solver = scenario.setdefault("solver", {})
    if isinstance(solver, dict):
        t = solver.get("time_limit_s")
        solver["time_limit_s"] = min(t, FUZZ_SOLVER_S) if _number(t) and t > 0 else FUZZ_SOLVER_S
    try:
        for i, region in enumerate(scenario["regions"]):  # horizontal convex polygons
            z = 0.0 if i == 0 else float(region["vertices"][0][2])
            pts = _hull([(float(p[0]), float(p[1])) for p in region["vertices"]])
            region["vertices"] = [[x, y, z] for x, y in pts]
        hull = [(p[0], p[1]) for p in scenario["regions"][0]["vertices"]]
        cx = sum(x for x, _ in hull) / len(hull)
        cy = sum(y for _, y in hull) / len(hull)
        start = scenario["start"] if isinstance(scenario.get("start"), dict) else {}
        goal = scenario["goal"] if isinstance(scenario.get("goal"), dict) else {}
        scenario["start"] = {**start, "xy": [cx, cy]}
        scenario["goal"] = {**goal, "xy": [cx + 0.05, cy]}
    except (KeyError, IndexError, TypeError, ValueError, AttributeError):
        pass
    return body


# (the transports above are imported here, not lazily by schemathesis while hypothesis builds
# the tests at collection: CPython 3.11.7's parser once failed that import with "SystemError:
# AST constructor recursion depth mismatch", hypothesis having changed the recursion limit)


def _fuzz_schema():
    """The OpenAPI schema of an app with its own one-worker runner, the
    :func:`reach_the_solver` hook on the plan bodies. (Made at import: schemathesis'
    fixture-based lazy schema does not work with this pytest; the runner is stopped by the
    module fixture below.)"""
    fuzz_runner = JobRunner(max_workers=1, result_ttl_s=60.0)
    app = create_app(fuzz_runner, max_job_s=120.0)
    schema = schemathesis.openapi.from_asgi("/openapi.json", app)

    @schema.hook("map_body")
    def _capped(ctx, body):
        if ctx.operation is not None and ctx.operation.path in ("/plan", "/jobs"):
            return reach_the_solver(body)
        return body

    return schema, fuzz_runner


FUZZ_SCHEMA, FUZZ_RUNNER = _fuzz_schema()


@pytest.fixture(scope="module", autouse=True)
def _fuzz_runner_stopped():
    """Stops the fuzzed jobs' worker processes after the module's last test."""
    yield
    FUZZ_RUNNER.shutdown()


def test_openapi_schema_names_the_robots(client):
    """``robot`` is an enum of the built-in ids (so a schema-driven client can make a valid
    scenario), in the served schema and the published files."""
    from app.io import SCHEMA_DIR

    spec = client.get("/openapi.json").json()
    for name in ("Scenario", "Plan"):
        assert spec["components"]["schemas"][name]["properties"]["robot"]["enum"] == list(
            robots.available()
        )
    scenario_file = json.loads((SCHEMA_DIR / "scenario.schema.json").read_text())
    assert scenario_file["properties"]["robot"]["enum"] == list(robots.available())


@FUZZ_SCHEMA.exclude(path="/plan", method="POST").parametrize()
@settings(max_examples=20, deadline=None, suppress_health_check=list(HealthCheck), database=None)
def test_fuzz_no_server_error_and_responses_follow_the_schema(case):
    """Generated requests on every operation but POST /plan (the next test): never a 5xx,
    every response as documented. Plan jobs reach the runner capped by the hook."""
    case.call_and_validate(checks=CHECKS, timeout=60)


@pytest.mark.slow
def test_fuzz_generated_scenarios_reach_the_solver_without_server_errors():
    """POST /plan with generated scenarios, capped by the hook: 0 server errors, responses as
    documented, and some of them planned (200: the solver ran) -- not all refused at the door."""
    from hypothesis import given

    outcomes: list[str] = []

    @given(case=FUZZ_SCHEMA["/plan"]["POST"].as_strategy())
    @settings(max_examples=14, deadline=None, suppress_health_check=list(HealthCheck),
              database=None)  # fmt: skip
    def run(case):
        r = case.call_and_validate(checks=CHECKS, timeout=150)
        outcomes.append(r.json()["status"] if r.status_code == 200 else str(r.status_code))

    run()
    planned = [o for o in outcomes if o in ("optimal", "feasible", "infeasible", "error")]
    assert planned, f"no generated scenario reached the solver: {outcomes}"
    assert not [o for o in outcomes if o.startswith("5")], outcomes


@pytest.mark.slow
def test_tiny_friction_is_not_a_server_error(client):
    """μ = 1e-10 is valid (μ > 0): planner/cwc.py's cone cache once rounded it to 0 (9
    decimals) and stage 2 raised, a 500."""
    doc = _with(["friction"], 1e-10)
    doc["max_footsteps"] = 8
    doc["solver"] = {"time_limit_s": 2.0}
    for r in doc["regions"]:
        r.pop("mu", None)
    r = client.post("/plan", json=doc)
    assert r.status_code < 500, r.text
