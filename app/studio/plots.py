"""The panel's plots (gait, CWC margin, |k_G|₁) with a cursor at the playback time.

:class:`Plots` owns its widgets, the plotted series and when the cursor was last sent; the
studio hands it the shown plan's timeline and the playback time.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import viser

from app import studio_scene as geo
from app.studio_timeline import Timeline

#: plot-cursor refresh rate while playing [Hz]
PLOT_HZ = 5.0


class Plots:
    """The three plots of the shown plan, in the panel folder open when it is made.

    Args:
        gui: the panel to add the plots to (a browser's ``client.gui``).
        shown: False for plots kept but never shown (the studio's own playhead's).
    """

    def __init__(self, gui: viser.GuiApi, shown: bool = True):
        self._gui = gui
        self.shown = shown
        self.gait = self._empty("Gait: contact (high) / swing (low)")
        self.margin = self._empty("CWC margin")
        self.k = self._empty("|k_G|_1 [N m s]")
        #: plot key -> (t [s], rows, uPlot series) of the shown plan
        self._data: dict[str, tuple[np.ndarray, list[Any], list[Any]]] = {}
        self._last = 0.0  # [s] time.monotonic() when the cursor was last sent
        self.dirty = False  # a cursor move waits to be sent (the playback thread sends it)

    def _empty(self, title: str):
        return self._gui.add_uplot(
            (np.zeros(2), np.zeros(2)),
            ({"label": "t [s]"}, {"label": "-"}),
            title=title,
            aspect=2.0,
            scales={"x": {"time": False}, "cursor": {"range": (0.0, 1.0)}},
            visible=False,
        )

    def show(self, tl: Timeline, t_now: float) -> None:
        """Plot timeline ``tl`` with the cursor at ``t_now`` [s]."""
        t = tl.t
        series = [{"label": "t [s]"}] + [
            {
                "label": leg,
                "stroke": "rgb({},{},{})".format(*geo.leg_color(i)),
                "width": 3,
            }
            for i, leg in enumerate(tl.legs)
        ]
        self._data = {"gait": (t, tl.gait_rows(), series)}
        if tl.margin is not None:
            rows = [tl.margin]
            ser = [
                {"label": "t [s]"},
                {"label": "CWC plan", "stroke": "rgb(255,170,0)", "width": 2},
            ]
            if tl.zmp_margin is not None and len(tl.zmp_margin) == len(t):
                rows.append(tl.zmp_margin)
                ser.append({"label": "ZMP baseline", "stroke": "rgb(200,0,200)", "width": 2})
            self._data["margin"] = (t, rows, ser)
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
            self._data["k"] = (t, rows, ser)
        self.update(t_now, force=True)

    def hide(self) -> None:
        """No plan: no plots."""
        self._data, self.dirty = {}, False
        for h in (self.gait, self.margin, self.k):
            h.visible = False

    def update(self, t_now: float, force: bool = False) -> None:
        """Move the cursor to ``t_now`` [s], at most :data:`PLOT_HZ` times a second unless
        ``force`` (a later call, or the playback thread, sends a skipped move)."""
        if not self.shown:  # never shown (the studio's own playhead): nothing to send
            self.dirty = False
            return
        now = time.monotonic()
        if not force and now - self._last < 1.0 / PLOT_HZ:
            self.dirty = True
            return
        self._last = now
        self.dirty = False
        for key, h in (("gait", self.gait), ("margin", self.margin), ("k", self.k)):
            if key not in self._data:
                h.visible = False
                continue
            t, rows, series = self._data[key]
            x, ys = _with_cursor(t, rows, t_now)
            h.series = tuple(series) + (
                {"label": "now", "stroke": "rgb(0,0,0)", "width": 1.5, "scale": "cursor"},
            )
            h.data = (x, *ys)
            h.visible = self.shown


def _with_cursor(
    t: np.ndarray, rows: list[np.ndarray], t_now: float
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Insert three samples at ``t_now`` so uPlot draws a vertical 'now' line.

    uPlot gets float arrays (no nulls), so the cursor is a series on its own 0..1 scale: 0
    everywhere (the bottom edge) and 0, 1, 0 at the inserted samples (a vertical stroke). The
    data series get their interpolated values there; their knots are untouched.
    """
    t = np.asarray(t, float)
    k = int(np.searchsorted(t, t_now))
    x = np.concatenate([t[:k], [t_now] * 3, t[k:]])
    ys = []
    for r in rows:
        r = np.asarray(r, float)
        v = float(np.interp(t_now, t, r))
        ys.append(np.concatenate([r[:k], [v] * 3, r[k:]]))
    cursor = np.zeros(len(x))
    cursor[k + 1] = 1.0
    ys.append(cursor)
    return x, ys
