"""The panel's plots (gait, CWC margin, |k_G|₁) with a cursor at the playback time."""

from __future__ import annotations

import logging
import time

import numpy as np

from app import studio_scene as geo
from app.studio.base import StudioBase

log = logging.getLogger(__name__)

#: plot-cursor refresh rate while playing [Hz]
PLOT_HZ = 5.0


class PlotsMixin(StudioBase):
    """The panel's plots (gait, CWC margin, |k_G|₁) with a cursor at the playback time."""

    def _draw_plots(self) -> None:
        tl = self.timeline
        assert tl is not None
        t = tl.t
        series = [{"label": "t [s]"}] + [
            {
                "label": leg,
                "stroke": "rgb({},{},{})".format(*geo.leg_color(i)),
                "width": 3,
            }
            for i, leg in enumerate(tl.legs)
        ]
        self._plot_data = {
            "gait": (t, tl.gait_rows(), series),
        }
        if tl.margin is not None:
            rows = [tl.margin]
            ser = [
                {"label": "t [s]"},
                {"label": "CWC plan", "stroke": "rgb(255,170,0)", "width": 2},
            ]
            if tl.zmp_margin is not None and len(tl.zmp_margin) == len(t):
                rows.append(tl.zmp_margin)
                ser.append({"label": "ZMP baseline", "stroke": "rgb(200,0,200)", "width": 2})
            self._plot_data["margin"] = (t, rows, ser)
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
            self._plot_data["k"] = (t, rows, ser)
        self._update_plots(force=True)

    def _update_plots(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self._last_plot < 1.0 / PLOT_HZ:
            self._plots_dirty = True  # the playback thread sends it a moment later
            return
        self._last_plot = now
        self._plots_dirty = False
        handles = {"gait": self.gui_plot_gait, "margin": self.gui_plot_margin, "k": self.gui_plot_k}
        data = getattr(self, "_plot_data", {})
        for key, h in handles.items():
            if key not in data:
                h.visible = False
                continue
            t, rows, series = data[key]
            x, ys = _with_cursor(t, rows, self.t)
            h.series = tuple(series) + (
                {"label": "now", "stroke": "rgb(0,0,0)", "width": 1.5, "scale": "cursor"},
            )
            h.data = (x, *ys)
            h.visible = True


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
