"""Studio replan latency: edit → first plan drawn (anytime) and → final plan drawn, on the
default scenario (median of 5).

A :class:`app.studio.Studio` runs on a free port with the real :class:`app.jobs.JobRunner`
(worker processes, the real pipeline). Each repetition moves the goal by 1 cm (an edit, as a
user dragging the goal gizmo would), presses Plan and waits until the plan layers of the scene
have been redrawn. The latency is split into the job (queue + worker + solve, as the runner
reports it) and the studio's own part (edit, submit, result hand-over, drawing the plan,
IK-posing the robot). A second table times the display alone on the same plan document.

Then the page in headless Chromium (Playwright, /usr/bin/chromium with the browser tests'
flags: software WebGL, SwiftShader), 1400 x 850 px, one browser connected:

* page load → first frame: ``page.goto`` until the first WebGL render after the scene's
  terrain regions and robot exist as three.js objects (an init script watches every
  animation frame and the renderer's frame count; ``performance.now()`` counts from the
  navigation's start);
* draw time of a 200-step plan (50 crawl cycles of 2 cm on flat-littledog, the hand-built plan
  of tests/app/studio_fixtures.py with its motion): the time in ``Studio.show_plan`` (which
  sends the nodes to the browser) and from its call until the page holds the plan's nodes as
  three.js objects (footholds, swing arcs, step labels, CoM path, robot posed);
* playback with every layer on (that plan, a check recording of it shown too, so the
  simulated robot is drawn): WebGL renders per second while it plays (the renderer's frame
  count over 6 s; viser renders on demand), how many animation frames show a new robot pose,
  and the renders per second of the same scene paused.
"""

from __future__ import annotations

import os
import socket
import statistics
import time

SCENARIO = "stepping_stones-littledog"
REPEATS = 5
#: page loads and 200-step draws timed in the browser (median)
BROWSER_REPEATS = 3
#: [s] playback measured for
PLAY_S = 6.0
#: every animation frame: the first WebGL render after the one in which the terrain regions
#: and the robot are three.js objects
FIRST_FRAME_JS = """(() => {
  const look = () => {
    const m = window.__viserMutable, tp = window.__viserTestpoints;
    const ok = m && tp && m.nodeRefFromName["/robot"] &&
      Object.keys(m.nodeRefFromName).some((k) => k.startsWith("/terrain/region_"));
    if (ok && window.__sceneAt === undefined) {
      window.__sceneAt = performance.now();
      window.__render0 = tp.rendererInfo.render.frame;
    } else if (window.__sceneAt !== undefined
               && tp.rendererInfo.render.frame > window.__render0) {
      window.__firstFrame = performance.now();
      return;
    }
    requestAnimationFrame(look);
  };
  requestAnimationFrame(look);
})();"""
#: the plan's nodes the page must hold (three.js objects) for the plan to be drawn
PLAN_NODES = (
    "/plan/footholds/LF",
    "/plan/footholds/RH",
    "/plan/swings/RH",
    "/plan/com",
    "/plan/zmp/zmp",
)
#: and its last step's label (the first and last are always drawn; a label is drawn by
#: viser's label renderer, not a three.js object: the scene tree is asked)
PLAN_LABEL = "/plan/order/step_200"
IN_TREE = (
    """(n) => !!window.__viserSceneTree && window.__viserSceneTree.getState()[n] !== undefined"""
)
#: the nodes are in the page's scene tree and mounted as three.js objects other than the ones
#: stashed by STASH (viser keeps a removed node's last object in ``nodeRefFromName``)
HAS_NODES = """(names) => { const m = window.__viserMutable, t = window.__viserSceneTree;
  if (!m || !t) return false;
  const tree = t.getState(), old = window.__stash || {};
  return names.every((n) => tree[n] !== undefined && m.nodeRefFromName[n] != null
    && m.nodeRefFromName[n] !== old[n]); }"""
STASH = """(names) => { const m = window.__viserMutable; window.__stash = {};
  for (const n of names) window.__stash[n] = m.nodeRefFromName[n]; }"""
GONE = """(names) => { const t = window.__viserSceneTree;
  return !!t && names.every((n) => t.getState()[n] === undefined); }"""
