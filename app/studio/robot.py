"""The drawn robots: the plan's (its URDF posed by the check's reference, or the leg IK)
and the MuJoCo check's recording."""

from __future__ import annotations

import logging
import threading

import numpy as np

import robots
from app.studio.base import StudioBase
from app.studio_timeline import Timeline, reference_poses
from robots.frames import rot_z, yaw_quat_wxyz

log = logging.getLogger(__name__)


class RobotMixin(StudioBase):
    """The drawn robots: the plan's (its URDF posed by the check's reference, or the leg IK)
    and the MuJoCo check's recording."""

    # ----------------------------------------------------------------- robot
    def _robot_model(self):
        return robots.load(self.scenario["robot"] if self.plan is None else self.plan["robot"])

    def _ensure_robot(self, robot) -> None:
        """(Re)create the robot's scene model (ViserUrdf) and its IK if the robot changed."""
        if self._urdf_robot == robot.id:
            return
        self._urdf = None
        self.server.scene.remove_by_name("/robot")  # the whole subtree, URDF links included
        self.server.scene.add_frame("/robot", show_axes=False, visible=self.layers["robot"])
        self._urdf_robot = robot.id
        self._update_views()  # the legend names this robot's legs
        self._ik = None
        try:
            if robot.urdf_path is None:
                raise FileNotFoundError("the robot has no URDF")
            from viser.extras import ViserUrdf

            self._urdf = ViserUrdf(self.server, self._load_urdf(robot), root_node_name="/robot")
            from robots.ik import LegIK

            self._ik = LegIK(robot, self._urdf.get_actuated_joint_names())
        except Exception as e:  # a broken model must not take the studio down
            log.warning("robot model %s not shown: %s", robot.id, e)
            self._notify(
                None, "Robot model not shown", f"{robot.id}: {e}; a box stands in", "yellow"
            )
            self._urdf = None
            hips = np.array([leg.hip_B for leg in robot.legs])
            size = np.ptp(hips, axis=0) + [0.04, 0.04, 0.04]
            self.server.scene.add_box("/robot/trunk", (60, 60, 60), tuple(size))

    @staticmethod
    def _load_urdf(robot):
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

    def _pose_robot(self, base: np.ndarray, yaw: float, feet: np.ndarray) -> None:
        node = self.server.scene.get_handle_by_name("/robot")
        if node is not None:
            node.position = (float(base[0]), float(base[1]), float(base[2]))
            node.wxyz = yaw_quat_wxyz(yaw)
        if self._urdf is not None and self._ik is not None:
            feet_B = (np.asarray(feet, float) - base) @ rot_z(yaw)  # R^T (p - b)
            unknown = np.isnan(feet_B[:, 0])  # a leg the plan never places: nominal
            nominal = np.array([leg.nominal_foot_B for leg in self._ik.robot.legs], float)
            feet_B[unknown] = nominal[unknown]
            q, worst = self._ik.solve(feet_B)
            note = (
                f"Model pose: a foot is {worst * 1000:.0f} mm from its planned position "
                "(out of the model's reach)."
                if worst > 0.005
                else ""
            )
            if self.gui_pose_note.content != note:
                self.gui_pose_note.content = note
            self._urdf.update_cfg(q)

    def _pose_robot_reference(self, t: float) -> bool:
        """Pose the drawn robot at the check's reference pose at ``t`` (:attr:`_poses`);
        False if it is not there (yet) for the shown robot model."""
        poses, node = self._poses, self.server.scene.get_handle_by_name("/robot")
        if poses is None or self._urdf is None or node is None:
            return False
        if poses.joint_names != tuple(self._urdf.get_actuated_joint_names()):
            return False
        base, wxyz, q = poses.at(t)
        node.position = (float(base[0]), float(base[1]), float(base[2]))
        node.wxyz = wxyz
        note = (
            f"Model pose: the check's reference leaves a foot {poses.ik_error * 1000:.0f} mm "
            "from its planned position somewhere in this plan (out of the model's reach)."
            if poses.ik_error > 0.005
            else ""
        )
        if self.gui_pose_note.content != note:
            self.gui_pose_note.content = note
        self._urdf.update_cfg(q)
        return True

    def _pose_robot_at_start(self) -> None:
        robot = self._robot_model()
        self._ensure_robot(robot)
        st = self.scenario["start"]
        feet = robot.nominal_stance_W(st["xy"], st["yaw"])
        for f in feet:
            f[2] = self._ground_z(f[:2])
        base = np.array(
            [st["xy"][0], st["xy"][1], float(np.mean(feet[:, 2])) + robot.nominal_height]
        )
        self._pose_robot(base, st["yaw"], feet)

    def _pose_sim(self, t: float) -> None:
        if self._sim_urdf is None or self.check is None:
            return
        rec = self.check["recording"]
        k = int(np.clip(np.searchsorted(self._sim_t, t), 0, len(self._sim_t) - 1))
        node = self.server.scene.get_handle_by_name("/sim")
        if node is not None:
            node.position = tuple(rec["base_position"][k])
            node.wxyz = tuple(rec["base_quaternion"][k])
        q = dict(zip(rec["joint_names"], rec["joint_positions"][k], strict=False))
        names = self._sim_urdf.get_actuated_joint_names()
        self._sim_urdf.update_cfg(np.array([q.get(n, 0.0) for n in names]))

    def _start_reference_poses(self, tl: Timeline) -> None:
        """Compute the check's reference pose along ``tl`` in a background thread (about a
        second per 5 s of walk); until it is there, the robot is posed by the IK alone."""
        if tl.ref is None or self._urdf is None:
            return
        names = tuple(self._urdf.get_actuated_joint_names())

        def work() -> None:
            try:
                poses = reference_poses(tl, names)
            except Exception:  # the drawn robot falls back to the IK alone
                log.warning("reference poses not computed", exc_info=True)
                return
            with self._lock:
                if self.timeline is not tl or self._closed:
                    return
                self._poses = poses
                try:
                    self.set_time(self.t)
                except Exception:  # a server stopping under us
                    log.debug("reference pose not drawn", exc_info=True)

        threading.Thread(target=work, name="studio-reference-poses", daemon=True).start()
