"""The stance force QP (sim/stance_qp.py): small problems with known answers."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.stance_qp import CONE_SAFETY, FACETS, contact_map, in_cone, solve_stance

UP = np.array([0.0, 0.0, 1.0])
SQUARE = np.array([[0.2, 0.1, -0.15], [0.2, -0.1, -0.15], [-0.2, 0.1, -0.15], [-0.2, -0.1, -0.15]])


def _solve(r, W, mu=1.0, f_ref=None, **kw):
    n = len(r)
    f_ref = np.zeros((n, 3)) if f_ref is None else f_ref
    return solve_stance(r, W, f_ref, np.tile(UP, (n, 1)), np.full(n, mu), 0.0, **kw)


def test_weight_on_a_symmetric_stance_is_shared_equally():
    mg = 30.0
    sol = _solve(SQUARE, np.array([0, 0, mg, 0, 0, 0.0]))
    assert sol.status == "qp"
    np.testing.assert_allclose(sol.forces, np.tile([0, 0, mg / 4], (4, 1)), atol=1e-2)
    assert sol.residual < 1e-2


def test_the_wrench_is_realised_when_it_can_be():
    W = np.array([2.0, -1.0, 30.0, 0.3, -0.2, 0.1])
    sol = _solve(SQUARE, W)
    np.testing.assert_allclose(contact_map(SQUARE) @ sol.forces.reshape(-1), W, atol=2e-2)


def test_a_sideways_push_beyond_friction_is_capped_at_the_safe_cone():
    mu, mg = 0.5, 30.0
    sol = _solve(SQUARE, np.array([mg, 0, mg, 0, 0, 0.0]), mu=mu)  # asks for |f_t| = f_n
    for f in sol.forces:
        assert in_cone(f, UP, CONE_SAFETY * mu, tol=1e-6)
    fx, fz = sol.forces[:, 0].sum(), sol.forces[:, 2].sum()
    assert fx <= CONE_SAFETY * mu * fz + 1e-6
    assert fx > 0.5 * CONE_SAFETY * mu * mg  # pushes as far as the cones let it
    assert sol.residual > 1.0  # and says the wrench was not realised


def test_the_plan_distribution_breaks_the_tie():
    # four feet leave the wrench's distribution free along the diagonals: more weight on
    # LF + RH than on RF + LH gives the same total force and moment, and the QP follows the plan
    W = np.array([0, 0, 40.0, 0, 0, 0])
    f_ref = np.array([[0, 0, 12.0], [0, 0, 8.0], [0, 0, 8.0], [0, 0, 12.0]])
    sol = _solve(SQUARE, W, f_ref=f_ref)
    np.testing.assert_allclose(sol.forces[:, 2], [12, 8, 8, 12], atol=0.05)


def test_torque_limits_hold_and_are_dropped_only_when_infeasible():
    # a one-joint "leg" per foot whose torque is tau = h - J^T f = -0.1 f_z (lever 0.1 m)
    J = [np.array([[0.0], [0.0], [0.1]])] * 4
    h = [np.zeros(1)] * 4
    W = np.array([0, 0, 40.0, 0, 0, 0])
    ok = _solve(SQUARE, W, jacobians=J, bias=h, tau_max=[np.array([10.0])] * 4)
    assert ok.status == "qp"
    tight = _solve(SQUARE, W, jacobians=J, bias=h, tau_max=[np.array([0.5])] * 4)
    # 0.9 * 0.5 N m / 0.1 m = 4.5 N per foot at most: the wrench is not realised in full
    assert tight.status == "qp"
    assert np.all(tight.forces[:, 2] <= 4.5 + 1e-6)
    assert tight.residual > 1.0
    neg = _solve(
        SQUARE, W, jacobians=J, bias=[np.array([5.0])] * 4, tau_max=[np.array([0.5])] * 4
    )  # h - 0.1 f_z <= 0.45 needs f_z >= 45.5 N and >= -0.45 needs f_z <= 54.5: feasible
    assert neg.status == "qp"
    assert np.all(neg.forces[:, 2] >= 45.5 - 1e-6)


def test_no_feasible_force_is_reported():
    # a foot whose torque rows ask for a negative normal force (tau = -5 - 0.1 f_z within
    # +-0.09 N m needs f_z ~ -50 N) against its normal force of at least 1 N
    J = [np.array([[0.0], [0.0], [0.1]])]
    sol = solve_stance(
        SQUARE[:1], np.array([0, 0, 10.0, 0, 0, 0]), np.zeros((1, 3)), UP[None], np.ones(1), 1.0,
        J, [np.array([-5.0])], [np.array([0.1])],
    )  # fmt: skip
    assert sol.status == "qp_no_torque"  # torque rows dropped, friction kept
    assert in_cone(sol.forces[0], UP, CONE_SAFETY)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-30, 30), min_size=6, max_size=6),
    st.floats(0.2, 1.2),
    st.floats(-0.4, 0.4),
    st.floats(-0.4, 0.4),
)
def test_forces_stay_in_their_cones_whatever_is_asked(w, mu, tx, ty):
    n = np.array([tx, ty, 1.0])
    n /= np.linalg.norm(n)
    W = np.array(w) + np.array([0, 0, 30.0, 0, 0, 0])
    sol = solve_stance(SQUARE, W, np.zeros((4, 3)), np.tile(n, (4, 1)), np.full(4, mu), 0.5)
    assert sol.status == "qp"
    for f in sol.forces:
        assert f @ n >= 0.5 - 1e-6
        assert in_cone(f, n, CONE_SAFETY * mu, tol=1e-6)
    assert FACETS >= 4
