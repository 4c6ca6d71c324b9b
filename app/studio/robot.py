"""The drawn robots: the plan's (its URDF posed by the check's reference, or the leg IK)
and the MuJoCo check's recording.

:class:`DrawnRobot` owns their scene models, the leg IK and the reference poses; the
studio's :class:`RobotMixin` only says which robot, where and when (and shows the notes).
"""

from __future__ import annotations

import logging
import threading
from typing import Any

import numpy as np

import robots
from app.studio.base import StudioBase
from app.studio.compare import sim_offset, stance_width
from app.studio.layers import SIM_COLOR
from app.studio_timeline import ReferencePoses, Timeline, reference_poses
from robots.frames import rot_z, yaw_quat_wxyz

log = logging.getLogger(__name__)

#: a pose note is shown when a drawn foot is farther than this from its planned position [m]
POSE_NOTE_M = 0.005


def load_urdf(robot):
    """The robot's URDF (yourdfpy, meshes loaded), ``package://`` paths found in its folders."""
    import yourdfpy

    path = robot.urdf_path
    dirs = [d for d in robot.package_dirs]

    def handler(fname: str) -> str:
        if fname.startswith("package://"):
            rel = fname[len("package://") :]
            for d in dirs:
                for cand in (d / rel, d / rel.split("/", 1)[-1]):
                    if cand.exists():
                        return str(cand)
        return yourdfpy.filename_handler_magic(fname, dir=path.parent)

    return yourdfpy.URDF.load(
        path, filename_handler=handler, load_meshes=True, build_scene_graph=True
    )


class DrawnRobot:
    """The plan's robot at ``/robot`` and the check's recorded robot at ``/sim``.

    Args:
        target: where they are drawn: the viser server (the shared scene) or a browser's
            client handle (its own scene; app/studio/playhead.py).
    """

    def __init__(self, target):
        self.target = target
        self.robot_id: str | None = None  # the robot the model at /robot is of
        self.urdf: Any = None  # its ViserUrdf (None: a box stands in)
        self.ik: Any = None  # robots.ik.LegIK of that model's joints
        #: the check's reference pose along the shown plan (computed in the background)
        self.poses: ReferencePoses | None = None
        self.sim_urdf: Any = None  # the check's recorded robot (ViserUrdf at /sim)
        self._rec: dict | None = None  # the check's recording
        self._sim_t = np.zeros(0)  # [s] its sample times
        #: where the recorded robot is drawn: beside the plan's ("offset"), over it
        #: ("overlay"), or "hidden" (app/studio/compare.py; a browser's choice)
        self.sim_mode = "offset"
        self._sim_width = 0.0  # [m] the recorded robot's nominal stance width

    def ensure(self, robot, visible: bool) -> tuple[bool, str | None]:
        """(Re)create the scene model and IK of ``robot`` if it is not the one drawn.
        Returns (changed, why a box stands in for the model, or None)."""
        if self.robot_id == robot.id:
            return False, None
        self.urdf, self.ik, self.poses = None, None, None
        self.target.scene.remove_by_name("/robot")  # the whole subtree, URDF links included
        self.target.scene.add_frame("/robot", show_axes=False, visible=visible)
        self.robot_id = robot.id
        try:
            if robot.urdf_path is None:
                raise FileNotFoundError("the robot has no URDF")
            from viser.extras import ViserUrdf

            self.urdf = ViserUrdf(self.target, load_urdf(robot), root_node_name="/robot")
            from robots.ik import LegIK

            self.ik = LegIK(robot, self.urdf.get_actuated_joint_names())
        except Exception as e:  # a broken model must not take the studio down
            log.warning("robot model %s not shown: %s", robot.id, e)
            self.urdf, self.ik = None, None
            hips = np.array([leg.hip_B for leg in robot.legs])
            size = np.ptp(hips, axis=0) + [0.04, 0.04, 0.04]
            self.target.scene.add_box("/robot/trunk", (60, 60, 60), tuple(size))
            return True, str(e)
        return True, None

    def joint_names(self) -> tuple[str, ...] | None:
        return None if self.urdf is None else tuple(self.urdf.get_actuated_joint_names())

    def pose_ik(self, base: np.ndarray, yaw: float, feet: np.ndarray) -> str | None:
        """Trunk at ``base`` [m] with ``yaw`` [rad], legs by the IK to ``feet`` (legs × 3,
        world [m], NaN: nominal). Returns the pose note ('' when the feet are reached), or
        None without a model."""
        node = self.target.scene.get_handle_by_name("/robot")
        if node is not None:
            node.position = (float(base[0]), float(base[1]), float(base[2]))
            node.wxyz = yaw_quat_wxyz(yaw)
        if self.urdf is None or self.ik is None:
            return None
        feet_B = (np.asarray(feet, float) - base) @ rot_z(yaw)  # R^T (p - b)
        unknown = np.isnan(feet_B[:, 0])  # a leg the plan never places: nominal
        nominal = np.array([leg.nominal_foot_B for leg in self.ik.robot.legs], float)
        feet_B[unknown] = nominal[unknown]
        q, worst = self.ik.solve(feet_B)
        self.urdf.update_cfg(q)
        if worst > POSE_NOTE_M:
            return (
                f"Model pose: a foot is {worst * 1000:.0f} mm from its planned position "
                "(out of the model's reach)."
            )
        return ""

    def pose_reference(self, t: float) -> str | None:
        """The check's reference pose at ``t`` [s]; its note, or None if the poses are not
        there (yet) for the drawn model."""
        poses, node = self.poses, self.target.scene.get_handle_by_name("/robot")
        if poses is None or self.urdf is None or node is None:
            return None
        if poses.joint_names != self.joint_names():
            return None
        base, wxyz, q = poses.at(t)
        node.position = (float(base[0]), float(base[1]), float(base[2]))
        node.wxyz = wxyz
        self.urdf.update_cfg(q)
        if poses.ik_error > POSE_NOTE_M:
            return (
                f"Model pose: the check's reference leaves a foot {poses.ik_error * 1000:.0f} "
                "mm from its planned position somewhere in this plan (out of the model's reach)."
            )
        return ""

    def show_sim(self, robot, rec: dict, visible: bool) -> None:
        """The check's recorded robot (orange, translucent) from ``rec`` (the recording)."""
        self.clear_sim()
        if not rec.get("t") or robot.urdf_path is None:
            return
        from viser.extras import ViserUrdf

        self.target.scene.add_frame("/sim", show_axes=False, visible=visible)
        self.sim_urdf = ViserUrdf(
            self.target,
            load_urdf(robot),
            root_node_name="/sim",
            mesh_color_override=(*SIM_COLOR, 0.6),
        )
        self._rec, self._sim_t = rec, np.asarray(rec["t"], float)
        nominal = np.array([leg.nominal_foot_B for leg in robot.legs], float)
        self._sim_width = stance_width(nominal, robot.foot_radius)

    def clear_sim(self) -> None:
        self.target.scene.remove_by_name("/sim")
        self.sim_urdf, self._rec = None, None

    def pose_sim(self, t: float) -> None:
        """The recorded robot at the recording's sample nearest after ``t`` [s], moved
        sideways in the ``"offset"`` mode (:func:`app.studio.compare.sim_offset`)."""
        rec = self._rec
        if self.sim_urdf is None or rec is None:
            return
        k = int(np.clip(np.searchsorted(self._sim_t, t), 0, len(self._sim_t) - 1))
        node = self.target.scene.get_handle_by_name("/sim")
        if node is not None:
            wxyz = rec["base_quaternion"][k]
            shift = sim_offset(self.sim_mode, wxyz, self._sim_width)
            node.position = tuple(float(v) for v in np.asarray(rec["base_position"][k]) + shift)
            node.wxyz = tuple(wxyz)
        q = dict(zip(rec["joint_names"], rec["joint_positions"][k], strict=False))
        names = self.sim_urdf.get_actuated_joint_names()
        self.sim_urdf.update_cfg(np.array([q.get(n, 0.0) for n in names]))


