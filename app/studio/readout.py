"""Click read-outs: a foothold's step, leg, region, touch-down time and force now; a region's
μ, height, tilt and area. The texts are pure functions; the clicking browser's View folder
shows them (``ClientView.gui_pick``), their first line a label at the click in its own scene."""

from __future__ import annotations

import math

import numpy as np

from app import studio_scene as geo
from app.studio.base import StudioBase

#: a swing's touch-down point counts as a foothold's when this close to it [m]
SAME_POINT_M = 0.02
#: the clicking browser's own label of its read-out (client.scene)
PICK_LABEL = "/pick"
#: the read-out's first words before anything was clicked
PICK_HINT = "Click a foothold or a region for its read-out."


def nearest_to_ray(points, origin, direction) -> tuple[int, float]:
    """The index of the point (n × 3) [m] nearest to the ray, and its distance [m] (pure)."""
    p = np.asarray(points, float) - np.asarray(origin, float)
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    along = np.clip(p @ d, 0.0, None)
    dist = np.linalg.norm(p - along[:, None] * d, axis=1)
    k = int(np.argmin(dist))
    return k, float(dist[k])


def foothold_readout(plan: dict, tl, index: int, t_now: float) -> str:
    """Markdown for footstep ``index`` of ``plan``: its step number (as the labels count),
    leg, region, position, touch-down time, and the force on it at ``t_now`` [s] (pure)."""
    steps = plan["footsteps"]
    f = steps[index]
    pos = np.asarray(f["position"], float)
    if f["phase"] == 0:
        what, t_down = "start stance", 0.0
    else:
        number = sum(1 for s in steps[: index + 1] if s["phase"] > 0)
        what = f"step **{number}** (phase {f['phase']})"
        leg = tl.leg_index.get(f["leg"], -1)
        near = [s for s in tl.swings if s.leg == leg and np.linalg.norm(s.p1 - pos) < SAME_POINT_M]
        t_down = min((s.t_touch for s in near), default=None)
    rows = [
        f"{what}, leg **{f['leg']}**, region {f['region']}",
        f"at ({pos[0]:.3f}, {pos[1]:.3f}, {pos[2]:.3f}) m"
        + ("" if t_down is None else f", down at t = {t_down:.2f} s"),
    ]
    here = [
        c
        for c in tl.contacts_at(t_now)
        if c["leg"] == f["leg"] and np.linalg.norm(np.asarray(c["position"]) - pos) < SAME_POINT_M
    ]
    c = here[0] if here else None
    if c is not None and c.get("force") is not None:
        force = np.asarray(c["force"], float)
        normal = np.asarray(c.get("normal") or (0.0, 0.0, 1.0), float)
        rows.append(
            f"force at t = {t_now:.2f} s: {np.linalg.norm(force):.1f} N "
            f"(normal {force @ normal:.1f} N)"
        )
    elif c is not None:
        rows.append(f"in contact at t = {t_now:.2f} s")
    else:
        rows.append(f"not in contact at t = {t_now:.2f} s")
    return "  \n".join(rows)


def region_readout(index: int, region: dict, mu_default: float) -> str:
    """Markdown for region ``index``: μ (its own or the scenario's), height, tilt, area (pure)."""
    pose = geo.region_pose(region["vertices"])
    mu = region.get("mu")
    mu_text = f"μ {mu:g}" if mu is not None else f"μ {mu_default:g} (the scenario's)"
    v = np.asarray(region["vertices"], float)
    x, y = v[:, 0], v[:, 1]
    area = 0.5 * abs(float(x @ np.roll(y, -1) - y @ np.roll(x, -1)))
    return (
        f"region **{index}**: {mu_text}, height {pose['height']:.3f} m, tilt "
        f"{math.degrees(pose['tilt_x']):.1f}° about y, {math.degrees(pose['tilt_y']):.1f}° "
        f"about x, {len(v)} corners, {area:.3f} m² (plan view)"
    )


class ReadoutMixin(StudioBase):
    """Click read-outs, shown in the clicking browser's View folder."""

    last_readout: str = ""  # the last read-out made (any browser's, or the API's)

    def _show_readout(self, client, text: str, at=None) -> None:
        """The whole read-out in the browser's View folder, its first line as a label in its
        own scene at ``at`` [m] (where the user clicked, as a tooltip)."""
        self.last_readout = text
        view = self.views.get(getattr(client, "client_id", -1))
        if view is None:
            return
        if view.gui_pick.content != text:
            view.gui_pick.content = text
        if at is not None:
            view.client.scene.add_label(
                PICK_LABEL,
                text.split("  \n")[0].replace("**", ""),
                position=tuple(float(v) for v in np.asarray(at, float) + [0.0, 0.0, 0.04]),
                font_screen_scale=0.8,
            )

    def _on_foothold_click(self, ev, leg: str) -> None:
        with self._lock:
            plan, tl = self.plan, self.timeline
            if plan is None or tl is None or self.drawing is not None or self.growing:
                return
            idx = [i for i, s in enumerate(plan["footsteps"]) if s["leg"] == leg]
            if not idx:
                return
            pts = [plan["footsteps"][i]["position"] for i in idx]
            k, _ = nearest_to_ray(pts, ev.ray_origin, ev.ray_direction)
            t_now = self._playhead_of(ev.client).t
            text = foothold_readout(plan, tl, idx[k], t_now)
            self._show_readout(ev.client, text, at=pts[k])

    def _region_readout(self, client, index: int) -> None:
        regions = self.scenario["regions"]
        if 0 <= index < len(regions):
            text = region_readout(index, regions[index], self.scenario["friction"])
            centre = np.asarray(regions[index]["vertices"], float).mean(axis=0)
            self._show_readout(client, text, at=centre)