#: over ``ms``: the page's animation frames, its WebGL renders (viser renders on demand: a
#: change in the scene, or its heartbeat), and the animation frames showing a new robot pose
PLAY_JS = """(ms) => new Promise((done) => {
  const m = window.__viserMutable, info = window.__viserTestpoints.rendererInfo;
  let frames = 0, moved = 0, last = null;
  const t0 = performance.now(), r0 = info.render.frame;
  const tick = () => {
    frames += 1;
    const o = m.nodeRefFromName["/robot"];
    const p = o ? o.position.x + "," + o.position.y + "," + o.position.z : null;
    if (p !== last) { moved += 1; last = p; }
    if (performance.now() - t0 < ms) requestAnimationFrame(tick);
    else done({frames, moved, renders: info.render.frame - r0,
               s: (performance.now() - t0) / 1000});
  };
  requestAnimationFrame(tick);
})"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def browser_rows(studio) -> tuple[list[str], dict[str, float]]:
    """The page in headless Chromium: load → first frame, a 200-step plan drawn, playback
    with every layer on (module docstring). Returns the section's lines and the medians."""
    from playwright.sync_api import sync_playwright

    from terrains import scenarios as builtin
    from tests.app.studio_fixtures import hand_check, hand_plan
    from tests.browser.test_studio_browser import ARGS, CHROMIUM

    url = f"http://127.0.0.1:{studio.server.get_port()}"
    studio.load_document(builtin.load("flat-littledog"))
    plan = hand_plan("flat-littledog", step=0.02, cycles=50)
    n_steps = sum(1 for f in plan["footsteps"] if f["phase"] > 0)
    assert n_steps == 200, n_steps
    loads, shows, drawn = [], [], []
    load_avg = os.getloadavg()[0]  # the machine is shared: how busy it was
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            for _ in range(BROWSER_REPEATS):  # a fresh page each time: load -> first frame
                page = browser.new_page(viewport={"width": 1400, "height": 850})
                page.add_init_script(FIRST_FRAME_JS)
                page.goto(url)
                page.wait_for_function("() => window.__firstFrame !== undefined", timeout=300_000)
                loads.append(page.evaluate("() => window.__firstFrame") / 1000)
                page.close()
            page = browser.new_page(viewport={"width": 1400, "height": 850})
            page.goto(url)
            page.wait_for_function(HAS_NODES, arg=["/robot"], timeout=300_000)
            for i in range(BROWSER_REPEATS):
                if i:  # the plan goes (its nodes leave the page), then it is drawn again
                    studio.load_document(builtin.load("flat-littledog"))
                    page.wait_for_function(GONE, arg=[*PLAN_NODES, PLAN_LABEL], timeout=300_000)
                page.evaluate(STASH, list(PLAN_NODES))
                t0 = time.perf_counter()
                studio.show_plan(plan)
                shows.append(time.perf_counter() - t0)
                page.wait_for_function(
                    HAS_NODES, arg=list(PLAN_NODES), polling="raf", timeout=300_000
                )
                page.wait_for_function(IN_TREE, arg=PLAN_LABEL, polling="raf", timeout=300_000)
                drawn.append(time.perf_counter() - t0)
            studio.show_check(hand_check(plan))  # the simulated robot: every layer has nodes
            page.wait_for_function(HAS_NODES, arg=["/sim"], timeout=300_000)
            assert all(studio.layers.values())
            idle = page.evaluate(PLAY_JS, PLAY_S * 1000)  # the same scene, paused
            page.get_by_role("button", name="Play", exact=True).click()
            play = page.evaluate(PLAY_JS, PLAY_S * 1000)
            page.get_by_role("button", name="Pause", exact=True).click()
            page.close()
        finally:
            browser.close()
    fps, poses = play["renders"] / play["s"], play["moved"] / play["s"]
    med = statistics.median
    idle_fps = idle["renders"] / idle["s"]
    medians = {"load": med(loads), "drawn": med(drawn), "fps": fps, "idle_fps": idle_fps}
    return [
        "",
        "### The page in headless Chromium",
        "",
        "Playwright with /usr/bin/chromium (the browser tests' flags: software WebGL through "
        "SwiftShader, no GPU), 1400 × 850 px, one browser connected; median of "
        f"{BROWSER_REPEATS}. The 200-step plan: 50 crawl cycles of 2 cm on flat-littledog "
        "(the hand-built plan of tests/app/studio_fixtures.py, with its motion).",
        "",
        "| measure | value |",
        "|---|---:|",
        f"| page load → first frame with the terrain and robot drawn [s] | {med(loads):.2f} |",
        f"| 200-step plan: time in `show_plan` (scene sent) [s] | {med(shows):.2f} |",
        f"| 200-step plan: `show_plan` called → the page holds its nodes [s] | {med(drawn):.2f} |",
        f"| playback, every layer on: frames rendered (WebGL renders) per second | {fps:.1f} |",
        f"| playback: animation frames per second showing a new robot pose | {poses:.1f} |",
        f"| the same scene paused: WebGL renders per second (viser's heartbeat) | {idle_fps:.1f} |",
        "",
        "Page loads [s]: "
        + ", ".join(f"{x:.2f}" for x in loads)
        + "; 200-step draws [s]: "
        + ", ".join(f"{x:.2f}" for x in drawn)
        + f"; playback over {play['s']:.1f} s: {play['renders']} renders, {play['frames']} "
        f"animation frames, {play['moved']} poses; "
        f"load average {load_avg:.1f} on 2 cores when it started.",
    ], medians


