"""Running a sweep: one (case, robot) per worker, its files and rows written as it finishes.

:func:`run_case` is the work of one case (plan, then one check per motion); it returns the
case's rows and its documents as text, so an engine whose workers do not share the output
folder (Ray) writes them where the sweep runs. :func:`run_sweep` writes, under OUTDIR,

* ``sweep.json`` (the document run; a rerun with another document is refused),
* ``cases/<case>/scenario.json``, ``plan.json``, ``check-<motion>.json`` and, last,
  ``result.json`` (the case's rows): a case with a ``result.json`` is finished and a rerun
  skips it, so an interrupted sweep loses nothing already written (files are atomic);
* ``results.csv`` and ``results.parquet``: one row per (case, robot, motion), columns
  :data:`COLUMNS`, rebuilt from the ``result.json`` files at the end of every run.

The local engine (:func:`run_local`) runs each case in its own worker process, started from
:mod:`app.jobs`' process context (a fork server that preloads the solvers): a native crash
(SCIP has done that) or a case past its time limit is recorded with its reason and the sweep
goes on. The Ray engine is :mod:`app.sweep.ray_engine`.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import multiprocessing.connection as mpc
import os
import signal
import socket
import sys
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from app.io import atomic_write_text
from app.sweep.families import PARAM_NAMES
from app.sweep.spec import Case, Sweep, expand

if TYPE_CHECKING:  # the planner's documents load in the workers, not with this module
    from planner.plan import Plan
    from planner.scenario import Scenario

#: the results table's columns and their types (pyarrow names); ``p_<name>`` are the family
#: parameters (null where the family has no such parameter)
COLUMNS: list[tuple[str, str]] = [
    ("sweep", "string"),
    ("case", "string"),
    ("case_id", "string"),
    ("source", "string"),  # the family, or the scenario entry's name
    ("index", "int64"),
    ("robot", "string"),
    ("motion", "string"),
    ("seed", "int64"),
    ("difficulty_name", "string"),
    ("difficulty", "float64"),
    ("push", "float64"),
    ("mu_scale", "float64"),
    *[(f"p_{n}", "float64") for n in PARAM_NAMES],
    ("outcome", "string"),  # ok | failed | no_plan | invalid | error | crashed | timeout
    ("reason", "string"),
    ("plan_status", "string"),
    ("steps", "int64"),
    ("footstep_solve_s", "float64"),
    ("footstep_build_s", "float64"),
    ("motion_solve_s", "float64"),
    ("first_solution_s", "float64"),
    ("gap", "float64"),
    ("plan_goal_error_m", "float64"),
    ("plan_goal_yaw_error", "float64"),  # [rad] the plan's final yaw from the goal's
    ("horizon", "int64"),  # stage 1's horizon used [steps] (the automatic one where null)
    ("min_cwc_margin", "float64"),  # planned, of the checked motion
    ("check_ok", "bool"),
    ("fell", "bool"),
    ("reached_goal", "bool"),
    ("check_reason", "string"),
    ("max_foothold_error_m", "float64"),
    ("max_slip_m", "float64"),
    ("check_goal_error_m", "float64"),
    # each verdict's distance from its threshold: measured / limit (sim.document.Threshold;
    # < 1 passes, 1.0 on the threshold), of the unpushed check
    ("goal_fraction", "float64"),
    ("goal_yaw_fraction", "float64"),
    ("foothold_fraction", "float64"),
    ("slip_fraction", "float64"),
    ("sim_time_s", "float64"),
    ("check_wall_s", "float64"),
    ("trials", "int64"),
    ("trials_passed", "int64"),
    ("trials_fell", "int64"),
    # the pushed starts' largest threshold fraction (sim.check.Robustness.worst_fraction)
    ("trials_worst_fraction", "float64"),
    # the unpushed check and every pushed start passed (null without a check)
    ("passed_all", "bool"),
    ("case_wall_s", "float64"),
    ("engine", "string"),
    ("worker", "string"),
    # "planned" in this sweep, "reused" from --plans-from (the check alone ran)
    ("plan_source", "string"),
    ("attempts", "int64"),
]
COLUMN_NAMES = [c for c, _ in COLUMNS]
#: the threshold columns: the check's threshold name for each
FRACTIONS = {
    "goal_fraction": "goal_error_m",
    "goal_yaw_fraction": "goal_yaw_error",
    "foothold_fraction": "foothold_error_m",
    "slip_fraction": "slip_m",
}
#: columns that depend on the machine and the run, not on the case (left out when two runs
#: are compared)
RUN_COLUMNS = frozenset(
    {"footstep_solve_s", "footstep_build_s", "motion_solve_s", "first_solution_s",
     "check_wall_s", "case_wall_s", "engine", "worker", "attempts", "plan_source"}
)  # fmt: skip


@dataclass
class CaseResult:
    """What a worker hands back: the rows and the case's documents (file name → text)."""

    rows: list[dict[str, Any]]
    files: dict[str, str]


