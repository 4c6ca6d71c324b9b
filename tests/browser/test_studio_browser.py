"""The studio in headless Chromium (Playwright, Debian chromium; no browser download).

The studio runs in-process on a free port with a fake job runner that answers a hand-built
plan (tests/app/studio_fixtures.py), so these tests check the page, not the planner. Waits are
on conditions (scene-tree nodes, DOM text), never fixed sleeps. Screenshots of each state go to
docs/screenshots/.
"""

from __future__ import annotations

import os
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from tests.app.studio_fixtures import FakeRunner

CHROMIUM = "/usr/bin/chromium"
SHOTS = Path(__file__).resolve().parents[2] / "docs" / "screenshots"
ARGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]
WAIT_MS = 90_000  # slow 2-core CI with software WebGL
SETTLE_S = 3.0  # before a screenshot (not a correctness wait)
#: a device-pixel ratio for the 3-D canvas of a page that a test drives through a heavy scene
#: (viser's ``fixedDpr``, :func:`set_dpr`): software WebGL pays per pixel, and Playwright's
#: actionability checks wait for frames; the heightmap upload test took 131 s at 1 and 39 s at
#: 0.25 (2026-12-24, the same load). Set it once the page's layout is final: the studio frames
#: the walk for the canvas size the page reported first at that layout (viser reports
#: drawing-buffer pixels; a change of resolution alone is not a new layout, view.py).
HEAVY_SCENE_DPR = 0.25

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"{CHROMIUM} not installed"),
]

NODES = "() => Object.keys(window.__viserSceneTree ? window.__viserSceneTree.getState() : {})"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def studio():
    from app.studio import run_studio

    server, st, runner = run_studio(
        port=free_port(), api_port=None, block=False, runner=FakeRunner()
    )
    st.url = f"http://127.0.0.1:{server.get_port()}"
    yield st
    if runner.gate is not None:  # a held job of a failed test
        runner.gate.set()
    st.close()
    server.stop()


def open_page(browser, studio):
    page = browser.new_page(viewport={"width": 1400, "height": 850})
    page.goto(studio.url)
    n = len(studio.scenario["regions"])
    page.wait_for_function(
        f"() => ({NODES})().filter(k => k.startsWith('/terrain/region_')).length === {n}"
        " && ({NODES})().includes('/robot')".replace("({NODES})", f"({NODES})"),
        timeout=WAIT_MS,
    )
    return page


def wait_nodes(page, *names: str) -> None:
    cond = " && ".join(f"({NODES})().includes('{n}')" for n in names)
    page.wait_for_function(f"() => {cond}", timeout=WAIT_MS)


#: the canvas' drawing buffer at ``dpr`` times its CSS size (to a pixel)
CANVAS_AT = """(dpr) => { const c = window.__viserMutable && window.__viserMutable.canvas;
  return !!c && Math.abs(c.width - Math.round(c.clientWidth * dpr)) <= 1
    && Math.abs(c.height - Math.round(c.clientHeight * dpr)) <= 1; }"""


def report_canvas(page) -> None:
    """Send the studio this page's camera with its canvas' size once the drawing buffer has
    the page's size (viser's report on a resize can carry the buffer's old size)."""
    page.wait_for_function(CANVAS_AT, arg=1.0, timeout=WAIT_MS)
    page.evaluate("() => window.__viserMutable.sendCamera()")


def set_dpr(page, dpr: float) -> None:
    """Draw the page's canvas at ``dpr`` from now on, and wait until it does."""
    page.evaluate("(d) => window.__viserTestpoints.devSettings.set({fixedDpr: d})", dpr)
    page.wait_for_function(CANVAS_AT, arg=dpr, timeout=WAIT_MS)


def wait_until(cond, what: str) -> None:
    """Wait up to WAIT_MS for ``cond()`` on the studio's side; fail with ``what``."""
    end = time.monotonic() + WAIT_MS / 1000
    while not cond() and time.monotonic() < end:
        time.sleep(0.05)
    assert cond(), what


