"""The studio in headless Chromium with its real job runner (app.jobs.JobRunner: worker
processes, the real planner and the real MuJoCo check), on a short flat walk.

The other browser tests answer Plan with a hand-built plan (FakeRunner); this one plans for
real, then reads the drawn robot's feet from the page's three.js scene and checks them
against the plan's footholds, and runs the MuJoCo check of that plan.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from tests.app.test_studio import wait_for
from tests.browser.test_studio_browser import (
    CHROMIUM,
    WAIT_MS,
    click_button,
    free_port,
    open_page,
    shot,
    wait_nodes,
)

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"{CHROMIUM} not installed"),
]

#: a stance foot drawn farther than this from its planned foothold fails [m]
FOOT_TOL_M = 0.005
#: sample times closer than this to a touch-down or lift-off are skipped [s]
EDGE_S = 0.03

#: world positions (relative to the scene's root node, i.e. viser's z-up world frame) of
#: three.js objects by scene name, as drawn: each object's world matrix from its current
#: position and quaternion; null while a node on a path has a pose not yet applied
WORLD_POSITIONS = """(names) => {
  const m = window.__viserMutable;
  const root = m.nodeRefFromName[""];
  if (!root) return null;
  root.updateWorldMatrix(true, false);
  const inv = root.matrixWorld.clone().invert();
  const out = {};
  for (const name of names) {
    let path = "";
    for (const part of name.split("/").slice(1)) {
      path += "/" + part;
      const d = m.nodePoseData[path];
      if (d && d.poseUpdateState !== "updated") return null;
    }
    const o = m.nodeRefFromName[name];
    if (!o) return null;
    o.updateWorldMatrix(true, false);
    const e = inv.clone().multiply(o.matrixWorld).elements;
    out[name] = [e[12], e[13], e[14]];
  }
  return out;
}"""


@pytest.fixture
def real_studio(tmp_path):
    """run_studio with the real JobRunner (one worker: the machine has 2 cores) on
    flat-littledog with its goal 0.3 m ahead (stage 1 + 2 in a few seconds)."""
    from app.jobs import JobRunner
    from app.studio import run_studio
    from terrains import scenarios as builtin

    doc = builtin.load("flat-littledog")
    doc["goal"]["xy"] = [0.3, 0.0]
    doc["max_footsteps"] = 16
    path = tmp_path / "short-flat.json"
    path.write_text(json.dumps(doc))
    runner = JobRunner(max_workers=1)
    started = run_studio(
        port=free_port(), api_port=None, scenario=str(path), block=False, runner=runner
    )
    assert started is not None  # block=False returns (server, studio, runner)
    server, st, _ = started
    st.url = f"http://127.0.0.1:{server.get_port()}"
    yield st
    st.close()
    server.stop()
    runner.shutdown()


def _foot_nodes(view) -> dict[str, str]:
    """Each leg's foot frame's scene name under the browser's own /robot (the URDF link
    frame at the foot-sphere centre, robots/mjcf.py)."""
    urdf = view.playhead.drawn.urdf
    assert urdf is not None, "the robot model is drawn"
    robot = view.studio._robot_model()
    names = [n for n in view.client.scene._handle_from_node_name if n.startswith("/robot/")]
    out = {}
    for leg in robot.legs:
        (name,) = [n for n in names if n.rsplit("/", 1)[-1] == leg.foot_frame]
        out[leg.name] = name
    return out


def test_real_plan_drawn_feet_stand_on_their_footholds(browser, real_studio):
    """Plan in the page with the real runner; then at sampled times the page's drawn feet
    (the foot links' world positions in the browser's three.js scene, minus the foot
    radius: flat ground) lie within 5 mm of the plan's stance footholds at that time (the
    plan document's contacts at the knots). The drawn robot is the check's reference,
    whose stance feet roll on their spheres (sim/controller.py: the centre moves by
    r (dphi x n) as the shank turns), so a stance foot is drawn up to a few mm from its
    foothold by design (4.4 mm at worst on this walk, 2026-12-18): 5 mm is the issue's bound,
    not a loose one. The browser's playhead is moved on the server
    (its own ``Playhead.set_time``, as its slider would) and each reading waits until the
    page has applied the robot's new pose. Then the MuJoCo check runs and the page shows
    its robot offset to the left and the foothold error plot, and *Simulation: overlay*
    picked in the page puts that robot where it really was."""
    st = real_studio
    page = open_page(browser, st)
    assert wait_for(lambda: len(st.views) == 1, WAIT_MS / 1000)
    (view,) = st.views.values()
    click_button(page, "Plan")
    assert wait_for(lambda: st.jobs_handled > 0, 300), "the plan job did not finish"
    assert st.plan is not None and st.plan["status"] in ("optimal", "feasible"), st.gui_status
    wait_nodes(page, "/plan/footholds/LF", "/plan/footholds/RH")
    # the drawn robot takes the check's reference once computed: sample after that
    assert wait_for(lambda: view.playhead.drawn.poses is not None, 120)
    tl = st.timeline
    assert tl is not None and tl.planned_motion
    gait = view.playhead.gait
    assert gait is not None
    edges = gait.edges_s()
    feet = _foot_nodes(view)
    r = st._robot_model().foot_radius
    checked, worst = 0, 0.0
    for t in np.linspace(0.05, tl.duration - 0.05, 14):
        if len(edges) and np.min(np.abs(edges - t)) < EDGE_S:
            continue
        with st._lock:
            view.playhead.set_time(float(t))
            base = np.asarray(view.client.scene.get_handle_by_name("/robot").position)
        page.wait_for_function(
            "(b) => { const p = (" + WORLD_POSITIONS + ")(['/robot']);"
            " return p && Math.hypot(p['/robot'][0] - b[0], p['/robot'][1] - b[1],"
            " p['/robot'][2] - b[2]) < 1e-6; }",
            arg=base.tolist(),
            timeout=WAIT_MS,
        )
        drawn = page.evaluate(WORLD_POSITIONS, list(feet.values()))
        assert drawn is not None
        for c in tl.contacts_at(float(t)):
            centre = np.asarray(drawn[feet[c["leg"]]])
            d = centre - [0.0, 0.0, r] - np.asarray(c["position"])
            err = float(np.linalg.norm(d))
            assert err <= FOOT_TOL_M, f"t={t:.2f} s: {c['leg']} drawn {err * 1000:.1f} mm off"
            worst, checked = max(worst, err), checked + 1
    assert checked >= 20, f"only {checked} stance feet sampled"
    print(f"{checked} stance feet at sampled times, worst {worst * 1000:.2f} mm")

    # the MuJoCo check of that plan: its robot offset to the left, the foothold error plot
    handled = st.jobs_handled
    click_button(page, "Check in MuJoCo")
    assert wait_for(lambda: st.jobs_handled > handled, 300), "the check job did not finish"
    assert st.check is not None and st.check.get("touchdowns"), st.gui_status.content
    wait_nodes(page, "/sim")
    title = page.get_by_text("MuJoCo check: foothold error [mm] per touch-down")
    title.wait_for(timeout=WAIT_MS)
    t = 0.5 * tl.duration
    with st._lock:
        view.playhead.set_time(t)
    rec = st.check["recording"]
    k = int(np.searchsorted(rec["t"], t))
    page.wait_for_function(
        "(y) => { const p = (" + WORLD_POSITIONS + ")(['/sim']); "
        "return p && Math.abs(p['/sim'][1] - y) < 1e-6; }",
        arg=float(view.client.scene.get_handle_by_name("/sim").position[1]),
        timeout=WAIT_MS,
    )
    sim = page.evaluate(WORLD_POSITIONS, ["/sim"])["/sim"]
    assert sim[1] - rec["base_position"][k][1] > 0.15  # beside the plan's robot, to its left
    title.scroll_into_view_if_needed()
    shot(page, "21_check_offset_foothold_errors.png")
    # "Simulation: overlay" picked in the page: the check's robot where it really was
    page.get_by_label("Simulation", exact=True).click()
    page.get_by_role("option", name="overlay", exact=True).click()
    page.wait_for_function(
        "(y) => { const p = (" + WORLD_POSITIONS + ")(['/sim']); "
        "return p && Math.abs(p['/sim'][1] - y) < 1e-6; }",
        arg=float(rec["base_position"][k][1]),
        timeout=WAIT_MS,
    )
    assert view.sim_mode == "overlay" and view.layers["MuJoCo check"]