def base_row(case: Case, motion: str, sweep: str) -> dict[str, Any]:
    row: dict[str, Any] = {c: None for c in COLUMN_NAMES}
    row.update(
        sweep=sweep, case=case.case, case_id=case.id, source=case.source, index=case.index,
        robot=case.robot, motion=motion, seed=case.seed, difficulty_name=case.difficulty_name,
        difficulty=case.difficulty, push=case.push, mu_scale=case.mu_scale, attempts=1,
    )  # fmt: skip
    for k, v in case.params.items():
        row[f"p_{k}"] = float(v)
    return row


def failed_rows(case: Case, sweep: str, outcome: str, reason: str, **extra) -> list[dict]:
    """The rows of a case that produced none itself (crash, time-out)."""
    out = []
    for m in case.motions:
        row = base_row(case, m, sweep) | {"outcome": outcome, "reason": reason}
        row.update(extra)
        out.append(row)
    return out


def _finite(x: Any) -> float | None:
    return None if x is None or not math.isfinite(float(x)) else float(x)


def _diagnose(case: Case) -> None:
    """The hidden test hook (see :class:`Case`)."""
    d = case.diagnostic
    if not d:
        return
    if d == "exit":
        os._exit(3)
    if d == "abort":
        os.abort()
    if d == "sleep":
        time.sleep(3600)
    if d.startswith("abort_once:"):
        marker = Path(d.split(":", 1)[1])
        if not marker.exists():
            marker.write_text("aborted once\n")
            os.abort()