def wait_notice(studio, title: str) -> None:
    """Wait until the studio has sent a notice titled ``title`` (its record of them)."""
    wait_until(lambda: any(t == title for t, _ in studio.notices), str(studio.notices))


def shot(page, name: str, dpr: float = 1.0) -> None:
    """The page's picture in docs/screenshots/, drawn at full resolution (a page driven at
    another ``dpr``, :func:`set_dpr`, goes back to it after the picture)."""
    SHOTS.mkdir(parents=True, exist_ok=True)
    if dpr != 1.0:
        set_dpr(page, 1.0)
    # the state was awaited already; this only lets software WebGL finish the camera fade-in
    time.sleep(SETTLE_S)
    page.screenshot(path=str(SHOTS / name))
    if dpr != 1.0:
        set_dpr(page, dpr)


def click_button(page, label: str) -> None:
    page.get_by_role("button", name=label, exact=True).click()


def robot_x(page) -> float:
    return page.evaluate(
        "() => { const e = window.__viserMutable.nodePoseData['/robot']; "
        "return e ? e.position[0] : NaN; }"
    )


def test_page_plans_and_the_timeline_moves_the_robot(browser, studio):
    page = open_page(browser, studio)
    shot(page, "01_loaded.png")
    click_button(page, "Plan")
    wait_nodes(page, "/plan/footholds/LF", "/plan/footholds/RH", "/plan/com", "/plan/order/step_1")
    shot(page, "02_planned.png")
    x0 = robot_x(page)
    click_button(page, "Play")
    page.wait_for_function(
        "(x0) => { const e = window.__viserMutable.nodePoseData['/robot'];"
        " return e && e.position[0] > x0 + 0.03; }",
        arg=x0,
        timeout=WAIT_MS,
    )
    click_button(page, "Pause")
    shot(page, "03_walking.png")
    page.close()


def _click_canvas(page, studio, points) -> None:
    """Click the ground at screen fractions; each click is awaited as a vertex on the server."""
    box = page.locator("canvas").first.bounding_box()
    for i, (fx, fy) in enumerate(points):
        time.sleep(0.6)  # keep clicks apart: two quick clicks are one double-click
        page.mouse.click(box["x"] + fx * box["width"], box["y"] + fy * box["height"])
        end = time.monotonic() + WAIT_MS / 1000
        while len(studio.drawing or []) < i + 1 and time.monotonic() < end:
            time.sleep(0.05)
        assert len(studio.drawing or []) == i + 1, f"click {i} did not reach the studio"


