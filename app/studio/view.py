"""Each browser's own view: the layers it shows, its camera presets, the legend, its
selected region and its playback time.

The document (scenario, plan, job) is shared by every browser; what one viewer chooses to
look at is not. A :class:`ClientView` per connected client holds that choice in viser's
per-client API: its panel widgets are ``client.gui`` (another browser does not see its
checkboxes, slider or selection move), a hidden layer is a client-scoped frame in
``client.scene`` with the name of the layer's root (viser draws a client's own node in place
of the shared one of that name, for that client only, so the shared subtree under it is
hidden there), the presets move ``client.camera``. Its :class:`app.studio.playhead.Playhead`
draws the robot, the CoM now, the cones and the check's robot at its own time in
``client.scene``; its :class:`app.studio.selection.Selection` puts its gizmos there.
"""

from __future__ import annotations

import logging
import math
import time
from typing import Any

import numpy as np
import viser

from app import studio_scene as geo
from app.studio.base import StudioBase
from app.studio.compare import SIM_MODES
from app.studio.layers import (
    COM_COLOR,
    CONE_COLOR,
    GOAL_COLOR,
    LAYER_ROOTS,
    LAYERS,
    ROUTE_COLOR,
    SIM_COLOR,
    START_COLOR,
    ZMP_COLOR,
    ZMP_COM_COLOR,
)
from app.studio.playhead import OWN_ROOTS, Playhead
from app.studio.readout import PICK_HINT
from app.studio.selection import Selection
from app.studio.surface import SLOPE_TICKS, SURFACE_COLOR, slope_color

log = logging.getLogger(__name__)

#: how often a following camera is moved while the robot walks [Hz]
FOLLOW_HZ = 10.0
#: camera reports this soon after the studio moved the camera may predate the move [s]
AUTO_GRACE_S = 1.0
#: a reported canvas of the same aspect ratio as the page's layout, to this fraction, is that
#: layout at another resolution, not a new layout (see ClientView.layout_px)
SAME_ASPECT = 0.01
#: μ values shown on the legend's colour scale
MU_TICKS = (0.2, 0.4, 0.6, 0.8, 1.0, 1.2)


def _chip(rgb, mark: str = "■") -> str:
    return '<span style="color:rgb({},{},{})">{}</span>'.format(*rgb, mark)


def legend_markdown(legs: tuple[str, ...] | list[str], by_slope: bool = False) -> str:
    """The legend (markdown): every line and marker colour of the scene, and the regions'
    colour scale: μ, or the slope when ``by_slope`` (over a terrain file's grey surface)."""
    feet = " ".join(f"{_chip(geo.leg_color(i), '●')} {leg}" for i, leg in enumerate(legs))
    if by_slope:
        ticks = " ".join(f"{_chip(slope_color(math.radians(d)))}{d}°" for d in SLOPE_TICKS)
        scale = f"regions coloured by slope: {ticks}; {_chip(SURFACE_COLOR)} the file's surface"
    else:
        scale = "terrain friction μ: " + " ".join(
            f"{_chip(geo.mu_color(m))}{m:g}" for m in MU_TICKS
        )
    rows = [
        f"{_chip(COM_COLOR, '━')} CoM path (plan), {_chip(COM_COLOR, '●')} CoM now",
        f"{_chip(ZMP_COM_COLOR, '━')} ZMP baseline CoM, {_chip(ZMP_COLOR, '━')} its ZMP",
        f"footholds and swing arcs by leg: {feet}",
        f"{_chip(ROUTE_COLOR, '━')} the trunk's route where it leaves the straight line "
        f"({_chip(ROUTE_COLOR, '●')} way points)",
        "numbers: step order (one left out where it would cover another)",
        f"{_chip(CONE_COLOR, '▲')} friction cones, arrows: contact forces (leg colour)",
        f"{_chip(SIM_COLOR)} MuJoCo check (simulated robot)",
        f"{_chip(START_COLOR, '➜')} start, {_chip(GOAL_COLOR, '➜')} goal",
        scale,
    ]
    return "  \n".join(rows)


