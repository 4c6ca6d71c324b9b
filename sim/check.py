"""The MuJoCo check: does the plan walk? ``check_plan(plan) -> CheckResult``.

The scenario's terrain and the planner's robot are built in MuJoCo (:mod:`sim.scene`); the
tracking controller (:mod:`sim.controller`) follows the plan's motion -- stage 2 (``"cwc"``)
or the ZMP baseline's CoM over the same footsteps and knots (``"zmp"``); MuJoCo steps at
1 ms, the controller runs at ``settings.control_hz``. The verdict is measured:

* **fell** -- the trunk origin drops below ``fall_height_fraction`` x nominal height above the
  local terrain (mean height of the planned stance feet), the trunk tilts more than
  ``fall_tilt``, or any robot geom other than a foot touches the terrain or the catch floor;
* **foothold error** -- for every planned touch-down, the distance between the planned
  foothold and the foot's contact point (sphere centre minus radius along the planned normal)
  at its first terrain contact in the window from 30 % of the swing to 0.25 s after the
  planned touch-down (no contact in the window: measured at the window's end, "missed");
* **slip** -- per stance (the initial one included), from 20 ms after touch-down to the planned
  lift-off, the largest horizontal displacement of the foot by sliding: the integral of the
  horizontal velocity of the sphere's material point at the contact while the foot touches
  the terrain (so a foot that rolls on its sphere as the leg turns does not count as
  slipping, and neither does a foot in the air);
* **re-landings** -- a stance foot that leaves the ground for at least :data:`RELAND_MIN_S`
  within its measured stance and lands again has a new foothold: where it lands is measured
  against the planned foothold like a touch-down (``CheckResult.relandings``) and counts in
  the foothold error. (Before 2026-12-17 the flight was integrated as slip: a foot unloaded
  when the other diagonal lands and moved ~2 cm through the air by its joint servo, which read
  as a 2 cm slip at μ = 1 with every contact force inside its cone, docs/check.md.)
* **reached_goal** -- the run completed the plan (a fall stops it 0.3 s later) and the final
  trunk x-y lies within ``goal_tolerance_m`` of the scenario goal, its yaw within
  ``goal_yaw_tolerance``.

``ok = reached_goal and not fell and max_foothold_error_m <= foothold_tolerance_m and
max_slip_m <= slip_tolerance_m`` (the foothold error over touch-downs and re-landings);
``reason`` says which failed.

Recording format (``CheckResult.recording``), sampled at ``record_hz`` (30 Hz), plan time
``t`` (negative while settling before the plan starts); all lists share the length of ``t``:

* ``base_position`` [[x, y, z]] m and ``base_quaternion`` [[w, x, y, z]] of the trunk;
* ``joint_positions`` [[q...]] rad in ``joint_names`` order (the URDF joint names, so a
  URDF viewer can pose the robot directly);
* ``feet`` [[[x, y, z] per leg]] foot-sphere centres and ``contacts`` [[bool per leg]], in
  ``legs`` order;
* the planned ghost at the same times: ``planned_base_position``, ``planned_base_yaw``,
  ``planned_com``, ``planned_feet``.

Numbers are rounded to 0.1 mm / 1e-4 rad to keep the document compact.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

import robots
from planner.plan import Plan
from robots.frames import wrap_angle, yaw_quat_wxyz
from robots.ik import LegIK
from robots.model import RobotModel
from sim.controller import ControlTable, TrackingController, control_table
from sim.document import CheckResult, CheckSettings, Recording, Threshold, Touchdown
from sim.gains import Gains, gains_for
from sim.reference import MotionReference
from sim.scene import Scene, build_scene
from terrains.heightmap import HeightMap, TerrainError, load_heightmap

__all__ = ["CheckResult", "CheckSettings", "Robustness", "check_plan", "check_robustness"]

TOUCHDOWN_WINDOW_START = 0.3  # fraction of the swing after which a contact counts as touch-down
TOUCHDOWN_WINDOW_AFTER = 0.25  # [s] after the planned touch-down
SLIP_SETTLE = 0.02  # [s] after touch-down before slip is measured
RELAND_MIN_S = 0.01  # [s] a stance foot this long off the ground has a new foothold when it lands
IK_NOTE = 0.005  # [m] reference IK error worth a note in the reason
RATE_NOTE = 3.0  # [rad/s] trunk rate implied by the planned k_G worth a note


#: [s] duration of a pushed walk's shove (CheckSettings.push_kind = "walk")
WALK_PUSH_S = 0.1


def _r(x, nd: int = 4):
    return np.round(np.asarray(x, dtype=float), nd).tolist()


def _threshold(name: str, measured: float, limit: float) -> Threshold:
    m, lim = float(measured), float(limit)
    return Threshold(name=name, measured=m, limit=lim, margin=lim - m,
                     fraction=m / lim if lim > 0 else (0.0 if m <= 0 else 1e9))  # fmt: skip


def _yaw_of(R: np.ndarray) -> float:
    return float(np.arctan2(R[1, 0], R[0, 0]))


@dataclass
class _Monitor:
    """Running measurements of the verdict."""

    L: int
    fell: bool = False
    fall_reason: str = ""
    fall_time: float | None = None
    next_stance: list[int] = field(default_factory=list)
    touchdowns: list[Touchdown] = field(default_factory=list)
    slip_anchor: list[np.ndarray] = field(default_factory=list)
    slip_stance: list[int] = field(default_factory=list)
    slip: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: per leg: whether the foot has touched the ground in the measured stance, and since when
    #: it is off it (None: on the ground)
    slip_touched: list[bool] = field(default_factory=list)
    slip_off_since: list[float | None] = field(default_factory=list)
    relandings: list[Touchdown] = field(default_factory=list)
    max_com_error: float = 0.0
    model: mujoco.MjModel | None = None

    def __post_init__(self) -> None:
        self.next_stance = [1] * self.L
        self.slip_anchor = [np.zeros(2) for _ in range(self.L)]
        self.slip_stance = [-1] * self.L
        self.slip = np.zeros(self.L)
        self.slip_touched = [False] * self.L
        self.slip_off_since = [None] * self.L


def _foot_contacts(data: mujoco.MjData, is_terrain: np.ndarray, foot_of: np.ndarray, L: int):
    """Which feet touch the terrain, and the first non-foot robot geom touching it (or -1)."""
    feet = np.zeros(L, dtype=bool)
    if data.ncon == 0:
        return feet, -1
    g = data.contact.geom
    t1, t2 = is_terrain[g[:, 0]], is_terrain[g[:, 1]]
    robot_geom = np.where(t1 & ~t2, g[:, 1], np.where(t2 & ~t1, g[:, 0], -1))
    robot_geom = robot_geom[robot_geom >= 0]
    legs = foot_of[robot_geom]
    feet[legs[legs >= 0]] = True
    others = robot_geom[legs < 0]
    return feet, int(others[0]) if len(others) else -1


def _failed(
    plan: Plan, motion: str, reason: str, settings: CheckSettings, t0: float
) -> CheckResult:
    return CheckResult(
        ok=False, reached_goal=False, fell=False, max_foothold_error_m=0.0, max_slip_m=0.0,
        sim_time_s=0.0, wall_time_s=time.perf_counter() - t0, motion=motion,  # type: ignore[arg-type]
        robot=plan.robot, reason=reason, settings=settings,
    )  # fmt: skip


@dataclass
class _Prepared:
    """What a check builds from the plan alone (scene, reference, IK table): shared by the
    trials of :func:`check_robustness` (the table was ~35 % of each run)."""

    robot: RobotModel
    gains: Gains
    scene: Scene
    ref: MotionReference
    table: ControlTable


def _is_file(p: Path) -> bool:
    """``p.is_file()``, False for a name the file system refuses (too long, ...)."""
    try:
        return p.is_file()
    except (OSError, ValueError):
        return False


def load_surface(
    plan: Plan, *folders: str | Path, by_name: bool = False
) -> tuple[HeightMap | None, str]:
    """The source surface of a plan's scenario (``Scenario.terrain``, made by
    ``legstudio terrain``) as a height field, and what was checked on: ``(surface, "heightmap
    FILE")``, or ``(None, "regions")`` when the scenario refers to none, or ``(None, "regions:
    WHY")`` when its file is not found in any of ``folders`` (relative paths are tried against
    each in turn; absolute ones as they are) or is not the file segmented (its SHA-256).

    With ``by_name`` only the file's own name is looked up in ``folders`` (its folders and an
    absolute path are ignored) and FILE is that name: a document from another machine (REST)
    names a path that means nothing here, and must not reach outside ``folders``."""
    ref = plan.scenario.terrain
    if ref is None:
        return None, "regions"
    name = Path(ref.file)
    if by_name:  # a Windows client's path too
        name = Path(Path(ref.file.replace("\\", "/")).name)
        candidates = [Path(f) / name for f in folders] if name.name else []
    else:
        candidates = [name] if name.is_absolute() else [Path(f) / name for f in folders]
    found = next((p for p in candidates if _is_file(p)), None)
    if found is None:
        return None, f"regions: the terrain file {ref.file!r} was not found"
    shown = found.name if by_name else found
    try:
        data = found.read_bytes()
    except OSError as e:
        return None, f"regions: {shown} cannot be read ({e.strerror or type(e).__name__})"
    if ref.sha256 is not None and hashlib.sha256(data).hexdigest() != ref.sha256:
        return None, f"regions: {shown} is not the surface the regions were made from (sha256)"
    try:
        hm = load_heightmap(found, ref.resolution, tuple(ref.origin), z_scale=ref.z_scale,
                            z_offset=ref.z_offset)  # fmt: skip
    except TerrainError as e:
        return None, f"regions: {e}" if not by_name else f"regions: {shown}: {e.reason}"
    return hm, f"{ref.kind} {shown}"


def _prepare(plan: Plan, robot: RobotModel, settings: CheckSettings, motion: str,
             surface: HeightMap | None = None) -> _Prepared:  # fmt: skip
    gains = gains_for(robot)
    scene = build_scene(plan.scenario, robot, gains, surface=surface)
    ref = MotionReference(plan, robot, motion)
    dt = scene.model.opt.timestep
    t_begin = ref.t_start - settings.settle_s
    n_steps = int(round((ref.t_end + settings.hold_s - t_begin) / dt))
    ctrl_every = max(1, int(round(1.0 / (settings.control_hz * dt))))
    t_ticks = t_begin + np.arange(n_steps // ctrl_every + 1) * ctrl_every * dt
    att = settings.trunk_attitude
    table = control_table(ref, LegIK(robot, scene.names.joints), t_ticks,
                          attitude=att in ("full", "momentum"),
                          terrain=att in ("full", "terrain"))  # fmt: skip
    return _Prepared(robot, gains, scene, ref, table)


def check_plan(
    plan: Plan,
    settings: CheckSettings | None = None,
    motion: str = "cwc",
    progress: Callable[[float, str], None] | None = None,
    _prepared: _Prepared | None = None,
    *,
    surface: HeightMap | None = None,
    surface_note: str = "regions",
    controller_log: list | None = None,
) -> CheckResult:
    """Run ``plan`` through MuJoCo physics and measure the verdict (see the module docstring).

    Args:
        plan: a plan document with footsteps and a stage-2 motion.
        settings: thresholds and rates (defaults documented in :class:`CheckSettings`).
        motion: ``"cwc"`` to track the stage-2 motion, ``"zmp"`` the ZMP baseline's.
        progress: optional callback ``(fraction done, message)``, called about every half
            simulated second.
        surface: the terrain as a height field instead of the regions' prisms (the scenario's
            source surface, :func:`load_surface`), so a region that misrepresents the surface
            shows as a failed touch-down; ``surface_note`` says what was checked on
            (``CheckResult.surface``).
        controller_log: a list that gets, per control tick, ``(tick, loaded legs,
            commanded forces (n, 3) [N], normals (n, 3), mus (n,))`` (for tests).

    Returns:
        The check document. A plan without a motion (infeasible, or stage 2 not run) gives
        ``ok = False`` with the reason, without simulating.
    """
    wall0 = time.perf_counter()
    settings = settings or CheckSettings()
    if motion not in ("cwc", "zmp"):
        raise ValueError(f"motion must be 'cwc' or 'zmp', got {motion!r}")
    if plan.status not in ("optimal", "feasible"):
        return _failed(plan, motion, f"the plan is {plan.status}: {plan.message}", settings, wall0)
    if plan.motion is None:
        return _failed(plan, motion, "the plan has no motion (stage 2 not run)", settings, wall0)
    if motion == "zmp" and plan.zmp is None:
        return _failed(plan, motion, "the plan has no ZMP baseline", settings, wall0)

    robot = _prepared.robot if _prepared is not None else robots.load(plan.robot)
    settings = settings.resolved(robot.nominal_height)
    tol_goal = float(settings.goal_tolerance_m or 0.0)
    tol_fh = float(settings.foothold_tolerance_m or 0.0)
    tol_slip = float(settings.slip_tolerance_m or 0.0)
    prep = _prepared if _prepared is not None else _prepare(plan, robot, settings, motion,
                                                             surface)  # fmt: skip
    gains, scene, ref, table = prep.gains, prep.scene, prep.ref, prep.table
    m = scene.model
    dt = m.opt.timestep
    t_begin = ref.t_start - settings.settle_s
    t_stop = ref.t_end + settings.hold_s
    n_steps = int(round((t_stop - t_begin) / dt))
    ctrl_every = max(1, int(round(1.0 / (settings.control_hz * dt))))
    rec_every = max(1, int(round(1.0 / (settings.record_hz * dt))))
    t_ticks = table.t  # the control ticks (_prepare)
    ctl = TrackingController(scene, table, robot, gains, stance=settings.stance_control,
                             log=controller_log is not None,
                             early_touch=settings.early_touch,
                             swing_inertia=settings.swing_inertia,
                             swing_tracking=settings.swing_tracking)  # fmt: skip
    data = mujoco.MjData(m)

    # initial state: the reference at the plan's first instant
    data.qpos[:] = scene.start_qpos
    data.qpos[0:3] = table.base[0]
    data.qpos[3:7] = yaw_quat_wxyz(float(table.yaw[0]))
    data.qpos[scene.joint_qpos] = table.q[0]
    data.qvel[:] = 0.0
    shove = None  # a pushed walk's (first step, last step, force (2,) [N]) on the trunk
    if settings.push_seed is not None:
        rng = np.random.default_rng(settings.push_seed)
        a = rng.uniform(0.0, 2.0 * np.pi)
        u = np.array([np.cos(a), np.sin(a)])
        if settings.push_kind == "start":
            data.qvel[0:2] = settings.push_velocity * u
        else:
            t_push = ref.t_start + rng.uniform(0.2, 0.8) * (ref.t_end - ref.t_start)
            s0 = int(round((t_push - t_begin) / dt))
            mass = float(np.sum(m.body_mass))
            shove = (s0, s0 + int(round(WALK_PUSH_S / dt)),
                     mass * settings.push_velocity / WALK_PUSH_S * u)  # fmt: skip
    mujoco.mj_forward(m, data)

    L = len(ref.legs)
    terrain = np.zeros(m.ngeom, dtype=bool)
    terrain[[*scene.region_geoms, scene.floor_geom]] = True
    foot_of = np.full(m.ngeom, -1)
    foot_of[scene.foot_geoms] = np.arange(L)
    mon = _Monitor(L)
    slip_idx = slip_stance_index(ref, t_ticks)
    mon.model = m
    foot_bodies = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in scene.names.feet]
    rec: dict[str, list] = {k: [] for k in (
        "t", "base_position", "base_quaternion", "joint_positions", "feet", "contacts",
        "planned_base_position", "planned_base_yaw", "planned_com", "planned_feet")}  # fmt: skip

    cos_tilt = np.cos(settings.fall_tilt)
    r_foot = robot.foot_radius
    stop_at = n_steps
    step = 0
    feet_c = np.zeros(L, dtype=bool)
    for step in range(n_steps + 1):
        t = t_begin + step * dt
        if step % ctrl_every == 0:
            k = step // ctrl_every
            feet_c, other = _foot_contacts(data, terrain, foot_of, L)
            ctl.control(data, k, feet_c)
            foot_xyz = data.site_xpos[scene.foot_sites]
            if not mon.fell:
                _fall_checks(mon, scene, data, table, k, robot, settings, t, other, cos_tilt)
                if mon.fell and other >= 0:
                    mon.fall_reason += _leg_phase(m, ref, scene, other, t)
                if mon.fell:
                    stop_at = min(n_steps, step + int(0.3 / dt))
            if ref.t_start <= t <= ref.t_end:
                err = float(np.linalg.norm(data.subtree_com[scene.trunk_body] - table.com[k]))
                mon.max_com_error = max(mon.max_com_error, err)
            _touchdown_checks(mon, ref, t, feet_c, foot_xyz, r_foot)
            _slip_checks(
                mon,
                ref,
                slip_idx[k],
                ctrl_every * dt,
                data,
                foot_bodies,
                r_foot,
                feet_c,
                t,
                foot_xyz,
            )
        if progress is not None and step % 500 == 0:
            progress(step / max(n_steps, 1), f"simulating t={t:.1f} s of {ref.t_end:.1f} s")
        if step % rec_every == 0:
            _record(rec, scene, data, table, table.index(t), t, feet_c)
        if step >= stop_at:
            break
        if shove is not None and shove[0] <= step < shove[1]:
            data.xfrc_applied[scene.trunk_body, 0:2] = shove[2]
        elif shove is not None and step == shove[1]:
            data.xfrc_applied[scene.trunk_body, 0:2] = 0.0
        mujoco.mj_step(m, data)
    sim_time = step * dt
    if controller_log is not None and ctl.log is not None:
        controller_log.extend(ctl.log)

    # leftover touch-downs never reached (the run stopped early): missed
    for l in range(L):
        while mon.next_stance[l] < len(ref.stances[l]):
            st = ref.stances[l][mon.next_stance[l]]
            if st.t0 > t_begin + sim_time:
                foot = data.site_xpos[scene.foot_sites[l]]
                mon.touchdowns.append(_landing(ref.legs[l], st, None, foot, r_foot))
            mon.next_stance[l] += 1

    R = data.xmat[scene.trunk_body].reshape(3, 3)
    base_xy = data.xpos[scene.trunk_body][:2].copy()
    yaw = _yaw_of(R)
    goal = plan.scenario.goal
    goal_err = float(np.linalg.norm(base_xy - np.asarray(goal.xy)))
    yaw_err = abs(wrap_angle(yaw - goal.yaw))
    end_base = table.base[table.index(ref.t_end)]
    completed = t_begin + sim_time >= ref.t_end
    reached = completed and goal_err <= tol_goal and yaw_err <= settings.goal_yaw_tolerance
    landings = mon.touchdowns + mon.relandings
    max_fh = max((td.error_m for td in landings), default=0.0)
    max_slip = float(mon.slip.max()) if L else 0.0
    reasons = []
    if mon.fell:
        reasons.append(f"fell at t={mon.fall_time:.2f} s: {mon.fall_reason}")
    if not completed:
        reasons.append("goal not reached: the run stopped after the fall")
    elif not reached:
        reasons.append(
            f"goal not reached: trunk {goal_err:.3f} m / {yaw_err:.2f} rad from the goal "
            f"(tolerance {tol_goal:.3f} m / {settings.goal_yaw_tolerance} rad; "
            f"the plan itself ends {float(np.linalg.norm(end_base[:2] - goal.xy)):.3f} m away)"
        )
    if max_fh > tol_fh:
        worst = max(landings, key=lambda td: td.error_m)
        relanded = any(worst is x for x in mon.relandings)
        where = (
            f"t={worst.t_actual:.2f} s, landed again in its stance"
            if relanded
            else (
                f"t={worst.t_planned:.2f} s"
                + (", missed the touch-down" if worst.t_actual is None else "")
            )
        )
        reasons.append(f"foothold error {max_fh:.3f} m > {tol_fh:.3f} m ({worst.leg} at {where})")
    if max_slip > tol_slip:
        leg = ref.legs[int(np.argmax(mon.slip))]
        reasons.append(f"stance foot slipped {max_slip:.3f} m > {tol_slip:.3f} m ({leg})")
    notes = plan_notes(plan, robot, table.ik_error, motion)
    if reasons and notes:
        reasons.append("the plan itself: " + "; ".join(notes))
    margins = (
        plan.motion.cwc_margin if motion == "cwc" else (plan.zmp.cwc_margin if plan.zmp else [])
    )
    recording = Recording(
        rate_hz=1.0 / (rec_every * dt),
        joint_names=list(scene.names.joints),
        legs=list(ref.legs),
        **rec,
    )
    return CheckResult(
        ok=not reasons,
        reached_goal=reached,
        fell=mon.fell,
        max_foothold_error_m=max_fh,
        max_slip_m=max_slip,
        sim_time_s=sim_time,
        wall_time_s=time.perf_counter() - wall0,
        recording=recording,
        motion=motion,  # type: ignore[arg-type]
        robot=robot.id,
        reason="; ".join(reasons),
        fall_reason=mon.fall_reason,
        fall_time_s=mon.fall_time,
        final_base_xy=_r(base_xy),
        final_base_yaw=yaw,
        goal_error_m=goal_err,
        goal_yaw_error=yaw_err,
        plan_end_base_error_m=float(np.linalg.norm(base_xy - end_base[:2])),
        max_com_error_m=mon.max_com_error,
        max_ik_error_m=table.ik_error,
        touchdowns=mon.touchdowns,
        relandings=mon.relandings,
        surface=surface_note,
        slip_per_leg_m={ref.legs[l]: float(mon.slip[l]) for l in range(L)},
        min_cwc_margin_planned=float(min(margins)) if margins else None,
        plan_notes=notes,
        stance_ticks=dict(sorted(ctl.qp_status.items())),
        early_touch_ticks=int(ctl.early_holds),
        thresholds=[
            _threshold("goal_error_m", goal_err, tol_goal),
            _threshold("goal_yaw_error", yaw_err, settings.goal_yaw_tolerance),
            _threshold("foothold_error_m", max_fh, tol_fh),
            _threshold("slip_m", max_slip, tol_slip),
        ],
        tracked_plan=(
            completed
            and not mon.fell
            and float(np.linalg.norm(base_xy - end_base[:2])) <= tol_goal
            and max_fh <= tol_fh
            and max_slip <= tol_slip
        ),
        settings=settings,
    )


@dataclass
class Robustness:
    """Verdicts of one plan over pushed starts (:func:`check_robustness`).

    Attributes:
        motion: ``"cwc"`` or ``"zmp"``.
        push_velocity: initial trunk speed of every trial [m/s].
        seeds: the push seeds, one trial each.
        ok, fell: per trial.
        reasons: per trial, the check's reason ("" when it passed).
        worst: per trial, the threshold nearest its limit (or furthest past it) as
            ``(name, measured / limit)`` (:class:`sim.document.Threshold`; < 1 passes), so a
            trial that passes by a millimetre reads as such (issue 14: verdicts with margins).
    """

    motion: str
    push_velocity: float
    seeds: list[int]
    ok: list[bool]
    fell: list[bool]
    reasons: list[str]
    worst: list[tuple[str, float]] = field(default_factory=list)

    @property
    def passed(self) -> int:
        return int(sum(self.ok))

    @property
    def worst_fraction(self) -> float | None:
        """The largest threshold fraction over the trials (None without thresholds)."""
        return max((f for _, f in self.worst), default=None)

    def summary(self) -> str:
        n = len(self.seeds)
        out = (
            f"{self.motion}: {self.passed}/{n} pushed starts pass, {int(sum(self.fell))}/{n} "
            f"fall (initial trunk speed {self.push_velocity:g} m/s in random directions)"
        )
        if self.worst and len(self.worst) == n:  # every trial measured its thresholds
            q = max(range(n), key=lambda i: self.worst[i][1])
            name, frac = self.worst[q]
            out += f"; nearest a threshold: {name} at {100 * frac:.0f} % (seed {self.seeds[q]})"
        return out


def check_robustness(
    plan: Plan,
    trials: int = 8,
    push_velocity: float = 0.05,
    motion: str = "cwc",
    settings: CheckSettings | None = None,
    *,
    surface: HeightMap | None = None,
    surface_note: str = "regions",
) -> Robustness:
    """Run the check ``trials`` times, each start pushed (``CheckSettings.push_seed`` =
    0..trials-1): how robust a verdict is. Some walks pass or fall depending on millimetres,
    so a single run is a sample, not a verdict (docs/check.md, "Measured choices").
    ``surface``: the terrain as a height field, as in :func:`check_plan`."""
    base = settings or CheckSettings()
    seeds = list(range(int(trials)))
    ok, fell, reasons, worst = [], [], [], []
    prep = None
    if (
        plan.status in ("optimal", "feasible")
        and plan.motion is not None
        and (motion != "zmp" or plan.zmp is not None)
    ):
        robot = robots.load(plan.robot)
        prep = _prepare(plan, robot, base.resolved(robot.nominal_height), motion, surface)
    for seed in seeds:
        s = base.model_copy(update={"push_seed": seed, "push_velocity": push_velocity})
        r = check_plan(plan, settings=s, motion=motion, _prepared=prep, surface=surface,
                       surface_note=surface_note)  # fmt: skip
        ok.append(bool(r.ok))
        fell.append(bool(r.fell))
        reasons.append(r.reason)
        if r.thresholds:
            t = max(r.thresholds, key=lambda t: t.fraction)
            worst.append((t.name, float(t.fraction)))
    return Robustness(motion, float(push_velocity), seeds, ok, fell, reasons, worst)


def plan_notes(plan: Plan, robot, ik_error: float, motion: str = "cwc") -> list[str]:
    """What in the plan itself makes it hard to walk: unreachable feet, large centroidal
    angular momentum (read as a trunk rate ``|k_G| / I``), loss of normal force."""
    notes = []
    if ik_error > IK_NOTE:
        notes.append(f"asks for foot positions {ik_error:.3f} m out of the legs' reach")
    m = plan.motion
    if m is not None and m.angular_momentum and motion == "cwc":
        k = np.abs(np.asarray(m.angular_momentum)).max(axis=0)
        inertia = np.diag(np.asarray(robot.inertia_B))
        rate = float((k / np.maximum(inertia, 1e-9)).max())
        if rate > RATE_NOTE:
            notes.append(
                f"centroidal angular momentum up to {np.round(k, 3).tolist()} N m s, i.e. a "
                f"trunk rate of ~{rate:.0f} rad/s for this robot's inertia (level trunk tracked)"
            )
    if m is not None and motion == "cwc":
        fz = [sum(c.force[2] for c in cs) for cs in m.contacts if cs]
        if fz and min(fz) < 0.05 * m.mass * 9.81:
            notes.append(f"total normal force drops to {min(fz):.2f} N (near flight)")
    return notes


def _leg_phase(m, ref, scene, geom: int, t: float) -> str:
    """What the leg owning ``geom`` was doing at ``t`` by the plan: `` (RH standing, 0.31 s
    after its touch-down)`` or `` (RH swinging, 40 % into its swing)``; "" for a geom on no
    leg (the trunk). A touching stance leg points at the stance posture (the shank keep-out),
    a swinging one at the swing plan."""
    body = int(m.geom_bodyid[geom])
    for l, fg in enumerate(scene.foot_geoms):
        b = int(m.geom_bodyid[fg])
        while b not in (body, scene.trunk_body, 0):  # up the leg's chain to the trunk
            b = int(m.body_parentid[b])
        if b != body or b == scene.trunk_body:
            continue
        leg = ref.legs[l]
        st = ref.stance_of(l, t)
        if st is not None:
            return f" ({leg} standing, {t - st.t0:.2f} s after its touch-down)"
        sw = ref.swing_of(l, t)
        if sw is not None:
            return f" ({leg} swinging, {100 * sw[2]:.0f} % into its swing)"
        return f" ({leg})"
    return ""


def _fall_checks(mon, scene, data, table, k, robot, settings, t, other, cos_tilt) -> None:
    R = data.xmat[scene.trunk_body].reshape(3, 3)
    h = data.xpos[scene.trunk_body][2] - table.ground[k]
    if other >= 0:
        name = mujoco.mj_id2name(scene.model, mujoco.mjtObj.mjOBJ_GEOM, other) or ""
        body = mujoco.mj_id2name(
            scene.model, mujoco.mjtObj.mjOBJ_BODY, scene.model.geom_bodyid[other]
        )
        mon.fell, mon.fall_reason = True, f"{name or 'a geom'} of {body} touched the terrain"
    elif h < settings.fall_height_fraction * robot.nominal_height:
        mon.fell, mon.fall_reason = (
            True,
            (
                f"trunk {h:.3f} m above the local terrain < {settings.fall_height_fraction} x "
                f"nominal {robot.nominal_height:.3f} m"
            ),
        )
    elif R[2, 2] < cos_tilt:
        mon.fell = True
        mon.fall_reason = f"trunk tilted {np.degrees(np.arccos(np.clip(R[2, 2], -1, 1))):.0f} deg"
    if mon.fell:
        mon.fall_time = t


def _landing(leg: str, st, t_actual: float | None, foot: np.ndarray, r_foot: float) -> Touchdown:
    """Where leg ``leg``'s foot (sphere centre ``foot`` [m]) stands against stance ``st``'s
    planned foothold: its contact point, the sphere centre less ``r_foot`` along the planned
    normal (``t_actual`` None: missed)."""
    p = foot - r_foot * st.normal
    return Touchdown(leg=leg, footstep=st.footstep, t_planned=st.t0, t_actual=t_actual,
                     planned=_r(st.point), actual=_r(p),
                     error_m=float(np.linalg.norm(p - st.point)))  # fmt: skip


def _touchdown_checks(mon, ref, t, feet_c, foot_xyz, r_foot) -> None:
    for l in range(len(ref.legs)):
        k = mon.next_stance[l]
        sts = ref.stances[l]
        if k >= len(sts):
            continue
        st, prev = sts[k], sts[k - 1]
        w0 = prev.t1 + TOUCHDOWN_WINDOW_START * (st.t0 - prev.t1)
        w1 = st.t0 + TOUCHDOWN_WINDOW_AFTER
        hit = w0 <= t and feet_c[l]
        if hit or t > w1:
            t_hit = float(t) if hit else None
            mon.touchdowns.append(_landing(ref.legs[l], st, t_hit, foot_xyz[l], r_foot))
            mon.next_stance[l] += 1


def slip_stance_index(ref, t_ticks: np.ndarray) -> np.ndarray:
    """Per tick and leg, the stance whose slip is being measured (-1: none), (N, L).

    Stance ``i`` from ``SLIP_SETTLE`` after its touch-down to its lift-off; the initial one
    from the start of the run."""
    out = np.full((len(t_ticks), len(ref.legs)), -1, dtype=int)
    for l in range(len(ref.legs)):
        for i, s in enumerate(ref.stances[l]):
            lo = -np.inf if i == 0 else s.t0 + SLIP_SETTLE
            sel = (t_ticks >= lo) & (t_ticks <= s.t1) & (out[:, l] < 0)
            out[sel, l] = i
    return out


def _slip_checks(mon, ref, idx_row, dt, data, foot_bodies, r_foot, touching, t, foot_xyz
                 ) -> None:  # fmt: skip
    """Integrate the sliding of each stance foot that touches the terrain: the horizontal
    velocity of the sphere's material point at the contact (``v + w x (-r n)``, zero when it
    rolls without slipping). A stance foot back on the ground after :data:`RELAND_MIN_S` in the
    air is a re-landing, measured against its planned foothold (module docstring)."""
    vel = np.zeros(6)
    for l in range(len(ref.legs)):
        idx = int(idx_row[l])
        if idx < 0:
            mon.slip_stance[l] = -1
            continue
        if mon.slip_stance[l] != idx:
            mon.slip_stance[l] = idx
            mon.slip_anchor[l] = np.zeros(2)
            mon.slip_touched[l] = bool(touching[l])
            mon.slip_off_since[l] = None if touching[l] else t
            continue
        if not touching[l]:
            if mon.slip_off_since[l] is None:
                mon.slip_off_since[l] = t
            continue
        off = mon.slip_off_since[l]
        mon.slip_off_since[l] = None
        if not mon.slip_touched[l]:
            mon.slip_touched[l] = True
        elif off is not None and t - off >= RELAND_MIN_S - 1e-9:
            st = ref.stances[l][idx]
            mon.relandings.append(_landing(ref.legs[l], st, float(t), foot_xyz[l], r_foot))
        mujoco.mj_objectVelocity(mon.model, data, mujoco.mjtObj.mjOBJ_XBODY, foot_bodies[l], vel, 0)
        w, n = vel[:3], ref.stances[l][idx].normal
        # v_contact = v + w x (-r n), horizontal part
        vx = vel[3] - r_foot * (w[1] * n[2] - w[2] * n[1])
        vy = vel[4] - r_foot * (w[2] * n[0] - w[0] * n[2])
        a = mon.slip_anchor[l]
        a[0] += vx * dt
        a[1] += vy * dt
        d = float(np.hypot(a[0], a[1]))
        if d > mon.slip[l]:
            mon.slip[l] = d


def _record(rec, scene, data, table, k, t, feet_c) -> None:
    rec["t"].append(round(float(t), 4))
    rec["base_position"].append(_r(data.qpos[0:3]))
    rec["base_quaternion"].append(_r(data.qpos[3:7], 5))
    rec["joint_positions"].append(_r(data.qpos[scene.joint_qpos]))
    rec["feet"].append(_r(data.site_xpos[scene.foot_sites]))
    rec["contacts"].append([bool(c) for c in feet_c])
    rec["planned_base_position"].append(_r(table.base[k]))
    rec["planned_base_yaw"].append(round(float(table.yaw[k]), 4))
    rec["planned_com"].append(_r(table.com[k]))
    rec["planned_feet"].append(_r(table.feet[k]))