def run() -> str:
    import copy

    import viser

    from app.jobs import JobRunner
    from app.studio import Studio
    from app.warm import WARM_ENV

    os.environ.setdefault(WARM_ENV, SCENARIO)  # as `legstudio studio` does (app/warm.py)
    server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
    runner = JobRunner(max_workers=1)
    studio = Studio(server, runner, SCENARIO)
    rows, last_plan = [], None
    try:
        for i in range(REPEATS + 1):  # the first run warms the worker (imports), not counted
            version, handled = studio.scene_version, studio.jobs_handled
            t0 = time.perf_counter()
            s = copy.deepcopy(studio.scenario)
            s["goal"]["xy"][0] += 0.01 if i % 2 else -0.01
            studio._set_scenario(s, what="bench edit")
            job = studio.request_plan()
            assert job is not None
            first = None  # edit -> the anytime first plan drawn (scene_version moves)
            first_goal = None  # that plan's goal error [m]
            end = time.monotonic() + 900
            while time.monotonic() < end:
                if first is None and studio.scene_version > version:
                    first = time.perf_counter() - t0
                    first_goal = ((studio.plan or {}).get("stats") or {}).get("goal_error_m")
                info = runner.get(job)
                if info.final:
                    break
                time.sleep(0.005)
            info = runner.wait(job, timeout=900)
            end = time.monotonic() + 60
            while time.monotonic() < end:
                if studio.jobs_handled > handled:
                    break
                time.sleep(0.002)
            total = time.perf_counter() - t0
            job_s = (info.finished or 0) - (info.started or info.created or 0)
            plan = info.result or {}
            last_plan = plan or last_plan
            status = plan.get("status", f"job {info.state}: {info.error}")
            if i > 0:
                rows.append(
                    (total, job_s, status, studio.scene_version > version, plan, first, first_goal)
                )
        disp = []
        if last_plan and last_plan.get("footsteps"):
            for _ in range(REPEATS):
                t0 = time.perf_counter()
                studio.show_plan(last_plan)
                disp.append(time.perf_counter() - t0)
        browser, browser_medians = browser_rows(studio)
    finally:
        studio.close()
        runner.shutdown()
        server.stop()

    firsts = [r[5] for r in rows if r[5] is not None]
    med_first = statistics.median(firsts) if firsts else float("nan")
    goals = [r[6] for r in rows if r[6] is not None]
    first_goal = f"{max(goals):.3f}" if goals else "—"
    med = statistics.median(r[0] for r in rows)
    med_job = statistics.median(r[1] for r in rows)
    p = rows[-1][4]
    n_steps = sum(1 for f in p.get("footsteps", []) if f["phase"] > 0)
    st = p.get("stats", {})
    lines = [
        "## Studio: replan latency",
        "",
        f"Default scenario `{SCENARIO}`: edit (goal moved 1 cm) → Plan → scene updated, real job "
        f"runner and pipeline, median of {REPEATS} (after one warm-up). Target ≤ 1 s.",
        "",
        "| edit → first plan drawn [s] | its goal error [m] (largest) "
        "| edit → final plan drawn [s] | of which the job [s] "
        "| studio's own part [s] | plan status | steps | footstep solve [s] | motion solve [s] "
        "| scene redrawn |",
        "|---:|---:|---:|---:|---:|---|---:|---:|---:|---|",
        f"| {med_first:.2f} | {first_goal} | {med:.2f} | {med_job:.2f} | {med - med_job:.3f} "
        f"| {rows[-1][2]} "
        f"| {n_steps} | "
        f"{st.get('footstep_solve_s', 0):.2f} | {st.get('motion_solve_s', 0):.2f} | "
        f"{all(r[3] for r in rows)} |",
        "",
        "Every run [s]: " + ", ".join(f"{r[0]:.2f} ({r[2]})" for r in rows),
    ]
    if disp:
        lines += [
            "",
            "| display of that plan alone (draw layers, plots, IK pose at t = 0) [s], median |",
            "|---:|",
            f"| {statistics.median(disp):.3f} |",
        ]
    target = "meets" if med_first <= 1.0 else f"misses (×{med_first:.1f})"
    lines += [
        "",
        f"The studio {target} the 1 s target for the first plan drawn on this scenario; the "
        "final plan's latency is "
        f"{100 * med_job / med:.0f} % the planning job (stage 1 MIQP and stage 2), the rest is "
        "the studio.",
    ]
    lines += browser + [
        "",
        "What they mean: a new browser shows the scene about "
        f"{browser_medians['load']:.0f} s after it opens the page, a 200-step plan is in it "
        f"{browser_medians['drawn']:.0f} s after the studio starts sending it (the studio's own "
        "part is the time in `show_plan`), and while it plays with every layer on the page "
        f"renders {browser_medians['fps']:.1f} frames a second. All of this is software WebGL "
        "(SwiftShader: the CPU rasterises every pixel) on a shared 2-core machine, which is "
        "slow: these are upper bounds on the wait and a lower bound on the frame rate, not what "
        "a desktop browser with a GPU shows. viser renders on demand: paused, the page draws "
        f"only on its heartbeat ({browser_medians['idle_fps']:.1f} renders a second); playing, "
        "every new robot pose is a full render of the scene (200 footholds, swing arcs, labels, "
        "CoM and ZMP paths, two robots), so the frame rate is how many software renders of "
        "that scene a core manages while the studio sends 30 poses a second.",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    print(run())
