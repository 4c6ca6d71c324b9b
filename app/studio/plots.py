"""The plots (gait phase diagram, CWC margin, |k_G|₁ and, after a MuJoCo check, the
per-leg foothold error) with a cursor at the playback time, in a wide panel of their own.

:class:`Plots` owns its widgets, the plotted series and when the cursor was last sent; the
studio hands it the shown plan's timeline (and its gait diagram) and the playback time. A
browser's plots live in a viser panel of their own (``gui.add_panel``) docked on the left
edge, :data:`DOCK_WIDTH_PX` wide: the user can move, float, resize or minimise it. Without a
plan it is minimised (a rail at the edge) and holds a note; a plan expands it again (the
cameras of browsers that did not move theirs are framed again for the narrower canvas).
Above the plots a time slider scrubs this browser's playback (the cursor you drag); the
studio's own plots (never shown) stay in the hidden Plots folder.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import viser
from viser import uplot

from app import studio_scene as geo
from app.studio.compare import error_steps
from app.studio_gait import BAR_HALF, GaitDiagram, bar_rows, phase_ticks, row_base
from app.studio_timeline import Timeline

#: plot-cursor refresh rate while playing [Hz]
PLOT_HZ = 5.0
#: width of the docked plots panel [CSS px]
DOCK_WIDTH_PX = 540
#: the gait diagram's height: per leg row, and for the title and the two axes [CSS px]
GAIT_ROW_PX, GAIT_AXIS_PX = 30, 110
#: width-to-height ratio of the margin and |k_G|₁ plots
LINE_ASPECT = 2.4
#: the cursor's series (its own 0..1 scale)
#: the plots panel without a plan
NO_PLAN = "The gait phase diagram, CWC margin and |k_G|₁ of a plan appear here: press **Plan**."
NO_POINTS: uplot.Series_Points = {"show": False}
CURSOR_SERIES: uplot.Series = {
    "label": "now",
    "stroke": "rgb(0,0,0)",
    "width": 1.5,
    "scale": "cursor",
    "points": NO_POINTS,
}


class Plots:
    """The three plots of the shown plan.

    Args:
        gui: the panel to add the plots to (a browser's ``client.gui``).
        shown: False for plots kept but never shown (the studio's own playhead's): they go
            in the folder open when they are made, not in a panel.
        on_scrub: called with a time [s] when the user drags the plots' time slider.
    """

    def __init__(
        self,
        gui: viser.GuiApi,
        shown: bool = True,
        on_scrub: Callable[[float], None] | None = None,
    ):
        self._gui = gui
        self.shown = shown
        self._on_scrub = on_scrub
        self.panel = gui.add_panel() if shown else None
        ctx: Any = contextlib.nullcontext()
        if self.panel is not None:
            ctx = self.panel.add_tab("Plots", icon=viser.Icon.CHART_LINE)
            self.panel.dock_left()
            self.panel.set_width(DOCK_WIDTH_PX)
        self._minimised = False  # the panel was minimised by :meth:`hide` (not the user)
        with ctx:
            self.gui_note = gui.add_markdown(NO_PLAN, visible=shown)
            self.gui_time = gui.add_slider(
                "Cursor [s]", min=0.0, max=1.0, step=0.01, initial_value=0.0, visible=False
            )
            self.gait = self._empty("Gait phase diagram: stance (bars) / swing (gaps)")
            self.margin = self._empty("CWC margin")
            self.k = self._empty("|k_G|_1 [N m s]")
            self.foothold = self._empty("MuJoCo check: foothold error [mm] per touch-down")
        self._scrubbing = False  # the slider is being set from code
        self.gui_time.on_update(self._on_time)
        #: plot key -> (t [s], rows, uPlot series, hold) of the shown plan
        self._data: dict[str, tuple[np.ndarray, list[Any], list[Any], bool]] = {}
        self._last = 0.0  # [s] time.monotonic() when the cursor was last sent
        self._t_now = 0.0  # [s] the cursor's time
        self.dirty = False  # a cursor move waits to be sent (the playback thread sends it)
        self._show_controls(False)  # no plan yet (show() follows at once if there is one)

    def _empty(self, title: str):
        return self._gui.add_uplot(
            (np.zeros(2), np.zeros(2)),
            ({"label": "t [s]"}, {"label": "-"}),
            title=title,
            aspect=LINE_ASPECT,
            scales={"x": {"time": False}, "cursor": {"range": (0.0, 1.0)}},
            visible=False,
        )

    def _on_time(self, ev) -> None:
        if self._scrubbing or ev.client is None or self._on_scrub is None:
            return
        self._on_scrub(float(self.gui_time.value))

    def show(self, tl: Timeline, t_now: float, gait: GaitDiagram) -> None:
        """Plot timeline ``tl`` (and its gait diagram ``gait``) with the cursor at ``t_now``."""
        if not self.shown:  # never shown (the studio's own playhead): nothing to send
            return
        t = tl.t
        self._data = {"gait": self._gait_data(gait)}
        if tl.margin is not None:
            rows = [tl.margin]
            ser = [
                {"label": "t [s]"},
                {"label": "CWC plan", "stroke": "rgb(255,170,0)", "width": 2},
            ]
            if tl.zmp_margin is not None and len(tl.zmp_margin) == len(t):
                rows.append(tl.zmp_margin)
                ser.append({"label": "ZMP baseline", "stroke": "rgb(200,0,200)", "width": 2})
            self._data["margin"] = (t, rows, ser, False)
            assert tl.k_l1 is not None  # a motion has both
            rows = [tl.k_l1]
            ser = [
                {"label": "t [s]"},
                {"label": "|k_G|_1", "stroke": "rgb(30,120,220)", "width": 2},
            ]
            if tl.k_bound is not None:
                rows.append(tl.k_bound)
                ser.append(
                    {"label": "bound s", "stroke": "rgb(120,120,120)", "width": 1, "dash": [4, 4]}
                )
            unit, scale = k_unit(rows)
            self._data["k"] = (t, [r * scale for r in rows], ser, False)
            title = f"|k_G|_1 [{unit}]"
            if self.k.title != title:
                self.k.title = title
        top = max(round(tl.duration, 2), 0.01)
        if self.gui_time.max != top:
            self.gui_time.max = top
        self._show_controls(True)
        self.update(t_now, force=True)

    def set_check(
        self,
        series: dict[str, tuple[np.ndarray, np.ndarray]] | None,
        duration_s: float = 0.0,
        tolerance_mm: float | None = None,
    ) -> None:
        """Plot a MuJoCo check's foothold errors (per leg: planned touch-down times [s],
        errors [mm], :func:`app.studio.compare.foothold_errors`; legs in contract order, so
        in the footholds' colours), each leg a step line holding its last touch-down's error,
        with the check's tolerance dashed; None: no check (the plot goes)."""
        if not self.shown:
            return
        if series is None:
            self._data.pop("foothold", None)
        else:
            x, rows = error_steps(series, duration_s)
            ser: list[Any] = [{"label": "t [s]"}] + [
                {
                    "label": leg,
                    "stroke": "rgb({},{},{})".format(*geo.leg_color(i)),
                    "width": 2,
                    "points": NO_POINTS,
                }
                for i, leg in enumerate(series)
            ]
            if tolerance_mm is not None:
                rows.append(np.full(len(x), float(tolerance_mm)))
                ser.append(
                    {
                        "label": "tolerance",
                        "stroke": "rgb(200,0,0)",
                        "width": 1,
                        "dash": [4, 4],
                        "points": NO_POINTS,
                    }
                )
            self._data["foothold"] = (x, rows, ser, True)
        self.update(self._t_now, force=True)

    def _gait_data(self, gait: GaitDiagram) -> tuple[np.ndarray, list[Any], list[Any], bool]:
        """The gait diagram's uPlot set-up (axes, scales, height by leg count) and data."""
        L = len(gait.legs)
        x, rows = bar_rows(gait)
        series = [{"label": "t [s]"}] + [
            {
                "label": leg,
                "stroke": "rgb({},{},{})".format(*geo.leg_color(i)),
                "fill": "rgba({},{},{},0.75)".format(*geo.leg_color(i)),
                "fillTo": row_base(L, i),
                "width": 1,
                "points": NO_POINTS,
            }
            for i, leg in enumerate(gait.legs)
        ]
        h = self.gait
        axes: tuple[uplot.Axis, ...] = (
            {"label": "t [s]"},
            {
                "splits": tuple(float(L - i) for i in range(L)),
                "values": tuple(gait.legs),
                "size": 40,
            },
        )
        splits, labels = phase_ticks(gait)
        if splits:  # stage 1's phase index above the time axis (the thesis' x axis)
            phase_axis: uplot.Axis = {
                "scale": "x",
                "side": 0,
                "label": "phase",
                "labelSize": 18,
                "size": 24,
                "splits": splits,
                "values": labels,
                "grid": {"show": False},
            }
            axes += (phase_axis,)
        scales: dict[str, uplot.Scale] = {
            "x": {"time": False},
            "y": {"range": (1.0 - BAR_HALF - 0.25, L + BAR_HALF + 0.25)},
            "cursor": {"range": (0.0, 1.0)},
        }
        if h.axes != axes:
            h.axes = axes
        if h.scales != scales:
            h.scales = scales
        if h.legend != {"show": False}:
            h.legend = {"show": False}  # the legs are the y axis
        height = GAIT_AXIS_PX + GAIT_ROW_PX * L
        if h.height != height:
            h.height = height
        return x, rows, series, True

    def _show_controls(self, plan: bool) -> None:
        """The slider with a plan, the note without; without a plan the panel is minimised
        (a rail: the 3D view gets the width back), a plan expands it again if this did."""
        if not self.shown:
            return
        if self.panel is not None and plan and self._minimised:
            self.panel.expand()
            self._minimised = False
        elif self.panel is not None and not plan and not self._minimised:
            self.panel.minimize()
            self._minimised = True
        if self.gui_time.visible != plan:
            self.gui_time.visible = plan
        if self.gui_note.visible == plan:
            self.gui_note.visible = not plan

    def hide(self) -> None:
        """No plan: no plots, the note says why."""
        self._data, self.dirty = {}, False
        for h in (self.gait, self.margin, self.k, self.foothold):
            h.visible = False
        self._show_controls(False)

    def update(self, t_now: float, force: bool = False) -> None:
        """Move the cursor to ``t_now`` [s], at most :data:`PLOT_HZ` times a second unless
        ``force`` (a later call, or the playback thread, sends a skipped move)."""
        if not self.shown:  # never shown (the studio's own playhead): nothing to send
            self.dirty = False
            return
        self._t_now = t_now
        now = time.monotonic()
        if not force and now - self._last < 1.0 / PLOT_HZ:
            self.dirty = True
            return
        self._last = now
        self.dirty = False
        plots = (("gait", self.gait), ("margin", self.margin), ("k", self.k))
        for key, h in plots + (("foothold", self.foothold),):
            if key not in self._data:
                h.visible = False
                continue
            t, rows, series, hold = self._data[key]
            x, ys = _with_cursor(t, rows, t_now, hold=hold)
            h.series = tuple(series) + (CURSOR_SERIES,)
            h.data = (x, *ys)
            h.visible = self.shown
        if self._data and self.gui_time.value != round(t_now, 2):
            self._scrubbing = True
            try:
                self.gui_time.value = round(min(t_now, self.gui_time.max), 2)
            finally:
                self._scrubbing = False

    def remove(self) -> None:
        """The plots panel goes (a browser that left)."""
        if self.panel is not None:
            self.panel.remove()


def k_unit(rows: list[np.ndarray]) -> tuple[str, float]:
    """The unit of the |k_G|₁ plot and the factor from N m s: mN m s when every value is
    under 0.1 N m s (uPlot's ticks would read 0, 0.001, 0.001 …)."""
    top = max((float(np.nanmax(np.abs(r))) for r in rows if len(r)), default=0.0)
    return ("mN m s", 1e3) if top < 0.1 else ("N m s", 1.0)


def _with_cursor(
    t: np.ndarray, rows: list[np.ndarray], t_now: float, hold: bool = False
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Insert three samples at ``t_now`` so uPlot draws a vertical 'now' line.

    uPlot gets float arrays (no nulls), so the cursor is a series on its own 0..1 scale: 0
    everywhere (the bottom edge) and 0, 1, 0 at the inserted samples (a vertical stroke). The
    data series get their interpolated values there (``hold``: the value of the sample
    before, for piecewise-constant series such as the gait bars, whose edges are two samples
    at one time); their knots are untouched.
    """
    t = np.asarray(t, float)
    k = int(np.searchsorted(t, t_now, side="right" if hold else "left"))
    x = np.concatenate([t[:k], [t_now] * 3, t[k:]])
    ys = []
    for r in rows:
        r = np.asarray(r, float)
        v = float(r[max(k - 1, 0)]) if hold else float(np.interp(t_now, t, r))
        ys.append(np.concatenate([r[:k], [v] * 3, r[k:]]))
    cursor = np.zeros(len(x))
    cursor[k + 1] = 1.0
    ys.append(cursor)
    return x, ys
