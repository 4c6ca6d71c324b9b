"""One job runner shared by the REST API and the studio: solves run in worker processes.

The solvers (SCIP, Clarabel through cvxpy) hold the GIL for seconds, so every job runs in its own
worker *process*: one process per running job, at most ``max_workers`` at once, a FIFO queue for
the rest. Cancelling a job terminates its process (SIGTERM, then SIGKILL after
``KILL_GRACE_S``), so a cancel takes effect within a second whatever the solver is doing.

Processes are started with the ``forkserver`` context (``spawn`` where it is missing): the
studio runs viser's threads in the parent, and ``fork`` with threads is unsafe. The fork server
preloads the heavy third-party modules (numpy, scipy, cvxpy, the solvers) once, so a job starts
in milliseconds rather than paying seconds of imports.

Job kinds:

* ``"plan"``: payload = scenario document (dict) → result = plan document (dict,
  :class:`planner.plan.Plan` dumped in JSON mode).
* ``"check"``: payload = plan document (dict), or a :class:`CheckRequest` (the plan and where
  its scenario's source surface may be found) → result = check document (dict,
  ``sim.check.check_plan``; format ``legstudio.check/1``; its ``surface`` says what the
  terrain was: the regions' prisms or the source heightmap / mesh, ``sim.check.load_surface``).

Payloads are validated in the caller's process by :meth:`JobRunner.submit`: an invalid document
raises :class:`planner.errors.ScenarioError` naming the field at once (the REST API turns that
into a 422) and no job is created. That includes what the planner would refuse first (a start
or goal stance off every region, a solver that is not installed: :func:`preflight_plan`) and a
plan whose robot is not the built-in one it names. A payload may be the validated document
itself (:class:`planner.scenario.Scenario` / :class:`planner.plan.Plan`, as the REST API
passes it): it is not validated again, and the worker gets it as it is (pickled, not parsed).

Threads: one supervisor thread owns every worker process (starts, reaps, enforces time limits);
the public methods may be called from any thread. ``on_update`` callbacks run on the supervisor
thread and must be quick (e.g. push a progress value to a GUI handle).
"""

from __future__ import annotations

import contextlib
import dataclasses
import itertools
import logging
import multiprocessing
import multiprocessing.connection as mpc
import os
import secrets
import signal
import sys
import threading
import time
import traceback
from collections import OrderedDict, deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

from planner.errors import LegstudioError, ScenarioError
from planner.scenario import AUTO_BUDGET_MAX_S

log = logging.getLogger(__name__)

JobKind = Literal["plan", "check"]
JobState = Literal["queued", "running", "done", "failed", "cancelled"]
FINAL_STATES: frozenset[str] = frozenset({"done", "failed", "cancelled"})

#: after SIGTERM, how long a worker gets before SIGKILL [s]
KILL_GRACE_S = 0.5
#: wall-time margin added to the scenario's solver time limit for the default job limit [s]
TIME_LIMIT_MARGIN_S = 60.0
#: modules the fork server imports once (third-party only: a broken project module must not
#: take the fork server down; ImportErrors are ignored by multiprocessing); ``numerics``
#: first, so the fork server's numpy loads with the pinned kernels even if it was started
#: from an environment without them (numerics/)
PRELOAD = [
    "numerics", "numpy", "scipy.sparse", "pydantic", "cvxpy", "pyscipopt", "clarabel", "app.jobs",
    "app.warm",  # compiles one scenario's stage-1 problems if LEGSTUDIO_WARM_SCENARIO is set
]  # fmt: skip


class RunnerBusy(LegstudioError):
    """The runner holds ``max_jobs`` unfinished jobs; try again later."""