def test_drawn_region_appears_and_is_used_by_the_next_plan(browser, studio):
    page = open_page(browser, studio)
    n = len(studio.scenario["regions"])
    page.wait_for_function("() => window.__viserPointer.hasSceneClickFilter()", timeout=WAIT_MS)
    click_button(page, "Draw region")
    _click_canvas(page, studio, [(0.12, 0.80), (0.24, 0.80), (0.26, 0.90), (0.10, 0.90)])
    page.wait_for_function(
        "() => window.__viserSceneTree.getState()['/drawing/edges'] !== undefined",
        timeout=WAIT_MS,
    )
    click_button(page, "Finish region")
    wait_nodes(page, f"/terrain/region_{n}")
    # the notice closes itself after 3 s, which a loaded machine can spend on wait_nodes alone:
    # read it from the studio's record of what it sent the browser
    wait_notice(studio, "Region added")
    shot(page, "04_region_drawn.png")
    assert len(studio.scenario["regions"]) == n + 1
    # undo and redo round-trip the drawn region (the buttons say what they would do)
    click_button(page, "Undo region add")
    page.wait_for_function(f"() => !({NODES})().includes('/terrain/region_{n}')", timeout=WAIT_MS)
    redo = page.get_by_role("button", name="Redo region add", exact=True)
    redo.wait_for(timeout=WAIT_MS)
    assert len(studio.scenario["regions"]) == n and redo.is_enabled()
    assert page.get_by_role("button", name="Undo", exact=True).is_disabled()
    redo.click()
    wait_nodes(page, f"/terrain/region_{n}")
    page.get_by_role("button", name="Redo", exact=True).wait_for(timeout=WAIT_MS)
    assert page.get_by_role("button", name="Redo", exact=True).is_disabled()
    assert len(studio.scenario["regions"]) == n + 1
    page.keyboard.press("Control+z")  # the same by the keyboard
    page.wait_for_function(f"() => !({NODES})().includes('/terrain/region_{n}')", timeout=WAIT_MS)
    page.keyboard.press("Control+Shift+z")
    wait_nodes(page, f"/terrain/region_{n}")
    # the goal's numeric boxes: a typed x moves the goal gizmo; one off the regions is refused
    page.get_by_text("Start & goal", exact=True).first.click()
    goal_x = page.get_by_label("Goal x [m]", exact=True)
    goal_x.fill("2.1")
    goal_x.press("Enter")
    page.wait_for_function(
        "() => { const e = window.__viserMutable.nodePoseData['/goal'];"
        " return e && Math.abs(e.position[0] - 2.1) < 1e-6; }",
        timeout=WAIT_MS,
    )
    assert studio.scenario["goal"]["xy"][0] == pytest.approx(2.1)
    goal_x.fill("3.5")
    goal_x.press("Enter")
    page.get_by_text("goal x: feet").first.wait_for(timeout=WAIT_MS)
    assert studio.scenario["goal"]["xy"][0] == pytest.approx(2.1)
    page.wait_for_function(
        "(id) => Math.abs(+document.getElementById(id).value - 2.1) < 1e-6",
        arg=goal_x.get_attribute("id"),
        timeout=WAIT_MS,
    )  # the box shows the goal kept
    shot(page, "17_goal_box_refused.png")
    assert studio.undo() and studio.scenario["goal"]["xy"][0] == pytest.approx(2.0)
    click_button(page, "Plan")
    wait_nodes(page, "/plan/footholds/LF")
    assert len(studio.runner.payloads[-1]["regions"]) == n + 1
    # an invalid (degenerate) region: three clicks on one screen line map to one ground line
    click_button(page, "Draw region")
    _click_canvas(page, studio, [(0.12, 0.80), (0.17, 0.85), (0.22, 0.90)])
    page.wait_for_function(
        "() => window.__viserSceneTree.getState()['/drawing/edges'] !== undefined",
        timeout=WAIT_MS,
    )
    click_button(page, "Finish region")
    page.get_by_text("Region refused").first.wait_for(timeout=WAIT_MS)
    shot(page, "05_region_refused.png")
    assert len(studio.scenario["regions"]) == n + 1
    page.close()


def test_two_clients_agree_and_a_second_plan_is_refused(browser, studio):
    studio.runner.gate = threading.Event()
    a = open_page(browser, studio)
    b = open_page(browser, studio)
    click_button(a, "Plan")
    a.get_by_text("Planning").first.wait_for(timeout=WAIT_MS)
    wait_until(lambda: len(studio.runner.jobs) == 1, "a's plan was not submitted")
    click_button(b, "Plan")  # while the first runs (held by the gate)
    # the notice closes itself after 6 s, which a loaded machine can spend before the page
    # draws it (CI-like load, 2026-12-24): read it from the studio's record of what it sent
    # (as the drawn-region test does); the page shows it where it still can
    wait_notice(studio, "A plan is already running")
    shot(b, "06_second_plan_refused.png")
    assert len(studio.runner.jobs) == 1
    studio.runner.gate.set()
    for page in (a, b):
        wait_nodes(page, "/plan/footholds/LF", "/plan/com")
    na = sorted(n for n in a.evaluate(NODES) if n.startswith("/plan/"))
    nb = sorted(n for n in b.evaluate(NODES) if n.startswith("/plan/"))
    assert na == nb and na
    a.close()
    b.close()