class ClientView:
    """One browser's view choices (its panel folder, hidden layers, camera, selection and
    playback).

    Args:
        studio: the studio (for the scene's extent, the robot and the default layers).
        client: the viser client handle of the browser.
        order: the folder's place in the panel (between the shared folders).
    """

    def __init__(self, studio: ViewMixin, client: viser.ClientHandle, order: float):
        self.studio, self.client = studio, client
        self.layers = dict(studio.layers)  # this browser's layer choice (name -> shown)
        self._shadows: dict[str, list[Any]] = {}  # a hidden layer's client-scoped frames
        self.following = False
        self._last_follow = 0.0
        gui = client.gui
        with gui.add_folder("View", order=order):
            self.gui_pick = gui.add_markdown(PICK_HINT)  # the last click's read-out
            self.gui_frame = gui.add_button("Frame the walk", icon=viser.Icon.FOCUS_CENTERED)
            self.gui_top = gui.add_button("Top view", icon=viser.Icon.MAP_2)
            self.gui_follow = gui.add_checkbox("Follow the robot", False)
            #: the check's recorded robot: beside the plan's, over it, or hidden
            self.sim_mode = "offset" if self.layers["MuJoCo check"] else "hidden"
            self.gui_sim = gui.add_dropdown(
                "Simulation",
                SIM_MODES,
                initial_value=self.sim_mode,
                hint="The MuJoCo check's robot (orange): offset to the left of the plan's "
                "robot, drawn over it, or hidden",
            )
            with gui.add_folder("Layers", expand_by_default=False):
                self.gui_layers = {
                    name: gui.add_checkbox(name, self.layers[name]) for name in LAYERS
                }
            with gui.add_folder("Legend", expand_by_default=False):
                self.gui_legend = gui.add_markdown(
                    legend_markdown(studio.legs(), studio.slope_coloured())
                )
        #: (preset, position [m], canvas size [px]) of the camera the studio last set; None once
        #: the user moved it. First the shared initial camera, framed for a page without dock
        self._auto: tuple[str, np.ndarray, tuple[float, float]] | None = (
            "oblique",
            np.asarray(studio.server.initial_camera.position, float),
            geo.FRAMING_CANVAS_PX,
        )
        self._auto_t = time.monotonic()  # [s] when it was set
        self._reported = False  # the browser has reported its camera and canvas size
        #: the canvas size [px] the framing uses (:meth:`_note_canvas`)
        self.layout_px: tuple[float, float] | None = None
        on_camera = getattr(client.camera, "on_update", None)  # (a test's stand-in has none)
        if on_camera is not None:
            on_camera(self._on_camera)
        self.gui_frame.on_click(lambda _: self.frame("oblique"))
        self.gui_top.on_click(lambda _: self.frame("top"))
        self.gui_follow.on_update(lambda _: self._on_follow())
        self.gui_sim.on_update(lambda _: self.set_sim_mode(str(self.gui_sim.value)))
        for name, h in self.gui_layers.items():
            h.on_update(lambda _, name=name, h=h: self.set_layer(name, bool(h.value)))
        for name, on in self.layers.items():
            if not on:
                self._hide(name)
        self.selection = Selection(studio, client)
        self.playhead = Playhead(studio, client, self.layers, client=client)
        self.playhead.drawn.sim_mode = self._shown_mode
        self.playhead.refresh()  # its own robot, at the start or at 0 of the shown plan
        if on_camera is not None and _canvas_px(client.camera) is not None:
            # viser connects a client once its first camera report is in, before this view
            # listens: that report is the page's first, framed for its canvas like later ones
            self._on_camera(client.camera)

    # ----------------------------------------------------------------- simulation
    @property
    def _shown_mode(self) -> str:
        """How the recorded robot is placed when shown (hidden: where it was last shown)."""
        return self.sim_mode if self.sim_mode != "hidden" else self._last_shown

    _last_shown = "offset"

    def set_sim_mode(self, mode: str) -> None:
        """Draw the check's recorded robot beside the plan's robot (``"offset"``), over it
        (``"overlay"``), or not at all (``"hidden"``: the *MuJoCo check* layer off), in this
        browser only."""
        if mode not in SIM_MODES:
            raise ValueError(f"simulation mode {mode!r}: choose one of {SIM_MODES}")
        self.sim_mode = mode
        if mode != "hidden":
            self._last_shown = mode
            self.playhead.drawn.sim_mode = mode
        if self.gui_sim.value != mode:
            self.gui_sim.value = mode
        if self.layers["MuJoCo check"] != (mode != "hidden"):
            self.set_layer("MuJoCo check", mode != "hidden")
        if self.studio.timeline is not None:
            self.playhead.set_time(self.playhead.t)  # the recorded robot where it now goes

    # ----------------------------------------------------------------- layers
    def set_layer(self, name: str, on: bool) -> None:
        """Show or hide layer ``name`` in this browser only."""
        self.layers[name] = on
        if name == "MuJoCo check" and on != (self.sim_mode != "hidden"):
            self.set_sim_mode(self._last_shown if on else "hidden")
        self.playhead.set_layer(name, on)  # its own robot, CoM now, cones (client.scene)
        if on:
            for h in self._shadows.pop(name, []):
                h.remove()  # the shared node of that name is drawn again, as it is now
        elif name not in self._shadows:
            self._hide(name)
        if self.gui_layers[name].value != on:
            self.gui_layers[name].value = on

    def _hide(self, name: str) -> None:
        own = {n for names in OWN_ROOTS.values() for n in names}  # the playhead's nodes
        self._shadows[name] = [
            self.client.scene.add_frame(root, show_axes=False, visible=False)
            for root in LAYER_ROOTS[name]
            if root not in own
        ]

    # ----------------------------------------------------------------- camera
    def frame(self, view: str = "oblique") -> None:
        """Point this browser's camera at the walk (``"oblique"``) or straight down (``"top"``)."""
        cam = self.client.camera
        canvas = self._note_canvas(_canvas_px(cam))
        pos, look = geo.camera_view(self.studio.walk_points(), view, canvas_px=canvas)
        self._auto = (view, np.asarray(pos, float), canvas or geo.FRAMING_CANVAS_PX)
        self._auto_t = time.monotonic()
        cam.up_direction = (0.0, 0.0, 1.0)
        cam.position = tuple(pos)  # position first: setting it carries look_at along
        cam.look_at = tuple(look)

    def _on_camera(self, cam) -> None:
        """A camera report: while the camera is where the studio last put it (the user has
        not moved it), a canvas whose width changed (the plots panel docked beside it, a
        window resized) is framed again for its new width."""
        canvas = self._note_canvas(_canvas_px(cam))
        first = not self._reported and canvas is not None
        self._reported = self._reported or canvas is not None
        if self._auto is None:
            return
        view, pos, canvas0 = self._auto
        try:
            moved = np.linalg.norm(np.asarray(cam.position) - pos) > 1e-3
        except AssertionError:  # no report yet
            return
        if first:  # the page's first camera (viser's default or the initial one): frame it
            self._frame_quietly(view)
        # a report sent before the studio's last move may arrive just after it: not a move
        elif moved and time.monotonic() - self._auto_t > AUTO_GRACE_S:
            self._auto = None  # the user's camera from now on (until a preset)
        elif canvas is not None and any(abs(a - b) > 0.05 * b for a, b in zip(canvas, canvas0)):
            self._frame_quietly(view)

    def _note_canvas(self, reported: tuple[float, float] | None) -> tuple[float, float] | None:
        """The canvas size the framing uses, given the one the browser just reported.

        viser reports the canvas in drawing-buffer pixels, CSS size times the page's
        device-pixel ratio, and that ratio changes on its own: viser's adaptive resolution
        lowers it by up to a quarter while frames are slow (software WebGL), and a page may
        fix it (``?fixedDpr=``). A report with the layout's aspect ratio is the same layout
        at another resolution and keeps the layout's size, so the walk is not framed again
        (nor framed otherwise by the next preset) for a change nobody sees; another aspect
        ratio is a new layout (the plots panel docked, the window resized). Not knowable from
        the report: the ratio itself (viser does not send it), so a high-density screen's
        first report reads as a larger canvas, and a layout changed at a lowered resolution
        as a smaller one."""
        if reported is None:
            return self.layout_px
        old = self.layout_px
        if old is None or abs(reported[0] / reported[1] - old[0] / old[1]) > SAME_ASPECT * (
            old[0] / old[1]
        ):
            self.layout_px = reported
        return self.layout_px

    def _frame_quietly(self, view: str) -> None:
        try:
            self.frame(view)
        except Exception:  # a client that just left
            log.debug("camera of a closed client", exc_info=True)

    def _on_follow(self) -> None:
        self.following = bool(self.gui_follow.value)
        if self.following:
            self._last_follow = 0.0
            self.follow(self.playhead.robot_base())

    def follow(self, base: np.ndarray | None) -> None:
        """Keep the robot's trunk ``base`` [m] at the centre of the view, from where the user
        put the camera (at most :data:`FOLLOW_HZ` moves a second)."""
        now = time.monotonic()
        if not self.following or base is None or now - self._last_follow < 1.0 / FOLLOW_HZ:
            return
        self._last_follow = now
        cam = self.client.camera
        try:
            offset = np.asarray(cam.position) - np.asarray(cam.look_at)
        except AssertionError:  # the browser has not reported its camera yet
            return
        base = np.asarray(base, float)
        cam.position = tuple(base + offset)  # carries look_at along
        cam.look_at = tuple(base)

    def set_legend(self, legs, by_slope: bool = False) -> None:
        text = legend_markdown(legs, by_slope)
        if self.gui_legend.content != text:
            self.gui_legend.content = text


