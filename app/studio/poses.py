"""Start and goal: their gizmos and their numeric boxes (x, y [m], yaw [deg]), kept in sync.

The boxes are the document's (shared, like the gizmos): a value typed in one browser moves
the gizmo in every browser, a gizmo dragged updates every browser's boxes. A typed value that
puts the robot's nominal stance off the regions is refused with a message naming the field
(``goal x``) and the foot; one that leaves an already-off stance off is taken, with the note.
"""

from __future__ import annotations

import math

import numpy as np

import robots
from app import studio_scene as geo
from app.studio.base import StudioBase
from robots.frames import wrap_angle

#: the boxes of one pose: field -> (label, step)
POSE_FIELDS = {"x": ("x [m]", 0.01), "y": ("y [m]", 0.01), "yaw": ("yaw [deg]", 1.0)}


def feet_off_regions(robot, regions, xy, yaw: float) -> list[tuple[str, np.ndarray]]:
    """The legs whose nominal foothold with the trunk at ``xy`` [m], ``yaw`` [rad] is on no
    region (in plan view), with that foothold's xy [m] (pure)."""
    feet = robot.nominal_stance_W(xy, yaw)
    return [
        (leg.name, f[:2])
        for leg, f in zip(robot.legs, feet, strict=True)
        if not any(r.contains_xy(f[:2]) for r in regions)
    ]


def stance_message(which: str, field: str | None, off: list[tuple[str, np.ndarray]]) -> str:
    """'goal x: foot RF at (2.61, -0.10) is off every region' ('' when no foot is)."""
    if not off:
        return ""
    legs = ", ".join(f"{leg} at ({p[0]:.2f}, {p[1]:.2f})" for leg, p in off)
    name = which if field is None else f"{which} {field}"
    if len(off) == 1:
        return f"{name}: foot {legs} is off every region"
    return f"{name}: feet {legs} are off every region"


class PosesMixin(StudioBase):
    """Start and goal: their gizmos and their numeric boxes."""

    def _build_pose_boxes(self, gui) -> None:
        self.gui_pose_boxes = {}
        with gui.add_folder("Start & goal", expand_by_default=False):
            for which in ("start", "goal"):
                for field, (label, step) in POSE_FIELDS.items():
                    self.gui_pose_boxes[which, field] = gui.add_number(
                        f"{which.capitalize()} {label}", 0.0, step=step
                    )
            self.gui_pose_check = gui.add_markdown("")
        self._sync_pose_boxes()

    def _wire_poses(self) -> None:
        for (which, field), h in self.gui_pose_boxes.items():
            h.on_update(lambda ev, which=which, field=field: self._on_pose_box(ev, which, field))

    def _pose_of_boxes(self, which: str) -> dict:
        b = self.gui_pose_boxes
        return {
            "xy": [round(float(b[which, "x"].value), 4), round(float(b[which, "y"].value), 4)],
            "yaw": round(float(wrap_angle(math.radians(float(b[which, "yaw"].value)))), 4),
        }

    def _feet_off(self, pose: dict) -> list[tuple[str, np.ndarray]]:
        robot = robots.load(self.scenario["robot"])
        return feet_off_regions(robot, self.region_objects(), pose["xy"], pose["yaw"])

    def set_pose(self, which: str, pose: dict, client=None, *, field: str | None = None) -> bool:
        """Move the start or goal to ``pose`` ({"xy": [x, y] m, "yaw": rad}): refused, with
        a message naming ``field``, if it puts the stance off the regions where it was on."""
        with self._lock:
            off = self._feet_off(pose)
            if off and not self._feet_off(self.scenario[which]):
                msg = stance_message(which, field, off) + " — not moved"
                self.gui_pose_check.content = f"**{msg}**"
                self._notify(client, f"{which.capitalize()} refused", msg, "red", 8)
                self._sync_pose_boxes(note=False)  # the boxes show the pose kept
                return False
            s = self._edit_copy()
            s[which] = pose
            key = None if field is None else f"{which} {field}"
            if not self._set_scenario(s, client, what=f"{which} move", key=key):
                self._sync_pose_boxes()
                self._draw_start_goal()
                return False
            return True

    def _on_pose_box(self, ev, which: str, field: str) -> None:
        if ev.client is None or self._suppress:
            return
        pose = self._pose_of_boxes(which)
        if pose == self.scenario[which]:
            return
        self.set_pose(which, pose, ev.client, field=field)

    def _on_start_goal(self, ev, which: str) -> None:
        if ev.phase != "end":
            return
        with self._lock:
            p = ev.target.position
            pose = {
                "xy": [round(float(p[0]), 4), round(float(p[1]), 4)],
                "yaw": round(float(wrap_angle(geo.wxyz_yaw(ev.target.wxyz))), 4),
            }
            s = self._edit_copy()
            s[which] = pose
            if not self._set_scenario(s, ev.client, what=f"{which} move"):
                self._draw_start_goal()

    def _sync_pose_boxes(self, note: bool = True) -> None:
        """The boxes show the scenario's start and goal; the note says which stance is off
        the regions (a gizmo may put it there)."""
        for (which, field), h in self.gui_pose_boxes.items():
            pose = self.scenario[which]
            if field == "yaw":
                v = round(math.degrees(pose["yaw"]), 1)
            else:
                v = round(float(pose["xy"][0 if field == "x" else 1]), 4)
            if h.value != v:
                self._quiet_set(h, v)
        if note:
            msgs = [
                stance_message(w, None, self._feet_off(self.scenario[w])) for w in ("start", "goal")
            ]
            text = "  \n".join(m for m in msgs if m)
            if self.gui_pose_check.content != text:
                self.gui_pose_check.content = text