def test_replay_file_opens_without_the_server(browser, studio, tmp_path):
    from tests.app.studio_fixtures import hand_plan

    studio.show_plan(hand_plan(studio.scenario))
    path = tmp_path / "replay.html"
    path.write_text(studio.replay_html(fps=10.0))
    page = browser.new_page(viewport={"width": 1200, "height": 800})
    page.goto(path.as_uri())
    wait_nodes(page, "/plan/com", "/plan/footholds/LF", "/robot")
    shot(page, "10_replay_offline.png")
    page.close()


# ----------------------------------------------------------------- panel state (issue 12)
def pick_scenario(page, name: str) -> None:
    """Choose ``name`` in the Scenario dropdown as a user does (open it, click the option)."""
    box = page.get_by_label("Built-in", exact=True)
    box.click()
    page.get_by_role("option", name=name, exact=True).click()


def edit_nodes(page) -> list[str]:
    return [n for n in page.evaluate(NODES) if n.startswith("/edit")]


def panel_text(page) -> str:
    return page.locator("body").inner_text()


def views_of(studio, n: int) -> list:
    """The ``n`` connected browsers' views, in the order they connected."""
    end = time.monotonic() + WAIT_MS / 1000
    while len(studio.views) < n and time.monotonic() < end:
        time.sleep(0.05)
    assert len(studio.views) == n
    return list(studio.views.values())


def test_scenario_switch_leaves_no_selection_or_gizmo_behind(browser, studio):
    page = open_page(browser, studio)
    (view,) = views_of(studio, 1)
    with studio._lock:  # a region selected, as a click on it does (test_studio covers clicks)
        view.selection.select(2)
    page.get_by_text("region 2, 4 corners").first.wait_for(timeout=WAIT_MS)
    wait_nodes(page, "/edit/move", "/edit/vertex_0")
    delete = page.get_by_role("button", name="Delete region", exact=True)
    assert delete.is_enabled()
    pick_scenario(page, "flat-littledog")
    page.wait_for_function(
        f"() => ({NODES})().filter(k => k.startsWith('/terrain/region_')).length === 1",
        timeout=WAIT_MS,
    )
    page.wait_for_function(f"() => !({NODES})().some(k => k.startsWith('/edit'))", timeout=WAIT_MS)
    page.get_by_text("region 2, 4 corners").wait_for(state="detached", timeout=WAIT_MS)
    assert delete.is_disabled()
    assert studio.scenario["name"] == "flat-littledog" and view.selection.selected is None
    names = page.evaluate(NODES)
    assert "/robot" in names and "/start" in names and "/goal" in names
    assert page.get_by_label("Built-in", exact=True).input_value() == "flat-littledog"
    shot(page, "11_scenario_switched.png")
    page.close()


def test_a_plan_missing_its_goal_shows_the_goal_error_and_message(browser, studio):
    def missed(plan: dict) -> dict:
        plan["status"], plan["message"] = "feasible", "the final stance is 0.09 m from the goal"
        plan["stats"]["goal_error_m"] = 0.09
        return plan

    studio.runner.edit_plan = missed
    page = open_page(browser, studio)
    click_button(page, "Plan")
    wait_nodes(page, "/plan/footholds/LF")
    n = sum(1 for f in studio.plan["footsteps"] if f["phase"] > 0)
    page.get_by_text(
        f"feasible, {n} steps in {studio.timeline.duration:.1f} s — final stance 9 cm from the goal"
    ).first.wait_for(timeout=WAIT_MS)
    page.get_by_text("the final stance is 0.09 m from the goal").first.wait_for(timeout=WAIT_MS)
    shot(page, "12_goal_missed_status.png")
    page.close()


def button_icon(page, label: str) -> str:
    """The class of the icon drawn on the button named ``label`` (tabler icon name)."""
    button = page.get_by_role("button", name=label, exact=True)
    return button.locator("svg").first.get_attribute("class") or ""


def time_slider_max(page) -> float:
    label = page.locator("label", has_text="Time [s]").first
    uuid = label.get_attribute("for")
    return float(page.locator(f"[id='{uuid}'] [role=slider]").get_attribute("aria-valuemax"))


def progress_value(page) -> float:
    return float(page.get_by_role("progressbar").first.get_attribute("aria-valuenow") or "nan")


