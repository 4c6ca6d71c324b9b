"""Per-leg inverse kinematics for posing the robot model along a plan (display only).

The trunk pose comes from :class:`app.studio_timeline.Timeline`; each leg's joints are then
solved so its foot frame reaches the planned (or swing-arc) foot position: damped least squares
on the foot position (3 equations, the leg's joints), from the previous solution, clipped to
the joint limits. Pinocchio computes the kinematics from the robot's own URDF, the same model
the planner's reach was derived from. A foot that is out of reach ends at the closest reachable
point; :meth:`LegIK.solve` reports the worst residual so the studio can show it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planner.frames import rot_z


class LegIK:
    """Damped-least-squares foot-position IK on a fixed-base pinocchio model of the URDF."""

    def __init__(self, robot, damping: float = 1e-3, iterations: int = 40, tol: float = 1e-4):
        import pinocchio as pin

        self._pin = pin
        self.robot = robot
        self.model = pin.buildModelFromUrdf(str(Path(robot.urdf_path)))
        self.data = self.model.createData()
        self.damping, self.iterations, self.tol = damping, iterations, tol
        self.q0 = pin.neutral(self.model)
        for name, value in robot.q_nominal.items():
            if self.model.existJointName(name):
                self.q0[self.model.joints[self.model.getJointId(name)].idx_q] = value
        self.legs = []
        for leg in robot.legs:
            jids = [self.model.getJointId(j) for j in leg.joint_names]
            iq = [self.model.joints[j].idx_q for j in jids]
            iv = [self.model.joints[j].idx_v for j in jids]
            fid = self.model.getFrameId(leg.foot_frame)
            self.legs.append((iq, iv, fid))
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        self.q = self.q0.copy()

    def joint_positions(self, q: np.ndarray, names) -> np.ndarray:
        """The joint values of ``q`` in the order of ``names`` (e.g. ViserUrdf's joints)."""
        out = []
        for n in names:
            jid = self.model.getJointId(n)
            out.append(q[self.model.joints[jid].idx_q] if jid < self.model.njoints else 0.0)
        return np.asarray(out)

    def solve(
        self, base_W: np.ndarray, yaw: float, feet_W: np.ndarray, q_start=None
    ) -> tuple[np.ndarray, float]:
        """Joint positions placing each foot at ``feet_W`` (n_legs, 3) for a level trunk.

        Returns:
            (q, worst foot-position residual [m]).
        """
        pin = self._pin
        R = rot_z(yaw)
        targets_B = (np.asarray(feet_W, float) - np.asarray(base_W, float)) @ R  # R^T (p - b)
        q = (self.q if q_start is None else q_start).copy()
        worst = 0.0
        for (iq, iv, fid), target in zip(self.legs, targets_B, strict=True):
            if np.any(np.isnan(target)):
                continue
            err = np.zeros(3)
            for _ in range(self.iterations):
                pin.forwardKinematics(self.model, self.data, q)
                pin.updateFramePlacement(self.model, self.data, fid)
                err = target - self.data.oMf[fid].translation
                if np.linalg.norm(err) < self.tol:
                    break
                J = pin.computeFrameJacobian(
                    self.model, self.data, q, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
                )[:3, iv]
                dq = J.T @ np.linalg.solve(J @ J.T + self.damping * np.eye(3), err)
                q[iq] = np.clip(q[iq] + dq, self.lower[iq], self.upper[iq])
            worst = max(worst, float(np.linalg.norm(err)))
        self.q = q
        return q, worst

    def foot_positions_B(self, q: np.ndarray) -> np.ndarray:
        pin = self._pin
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return np.array([self.data.oMf[fid].translation.copy() for _, _, fid in self.legs])