def _canvas_px(camera) -> tuple[float, float] | None:
    """The canvas (width, height) [px] a browser's camera reported (None before its first
    report)."""
    try:
        w, h = float(camera.image_width), float(camera.image_height)
    except (AssertionError, AttributeError):
        return None
    return (w, h) if w > 0 and h > 0 else None


class ViewMixin(StudioBase):
    """The views of the connected browsers (:class:`ClientView`), and the shared initial
    camera (the walk framed from behind-left, above)."""

    views: dict[int, ClientView]  # by client id

    def _start_views(self, order: float) -> None:
        self._view_order = order
        self.server.on_client_connect(self._on_connect)
        self.server.on_client_disconnect(self._on_disconnect)

    def _on_connect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            try:
                self.views[client.client_id] = ClientView(self, client, self._view_order)
            except Exception:  # a browser that left while its folder was being made
                log.debug("view of a closed client", exc_info=True)

    def _on_disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            self.views.pop(client.client_id, None)

    def legs(self) -> tuple[str, ...]:
        """The shown robot's leg names (contract order)."""
        return tuple(leg.name for leg in self._robot_model().legs)

    def walk_points(self) -> np.ndarray:
        """Points [m] a camera should frame: the plan's footholds, or start and goal."""
        pts = [
            [*self.scenario[w]["xy"], self._ground_z(self.scenario[w]["xy"])]
            for w in ("start", "goal")
        ]
        if self.plan is not None:
            pts += [f["position"] for f in self.plan["footsteps"]]
        return np.asarray(pts, float)

    def robot_base(self) -> np.ndarray | None:
        """The drawn robot's trunk position [m] now."""
        node = self.server.scene.get_handle_by_name("/robot")
        return None if node is None else np.asarray(node.position, float)

    def _camera_view(self) -> tuple[np.ndarray, np.ndarray]:
        """(position, look_at) framing the walk (start and goal, the plan's footholds)."""
        return geo.camera_view(self.walk_points(), "oblique")

    def _frame_camera(self, client=None) -> None:
        """The initial camera frames the walk; every browser's camera (or ``client``'s) too."""
        pos, look = self._camera_view()
        self.server.initial_camera.position = tuple(pos)
        self.server.initial_camera.look_at = tuple(look)
        views = list(self.views.values())
        for v in views if client is None else [v for v in views if v.client is client]:
            try:
                v.frame("oblique")
            except Exception:  # a client that just left
                log.debug("camera of a closed client", exc_info=True)

    def _update_views(self) -> None:
        """After a robot or terrain file change: the legend names the new robot's legs and
        the regions' colour scale."""
        legs, by_slope = self.legs(), self.slope_coloured()
        for v in list(self.views.values()):
            try:
                v.set_legend(legs, by_slope)
            except Exception:
                log.debug("legend of a closed client", exc_info=True)