def test_panel_follows_the_plan_slider_progress_play_button_and_upload(browser, studio, tmp_path):
    import json

    page = open_page(browser, studio)
    studio.runner.edit_plan = lambda p: hand_plan_cycles(p, 3)
    click_button(page, "Plan")
    wait_nodes(page, "/plan/footholds/LF")
    long = round(studio.timeline.duration, 2)
    page.wait_for_function(
        "(m) => [...document.querySelectorAll('[role=slider]')]"
        ".some(s => Math.abs(+s.getAttribute('aria-valuemax') - m) < 1e-6)",
        arg=long,
        timeout=WAIT_MS,
    )
    assert time_slider_max(page) == pytest.approx(long)
    studio.runner.edit_plan = lambda p: hand_plan_cycles(p, 1)
    click_button(page, "Plan")
    short = None
    end = time.monotonic() + WAIT_MS / 1000
    while time.monotonic() < end:
        if studio.timeline is not None and round(studio.timeline.duration, 2) < long:
            short = round(studio.timeline.duration, 2)
            break
        time.sleep(0.05)
    assert short is not None
    page.wait_for_function(
        "(m) => [...document.querySelectorAll('[role=slider]')]"
        ".some(s => Math.abs(+s.getAttribute('aria-valuemax') - m) < 1e-6)",
        arg=short,
        timeout=WAIT_MS,
    )
    assert time_slider_max(page) == pytest.approx(short)
    # Play then Pause: the label and the icon agree each time
    click_button(page, "Play")
    page.get_by_role("button", name="Pause", exact=True).wait_for(timeout=WAIT_MS)
    assert "player-pause" in button_icon(page, "Pause")
    click_button(page, "Pause")
    page.get_by_role("button", name="Play", exact=True).wait_for(timeout=WAIT_MS)
    assert "player-play" in button_icon(page, "Play")
    assert progress_value(page) == pytest.approx(100.0)
    # a switch: "No plan yet" under an empty bar
    pick_scenario(page, "flat-littledog")
    page.get_by_text("No plan yet").first.wait_for(timeout=WAIT_MS)
    page.wait_for_function(
        "() => +document.querySelector('[role=progressbar]').getAttribute('aria-valuenow') === 0",
        timeout=WAIT_MS,
    )
    # an upload: the dropdown names the file, not the built-in it replaced
    doc = dict(studio.scenario, name="my-walk")
    path = tmp_path / "my_walk.json"
    path.write_text(json.dumps(doc))
    page.locator("input[type=file]").first.set_input_files(str(path))
    page.get_by_text("Scenario loaded").first.wait_for(timeout=WAIT_MS)
    box = page.get_by_label("Built-in", exact=True)
    page.wait_for_function(
        "(id) => document.getElementById(id).value === 'uploaded: my_walk.json'",
        arg=box.get_attribute("id"),
        timeout=WAIT_MS,
    )
    assert box.input_value() == "uploaded: my_walk.json"
    shot(page, "13_uploaded_no_plan.png")
    page.close()


def hand_plan_cycles(plan: dict, cycles: int) -> dict:
    from tests.app.studio_fixtures import hand_plan

    return hand_plan(plan["scenario"], cycles=cycles)


