"""A terrain file uploaded in headless Chromium: the regions and the grey surface appear
(Playwright, Debian chromium; the helpers of tests/browser/test_studio_browser.py)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from tests.app.studio_fixtures import FakeRunner
from tests.browser.test_studio_browser import (
    CHROMIUM,
    HEAVY_SCENE_DPR,
    NODES,
    WAIT_MS,
    click_button,
    free_port,
    open_page,
    report_canvas,
    set_dpr,
    shot,
    wait_nodes,
    wait_until,
)

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"{CHROMIUM} not installed"),
]


@pytest.fixture
def studio():
    from app.studio import run_studio

    server, st, _ = run_studio(port=free_port(), api_port=None, block=False, runner=FakeRunner())
    st.url = f"http://127.0.0.1:{server.get_port()}"
    yield st
    st.close()
    server.stop()


def text_input(page, label: str):
    """viser 1.1.1's text inputs: the label's ``for`` does not name the input; the input
    follows its label."""
    return page.locator(f"xpath=//label[normalize-space()='{label}']/following::input[1]")


def test_an_uploaded_heightmap_shows_its_surface_and_regions(browser, studio):
    from terrains import data

    ex = data.EXAMPLES["stones_course"]
    page = open_page(browser, studio)
    page.set_viewport_size({"width": 1400, "height": 1000})  # the terrain folder in the shot
    report_canvas(page)
    wait_until(lambda: [(v.layout_px or (0, 0))[1] for v in studio.views.values()] == [1000.0],
               "the new canvas size did not reach the studio")  # fmt: skip
    set_dpr(page, HEAVY_SCENE_DPR)  # the layout framed: a 171 x 91 cell surface mesh ahead
    origin = "{},{}".format(*ex["origin"])
    text_input(page, "Origin X,Y [m]").fill(origin)
    text_input(page, "Min height [m]").fill(str(ex["min_height"]))
    wait_until(lambda: studio.gui_tf_origin.value == origin, "the origin did not reach the studio")
    wait_until(lambda: studio.gui_tf_min_height.value == str(ex["min_height"]), "min height")
    page.locator("input[type=file][accept*='.npy']").set_input_files(
        str(data.path("stones_course"))
    )
    # the new scenario adopted and its surface drawn (the source is set just before)
    wait_until(lambda: studio._surface_drawn is not None, "the upload did not reach the studio")
    n = len(studio.scenario["regions"])
    assert n == 11 and studio.scenario["terrain"]["file"] == "stones_course.npy"
    wait_nodes(page, "/surface/mesh", *(f"/terrain/region_{i}" for i in range(n)))
    # the built-in's regions beyond the new count are gone from the page
    page.wait_for_function(
        f"() => !({NODES})().some(k => k.startsWith('/terrain/region_')"
        f" && +k.split('_').pop() >= {n})",
        timeout=WAIT_MS,
    )
    assert any(t == "Terrain loaded" for t, _ in studio.notices)  # it closes itself in 8 s
    # the legend says the regions are coloured by slope
    page.get_by_text("Legend", exact=True).first.click()
    page.get_by_text("regions coloured by slope").first.wait_for(timeout=WAIT_MS)
    for folder in ("Scenario", "Plan", "Playback"):  # folded: the terrain folder shows
        page.get_by_text(folder, exact=True).first.click()
    # the middle stone's region deleted, then grown again by a click on the surface there
    regions = studio.region_objects()
    middle = np.mean([r.centroid for r in regions], axis=0)
    k = int(np.argmin([np.linalg.norm(r.centroid[:2] - middle[:2]) for r in regions]))
    stone = regions[k].centroid
    with studio._lock:
        studio._select(k)
        studio._on_delete(type("Ev", (), {"client": None})())
    wait_nodes(page, f"/terrain/region_{n - 2}")
    page.wait_for_function(
        f"() => !({NODES})().includes('/terrain/region_{n - 1}')", timeout=WAIT_MS
    )
    click_button(page, "Grow region (click)")
    wait_until(lambda: studio.growing, "grow mode did not start")
    # the grey surface shows where the stone's region was (shot() waits for the camera)
    shot(page, "16_terrain_file_grow.png", dpr=HEAVY_SCENE_DPR)
    (client,) = [v.client for v in studio.views.values()]
    fx, fy = screen_of(client.camera, stone)
    box = page.locator("canvas").first.bounding_box()
    assert box is not None and 0 < fx < 1 and 0 < fy < 1, (fx, fy)
    page.mouse.click(box["x"] + fx * box["width"], box["y"] + fy * box["height"])
    wait_until(lambda: any(t == "Region grown" for t, _ in studio.notices), str(studio.notices))
    assert len(studio.scenario["regions"]) == n
    assert studio.region_objects()[-1].contains_xy(stone[:2])
    wait_nodes(page, f"/terrain/region_{n - 1}")
    page.close()


def screen_of(camera, point) -> tuple[float, float]:
    """Where the world ``point`` [m] is on the canvas (fractions, 0 at the top left), from a
    viser client's camera (OpenCV frame: x right, y down, z forward; vertical fov)."""
    from viser import transforms as tf

    R = tf.SO3(np.asarray(camera.wxyz)).as_matrix()
    p = R.T @ (np.asarray(point, float) - np.asarray(camera.position, float))
    t = math.tan(0.5 * camera.fov)
    return 0.5 + 0.5 * p[0] / (p[2] * t * camera.aspect), 0.5 + 0.5 * p[1] / (p[2] * t)