@dataclass
class JobInfo:
    """A snapshot of one job (the runner hands out copies; mutate freely).

    Attributes:
        id: job id (URL-safe).
        kind: ``"plan"`` or ``"check"``.
        state: ``queued`` → ``running`` → ``done`` | ``failed`` | ``cancelled``.
        progress: fraction done in [0, 1] as reported by the pipeline.
        message: the pipeline's last progress message (or the final word).
        result: the plan / check document as a JSON-able dict (state ``done`` only).
        interim: while a plan job runs, the best plan so far (the anytime strategy's first
            complete footstep plan, status "feasible", no motion yet); None otherwise.
        error: why the job failed or was cancelled (``None`` otherwise).
        error_field: the document field an "invalid input" failure names (``None`` otherwise).
        name: the scenario name of the payload (plan) or of the plan's scenario (check).
        time_limit_s: wall-time limit of the job [s].
        pid: the worker process id while it runs (and after, for the record).
        created, started, finished: UNIX timestamps [s] (``None`` until reached).
        revision: counts the job's changes (state, progress, interim, result): two snapshots
            with the same revision are the same (the REST API's ETag).
    """

    id: str
    kind: JobKind
    state: JobState = "queued"
    progress: float = 0.0
    message: str = ""
    result: dict | None = None
    interim: dict | None = None
    error: str | None = None
    error_field: str | None = None
    name: str = ""
    time_limit_s: float = 0.0
    pid: int | None = None
    created: float = 0.0
    started: float | None = None
    finished: float | None = None
    revision: int = 0

    @property
    def final(self) -> bool:
        return self.state in FINAL_STATES

    def to_dict(self, *, result: bool = True) -> dict[str, Any]:
        """The fields as a dict (shallow: ``result`` is shared, not copied)."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if not result:
            d["result"] = d["interim"] = None
        return d


# ------------------------------------------------------------------ worker side (child process)


def check_available() -> bool:
    """Whether the MuJoCo check (``sim.check``) is part of this build.

    Looks the module up without importing it (importing MuJoCo takes seconds and would stall a
    server's event loop); a module that exists but fails to import makes the check *job* fail
    with the import error.
    """
    import importlib.util

    try:
        return importlib.util.find_spec("sim.check") is not None
    except (ImportError, ValueError):
        return False


def run_plan(payload: Any, progress: Callable[[float, str], None] | None = None,
             interim: Callable[[dict], None] | None = None) -> dict:  # fmt: skip
    """Plan a scenario document; the plan document as a JSON-able dict (what a job returns).
    ``interim`` gets the first complete footstep plan (anytime strategy) while it runs."""
    from app.io import parse_scenario
    from planner.pipeline import plan
    from planner.scenario import Scenario

    def first(p) -> None:
        if interim is not None:
            interim(p.model_dump(mode="json"))

    scenario = payload if isinstance(payload, Scenario) else parse_scenario(payload)
    return plan(scenario, progress=progress, on_first=first).model_dump(mode="json")


@dataclass(frozen=True)
class CheckRequest:
    """A check job's payload: the plan, and where the check looks for its scenario's source
    surface (``Scenario.terrain``): :func:`sim.check.load_surface` tries ``surface_folders``
    in turn (``by_name``: the file's own name only, for a document from another machine).
    Without folders, or when the file is not found there, the check runs on the regions'
    prisms and its ``surface`` says why."""

    plan: Any  # the plan document (dict) or a planner.plan.Plan
    surface_folders: tuple[str, ...] = ()
    by_name: bool = False


def run_check(payload: Any, progress: Callable[[float, str], None] | None = None,
              interim: Callable[[dict], None] | None = None) -> dict:  # fmt: skip
    """Check a plan document (or a :class:`CheckRequest`) in MuJoCo, on the scenario's source
    surface when it is found, as ``legstudio check --surface auto`` does; the check document
    as a JSON-able dict (a check has no interim result: ``interim`` is never called)."""
    from planner.plan import Plan
    from sim.check import check_plan, load_surface

    req = payload if isinstance(payload, CheckRequest) else CheckRequest(payload)
    plan_doc = req.plan if isinstance(req.plan, Plan) else Plan.model_validate(req.plan)
    surface, note = load_surface(plan_doc, *req.surface_folders, by_name=req.by_name)
    return check_plan(plan_doc, progress=progress, surface=surface,
                      surface_note=note).model_dump(mode="json")  # fmt: skip


def run_selftest(payload: dict, progress: Callable[[float, str], None] | None = None,
                 interim: Callable[[dict], None] | None = None) -> dict:  # fmt: skip
    """Diagnostic job (not exposed over REST): sleep ``seconds`` reporting progress, then echo.

    ``{"fail": "why"}`` makes it fail, ``{"exit": code}`` makes the process exit abruptly,
    ``{"abort": true}`` makes it die of SIGABRT (as a native crash would).
    Used by the tests of the runner itself, independent of the solvers.
    """
    seconds = float(payload.get("seconds", 0.0))
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        if progress is not None:
            progress(1.0 - left / seconds, f"sleeping, {left:.1f} s left")
        time.sleep(min(0.02, left))
    if "exit" in payload:
        os._exit(int(payload["exit"]))
    if payload.get("abort"):
        os.abort()
    if "fail" in payload:
        raise LegstudioError(str(payload["fail"]))
    return {"echo": payload, "pid": os.getpid()}


#: what a job of each kind runs: ``runner(payload, progress, interim) -> document``
_RUNNERS: dict[str, Callable[..., dict]] = {
    "plan": run_plan,
    "check": run_check,
    "selftest": run_selftest,
}


def _worker_main(kind: str, payload: Any, conn: mpc.Connection) -> None:
    """Child process: run one job, report progress and the outcome through ``conn``."""
    last = [0.0]

    def progress(fraction: float, message: str) -> None:
        now = time.monotonic()
        if now - last[0] < 0.05 and fraction < 1.0:  # at most ~20 messages/s
            return
        last[0] = now
        with contextlib.suppress(Exception):
            conn.send(("progress", float(fraction), str(message)))

    def interim(doc: dict) -> None:
        with contextlib.suppress(Exception):
            conn.send(("interim", doc))

    try:
        result = _RUNNERS[kind](payload, progress, interim)
    except ScenarioError as e:
        conn.send(("invalid", e.field, e.reason))
    except LegstudioError as e:
        conn.send(("failed", f"{type(e).__name__}: {e}"))
    except BaseException as e:  # a genuine bug: one line for the caller, the trace on stderr
        traceback.print_exc()
        where = traceback.extract_tb(e.__traceback__)[-1]
        conn.send(
            (
                "failed",
                f"internal error: {type(e).__name__}: {e} "
                f"(at {os.path.basename(where.filename)}:{where.lineno})",
            )
        )
    else:
        conn.send(("done", result))
    finally:
        conn.close()


# ------------------------------------------------------------------ parent side


def _context() -> Any:  # a multiprocessing context (forkserver or spawn)
    methods = multiprocessing.get_all_start_methods()
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        with contextlib.suppress(Exception):
            ctx.set_forkserver_preload(PRELOAD)
        return ctx
    return multiprocessing.get_context("spawn")


def default_time_limit(kind: str, payload: Any) -> float:
    """The default wall-time limit of a job [s]: the scenario's solver limit × 2 + margin.

    The pipeline may run the MIQP in receding-horizon chunks and then the motion SOCP, so the
    solver limit alone is not a bound on the job; a check job gets a fixed 300 s. A scenario
    whose ``time_limit_s`` is null (automatic) has its budget chosen by the planner from the
    walk (at most ``AUTO_BUDGET_MAX_S``), so its job is bounded by that ceiling.
    """
    if kind == "plan":
        try:
            if hasattr(payload, "solver"):  # a Scenario
                limit = payload.solver.time_limit_s
            else:
                limit = payload.get("solver", {}).get("time_limit_s")
            t = float(limit) if limit is not None else AUTO_BUDGET_MAX_S
        except (AttributeError, TypeError, ValueError):
            t = AUTO_BUDGET_MAX_S
        return 2.0 * t + TIME_LIMIT_MARGIN_S
    return 300.0


def _payload_name(kind: str, payload: Any) -> str:
    if isinstance(payload, CheckRequest):
        payload = payload.plan
    try:
        if kind == "plan":
            name = payload.name if hasattr(payload, "name") else payload.get("name", "")
        elif hasattr(payload, "scenario"):  # a Plan
            name = payload.scenario.name
        else:
            name = payload.get("scenario", {}).get("name", "")
        return str(name)
    except AttributeError:
        return ""


def preflight_plan(scenario: Any) -> None:
    """Raise :class:`ScenarioError` for what the planner would refuse before solving: the
    start or goal stance with a foot off every region (field ``start`` / ``goal``, the
    planner's own check) and a solver that is not installed (``solver.name``).

    Run in the caller's process by :meth:`JobRunner.submit`, so a REST client gets a 422 naming
    the field instead of a job that fails (imports the planner's stage 1, ~2 s the first time).
    """
    import robots
    from planner.errors import SolverUnavailableError
    from planner.footsteps.solver import choose_solver
    from planner.footsteps.structure import project_stance

    robot = robots.load(scenario.robot)
    regions = scenario.region_objects()
    for field in ("start", "goal"):
        pose = getattr(scenario, field)
        project_stance(robot, regions, pose.xy, pose.yaw, field)
    try:
        choose_solver(scenario.solver.name)
    except SolverUnavailableError as e:
        raise ScenarioError("solver.name", str(e)) from None


def preflight_check(plan: Any) -> None:
    """Raise :class:`ScenarioError` for a plan document the MuJoCo check cannot follow, naming
    the field: its ``robot`` must be the scenario's with the legs the plan lists; footsteps
    as the contract has them (every leg's initial stance at phase 0, each leg's phases
    strictly increasing, regions of the scenario); a motion and a ZMP baseline with one entry
    per knot, at least two knots at increasing times, contacts of the plan's legs, each leg
    in contact at some knot."""
    import math

    import robots

    if plan.robot != plan.scenario.robot:
        raise ScenarioError(
            "robot", f"{plan.robot!r} is not the scenario's robot {plan.scenario.robot!r}"
        )
    legs = list(robots.load(plan.robot).leg_names)
    if list(plan.legs) != legs:
        raise ScenarioError("legs", f"{plan.robot} has the legs {legs}, not {list(plan.legs)}")
    last: dict[str, int] = {}
    n_regions = len(plan.scenario.regions)
    for i, f in enumerate(plan.footsteps):
        if f.leg not in legs:
            raise ScenarioError(f"footsteps[{i}].leg", f"{f.leg!r} is not a leg of {plan.robot}")
        if not 0 <= f.region < n_regions:
            raise ScenarioError(
                f"footsteps[{i}].region", f"{f.region} is not one of the {n_regions} regions"
            )
        if f.phase <= last.get(f.leg, -1) or (f.leg not in last and f.phase != 0):
            raise ScenarioError(
                f"footsteps[{i}].phase",
                f"{f.leg}'s steps must start at phase 0 and their phases strictly increase",
            )
        last[f.leg] = f.phase
    if plan.footsteps and set(last) != set(legs):
        missing = [leg for leg in legs if leg not in last]
        raise ScenarioError("footsteps", f"no initial stance (phase 0) for {', '.join(missing)}")
    for name, part, per_knot in (
        ("motion", plan.motion, ("com", "com_velocity", "com_acceleration", "angular_momentum",
                                 "angular_momentum_rate", "angular_momentum_bound",
                                 "cwc_margin", "contacts", "phase_of_knot")),
        ("zmp", plan.zmp, ("com", "com_acceleration", "zmp", "cwc_margin")),
    ):  # fmt: skip
        if part is None:
            continue
        t = list(part.t)
        if len(t) < 2 or any(b <= a for a, b in zip(t, t[1:])):
            raise ScenarioError(f"{name}.t", "at least two knot times, increasing")
        for key in per_knot:
            values = getattr(part, key)
            if values is not None and len(values) != len(t):
                raise ScenarioError(
                    f"{name}.{key}", f"{len(values)} entries for {len(t)} knots ({name}.t)"
                )
    if plan.motion is not None:
        if not plan.motion.mass > 0:
            raise ScenarioError("motion.mass", "must be > 0")
        zmp_t, motion_t = (plan.zmp.t if plan.zmp is not None else None), plan.motion.t
        if zmp_t is not None and (
            len(zmp_t) != len(motion_t)
            or not all(math.isclose(a, b, abs_tol=1e-9) for a, b in zip(zmp_t, motion_t))
        ):
            raise ScenarioError("zmp.t", "the ZMP baseline must use the motion's knots")
        for k, cs in enumerate(plan.motion.contacts):
            for j, c in enumerate(cs):
                if c.leg not in legs:
                    raise ScenarioError(
                        f"motion.contacts[{k}][{j}].leg", f"{c.leg!r} is not a leg of {plan.robot}"
                    )
        standing = {c.leg for cs in plan.motion.contacts for c in cs}
        for leg in legs:  # the check follows each foot from stance to stance
            if leg not in standing:
                raise ScenarioError("motion.contacts", f"{leg} is in contact at no knot")


@dataclass
class _Job:
    info: JobInfo
    payload: Any  # the document (a dict, or the validated model)
    on_update: Callable[[JobInfo], None] | None = None
    process: Any = None  # multiprocessing Process while running
    conn: mpc.Connection | None = None
    deadline: float = 0.0  # monotonic
    kill_at: float | None = None  # monotonic; SIGKILL if still alive then
    reaped: threading.Event = dataclasses.field(default_factory=threading.Event)
    outcome: tuple[str, str | None] | None = None  # state and error decided by the parent


class JobRunner:
    """Runs plan/check jobs in worker processes; see the module docstring.

    Args:
        max_workers: at most this many jobs run at once (each in its own process).
        result_ttl_s: finished jobs are forgotten this long after they finished [s].
        max_jobs: at most this many jobs are kept; the oldest finished ones are dropped first,
            and :meth:`submit` raises :class:`RunnerBusy` when all are unfinished.
    """

    def __init__(self, max_workers: int = 2, result_ttl_s: float = 600.0, max_jobs: int = 256):
        if max_workers < 1:
            raise ValueError("max_workers must be >= 1")
        self.max_workers = max_workers
        self.result_ttl_s = result_ttl_s
        self.max_jobs = max_jobs
        self._ctx = _context()
        self._jobs: OrderedDict[str, _Job] = OrderedDict()
        self._queue: deque[str] = deque()
        self._running: dict[str, _Job] = {}
        self._lock = threading.RLock()
        self._changed = threading.Condition(self._lock)
        self._wake_r, self._wake_w = self._ctx.Pipe(duplex=False)
        self._wake_lock = threading.Lock()
        self._closed = False
        self._counter = itertools.count(1)
        self._supervisor = threading.Thread(
            target=self._supervise, name="legstudio-jobs", daemon=True
        )
        self._supervisor.start()

    # -------------------------------------------------------------- public API

    def submit(
        self,
        kind: JobKind,
        payload: Any,
        *,
        time_limit_s: float | None = None,
        on_update: Callable[[JobInfo], None] | None = None,
    ) -> str:
        """Queue a job; its id. Raises ScenarioError (invalid payload) or RunnerBusy.

        Args:
            kind: ``"plan"`` (payload: scenario document) or ``"check"`` (payload: plan, or
                a :class:`CheckRequest` with it).
            payload: the document as a dict (JSON-able), or the validated
                :class:`~planner.scenario.Scenario` / :class:`~planner.plan.Plan` (not
                validated again; the worker gets the model itself).
            time_limit_s: wall-time limit [s]; default :func:`default_time_limit`.
            on_update: called with a :class:`JobInfo` snapshot on every state/progress change
                (supervisor thread; keep it quick).
        """
        if kind not in _RUNNERS:
            raise ValueError(f"unknown job kind {kind!r}; choose 'plan' or 'check'")
        # ("selftest" is a hidden diagnostic kind, see run_selftest)
        payload = self._validate(kind, payload)
        limit = (
            float(time_limit_s) if time_limit_s is not None else default_time_limit(kind, payload)
        )
        if not limit > 0:
            raise ValueError("time_limit_s must be > 0")
        with self._lock:
            if self._closed:
                raise RuntimeError("the job runner is shut down")
            self._purge()
            if len(self._jobs) >= self.max_jobs:
                raise RunnerBusy(
                    f"{len(self._jobs)} unfinished jobs (max {self.max_jobs}); try again later"
                )
            job_id = f"{next(self._counter):x}-{secrets.token_urlsafe(6)}"
            info = JobInfo(
                id=job_id,
                kind=kind,
                name=_payload_name(kind, payload),
                time_limit_s=limit,
                created=time.time(),
                message="queued",
            )
            self._jobs[job_id] = _Job(info=info, payload=payload, on_update=on_update)
            self._queue.append(job_id)
            self._changed.notify_all()
        self._wake()
        return job_id

    def get(self, job_id: str) -> JobInfo:
        """A snapshot of the job; ``KeyError`` if unknown or expired."""
        with self._lock:
            self._purge()
            return dataclasses.replace(self._jobs[job_id].info)

    def list(self) -> list[JobInfo]:
        """Snapshots of every kept job, oldest first (results included)."""
        with self._lock:
            self._purge()
            return [dataclasses.replace(j.info) for j in self._jobs.values()]

    def cancel(self, job_id: str) -> JobInfo:
        """Cancel a job: a queued one never starts, a running one's process is terminated.

        Returns once the worker process is gone (within ~``KILL_GRACE_S`` + a little). A job
        already finished is left as it is. ``KeyError`` if unknown or expired.
        """
        with self._lock:
            job = self._jobs[job_id]
            info = job.info
            if info.final:
                return dataclasses.replace(info)
            if info.state == "queued":
                with contextlib.suppress(ValueError):
                    self._queue.remove(job_id)
                self._finish(job, "cancelled", "cancelled before it started")
                return dataclasses.replace(info)
            # running: the supervisor reaps; we terminate and wait for it to do so
            job.outcome = ("cancelled", "cancelled while running")
            job.kill_at = time.monotonic() + KILL_GRACE_S
            proc = job.process
        with contextlib.suppress(Exception):
            proc.terminate()
        self._wake()
        if not job.reaped.wait(KILL_GRACE_S + 0.4):
            with contextlib.suppress(Exception):
                proc.kill()
            self._wake()
            job.reaped.wait(2.0)
        with self._lock:
            return dataclasses.replace(job.info)

    def wait(self, job_id: str, timeout: float | None = None) -> JobInfo:
        """Block until the job is finished (or ``timeout`` [s] passed); its snapshot then."""
        end = None if timeout is None else time.monotonic() + timeout
        with self._lock:
            job = self._jobs[job_id]
            while not job.info.final:
                remaining = None if end is None else end - time.monotonic()
                if remaining is not None and remaining <= 0:
                    break
                self._changed.wait(remaining if remaining is not None else 1.0)
            return dataclasses.replace(job.info)

    def stats(self) -> dict[str, int]:
        """Counts of kept jobs by state, plus ``workers`` (max) and ``running``."""
        with self._lock:
            out: dict[str, int] = {
                s: 0 for s in ("queued", "running", "done", "failed", "cancelled")
            }
            for j in self._jobs.values():
                out[j.info.state] += 1
            out["workers"] = self.max_workers
            return out

    def shutdown(self) -> None:
        """Cancel every unfinished job, stop the worker processes and the supervisor."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            ids = [i for i, j in self._jobs.items() if not j.info.final]
        for i in ids:
            with contextlib.suppress(KeyError):
                self.cancel(i)
        self._wake()
        self._supervisor.join(timeout=5.0)
        with contextlib.suppress(Exception):
            self._wake_r.close()
            self._wake_w.close()

    def __enter__(self) -> JobRunner:
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()

    # -------------------------------------------------------------- internals

    @staticmethod
    def _validate(kind: str, payload: Any) -> Any:
        """The payload to run: the validated model (parsed here once; a model passed in is not
        parsed again, and the worker gets it as it is)."""
        if kind == "plan":
            from app.io import parse_scenario
            from planner.scenario import Scenario

            if not isinstance(payload, Scenario):
                if not isinstance(payload, dict):
                    raise ScenarioError("(document)", "a plan payload must be a JSON object")
                payload = parse_scenario(payload)
            preflight_plan(payload)
        elif kind == "check":
            from pydantic import ValidationError

            from app.io import scenario_error
            from planner.plan import Plan

            req = payload if isinstance(payload, CheckRequest) else None
            plan = req.plan if req is not None else payload
            if not isinstance(plan, Plan):
                if not isinstance(plan, dict):
                    raise ScenarioError("(document)", "a check payload must be a JSON object")
                try:
                    plan = Plan.model_validate(plan)
                except ValidationError as e:
                    raise scenario_error(e) from None
            preflight_check(plan)
            payload = plan if req is None else dataclasses.replace(req, plan=plan)
        elif not isinstance(payload, dict):
            raise ScenarioError("(document)", f"a {kind} payload must be a JSON object")
        return payload

    def _wake(self) -> None:
        with self._wake_lock, contextlib.suppress(Exception):
            self._wake_w.send_bytes(b"w")

    def _notify(self, job: _Job) -> None:
        """Count the change, wake waiters and call the job's ``on_update`` (lock held)."""
        job.info.revision += 1
        self._changed.notify_all()
        if job.on_update is not None:
            try:
                job.on_update(dataclasses.replace(job.info))
            except Exception:
                log.exception("on_update callback of job %s failed", job.info.id)

    def _finish(self, job: _Job, state: JobState, error: str | None, result: dict | None = None):
        info = job.info
        info.state = state
        info.error = error
        info.result = result
        info.finished = time.time()
        if state == "done":
            info.progress = 1.0
            info.message = "done"
        else:
            info.message = error or state
        job.payload = {}  # not needed any more
        self._notify(job)

    def _purge(self) -> None:
        """Drop expired finished jobs; keep the count under max_jobs (lock held)."""
        now = time.time()
        for job_id in [
            i
            for i, j in self._jobs.items()
            if j.info.final
            and j.info.finished is not None
            and now - j.info.finished > self.result_ttl_s
        ]:
            del self._jobs[job_id]
        if len(self._jobs) >= self.max_jobs:
            finished = sorted(
                (j.info.finished or 0.0, i) for i, j in self._jobs.items() if j.info.final
            )
            for _t, job_id in finished[: len(self._jobs) - self.max_jobs + 1]:
                del self._jobs[job_id]

    def _start(self, job: _Job) -> None:
        """Start a job's worker process (supervisor thread, lock NOT held: the first start
        waits for the fork server to finish its preload, seconds, and must not block the
        callers of get/list/stats)."""
        parent_conn, child_conn = self._ctx.Pipe(duplex=False)
        proc = self._ctx.Process(
            target=_worker_main,
            args=(job.info.kind, job.payload, child_conn),
            name=f"legstudio-job-{job.info.id}",
            daemon=True,
        )
        try:
            with _main_module_importable():
                proc.start()
        except Exception as e:
            parent_conn.close()
            child_conn.close()
            with self._lock:
                if not job.info.final:
                    self._finish(job, "failed", f"could not start a worker process: {e}")
            return
        child_conn.close()
        with self._lock:
            job.process, job.conn = proc, parent_conn
            job.deadline = time.monotonic() + job.info.time_limit_s
            job.info.pid = proc.pid
            self._running[job.info.id] = job
            if job.info.final:  # cancelled while it was being started: stop it at once
                job.kill_at = time.monotonic()
                with contextlib.suppress(Exception):
                    proc.kill()
                return
            job.info.state = "running"
            job.info.started = time.time()
            job.info.message = "started"
            self._notify(job)

    def _warm(self) -> None:
        """Start the fork server now, so its preload overlaps with whatever comes first."""
        if self._ctx.get_start_method() == "forkserver":
            with contextlib.suppress(Exception):
                from multiprocessing import forkserver

                forkserver.ensure_running()

    def _supervise(self) -> None:
        self._warm()
        while True:
            with self._lock:
                if self._closed and not self._running:
                    self._changed.notify_all()
                    return
                to_start = []
                while (
                    self._queue
                    and len(self._running) + len(to_start) < self.max_workers
                    and not self._closed
                ):
                    job = self._jobs.get(self._queue.popleft())
                    if job is not None and job.info.state == "queued":
                        to_start.append(job)
            for job in to_start:
                self._start(job)
            with self._lock:
                running = list(self._running.values())
            now = time.monotonic()
            timeout = 0.5
            for job in running:
                timeout = min(timeout, max(0.0, job.deadline - now))
                if job.kill_at is not None:
                    timeout = min(timeout, max(0.0, job.kill_at - now))
            objs: list[Any] = [self._wake_r]
            for job in running:
                objs += [job.conn, job.process.sentinel]
            try:
                ready = mpc.wait(objs, timeout=timeout)
            except OSError:
                ready = []
            if self._wake_r in ready:
                with contextlib.suppress(Exception):
                    while self._wake_r.poll():
                        self._wake_r.recv_bytes()
            for job in running:
                self._service(job, ready)

    def _service(self, job: _Job, ready: list[Any]) -> None:
        """Read a job's messages, reap its process, enforce its limits (supervisor thread)."""
        conn, proc = job.conn, job.process
        assert conn is not None and proc is not None
        if conn in ready or proc.sentinel in ready:
            self._drain(job)
        now = time.monotonic()
        with self._lock:
            if job.outcome is None and now > job.deadline:
                job.outcome = (
                    "failed",
                    f"time limit: the job ran longer than {job.info.time_limit_s:g} s",
                )
                job.kill_at = now + KILL_GRACE_S
                with contextlib.suppress(Exception):
                    proc.terminate()
        if job.kill_at is not None and now > job.kill_at and proc.exitcode is None:
            with contextlib.suppress(Exception):
                proc.kill()
        if proc.sentinel in ready or proc.exitcode is not None:
            proc.join(timeout=0.1)
            if proc.exitcode is None:
                return
            self._drain(job)
            with self._lock:
                self._running.pop(job.info.id, None)
                if not job.info.final:
                    if job.outcome is not None:
                        self._finish(job, job.outcome[0], job.outcome[1])  # type: ignore[arg-type]
                    else:
                        self._finish(job, "failed", _exit_reason(proc.exitcode))
            with contextlib.suppress(Exception):
                conn.close()
            with contextlib.suppress(Exception):
                proc.close()
            job.process = None
            job.reaped.set()
            self._wake()  # a slot is free

    def _drain(self, job: _Job) -> None:
        conn = job.conn
        assert conn is not None
        while True:
            try:
                if not conn.poll():
                    return
                msg = conn.recv()
            except (EOFError, OSError):
                return
            with self._lock:
                if job.info.final or job.outcome is not None:
                    continue  # cancelled / timed out: late messages are ignored
                if msg[0] == "progress":
                    job.info.progress = min(1.0, max(0.0, msg[1]))
                    job.info.message = msg[2]
                    self._notify(job)
                elif msg[0] == "interim":
                    job.info.interim = msg[1]
                    self._notify(job)
                elif msg[0] == "done":
                    job.info.interim = None
                    self._finish(job, "done", None, msg[1])
                elif msg[0] == "failed":
                    self._finish(job, "failed", msg[1])
                elif msg[0] == "invalid":  # a ScenarioError in the worker: (field, reason)
                    job.info.error_field = msg[1]
                    self._finish(job, "failed", f"invalid input: {msg[1]}: {msg[2]}")


@contextlib.contextmanager
def _main_module_importable():
    """Hide a ``__main__.__file__`` that is not a file (``python - < script``, some REPLs)
    while a worker starts: multiprocessing would make the child re-run it and die. The job
    function lives in this module, so the child never needs the caller's main module."""
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if main is None or path is None or os.path.isfile(path):
        yield
        return
    del main.__file__
    try:
        yield
    finally:
        main.__file__ = path


def _exit_reason(code: int | None) -> str:
    """Why a worker ended without a result, in words (negative codes are signals)."""
    if code is not None and code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return (
            f"the worker process was killed by {name} without a result "
            "(a native crash in a solver or library, or out of memory)"
        )
    return f"the worker process exited (code {code}) without a result"


def default_workers() -> int:
    """A sensible worker count: the CPU count minus one, at least 1, at most 4."""
    return max(1, min(4, (os.cpu_count() or 2) - 1))
