"""The MuJoCo check on a scenario's source surface (issue 16): a scenario made by
``legstudio terrain`` is planned on its regions and checked on the height field they were cut
from, so a region that misrepresents the surface shows as a failed touch-down."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from app.cli import main
from app.io import load_plan
from sim.check import check_plan, load_surface
from terrains.data import EXAMPLES, path
from terrains.heightmap import HeightMap

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def stairs(tmp_path_factory):
    """The bundled stairs converted (``legstudio terrain``) into one folder and planned
    (``legstudio plan``) into another: the plan's terrain path is rebased onto its folder."""
    root = tmp_path_factory.mktemp("stairs")
    (root / "scenarios").mkdir()
    (root / "plans").mkdir()
    ex = EXAMPLES["stairs_landing"]
    scn = root / "scenarios" / "stairs.json"
    xy = lambda v: ",".join(str(x) for x in v)  # noqa: E731
    args = ["terrain", str(path("stairs_landing")), "-o", str(scn), "--robot", "littledog",
            "--start", xy(ex["start"]), "--goal", xy(ex["goal"]),
            "--resolution", str(ex["resolution"]), "--origin", xy(ex["origin"])]  # fmt: skip
    assert main(args) == 0
    doc = json.loads(scn.read_text())
    doc["solver"] = {"time_limit_s": 300.0}  # optimal whatever the load (not a time-out incumbent)
    scn.write_text(json.dumps(doc))
    plan_path = root / "plans" / "stairs.plan.json"
    assert main(["plan", str(scn), "-o", str(plan_path), "-q"]) == 0
    return root, plan_path


def test_check_runs_on_the_source_surface_and_walks(stairs):
    root, plan_path = stairs
    p = load_plan(plan_path)
    assert p.status in ("optimal", "feasible"), p.message
    assert p.scenario.terrain is not None
    assert not Path(p.scenario.terrain.file).is_absolute()
    assert (plan_path.parent / p.scenario.terrain.file).resolve() == path("stairs_landing")
    out = root / "plans" / "stairs.check.json"
    # this walk stands with the trunk tilted onto the plane of its feet ("full"; "terrain"
    # passes too) and falls with the default level trunk (docs/check.md, "Trunk attitude and
    # the leg IK": no setting wins everywhere); this test is about the surface, so it says so
    assert main(["check", str(plan_path), "-o", str(out), "--trunk-attitude", "full"]) == 0
    r = json.loads(out.read_text())
    assert r["surface"].startswith("heightmap ") and r["surface"].endswith("stairs_landing.npy")
    assert r["reached_goal"] and not r["fell"], r["reason"]
    # on the regions' prisms, as asked
    out2 = root / "plans" / "stairs.regions.check.json"
    assert main(["check", str(plan_path), "-o", str(out2), "--surface", "regions"]) == 0
    assert json.loads(out2.read_text())["surface"] == "regions"


def test_a_surface_unlike_the_regions_fails_its_touchdowns(stairs):
    """The same plan checked on the stairs with the second tread 4 cm lower than the region
    the planner stepped on: the feet planned there land (or miss) more than the foothold
    tolerance below it."""
    _, plan_path = stairs
    p = load_plan(plan_path)
    hm, note = load_surface(p, plan_path.parent)
    assert hm is not None, note
    H = hm.heights.copy()
    xs = hm.origin[0] + hm.resolution * np.arange(H.shape[1])
    treads = sorted({round(float(f.position[2]), 2) for f in p.footsteps})
    assert len(treads) >= 4  # landing, three treads, top landing (the feet climb)
    z2 = treads[2]
    on = [f for f in p.footsteps if abs(f.position[2] - z2) < 0.005]
    x_lo = min(f.position[0] for f in on) - 0.03
    x_hi = max(f.position[0] for f in on) + 0.03
    cols = (xs >= x_lo) & (xs <= x_hi)
    H[:, cols] = np.where(np.abs(H[:, cols] - z2) < 0.01, H[:, cols] - 0.04, H[:, cols])
    r = check_plan(p, surface=HeightMap(H, hm.resolution, hm.origin), surface_note="doctored")
    assert not r.ok
    assert r.fell or r.max_foothold_error_m > r.settings.foothold_tolerance_m, r.reason
    bad = [t for t in r.touchdowns if t.error_m > r.settings.foothold_tolerance_m]
    assert r.fell or any(abs(t.planned[2] - z2) < 0.005 for t in bad)


def test_a_missing_or_changed_surface_file_falls_back_to_the_regions(stairs, tmp_path):
    _, plan_path = stairs
    p = load_plan(plan_path)
    q = p.model_copy(deep=True)
    assert q.scenario.terrain is not None
    q.scenario.terrain.file = "no/such/stairs_landing.npy"
    hm, note = load_surface(q, tmp_path, plan_path.parent)
    assert hm is None and note.startswith("regions: the terrain file")
    copy = tmp_path / "stairs_landing.npy"
    copy.write_bytes(path("stairs_landing").read_bytes() + b"\0")
    q.scenario.terrain.file = str(copy)
    hm, note = load_surface(q)
    assert hm is None and "sha256" in note


def test_go2_walks_its_ramp_on_the_source_surface(tmp_path):
    """The go2-sized ramp with a curb (terrains/data: ramp_go2): planned to the goal and
    passing the MuJoCo check on its height field (docs/terrain.md: footholds <= 1.7 cm of
    6.7 cm, measured 2026-12-17)."""
    ex = EXAMPLES["ramp_go2"]
    scn, plan_path = tmp_path / "ramp.json", tmp_path / "ramp.plan.json"
    xy = lambda v: ",".join(str(x) for x in v)  # noqa: E731
    args = ["terrain", str(path("ramp_go2")), "-o", str(scn), "--robot", ex["robot"],
            "--start", xy(ex["start"]), "--goal", xy(ex["goal"]),
            "--resolution", str(ex["resolution"]), "--origin", xy(ex["origin"])]  # fmt: skip
    assert main(args) == 0
    doc = json.loads(scn.read_text())
    doc["solver"] = {"time_limit_s": 300.0}  # optimal whatever the load
    scn.write_text(json.dumps(doc))
    assert main(["plan", str(scn), "-o", str(plan_path), "-q"]) == 0
    p = load_plan(plan_path)
    assert p.status == "optimal" and p.stats.goal_error_m < 0.05, p.message
    out = tmp_path / "ramp.check.json"
    assert main(["check", str(plan_path), "-o", str(out)]) == 0
    r = json.loads(out.read_text())
    assert r["surface"].startswith("heightmap ") and r["surface"].endswith("ramp_go2.npy")
    assert r["ok"], r["reason"]