def test_downloads_are_single_clicks_and_the_replay_has_no_gizmos(browser, studio, tmp_path):
    page = open_page(browser, studio)
    click_button(page, "Plan")
    wait_nodes(page, "/plan/footholds/LF")
    (view,) = views_of(studio, 1)
    with studio._lock:  # a selected region: its gizmos are in the live scene
        view.selection.select(2)
    wait_nodes(page, "/edit/move")
    page.get_by_text("Download", exact=True).first.click()  # open the folder
    files = {}
    for label in ("Scenario (.json)", "Plan (.json)", "Replay (.html)"):
        with page.expect_download(timeout=WAIT_MS) as dl:
            click_button(page, label)
        d = dl.value
        target = tmp_path / d.suggested_filename
        d.save_as(str(target))
        files[label] = target
    assert files["Scenario (.json)"].name == "stepping_stones-littledog.json"
    assert files["Plan (.json)"].name == "stepping_stones-littledog.plan.json"
    assert "window.__VISER_EMBED_DATA__" in files["Replay (.html)"].read_text()
    # no notice holding a second download button
    assert page.get_by_role("button", name="stepping_stones-littledog.json").count() == 0
    # the live scene keeps its gizmos; the replay shows none
    names = page.evaluate(NODES)
    assert "/start" in names and "/edit/move" in names
    replay = browser.new_page(viewport={"width": 1200, "height": 800})
    replay.goto(files["Replay (.html)"].as_uri())
    wait_nodes(replay, "/plan/com", "/plan/footholds/LF", "/robot")
    shown = replay.evaluate(
        "() => Object.entries(window.__viserSceneTree.getState())"
        ".filter(([k, v]) => v && v.effectiveVisibility !== false).map(([k]) => k)"
    )
    gizmos = [n for n in shown if (n + "/").split("/")[1] in ("start", "goal", "edit", "drawing")]
    assert gizmos == [], gizmos
    shot(replay, "14_replay_without_gizmos.png")
    replay.close()
    page.close()


def effective(page, name: str):
    """The node's visibility as the page draws it (parents included); None if not there."""
    return page.evaluate(
        "(n) => { const v = window.__viserSceneTree.getState()[n];"
        " return v ? v.effectiveVisibility !== false : null; }",
        name,
    )