class RobotMixin(StudioBase):
    """Which robot is drawn, where and when: glue between the studio and :class:`DrawnRobot`
    (the studio's own; each browser's playhead follows it, app/studio/playhead.py)."""

    @property
    def _ik(self):
        """The drawn model's leg IK (robots.ik.LegIK), None without a model."""
        return self.drawn.ik

    @property
    def _poses(self) -> ReferencePoses | None:
        """The check's reference poses along the shown plan, once computed."""
        return self.drawn.poses

    def _robot_model(self):
        return robots.load(self.scenario["robot"] if self.plan is None else self.plan["robot"])

    def _ensure_robot(self, robot) -> None:
        """(Re)create the robot's scene model (ViserUrdf) and its IK if the robot changed."""
        changed, why = self.drawn.ensure(robot, self.layers["robot"])
        if changed:
            self._update_views()  # the legend names this robot's legs
        if why is not None:
            self._notify(
                None, "Robot model not shown", f"{robot.id}: {why}; a box stands in", "yellow"
            )

    def _pose_robot_at_start(self) -> None:
        """Every view's robot standing at the start (no plan)."""
        self._ensure_robot(self._robot_model())
        for p in self._playheads():
            try:
                p.pose_at_start()
            except Exception:  # a client that just left
                log.debug("robot of a closed client", exc_info=True)

    def _start_reference_poses(self, tl: Timeline) -> None:
        """Compute the check's reference pose along ``tl`` in a background thread (about a
        second per 5 s of walk); until it is there, the robot is posed by the IK alone."""
        names = self.drawn.joint_names()
        if tl.ref is None or names is None:
            return

        def work() -> None:
            try:
                poses = reference_poses(tl, names)
            except Exception:  # the drawn robot falls back to the IK alone
                log.warning("reference poses not computed", exc_info=True)
                return
            with self._lock:
                if self.timeline is not tl or self._closed:
                    return
                self.drawn.poses = poses
                try:
                    self.set_time(self.t)  # every view at its own time
                except Exception:  # a server stopping under us
                    log.debug("reference pose not drawn", exc_info=True)

        threading.Thread(target=work, name="studio-reference-poses", daemon=True).start()
