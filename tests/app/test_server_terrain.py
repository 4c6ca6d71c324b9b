"""``POST /terrain``: a terrain file (base64) → the scenario of its convex regions; bad input
→ 422 naming the body's field (never a 500)."""

from __future__ import annotations

import base64
import io

import numpy as np
import pytest
from fastapi.testclient import TestClient
from hypothesis import given, settings
from hypothesis import strategies as st

from app.jobs import JobRunner
from app.server import create_app
from terrains import surfaces
from terrains.data import EXAMPLES, path

STAIRS = EXAMPLES["stairs_landing"]


@pytest.fixture(scope="module")
def client():
    runner = JobRunner(max_workers=1)
    with TestClient(create_app(runner), raise_server_exceptions=False) as c:
        yield c
    runner.shutdown()


def body(data: bytes, filename: str = "stairs_landing.npy", **kw) -> dict:
    b = {
        "filename": filename,
        "data": base64.b64encode(data).decode(),
        "robot": "littledog",
        "start": {"xy": [0.2, 0.0], "yaw": 0.0},
        "goal": {"xy": [1.26, 0.0], "yaw": 0.0},
        "resolution": STAIRS["resolution"],
        "origin": list(STAIRS["origin"]),
    }
    b.update(kw)
    return b


def npy(H: np.ndarray) -> bytes:
    f = io.BytesIO()
    np.save(f, H)
    return f.getvalue()


def _field(r) -> str:
    assert r.status_code == 422, r.text
    return r.json()["detail"][0]["field"]


def test_heightmap_to_scenario(client):
    r = client.post("/terrain", json=body(path("stairs_landing").read_bytes()))
    assert r.status_code == 200, r.text
    doc = r.json()
    assert doc["format"] == "legstudio.scenario/1" and len(doc["regions"]) == 5
    assert doc["terrain"]["file"] == "stairs_landing.npy" and doc["terrain"]["kind"] == "heightmap"
    assert "stairs_landing.npy" in doc["description"]
    # the answer is a scenario the API plans
    assert client.post("/jobs", json={"kind": "plan", "document": doc}).status_code == 202


def test_mesh_to_scenario(client):
    surf = surfaces.stairs(steps=3, rise=0.03, run=0.22, landing=0.4, width=0.7)
    stl = surf.heightmap.to_mesh().export(file_type="stl")
    assert isinstance(stl, bytes)
    r = client.post("/terrain", json=body(stl, "stairs.stl", resolution=None, origin=None))
    assert r.status_code == 200, r.text
    assert r.json()["terrain"]["kind"] == "mesh" and len(r.json()["regions"]) == 5


@pytest.mark.parametrize(
    "change, field, words",
    [
        ({"data": "not base64!"}, "data", "base64"),
        ({"filename": "x.tif"}, "filename", "unknown kind"),
        ({"filename": "../x"}, "filename", "unknown kind"),
        ({"data": base64.b64encode(b"garbage").decode()}, "data", "cannot read"),
        ({"resolution": None}, "resolution", "heightmap"),
        ({"resolution": 0.0}, "resolution", ""),
        ({"resolution": 0.0001}, "resolution", ""),
        ({"goal": {"xy": [5.0, 0.0], "yaw": 0.0}}, "goal", "off every region"),
        ({"robot": "robodog"}, "robot", "unknown robot"),
    ],
)
def test_bad_input_names_the_field(client, change, field, words):
    r = client.post("/terrain", json={**body(path("stairs_landing").read_bytes()), **change})
    assert _field(r) == field
    assert words in r.json()["detail"][0]["msg"]


def test_no_steppable_area(client):
    X, _ = np.meshgrid(np.arange(80) * 0.01, np.arange(60) * 0.01)
    r = client.post("/terrain", json=body(npy(1.5 * X), "steep.npy", origin=[0.0, 0.0]))
    assert _field(r) == "data"
    assert "no steppable area" in r.json()["detail"][0]["msg"]


@settings(max_examples=30, deadline=None, database=None)
@given(
    data=st.binary(max_size=400),
    suffix=st.sampled_from([".npy", ".png", ".stl", ".obj", ".ply"]),
    resolution=st.floats(0.001, 10.0),
    origin=st.lists(st.floats(-1000, 1000), min_size=2, max_size=2),
)
def test_any_bytes_give_a_scenario_or_a_named_field(data, suffix, resolution, origin):
    """Whatever the bytes, the conversion answers a scenario or a ScenarioError (a 422), not
    another exception (a 500)."""
    from app.server import TerrainRequest, terrain_from_request
    from planner.errors import ScenarioError

    req = TerrainRequest.model_validate(
        body(data, f"f{suffix}", resolution=resolution, origin=origin)
    )
    try:
        terrain_from_request(req)
    except ScenarioError as e:
        assert e.field in ("data", "resolution", "origin", "start", "goal") or e.field.startswith(
            "regions"
        ), e


@settings(max_examples=20, deadline=None, database=None)
@given(
    H=st.lists(
        st.lists(st.one_of(st.floats(-2, 2), st.just(float("nan"))), min_size=12, max_size=12),
        min_size=10,
        max_size=10,
    ),
)
def test_any_small_heightmap_gives_a_scenario_or_a_named_field(H):
    from app.server import TerrainRequest, terrain_from_request
    from planner.errors import ScenarioError

    req = TerrainRequest.model_validate(
        body(npy(np.array(H)), "h.npy", resolution=0.05, origin=[0.0, 0.0])
    )
    try:
        terrain_from_request(req)
    except ScenarioError as e:
        assert e.field in ("data", "start", "goal"), e
