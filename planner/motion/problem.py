"""The motion SOCP (thesis §4.2.2, eq. 4.8–4.10), assembled as conic matrices for Clarabel.

One constraint family per function; each takes the variable layout (:class:`Layout`), the
numbers it needs, and appends rows to a :class:`Conic`. :func:`build` only stacks them.

Why not cvxpy: its compilation cost ~2.7 s against ~0.18 s of Clarabel for a 67-knot problem
(``bench/motion.py`` measures both, BENCHMARKS.md). Every family here is a few vectorised numpy
lines, so assembling the matrices directly costs milliseconds and there is nothing to compile
or cache but the CWC facets (cached per stance in :mod:`planner.cwc`).

Variables per knot k (Layout order): CoM r_k [m], ṙ_k [m/s], r̈_k [m/s²], angular momentum about
the world origin k_O,k [N m s] and its rate k̇_O,k [N m], margin ε_k [N, N m], bound s_k on
|k_G|_1 [N m s], reach slack σ_k ≥ 0 [m] (planner/motion/kinematics.py); then ε_min and,
with the ``torque_limits`` family, the contact forces' edge weights λ [N]
(planner/motion/actuation.py). Integration:
piecewise-linear acceleration between knots (cubic position), the same for k_O — exact and
consistent, so r, ṙ, r̈ of the plan satisfy it to round-off.

Clarabel form: ``min ½ xᵀPx + qᵀx  s.t.  A x + z = b,  z ∈ {0}ⁿ × ℝ₊ⁿ × SOC × … × SOC``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from planner.cwc import GRAVITY

G0 = -float(GRAVITY[2])  # [m/s^2]
NAMES = ("r", "v", "a", "kO", "kd", "eps", "s", "sr")
WIDTH = {"r": 3, "v": 3, "a": 3, "kO": 3, "kd": 3, "eps": 1, "s": 1, "sr": 1}
#: the 8 sign vectors ω_j of |k_G|_1 = max_j ω_j · k_G (eq. 4.9)
OMEGAS = np.array([[sx, sy, sz] for sx in (1, -1) for sy in (1, -1) for sz in (1, -1)], float)


@dataclass(frozen=True)
class Layout:
    """Index of every variable: ``idx(name)`` is a (K, width) array of columns of x; after
    them ε_min, then ``n_lam`` contact-force edge weights (``idx("lam")``, a flat array: the
    ``torque_limits`` family, planner/motion/actuation.py)."""

    K: int
    n_lam: int = 0

    @property
    def per_knot(self) -> int:
        return sum(WIDTH.values())

    @property
    def n(self) -> int:
        # + the common lower bound ε_min of the margins, + the force edge weights
        return self.K * self.per_knot + 1 + self.n_lam

    @property
    def eps_min(self) -> int:
        """Column of ε_min, the worst margin over the knots (see :func:`worst_margin`)."""
        return self.K * self.per_knot

    def idx(self, name: str) -> np.ndarray:
        if name == "lam":
            return self.K * self.per_knot + 1 + np.arange(self.n_lam)
        off = 0
        for nm in NAMES:
            if nm == name:
                return off + np.arange(self.K * WIDTH[nm]).reshape(self.K, WIDTH[nm])
            off += self.K * WIDTH[nm]
        raise KeyError(name)


@dataclass
class _Block:
    rows: list = field(default_factory=list)
    cols: list = field(default_factory=list)
    vals: list = field(default_factory=list)
    b: list = field(default_factory=list)
    n: int = 0

    def add(self, rows, cols, vals, b, n_rows: int) -> None:
        """Rows local to this call (0..n_rows-1) are shifted after the existing ones."""
        self.rows.append(np.asarray(rows, dtype=np.int64).ravel() + self.n)
        self.cols.append(np.asarray(cols, dtype=np.int64).ravel())
        self.vals.append(np.asarray(vals, dtype=float).ravel())
        self.b.append(np.asarray(b, dtype=float).ravel())
        self.n += n_rows


@dataclass
class Conic:
    """Rows of ``A x + z = b`` grouped by cone: equalities, inequalities, SOC blocks."""

    n: int
    eq: _Block = field(default_factory=_Block)
    ineq: _Block = field(default_factory=_Block)
    soc: _Block = field(default_factory=_Block)
    soc_dims: list = field(default_factory=list)

    def matrices(self):
        blocks = [self.eq, self.ineq, self.soc]
        rows, cols, vals, b = [], [], [], []
        off = 0
        for blk in blocks:
            for r, c, v in zip(blk.rows, blk.cols, blk.vals):
                rows.append(r + off)
                cols.append(c)
                vals.append(v)
            b.extend(blk.b)
            off += blk.n
        A = sp.csc_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(off, self.n),
        )
        return A, np.concatenate(b)


def _lin(nrows: int, terms: list[tuple[np.ndarray, np.ndarray]]):
    """Rows ``Σ coeff · x[cols]``: terms are (cols (nrows, m), coeffs (nrows, m)) pairs."""
    rows, cols, vals = [], [], []
    for c, v in terms:
        c = np.asarray(c)
        v = np.broadcast_to(np.asarray(v, dtype=float), c.shape)
        rows.append(np.repeat(np.arange(nrows), c.shape[1]) if c.ndim == 2 else np.arange(nrows))
        cols.append(c.ravel())
        vals.append(v.ravel())
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)


def integration(c: Conic, L: Layout, dt: float) -> None:
    """Piecewise-linear r̈ and k̇_O between knots (the dynamics' time discretisation):
    ``r⁺ = r + dt ṙ + dt² (r̈/3 + r̈⁺/6)``, ``ṙ⁺ = ṙ + dt (r̈ + r̈⁺)/2``,
    ``k_O⁺ = k_O + dt (k̇_O + k̇_O⁺)/2``."""
    r, v, a, kO, kd = (L.idx(n) for n in ("r", "v", "a", "kO", "kd"))
    m = 3 * (L.K - 1)

    def cols(x, shift):
        return x[shift : L.K - 1 + shift].reshape(-1, 1)

    specs = [
        [
            (cols(r, 1), 1.0),
            (cols(r, 0), -1.0),
            (cols(v, 0), -dt),
            (cols(a, 0), -dt * dt / 3),
            (cols(a, 1), -dt * dt / 6),
        ],
        [(cols(v, 1), 1.0), (cols(v, 0), -1.0), (cols(a, 0), -dt / 2), (cols(a, 1), -dt / 2)],
        [(cols(kO, 1), 1.0), (cols(kO, 0), -1.0), (cols(kd, 0), -dt / 2), (cols(kd, 1), -dt / 2)],
    ]
    for terms in specs:
        rows, cc, vals = _lin(m, terms)
        c.eq.add(rows, cc, vals, np.zeros(m), m)


def rest(c: Conic, L: Layout, r_start: np.ndarray, r_end: np.ndarray) -> None:
    """Initial and final rest: r fixed over the first/last stance, ṙ = r̈ = 0, k_O = k̇_O = 0
    (so k_G = 0 too, eq. 4.9)."""
    for k, r0 in ((0, r_start), (L.K - 1, r_end)):
        for name, val in (("r", r0), ("v", 0.0), ("a", 0.0), ("kO", 0.0), ("kd", 0.0)):
            cols = L.idx(name)[k]
            c.eq.add(np.arange(3), cols, np.ones(3), np.broadcast_to(val, 3), 3)


def height_band(c: Conic, L: Layout, z_nominal: np.ndarray, band: float) -> None:
    """The CoM height stays within ``band`` of the nominal height over the stance [m]."""
    z = L.idx("r")[:, 2]
    K = L.K
    c.ineq.add(np.arange(K), z, np.ones(K), z_nominal + band, K)
    c.ineq.add(np.arange(K), z, -np.ones(K), -(z_nominal - band), K)


def cwc_margin(
    c: Conic,
    L: Layout,
    mass: float,
    facets: list[np.ndarray],
    equalities: list[np.ndarray],
    eps_lower: float,
) -> None:
    """Eq. 4.8: ``ε_L ≤ ε_k ≤ −ā_i · w_k`` for every normalised facet ā_i of knot k's CWC, and
    the cone's equality rows ``E w_k = 0`` (degenerate stances, see planner/cwc.py), with
    ``w_k = [m r̈_k − m g; k̇_O,k − r_k × m g]`` (eq. 2.9)."""
    r, a, kd, eps = L.idx("r"), L.idx("a"), L.idx("kd"), L.idx("eps")
    # w = J [a; kd; r] + w0;  -r x m g = m g0 (r_y, -r_x, 0)
    Jr = mass * G0 * np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    w0 = np.array([0.0, 0.0, mass * G0, 0.0, 0.0, 0.0])
    for k in range(L.K):
        cols = np.concatenate([a[k], kd[k], r[k]])
        for Abar, is_eq in ((facets[k], False), (equalities[k], True)):
            nf = Abar.shape[0]
            if nf == 0:
                continue
            coef = np.hstack([mass * Abar[:, :3], Abar[:, 3:], Abar[:, 3:] @ Jr])
            rhs = -Abar @ w0
            if is_eq:
                c.eq.add(np.repeat(np.arange(nf), 9), np.tile(cols, nf), coef.ravel(), rhs, nf)
            else:
                rows = np.concatenate([np.repeat(np.arange(nf), 9), np.arange(nf)])
                cc = np.concatenate([np.tile(cols, nf), np.full(nf, eps[k, 0])])
                vals = np.concatenate([coef.ravel(), np.ones(nf)])
                c.ineq.add(rows, cc, vals, rhs, nf)
    K = L.K
    c.ineq.add(np.arange(K), eps[:, 0], -np.ones(K), np.full(K, -eps_lower), K)


def worst_margin(c: Conic, L: Layout) -> None:
    """``ε_min ≤ ε_k`` for every knot: with its weight in :func:`objective` this adds a
    max-min term to eq. 4.10, whose plain sum of margins may sacrifice one knot to ε_L to gain
    on the others (measured: margin exactly 0 at one knot of a hexapod tripod on blocks)."""
    eps = L.idx("eps")[:, 0]
    K = L.K
    rows = np.concatenate([np.arange(K), np.arange(K)])
    cols = np.concatenate([eps, np.full(K, L.eps_min)])
    vals = np.concatenate([-np.ones(K), np.ones(K)])
    c.ineq.add(rows, cols, vals, np.zeros(K), K)


def angular_momentum_bound(
    c: Conic, L: Layout, mass: float, r_star: np.ndarray, semi_axes: np.ndarray
) -> None:
    """The robust bound after eq. 4.9, for each ω_j ∈ {±1}³ and knot k:
    ``ω_j·k_O + m (r* × ω_j)·ṙ + m |L (ω_j × ṙ)| ≤ s`` — the worst ``ω_j · k_G`` over
    ``r ∈ B_r = {r* + L u, |u| ≤ 1}`` with ``k_G = k_O + m ṙ × r`` (an SOC per ω_j)."""
    v, kO, s = L.idx("v"), L.idx("kO"), L.idx("s")
    K, J = L.K, len(OMEGAS)
    # z0 = s - w.kO - m (r* x w).v ;  z1:4 = m L [w]x v   (one SOC of size 4 per (k, w))
    lin = mass * np.cross(r_star[:, None, :], OMEGAS[None, :, :])  # (K, J, 3)
    Wx = np.zeros((J, 3, 3))
    Wx[:, 0, 1], Wx[:, 0, 2] = -OMEGAS[:, 2], OMEGAS[:, 1]
    Wx[:, 1, 0], Wx[:, 1, 2] = OMEGAS[:, 2], -OMEGAS[:, 0]
    Wx[:, 2, 0], Wx[:, 2, 1] = -OMEGAS[:, 1], OMEGAS[:, 0]
    M = -mass * np.asarray(semi_axes, dtype=float)[None, :, None] * Wx  # (J, 3, 3)
    base = 4 * np.arange(K * J).reshape(K, J)
    rows0 = np.repeat(base[..., None], 7, axis=2)
    cols0 = np.concatenate(
        [
            np.broadcast_to(s[:, None, :], (K, J, 1)),
            np.broadcast_to(kO[:, None, :], (K, J, 3)),
            np.broadcast_to(v[:, None, :], (K, J, 3)),
        ],
        axis=2,
    )
    vals0 = np.concatenate(
        [-np.ones((K, J, 1)), np.broadcast_to(OMEGAS[None], (K, J, 3)), lin], axis=2
    )
    rows1 = base[..., None] + 1 + np.repeat(np.arange(3), 3)[None, None, :]
    cols1 = np.broadcast_to(np.tile(v, 3)[:, None, :], (K, J, 9))
    vals1 = np.broadcast_to(M.reshape(J, 9)[None], (K, J, 9))
    c.soc.add(
        np.concatenate([rows0.ravel(), rows1.ravel()]),
        np.concatenate([cols0.ravel(), cols1.ravel()]),
        np.concatenate([vals0.ravel(), vals1.ravel()]),
        np.zeros(4 * K * J),
        4 * K * J,
    )
    c.soc_dims.extend([4] * (K * J))


def com_ellipsoid(c: Conic, L: Layout, r_star: np.ndarray, semi_axes: np.ndarray) -> None:
    """The CoM stays in B_r (eq. 4.9's robust set): ``|L⁻¹ (r_k − r*_k)| ≤ 1``."""
    r = L.idx("r")
    K = L.K
    inv = 1.0 / np.asarray(semi_axes, dtype=float)
    rows = 4 * np.arange(K)[:, None] + 1 + np.arange(3)[None, :]
    b = np.zeros((K, 4))
    b[:, 0] = 1.0
    b[:, 1:] = -inv[None, :] * r_star
    c.soc.add(rows, r, -np.broadcast_to(inv, (K, 3)), b, 4 * K)
    c.soc_dims.extend([4] * K)


def objective(
    L: Layout,
    c_k: float,
    c_a: float,
    c_eps: float,
    c_min: float = 0.0,
    c_reach: float = 0.0,
    c_jerk: float = 0.0,
    dt: float = 0.1,
):
    """Eq. 4.10: ``Σ_k c_k s_k² + c_a |r̈_k|² − c_ε ε_k`` as ``½ xᵀPx + qᵀx``, plus
    ``− c_min ε_min`` (the max-min term of :func:`worst_margin`; 0 gives the thesis' sum),
    ``+ c_reach Σ σ_k`` (exact L1 penalty of the reach slack, kinematics.py) and
    ``+ c_jerk Σ |(r̈_k+1 − r̈_k)/dt|²`` (CoM jerk, against bobbing; 0 gives the thesis)."""
    d = np.zeros(L.n)
    d[L.idx("s").ravel()] = 2 * c_k
    d[L.idx("a").ravel()] = 2 * c_a
    q = np.zeros(L.n)
    q[L.idx("eps").ravel()] = -c_eps
    q[L.eps_min] = -c_min
    q[L.idx("sr").ravel()] = c_reach
    P = sp.diags(d, format="csc")
    if c_jerk > 0 and L.K > 1:
        a = L.idx("a")
        m = 3 * (L.K - 1)
        rows = np.concatenate([np.arange(m), np.arange(m)])
        cols = np.concatenate([a[1:].ravel(), a[:-1].ravel()])
        vals = np.concatenate([np.ones(m), -np.ones(m)]) / dt
        D = sp.csc_matrix((vals, (rows, cols)), shape=(m, L.n))
        P = P + 2 * c_jerk * (D.T @ D)
    return sp.triu(P, format="csc"), q
