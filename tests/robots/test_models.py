"""Every built-in robot loads, matches the contract, and its derived numbers hold up."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import robots
from robots import derive

LEGS = {4: ("LF", "RF", "LH", "RH"), 6: ("L1", "R1", "L2", "R2", "L3", "R3")}
MASS = {"littledog": (2.0, 3.2), "hexapod": (1.0, 3.0), "go2": (12.0, 17.0)}


@pytest.fixture(scope="module", params=robots.ROBOT_IDS)
def robot(request) -> robots.RobotModel:
    return robots.load(request.param)


def _pin(robot: robots.RobotModel) -> pin.Model:
    return derive.load_pinocchio(str(robot.urdf_path))


def test_legs_in_contract_order(robot):
    assert robot.leg_names == LEGS[robot.n_legs]
    for leg in robot.legs:
        assert len(leg.joint_names) == 3
        assert leg.foot_frame


def test_mass_in_range(robot):
    lo, hi = MASS[robot.id]
    assert lo <= robot.mass <= hi
    assert robot.inertia_B.shape == (3, 3)
    np.testing.assert_allclose(robot.inertia_B, robot.inertia_B.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(robot.inertia_B) > 0)


def test_nominal_stance_on_the_ground(robot):
    """At ``q_nominal`` with the base at nominal height, every foot sphere touches z = 0."""
    model = _pin(robot)
    data = model.createData()
    q = derive.q_vector(model, robot.q_nominal)
    q[2] = robot.nominal_height
    pin.framesForwardKinematics(model, data, q)
    for leg in robot.legs:
        centre = data.oMf[model.getFrameId(leg.foot_frame)].translation
        assert centre[2] - robot.foot_radius == pytest.approx(0.0, abs=1e-6)
        np.testing.assert_allclose(leg.nominal_foot_B[:2], centre[:2], atol=1e-9)
        assert leg.nominal_foot_B[2] == pytest.approx(-robot.nominal_height)


def test_hips_on_their_side(robot):
    for leg in robot.legs:
        assert leg.side == (1 if leg.name.startswith("L") else -1)
        assert leg.hip_B[1] * leg.side > 0
        assert leg.nominal_foot_B[1] * leg.side > 0
        lo, hi = leg.reach_box_B
        # The whole box stays on the leg's own side of the midline.
        assert min((leg.nominal_foot_B[1] + lo[1]) * leg.side,
                   (leg.nominal_foot_B[1] + hi[1]) * leg.side) > 0  # fmt: skip
        assert leg.nominal_foot_B[1] * leg.side - leg.reach_radius > 0


def test_front_legs_in_front(robot):
    xs = [leg.nominal_foot_B[0] for leg in robot.legs]
    assert xs[0] > xs[-1]
    assert robot.legs[0].hip_B[0] > robot.legs[-1].hip_B[0]


def test_reach_positive_and_box_contains_nominal(robot):
    for leg in robot.legs:
        assert leg.reach_radius > 0.01
        lo, hi = leg.reach_box_B
        assert np.all(lo < 0) and np.all(hi > 0)
    assert robot.dz_max > 0.01
    assert 0 < robot.swing_height < robot.nominal_height


def _ik(model, data, fid, q, target, idx_v, iters=100):
    """Independent check: damped least-squares IK with pinocchio's own frame Jacobian."""
    for _ in range(iters):
        pin.framesForwardKinematics(model, data, q)
        err = target - data.oMf[fid].translation
        if np.linalg.norm(err) < 1e-5:
            return q, True
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3, idx_v]
        dq = J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(3), err)
        q = q.copy()
        q[[v + 1 for v in idx_v]] += np.clip(dq, -0.2, 0.2)  # free flyer: idx_q = idx_v + 1
        q = np.clip(q, model.lowerPositionLimit, model.upperPositionLimit)
    return q, False


def test_reach_disc_and_box_reachable(robot):
    """Points on the reach circle and the box corners are reachable (pinocchio IK)."""
    model = _pin(robot)
    data = model.createData()
    q0 = derive.q_vector(model, robot.q_nominal)
    for leg in robot.legs:
        fid = model.getFrameId(leg.foot_frame)
        idx_v = [model.joints[model.getJointId(n)].idx_v for n in leg.joint_names]
        centre = leg.nominal_foot_B + np.array([0, 0, robot.foot_radius])
        angles = np.linspace(0, 2 * np.pi, 12, endpoint=False)
        ring = [centre + leg.reach_radius * np.array([np.cos(a), np.sin(a), 0]) for a in angles]
        lo, hi = leg.reach_box_B
        corners = [centre + np.array([x, y, 0]) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])]
        # dz_max assumes the trunk follows the contact centre: one foot moves (1 - 1/n) dz_max.
        dz = robot.dz_max * (1 - 1 / robot.n_legs)
        steps = [centre + np.array([0, 0, s * dz]) for s in (-1, 1)]
        for target in ring + corners + steps:
            # Walk there from the nominal posture in small steps (the set is connected to it).
            q = q0
            for t in np.linspace(0, 1, 6)[1:]:
                q, ok = _ik(model, data, fid, q, centre + t * (target - centre), idx_v)
            assert ok, f"{robot.id} {leg.name}: {target} not reachable"


