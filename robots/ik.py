"""Per-leg inverse kinematics of a robot's foot frames: the one leg IK of legstudio.

The MuJoCo check (:mod:`sim.controller`) solves its reference with it, so its behaviour decides
verdicts; the studio poses its drawn robot with the same class. Levenberg-Marquardt per leg
(:func:`ik_step`: damped least squares whose damping grows with the error) on the foot-frame
position (pinocchio, the robot's own URDF with a free-flyer root kept at identity, so the
targets are in the trunk frame ``B``), warm-started from the previous call, steps scaled to
at most :data:`IK_STEP` per joint and joints clipped to their limits, each knee kept on its
nominal side (:data:`KNEE_MARGIN`), a leg left more than :data:`IK_RESEED` off solved again
from the nominal stance. A foot out of reach converges to the nearest point the leg reaches
(within 0.1 mm of a bounded optimiser's, tests/robots/test_ik.py); :meth:`LegIK.solve` returns
the worst residual so callers can report it.

Units: m, rad.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from robots.derive import load_pinocchio
from robots.model import RobotModel

IK_ITERATIONS = 4  # damped least-squares steps per call (warm-started)
IK_DAMPING = 1e-3  # lambda of the damped least squares [m] (plus the error: ik_step)
IK_TOL = 1e-5  # [m] foot error at which the iteration stops
IK_STEP = 0.2  # [rad] largest joint change per damped least-squares step
IK_RESEED = 1e-3  # [m] leg error beyond which IK restarts from the nominal stance
IK_RESEED_ITERATIONS = 60
KNEE_MARGIN = 0.05  # [rad] the knee keeps this far from straight, on its nominal side


_EYE3 = np.eye(3)


def ik_step(
    J: np.ndarray,
    E: np.ndarray,
    q: np.ndarray | None = None,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
) -> np.ndarray:
    """One Levenberg-Marquardt step per leg: ``dq = Jᵀ (J Jᵀ + (λ² + |e|²) I)⁻¹ e`` for
    Jacobians ``J`` (L, 3, n) and foot errors ``E`` (L, 3) [m], each leg's step scaled down
    (direction kept) so no joint moves more than :data:`IK_STEP`; (L, n) [rad]. Given the
    joints ``q`` and their limits (each (L, n)), a joint at a limit that the step would push
    beyond it is left out of the step (its Jacobian column removed, the step solved again),
    so the others do the work instead of losing it to the clip.

    The error-dependent damping (Sugihara, "Solvability-unconcerned inverse kinematics by the
    Levenberg-Marquardt method", IEEE T-RO 2011) and the active limits make a target out of
    reach converge to the nearest point the leg reaches: with the constant damping alone, and
    each joint's step clipped on its own, a LittleDog foot 5 mm beyond its reach stalled
    15.9 mm off (measured 2026-12-24; the nearest reachable point is 5.0 mm off), and the
    check's reference put the foot there. Near a solution ``|e|² → 0`` and the step is the
    damped least-squares one.
    """
    L, _, n = J.shape
    lam = (IK_DAMPING**2 + (E * E).sum(axis=1))[:, None, None] * _EYE3
    Jf, free = J, None
    while True:
        Jt = np.swapaxes(Jf, 1, 2)
        dq = (Jt @ np.linalg.solve(Jf @ Jt + lam, E[:, :, None]))[:, :, 0]
        if q is None or lower is None or upper is None:
            break
        out = ((q <= lower + 1e-9) & (dq < 0)) | ((q >= upper - 1e-9) & (dq > 0))
        if free is not None:
            out &= free > 0
        if not out.any():  # the common case: no joint pushed beyond a limit
            break
        free = np.ones((L, n)) if free is None else free
        free[out] = 0.0
        Jf = J * free[:, None, :]
    big = np.abs(dq).max(axis=1)  # each leg's largest joint step
    if big.max() > IK_STEP:
        dq = dq * np.minimum(1.0, IK_STEP / np.maximum(big, 1e-300))[:, None]
    return dq


class LegIK:
    """Per-leg inverse kinematics of the foot frames with pinocchio (trunk frame fixed).

    Args:
        robot: the robot; its URDF is loaded with a free-flyer root (base kept at identity).
        joint_names: the order of the returned joint vector (MuJoCo's actuated joints, a URDF
            viewer's); the legs' joints in contract order by default.
    """

    def __init__(self, robot: RobotModel, joint_names: Sequence[str] | None = None) -> None:
        if robot.urdf_path is None:
            raise ValueError(f"robot {robot.id!r} has no URDF for inverse kinematics")
        self.model = load_pinocchio(str(robot.urdf_path), tuple(map(str, robot.package_dirs)))
        self.data = self.model.createData()
        self.robot = robot
        m = self.model
        self.q = pin.neutral(m)
        self.frames, self.v_idx, self.q_idx = [], [], []
        for leg in robot.legs:
            self.frames.append(m.getFrameId(leg.foot_frame))
            jids = [m.getJointId(n) for n in leg.joint_names]
            self.q_idx.append(np.array([m.joints[j].idx_q for j in jids]))
            self.v_idx.append(np.array([m.joints[j].idx_v for j in jids]))
        self.all_q = np.concatenate(self.q_idx)
        self.lower = m.lowerPositionLimit[self.all_q]
        self.upper = m.upperPositionLimit[self.all_q]
        name_to_q = {
            n: int(m.joints[m.getJointId(n)].idx_q) for leg in robot.legs for n in leg.joint_names
        }
        self.joint_names = tuple(robot.joint_names if joint_names is None else joint_names)
        for n in self.joint_names:
            if not m.existJointName(n) or m.joints[m.getJointId(n)].nq != 1:
                raise ValueError(f"robot {robot.id!r}: no 1-dof joint {n!r} for inverse kinematics")
        self.out_idx = np.array([int(m.joints[m.getJointId(n)].idx_q) for n in self.joint_names])
        for n, v in robot.q_nominal.items():
            if n in name_to_q:
                self.q[name_to_q[n]] = v
        self.q_nominal = self.q.copy()
        # each knee stays on its nominal branch: a target beyond reach straightens the leg,
        # and a solver free to cross the singular straight knee flips to the mirrored branch
        # (the trunk flipped over once; docs/check.md, "Measured choices")
        pos = {int(q): i for i, q in enumerate(self.all_q)}
        for leg in robot.legs:
            qi = name_to_q[leg.joint_names[-1]]
            nominal = self.q_nominal[qi]
            if abs(nominal) > KNEE_MARGIN:
                i = pos[qi]
                if nominal < 0:
                    self.upper[i] = min(self.upper[i], -KNEE_MARGIN)
                else:
                    self.lower[i] = max(self.lower[i], KNEE_MARGIN)

    def _iterate(self, q: np.ndarray, feet_B: np.ndarray, iterations: int) -> np.ndarray:
        """Levenberg-Marquardt steps (:func:`ik_step`) on ``q`` in place; returns each leg's
        foot error [m]."""
        m, d = self.model, self.data
        L = len(self.frames)
        lo, hi = self.lower.reshape(L, -1), self.upper.reshape(L, -1)
        for it in range(iterations + 1):
            pin.forwardKinematics(m, d, q)
            pin.updateFramePlacements(m, d)
            E = feet_B - np.array([d.oMf[f].translation for f in self.frames])
            err = np.sqrt((E * E).sum(axis=1))
            if err.max() < IK_TOL or it == iterations:
                return err
            pin.computeJointJacobians(m, d)  # at the kinematics just computed (no FK again)
            J = np.array([
                pin.getFrameJacobian(m, d, f, pin.LOCAL_WORLD_ALIGNED)[:3, v]
                for f, v in zip(self.frames, self.v_idx)
            ])  # fmt: skip
            qa = q[self.all_q]
            dq = ik_step(J, E, qa.reshape(L, -1), lo, hi)
            # np.minimum/np.maximum: np.clip costs ~6 us a call on these small arrays
            q[self.all_q] = np.minimum(np.maximum(qa + dq.reshape(-1), self.lower), self.upper)
        raise AssertionError("unreachable")

    def foot_positions_B(self) -> np.ndarray:
        """Each foot-frame origin in the trunk frame at the last solved joints [m], (L, 3)."""
        pin.forwardKinematics(self.model, self.data, self.q)
        pin.updateFramePlacements(self.model, self.data)
        return np.array([self.data.oMf[f].translation.copy() for f in self.frames])

    def foot_rotations_B(self) -> list[np.ndarray]:
        """Orientation of each foot frame in the trunk frame at the last solved joints."""
        pin.forwardKinematics(self.model, self.data, self.q)
        pin.updateFramePlacements(self.model, self.data)
        return [self.data.oMf[f].rotation.copy() for f in self.frames]

    def com_B(self) -> np.ndarray:
        """Whole-robot CoM in the trunk frame at the current (last solved) joints [m]."""
        return np.array(pin.centerOfMass(self.model, self.data, self.q))

    def solve(
        self, feet_B: np.ndarray, iterations: int = IK_ITERATIONS
    ) -> tuple[np.ndarray, float]:
        """Joint positions putting each foot-frame origin at ``feet_B`` (trunk frame) [rad].

        Levenberg-Marquardt steps (:func:`ik_step`) per leg (the legs' 3 x n blocks solved as
        one batch), warm-started from the previous call, joints clipped to their limits. A leg
        left more than :data:`IK_RESEED` m off (a target out of reach pulls the warm start onto
        a joint limit or the wrong knee branch) is solved again from the nominal stance and
        keeps the better answer. Returns the joints (``joint_names`` order) and the largest
        remaining foot error [m].
        """
        q = self.q
        err = self._iterate(q, feet_B, iterations)
        if err.max() > IK_RESEED:
            q2 = self.q_nominal.copy()
            err2 = self._iterate(q2, feet_B, IK_RESEED_ITERATIONS)
            for l in np.flatnonzero(err2 < err):
                q[self.q_idx[l]] = q2[self.q_idx[l]]
                err[l] = err2[l]
        return q[self.out_idx].copy(), float(err.max())