def run_case(case: Case, sweep: str, engine: str = "local", worker: str = "") -> CaseResult:
    """Plan one case and check it once per motion; its rows and documents.

    Errors of the planner or the check become rows (outcome ``invalid`` / ``error``), not
    exceptions; only a native crash or a kill ends a worker without a result."""
    t0 = time.perf_counter()
    worker = worker or f"{socket.gethostname()}:{os.getpid()}"
    _diagnose(case)
    from app.io import parse_scenario
    from planner.errors import ScenarioError
    from planner.pipeline import plan
    from sim.check import check_plan, check_robustness, load_surface
    from sim.document import CheckSettings

    files = {"scenario.json": json.dumps(case.scenario, indent=1) + "\n"}
    common = {"engine": engine, "worker": worker, "plan_source": "planned"}
    try:
        scenario = parse_scenario(case.scenario)
        p = reused_plan(case, scenario)
        if p is None:
            p = plan(scenario)
        else:
            common["plan_source"] = "reused"
    except ScenarioError as e:
        return CaseResult(failed_rows(case, sweep, "invalid", f"{e.field}: {e.reason}", **common),
                          files)  # fmt: skip
    except Exception as e:
        return CaseResult(failed_rows(case, sweep, "error", _error(e), **common), files)
    files["plan.json"] = p.model_dump_json(indent=1) + "\n"
    st = p.stats
    plan_cols = dict(
        plan_status=p.status,
        steps=sum(1 for f in p.footsteps if f.phase > 0),
        footstep_solve_s=st.footstep_solve_s,
        footstep_build_s=st.footstep_build_s,
        motion_solve_s=st.motion_solve_s,
        first_solution_s=st.first_solution_s,
        gap=_finite(st.gap),
        plan_goal_error_m=st.goal_error_m,
        plan_goal_yaw_error=st.goal_yaw_error,
        horizon=st.max_footsteps,
    )
    spec = case.check
    settings = CheckSettings.model_validate(spec["settings"])
    if case.push > 0:
        settings = settings.model_copy(update={"push_seed": case.seed, "push_velocity": case.push})
    # on the scenario's source surface when it has one (its file made absolute by expand)
    surface, note = load_surface(p)
    rows = []
    for m in case.motions:
        row = base_row(case, m, sweep) | plan_cols | common
        margins = (p.motion.cwc_margin if p.motion else None) if m == "cwc" else (
            p.zmp.cwc_margin if p.zmp else None)  # fmt: skip
        row["min_cwc_margin"] = _finite(min(margins)) if margins else None
        try:
            r = check_plan(p, settings, motion=m, surface=surface, surface_note=note)
            files[f"check-{m}.json"] = r.model_dump_json(indent=1) + "\n"
            row.update(
                check_ok=bool(r.ok), fell=bool(r.fell), reached_goal=bool(r.reached_goal),
                check_reason=r.reason, max_foothold_error_m=r.max_foothold_error_m,
                max_slip_m=r.max_slip_m, check_goal_error_m=r.goal_error_m,
                sim_time_s=r.sim_time_s, check_wall_s=r.wall_time_s,
            )  # fmt: skip
            by_name = {t.name: t for t in r.thresholds}
            for col, name in FRACTIONS.items():
                t = by_name.get(name)
                row[col] = _finite(t.fraction) if t is not None else None
            row["passed_all"] = bool(r.ok)
            if spec["trials"] > 0 and p.motion is not None:
                rob = check_robustness(p, spec["trials"], spec["push_velocity"], m, settings,
                                       surface=surface, surface_note=note)  # fmt: skip
                row.update(trials=len(rob.seeds), trials_passed=rob.passed,
                           trials_fell=int(sum(rob.fell)),
                           trials_worst_fraction=_finite(rob.worst_fraction))  # fmt: skip
                row["passed_all"] = bool(r.ok) and rob.passed == len(rob.seeds)
            if p.status not in ("optimal", "feasible"):
                row.update(outcome="no_plan", reason=f"plan {p.status}: {p.message}",
                           passed_all=False)  # fmt: skip
            else:
                row.update(outcome="ok" if r.ok else "failed", reason=r.reason)
        except Exception as e:
            row.update(outcome="error", reason=_error(e))
        rows.append(row)
    wall = time.perf_counter() - t0
    for row in rows:
        row["case_wall_s"] = wall
    return CaseResult(rows, files)


def reused_plan(case: Case, scenario: Scenario) -> Plan | None:
    """The plan document of ``case.plan_from`` (a finished sweep's case, ``legstudio sweep
    --plans-from``), or None when there is none, it cannot be read, or it plans another
    scenario than the case's (the case is then planned anew)."""
    if not case.plan_from:
        return None
    from planner.plan import Plan  # at run time here, in the worker

    try:
        p = Plan.model_validate_json(Path(case.plan_from).read_text())
    except (OSError, ValueError):
        return None
    same = p.scenario.model_dump(mode="json") == scenario.model_dump(mode="json")
    return p if same else None


def _error(e: BaseException) -> str:
    where = traceback.extract_tb(e.__traceback__)
    at = f" (at {os.path.basename(where[-1].filename)}:{where[-1].lineno})" if where else ""
    return f"{type(e).__name__}: {e}{at}"