def test_reach_ball_points_are_reachable(robot):
    """Stage 2's leg-length ball (``max_reach`` about ``reach_centre``): points 1 mm inside
    its surface, along directions within 25 deg of the nominal foot's from the centre, are
    reached by pinocchio IK from the nominal posture (walked there in small steps); 1 cm
    beyond it along the nominal direction is not (so the ball is not a loose bound)."""
    model = _pin(robot)
    data = model.createData()
    q0 = derive.q_vector(model, robot.q_nominal)
    rng = np.random.default_rng(1)
    for leg in robot.legs[:2]:
        fid = model.getFrameId(leg.foot_frame)
        idx_v = [model.joints[model.getJointId(n)].idx_v for n in leg.joint_names]
        c = leg.reach_centre
        start = leg.nominal_foot_B + np.array([0, 0, robot.foot_radius])
        u0 = (start - c) / np.linalg.norm(start - c)
        dirs = [u0]
        while len(dirs) < 6:
            d = u0 + np.tan(np.radians(25)) * rng.uniform(-1, 1, 3)
            d /= np.linalg.norm(d)
            if d @ u0 >= np.cos(np.radians(25)):
                dirs.append(d)
        for d in dirs:
            target = c + (leg.max_reach - 1e-3) * d
            q, ok = q0, False
            for t in np.linspace(0, 1, 10)[1:]:
                q, ok = _ik(model, data, fid, q, start + t * (target - start), idx_v)
            assert ok, f"{robot.id} {leg.name}: {target} in the reach ball is not reachable"
        q, ok = q0, False
        beyond = c + (leg.max_reach + 0.01) * u0
        for t in np.linspace(0, 1, 10)[1:]:
            q, ok = _ik(model, data, fid, q, start + t * (beyond - start), idx_v)
        assert not ok, f"{robot.id} {leg.name}: 1 cm beyond the reach ball is reachable"


def test_vectorised_fk_matches_pinocchio(robot):
    model = _pin(robot)
    data = model.createData()
    rng = np.random.default_rng(0)
    for leg in robot.legs:
        chain = derive.leg_chain(model, leg.joint_names, leg.foot_frame)
        Q = derive.sample_joints(chain, 5, rng)
        for qi, p in zip(Q, chain.fk(Q), strict=True):
            q = derive.q_vector(model, dict(zip(leg.joint_names, qi, strict=True)))
            pin.framesForwardKinematics(model, data, q)
            np.testing.assert_allclose(data.oMf[model.getFrameId(leg.foot_frame)].translation, p,
                                       atol=1e-9)  # fmt: skip


def test_urdf_loads_in_pinocchio(robot):
    model = _pin(robot)
    assert model.nq == 7 + 3 * robot.n_legs
    assert pin.computeTotalMass(model) == pytest.approx(robot.mass)


def test_unknown_robot():
    with pytest.raises(robots.UnknownRobotError):
        robots.load("nope")


def test_reach_sets_of_two_legs_never_overlap(robot):
    """Discs and boxes of different legs are disjoint (feet cannot be planned into each other)."""
    feet = [leg.nominal_foot_B[:2] for leg in robot.legs]
    for i, a in enumerate(robot.legs):
        for k in range(i + 1, robot.n_legs):
            b = robot.legs[k]
            gap = np.linalg.norm(feet[i] - feet[k]) - a.reach_radius - b.reach_radius
            assert gap >= 2 * robot.foot_radius - 1e-9
            lo_a, hi_a = feet[i] + a.reach_box_B[0], feet[i] + a.reach_box_B[1]
            lo_b, hi_b = feet[k] + b.reach_box_B[0], feet[k] + b.reach_box_B[1]
            assert np.any(hi_a <= lo_b + 1e-9) or np.any(hi_b <= lo_a + 1e-9)


def test_mirror_legs_have_mirrored_numbers(robot):
    flip = np.array([1.0, -1.0, 1.0])
    for leg in robot.legs:
        if leg.side < 0:
            continue
        twin = next(t for t in robot.legs if np.allclose(t.hip_B, leg.hip_B * flip))
        np.testing.assert_allclose(twin.nominal_foot_B, leg.nominal_foot_B * flip)
        assert twin.reach_radius == pytest.approx(leg.reach_radius)
        lo, hi = leg.reach_box_B
        np.testing.assert_allclose(twin.reach_box_B[0], [lo[0], -hi[1]])
        np.testing.assert_allclose(twin.reach_box_B[1], [hi[0], -lo[1]])