def test_two_browsers_keep_their_own_layers_and_camera(browser, studio):
    from tests.app.studio_fixtures import hand_plan

    studio.show_plan(hand_plan(studio.scenario))
    a = open_page(browser, studio)
    b = open_page(browser, studio)
    for page in (a, b):
        wait_nodes(page, "/plan/footholds/LF", "/plan/order/step_1")
    end = time.monotonic() + WAIT_MS / 1000
    while len(studio.views) < 2 and time.monotonic() < end:
        time.sleep(0.05)
    assert len(studio.views) == 2
    a.get_by_text("Layers", exact=True).first.click()  # open a's folder
    a.get_by_label("footholds", exact=True).click()
    a.wait_for_function(
        "() => { const v = window.__viserSceneTree.getState()['/plan/footholds/LF'];"
        " return v && v.effectiveVisibility === false; }",
        timeout=WAIT_MS,
    )
    assert effective(b, "/plan/footholds/LF") is True  # b still shows them
    assert effective(a, "/plan/com") is True  # a hides that layer only
    b.get_by_text("Layers", exact=True).first.click()
    assert b.get_by_label("footholds", exact=True).is_checked()  # b's checkbox did not move
    assert not a.get_by_label("footholds", exact=True).is_checked()
    # a redraw of the plan keeps each browser's choice
    studio.show_plan(hand_plan(studio.scenario, step=0.05))
    a.wait_for_function(
        "() => { const v = window.__viserSceneTree.getState()['/plan/footholds/LF'];"
        " return v && v.effectiveVisibility === false; }",
        timeout=WAIT_MS,
    )
    assert effective(b, "/plan/footholds/LF") is True
    # camera presets move one browser's camera
    views = list(studio.views.values())
    before = [np.asarray(v.client.camera.position) for v in views]
    click_button(a, "Top view")

    def looks_down(v) -> bool:
        d = np.asarray(v.client.camera.position) - np.asarray(v.client.camera.look_at)
        return d[2] / np.linalg.norm(d) > 0.99

    end = time.monotonic() + WAIT_MS / 1000
    while not any(looks_down(v) for v in views) and time.monotonic() < end:
        time.sleep(0.05)
    down = [looks_down(v) for v in views]
    assert sum(down) == 1, down
    other = views[down.index(False)]
    np.testing.assert_allclose(other.client.camera.position, before[down.index(False)])
    a.get_by_text("Legend", exact=True).first.click()
    a.get_by_text("CoM path (plan)").first.wait_for(timeout=WAIT_MS)
    shot(a, "15_own_layers_top_view_legend.png")
    # selection and playback time are each browser's own too (the document stays shared)
    va, vb = views  # in the order they connected: a first
    assert va.client is not vb.client
    centre = np.mean(studio.scenario["regions"][2]["vertices"], axis=0)
    a.mouse.click(*screen_xy(a, "/terrain/region_2", centre))  # a clicks region 2
    wait_nodes(a, "/edit/move", "/edit/vertex_0", "/pick")  # gizmos and read-out label in a
    assert "/pick" not in b.evaluate(NODES)
    a.get_by_text("region 2, 4 corners").first.wait_for(timeout=WAIT_MS)
    assert edit_nodes(b) == [] and b.get_by_text("region 2, 4 corners").count() == 0
    assert vb.selection.selected is None and studio.selection.selected is None
    xa, xb = robot_x(a), robot_x(b)
    slider = time_slider(a)
    slider.focus()
    slider.press("End")  # a scrubs to the end of the walk with its own slider
    a.wait_for_function(
        "(x0) => { const e = window.__viserMutable.nodePoseData['/robot'];"
        " return e && e.position[0] > x0 + 0.05; }",
        arg=xa,
        timeout=WAIT_MS,
    )
    assert va.playhead.t == pytest.approx(studio.timeline.duration, abs=0.01)
    assert vb.playhead.t == 0.0 and robot_x(b) == pytest.approx(xb, abs=1e-9)
    assert float(time_slider(b).get_attribute("aria-valuenow")) == 0.0
    click_button(b, "Play")  # b plays; a stays where it scrubbed
    b.wait_for_function(
        "(x0) => { const e = window.__viserMutable.nodePoseData['/robot'];"
        " return e && e.position[0] > x0 + 0.03; }",
        arg=xb,
        timeout=WAIT_MS,
    )
    click_button(b, "Pause")
    assert va.playhead.t == pytest.approx(studio.timeline.duration, abs=0.01)
    assert not va.playhead.playing and robot_x(a) > xa + 0.05
    # space plays and pauses b (its Play button still has the focus: one toggle, not two)
    t_b = vb.playhead.t
    b.keyboard.press(" ")
    b.get_by_role("button", name="Pause", exact=True).wait_for(timeout=WAIT_MS)
    assert vb.playhead.playing and not va.playhead.playing
    b.keyboard.press(" ")
    b.get_by_role("button", name="Play", exact=True).wait_for(timeout=WAIT_MS)
    assert not vb.playhead.playing and vb.playhead.t != t_b  # it played (it may have looped)
    # Delete removes a's selected region (the document's: b's page loses it too)
    n = len(studio.scenario["regions"])
    a.keyboard.press("Delete")
    b.wait_for_function(f"() => !({NODES})().includes('/terrain/region_{n - 1}')", timeout=WAIT_MS)
    assert len(studio.scenario["regions"]) == n - 1 and va.selection.selected is None
    assert edit_nodes(a) == []
    # a click on a foothold in b reads it out in b (its View folder and a label there)
    steps = studio.plan["footsteps"]
    i = [k for k, s in enumerate(steps) if s["leg"] == "LF"][-1]
    number = sum(1 for s in steps[: i + 1] if s["phase"] > 0)
    p = steps[i]["position"]
    b.mouse.click(*screen_xy(b, "/plan/footholds/LF", [p[0], p[1], p[2] + 0.002]))
    b.get_by_text(f"step {number} (phase {steps[i]['phase']}), leg LF").first.wait_for(
        timeout=WAIT_MS
    )
    wait_nodes(b, "/pick")
    assert vb.gui_pick.content.startswith(f"step **{number}**")
    assert va.gui_pick.content.startswith("region **2**: μ ")  # a's: its click on region 2
    a.close()
    b.close()