# ------------------------------------------------------------------ output folder


def case_dir(outdir: Path, case: Case) -> Path:
    return outdir / "cases" / case.id


def finished(outdir: Path, case: Case) -> list[dict] | None:
    """The rows of a finished case (its ``result.json``), or None."""
    try:
        return json.loads((case_dir(outdir, case) / "result.json").read_text())["rows"]
    except (OSError, ValueError, KeyError, TypeError):
        return None


def write_case(outdir: Path, case: Case, result: CaseResult) -> None:
    """The case's documents, then its rows (``result.json`` last: it marks the case done)."""
    d = case_dir(outdir, case)
    for name, text in result.files.items():
        atomic_write_text(d / name, text)
    atomic_write_text(d / "result.json", json.dumps({"rows": result.rows}, indent=1) + "\n")


def prepare_outdir(outdir: Path, spec: Sweep) -> None:
    """Create OUTDIR with ``sweep.json``; refuse an OUTDIR that holds another sweep."""
    from planner.errors import ScenarioError

    outdir.mkdir(parents=True, exist_ok=True)
    path = outdir / "sweep.json"
    doc = spec.model_dump(mode="json")
    if path.is_file():
        try:
            old = json.loads(path.read_text())
        except ValueError:
            old = None
        if old != doc:
            raise ScenarioError(
                "outdir", f"{outdir} holds another sweep (its sweep.json differs); use a new folder"
            )
        return
    atomic_write_text(path, json.dumps(doc, indent=1) + "\n")


