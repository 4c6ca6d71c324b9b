"""The REST API against the live app: documents in and out, field-named 4xx for bad input,
jobs and cancel, a real uvicorn on a free port, schemathesis over the OpenAPI schema."""

from __future__ import annotations

import copy
import json
import math
import platform
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import numpy as np
import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings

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
    ],
)
def test_invalid_scenarios_get_422_naming_the_field(client, doc, field):
    r = client.post("/plan", json=doc)
    assert r.status_code == 422, r.text
    assert field in _fields(r)
    r = client.post("/jobs", json={"kind": "plan", "document": doc})
    assert r.status_code == 422, r.text
    assert f"document.{field}" in _fields(r)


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
    assert isinstance(check["ok"], bool) and isinstance(check["fell"], bool)


def test_unknown_jobs_are_404(client):
    assert client.get("/jobs/nope").status_code == 404
    assert client.delete("/jobs/nope").status_code == 404


# ------------------------------------------------------------------ jobs


def test_job_lifecycle_over_http(client):
    r = client.post("/jobs", json={"kind": "plan", "document": flat(), "time_limit_s": 60})
    assert r.status_code == 202, r.text
    job = r.json()
    assert r.headers["location"] == f"/jobs/{job['id']}"
    assert job["state"] in ("queued", "running") and job["name"] == "flat-littledog"
    assert job["time_limit_s"] == 60
    end = time.monotonic() + 120
    while time.monotonic() < end:
        info = client.get(f"/jobs/{job['id']}").json()
        if info["state"] in ("done", "failed", "cancelled"):
            break
        time.sleep(0.1)
    assert info["state"] in ("done", "failed"), info
    if info["state"] == "done":
        assert info["result"]["format"] == "legstudio.plan/1"
        assert info["result"]["scenario"]["name"] == "flat-littledog"
    else:
        assert info["error"]  # a failure says why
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


def _fuzz_schema():
    import schemathesis

    fuzz_runner = JobRunner(max_workers=1, result_ttl_s=60.0)
    app = create_app(fuzz_runner, max_job_s=20.0)
    schema = schemathesis.openapi.from_asgi("/openapi.json", app)
    return schema, fuzz_runner


try:
    _SCHEMA, _FUZZ_RUNNER = _fuzz_schema()
except Exception as e:  # pragma: no cover - reported by the test below
    _SCHEMA, _FUZZ_RUNNER, _SCHEMA_ERROR = None, None, e
else:
    _SCHEMA_ERROR = None


def test_openapi_schema_loads():
    assert _SCHEMA_ERROR is None, _SCHEMA_ERROR


if _SCHEMA is not None:
    from schemathesis.checks import (
        content_type_conformance,
        not_a_server_error,
        response_schema_conformance,
        status_code_conformance,
    )

    @_SCHEMA.parametrize()
    @settings(
        max_examples=25,
        deadline=None,
        suppress_health_check=list(HealthCheck),
        database=None,
    )
    def test_fuzz_no_server_error_and_responses_follow_the_schema(case):
        """Generated requests (mostly invalid documents): never a 5xx, every response as
        documented. A valid scenario that slips through is given a 2 s solver limit."""
        if isinstance(case.body, dict) and case.operation.path == "/plan":
            solver = case.body.get("solver")
            if isinstance(solver, dict):
                solver["time_limit_s"] = 2.0
        if isinstance(case.body, dict) and case.operation.path == "/jobs":
            case.body["time_limit_s"] = 5.0
        case.call_and_validate(
            checks=[
                not_a_server_error,
                status_code_conformance,
                content_type_conformance,
                response_schema_conformance,
            ]
        )

    def test_zz_fuzz_runner_shutdown():
        """(Stops the fuzzed jobs' workers.)"""
        _FUZZ_RUNNER.shutdown()
        assert all(j.final for j in _FUZZ_RUNNER.list())