#: the screen point [px] where the page draws point ``p`` [m] of node ``name`` (its three.js
#: object's world matrix, the camera's view and projection)
PROJECT = """([name, p]) => {
  const m = window.__viserMutable, o = m.nodeRefFromName[name], cam = m.camera;
  o.updateWorldMatrix(true, false);
  cam.updateMatrixWorld();
  const mul = (e, v) => [0, 1, 2, 3].map(
    (r) => e[r] * v[0] + e[4 + r] * v[1] + e[8 + r] * v[2] + e[12 + r] * v[3]);
  const w = mul(o.matrixWorld.elements, [p[0], p[1], p[2], 1]);
  const c = mul(cam.projectionMatrix.elements, mul(cam.matrixWorldInverse.elements, w));
  const r = m.canvas.getBoundingClientRect();
  return [r.left + (c[0] / c[3] + 1) / 2 * r.width, r.top + (1 - c[1] / c[3]) / 2 * r.height];
}"""


def screen_xy(page, name: str, p) -> tuple[float, float]:
    x, y = page.evaluate(PROJECT, [name, list(p)])
    return float(x), float(y)


def time_slider(page):
    """The thumb of this browser's Time [s] slider (role slider, aria-valuenow)."""
    uuid = page.locator("label", has_text="Time [s]").first.get_attribute("for")
    return page.locator(f"[id='{uuid}'] [role=slider]")


def uplot_widths(page) -> list[float]:
    """The drawn width [CSS px] of every uPlot chart on the page."""
    return page.evaluate(
        "() => [...document.querySelectorAll('.uplot canvas')]"
        ".map(c => c.getBoundingClientRect().width)"
    )


def test_plots_are_docked_wide_with_the_gait_diagram_step_buttons_and_loop(browser, studio):
    from app.studio.plots import DOCK_WIDTH_PX

    page = open_page(browser, studio)
    click_button(page, "Plan")
    wait_nodes(page, "/plan/footholds/LF")
    page.get_by_text("Gait phase diagram").first.wait_for(timeout=WAIT_MS)
    page.wait_for_function(
        "() => document.querySelectorAll('.uplot canvas').length >= 3", timeout=WAIT_MS
    )
    widths = uplot_widths(page)
    assert min(widths) > 0.7 * DOCK_WIDTH_PX, widths  # not ~250 px at the bottom of the panel
    (view,) = views_of(studio, 1)
    touchdowns = view.playhead.gait.touchdowns_s()
    click_button(page, "Next step")
    page.wait_for_function(
        "(t) => [...document.querySelectorAll('[role=slider]')]"
        ".some(s => Math.abs(+s.getAttribute('aria-valuenow') - t) < 0.006)",
        arg=round(float(touchdowns[0]), 2),
        timeout=WAIT_MS,
    )
    click_button(page, "Next step")
    click_button(page, "Next step")
    end = time.monotonic() + WAIT_MS / 1000
    while time.monotonic() < end and view.playhead.t != pytest.approx(touchdowns[2]):
        time.sleep(0.05)
    assert view.playhead.t == pytest.approx(touchdowns[2])
    click_button(page, "Previous step")
    while time.monotonic() < end and view.playhead.t != pytest.approx(touchdowns[1]):
        time.sleep(0.05)
    assert view.playhead.t == pytest.approx(touchdowns[1])
    assert view.playhead.loop
    page.get_by_label("Loop", exact=True).click()
    while time.monotonic() < end and view.playhead.loop:
        time.sleep(0.05)
    assert not view.playhead.loop
    # Page Down / Page Up step too (the arrow keys are viser's camera's)
    page.evaluate("() => document.activeElement && document.activeElement.blur()")
    page.keyboard.press("PageDown")
    while time.monotonic() < end and view.playhead.t != pytest.approx(touchdowns[2]):
        time.sleep(0.05)
    assert view.playhead.t == pytest.approx(touchdowns[2])
    page.keyboard.press("PageUp")
    while time.monotonic() < end and view.playhead.t != pytest.approx(touchdowns[1]):
        time.sleep(0.05)
    assert view.playhead.t == pytest.approx(touchdowns[1])
    page.mouse.move(800, 500)  # no tooltip over the panel
    shot(page, "19_plots_docked_gait_diagram.png")
    page.close()