def write_tables(outdir: Path, rows: list[dict]) -> None:
    """``results.csv`` and ``results.parquet`` (atomically: a temp file, then a rename)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMN_NAMES, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in COLUMN_NAMES})
    atomic_write_text(outdir / "results.csv", buf.getvalue())
    types = {
        "string": pa.string(),
        "int64": pa.int64(),
        "float64": pa.float64(),
        "bool": pa.bool_(),
    }
    schema = pa.schema([(c, types[t]) for c, t in COLUMNS])
    table = pa.Table.from_pylist([{k: r.get(k) for k in COLUMN_NAMES} for r in rows], schema)
    tmp = outdir / ".results.parquet.tmp"
    pq.write_table(table, tmp)
    os.replace(tmp, outdir / "results.parquet")


# ------------------------------------------------------------------ progress


class Progress:
    """A live progress line with ETA on ``stream`` (rewritten in place on a terminal, one
    line per finished case otherwise)."""

    def __init__(self, total: int, done: int, stream: TextIO | None = None, quiet: bool = False):
        self.total, self.done, self.skipped = total, done, done
        self.stream = stream if stream is not None else sys.stderr
        self.quiet = quiet
        self.t0 = time.monotonic()
        self.counts: dict[str, int] = {}
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def update(self, rows: list[dict]) -> None:
        self.done += 1
        for r in rows:
            self.counts[r["outcome"]] = self.counts.get(r["outcome"], 0) + 1
        self.show()

    def line(self) -> str:
        ran = self.done - self.skipped
        el = time.monotonic() - self.t0
        rate = ran / el * 60.0 if el > 0 and ran else 0.0
        left = self.total - self.done
        eta = f"{_hms(left / rate * 60.0)}" if rate > 0 else "?"
        counts = " ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * int(20 * frac) + "." * (20 - int(20 * frac))
        return (f"[{bar}] {self.done}/{self.total} cases ({self.skipped} already done), "
                f"{rate:.1f}/min, ETA {eta}; rows: {counts or '-'}")  # fmt: skip

    def show(self) -> None:
        if self.quiet:
            return
        if self.tty:
            self.stream.write("\r" + self.line()[:200] + "\x1b[K")
        else:
            self.stream.write(self.line() + "\n")
        self.stream.flush()

    def close(self) -> None:
        if not self.quiet and self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _hms(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


# ------------------------------------------------------------------ the local engine

#: after SIGTERM, how long a worker gets before SIGKILL [s]
KILL_GRACE_S = 0.5
#: what the local engine's fork server imports once more than the job runner's (the planner
#: and the check), so a case's worker starts without seconds of imports
PRELOAD = [
    "app.sweep.engine",
    "planner.pipeline",
    "planner.footsteps",
    "sim.check",
    "app.sweep.warm",
]


def _case_main(case: Case, sweep: str, conn: mpc.Connection) -> None:
    """Worker process: run one case, send its result (Ctrl+C is the parent's to handle)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        result = run_case(case, sweep, "local")
    except BaseException as e:  # run_case turns errors into rows; this is a bug in it
        traceback.print_exc()
        result = CaseResult(failed_rows(case, sweep, "error", _error(e), engine="local"), {})
    conn.send(result)
    conn.close()


@dataclass
class _Running:
    case: Case
    proc: Any
    conn: mpc.Connection
    deadline: float
    result: CaseResult | None = None
    timed_out: bool = False
    kill_at: float | None = None


def run_local(
    cases: Iterable[Case], sweep: str, workers: int, on_result: Callable[[Case, CaseResult], None]
) -> None:
    """Run every case in its own worker process, at most ``workers`` at once; ``on_result``
    (in this process) gets each case's result as it finishes, crashes and time-outs as rows.
    Ctrl+C (KeyboardInterrupt) stops every worker, then propagates."""
    from app.jobs import PRELOAD as JOB_PRELOAD
    from app.jobs import _context, _exit_reason, _main_module_importable
    from app.sweep.warm import WARM_ENV

    cases = list(cases)
    robot_ids = sorted({c.robot for c in cases})
    if robot_ids and not os.environ.get(WARM_ENV):  # read once, when the fork server starts
        os.environ[WARM_ENV] = ",".join(robot_ids)
    ctx = _context()
    if ctx.get_start_method() == "forkserver":
        with contextlib.suppress(Exception):
            ctx.set_forkserver_preload(JOB_PRELOAD + PRELOAD)
    pending = deque(cases)
    running: list[_Running] = []
    try:
        while pending or running:
            while pending and len(running) < workers:
                case = pending.popleft()
                parent, child = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_case_main, args=(case, sweep, child), daemon=True,
                                   name=f"legstudio-sweep-{case.id}")  # fmt: skip
                with _main_module_importable():
                    proc.start()
                child.close()
                running.append(_Running(case, proc, parent, time.monotonic() + case.time_limit_s))
            now = time.monotonic()
            timeout = min([0.5] + [max(0.0, r.deadline - now) for r in running])
            objs = [o for r in running for o in (r.conn, r.proc.sentinel)]
            mpc.wait(objs, timeout=timeout)
            for r in list(running):
                _drain(r)
                now = time.monotonic()
                if r.result is None and not r.timed_out and now > r.deadline:
                    r.timed_out, r.kill_at = True, now + KILL_GRACE_S
                    with contextlib.suppress(Exception):
                        r.proc.terminate()
                if r.kill_at is not None and now > r.kill_at and r.proc.exitcode is None:
                    with contextlib.suppress(Exception):
                        r.proc.kill()
                if r.proc.exitcode is None:
                    continue
                r.proc.join(timeout=0.1)
                _drain(r)
                running.remove(r)
                r.conn.close()
                if r.result is None:
                    why = (f"time limit: the case ran longer than {r.case.time_limit_s:g} s"
                           if r.timed_out else _exit_reason(r.proc.exitcode))  # fmt: skip
                    outcome = "timeout" if r.timed_out else "crashed"
                    rows = failed_rows(r.case, sweep, outcome, why, engine="local",
                                       worker=f"{socket.gethostname()}:{r.proc.pid}")  # fmt: skip
                    r.result = CaseResult(
                        rows, {"scenario.json": json.dumps(r.case.scenario, indent=1) + "\n"}
                    )
                on_result(r.case, r.result)
    finally:  # Ctrl+C or an error in on_result: stop every worker
        for r in running:
            with contextlib.suppress(Exception):
                r.proc.terminate()
        end = time.monotonic() + KILL_GRACE_S
        for r in running:
            r.proc.join(timeout=max(0.0, end - time.monotonic()))
            if r.proc.exitcode is None:
                with contextlib.suppress(Exception):
                    r.proc.kill()
                r.proc.join(timeout=1.0)


def _drain(r: _Running) -> None:
    try:
        while r.result is None and r.conn.poll():
            r.result = r.conn.recv()
    except (EOFError, OSError):
        pass


# ------------------------------------------------------------------ a whole sweep


@dataclass
class SweepSummary:
    outdir: Path
    cases: int  # (case, robot) pairs in the sweep
    ran: int  # run now
    skipped: int  # finished before
    rows: list[dict]
    wall_s: float
    interrupted: bool = False


def run_sweep(
    spec: Sweep,
    outdir: str | os.PathLike,
    *,
    engine: str = "local",
    workers: int = 1,
    address: str | None = None,
    base_dir: str | os.PathLike = ".",
    report: bool = True,
    progress: bool = True,
    stream: TextIO | None = None,
    diagnostics: dict[str, str] | None = None,
    limit: int | None = None,
    plans_from: str | os.PathLike | None = None,
) -> SweepSummary:
    """Run (or resume) a sweep into ``outdir``; see the module docstring.

    Args:
        engine: ``"local"`` (worker processes here) or ``"ray"``.
        workers: cases at once (local; a local Ray instance gets this many CPUs).
        address: the Ray cluster to join (``auto``, ``ray://host:10001``); None starts one.
        base_dir: where the document's relative scenario paths start.
        report: also write ``report.html``.
        diagnostics: test hooks by case id (see :class:`~app.sweep.spec.Case`).
        limit: run at most this many of the unfinished cases (a partial run).
        plans_from: a finished sweep's OUTDIR: each case whose plan is there, for the same
            scenario, is checked on that plan instead of being planned again (a changed
            check or controller re-measured on the same plans, in a fraction of the time).

    Ctrl+C stops the workers, writes the tables of what finished and re-raises
    KeyboardInterrupt."""
    out = Path(outdir)
    t0 = time.perf_counter()
    cases = expand(spec, base_dir)
    for c in cases:
        c.diagnostic = (diagnostics or {}).get(c.id)
        if plans_from is not None:
            f = case_dir(Path(plans_from), c) / "plan.json"
            c.plan_from = str(f.resolve()) if f.is_file() else None
    prepare_outdir(out, spec)
    todo = [c for c in cases if finished(out, c) is None]
    if limit is not None:
        todo = todo[:limit]
    bar = Progress(len(cases), len(cases) - len([c for c in cases if finished(out, c) is None]),
                   stream, quiet=not progress)  # fmt: skip
    bar.show()

    def on_result(case: Case, result: CaseResult) -> None:
        write_case(out, case, result)
        bar.update(result.rows)

    interrupted = False
    try:
        if engine == "local":
            run_local(todo, spec.name, workers, on_result)
        elif engine == "ray":
            from app.sweep.ray_engine import run_ray

            run_ray(todo, spec.name, workers, address, on_result)
        else:
            raise ValueError(f"engine must be 'local' or 'ray', got {engine!r}")
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
        rows = [r for c in cases for r in (finished(out, c) or [])]
        write_tables(out, rows)
        if report:
            from app.sweep.report import write_report

            write_report(out, spec, rows)
    summary = SweepSummary(out, len(cases), len(todo), bar.skipped, rows,
                           time.perf_counter() - t0, interrupted)  # fmt: skip
    if interrupted:
        raise KeyboardInterrupt
    return summary
