"""Studio replan latency: edit → first plan drawn (anytime) and → final plan drawn, on the
default scenario (median of 5).

A :class:`app.studio.Studio` runs on a free port with the real :class:`app.jobs.JobRunner`
(worker processes, the real pipeline). Each repetition moves the goal by 1 cm (an edit, as a
user dragging the goal gizmo would), presses Plan and waits until the plan layers of the scene
have been redrawn. The latency is split into the job (queue + worker + solve, as the runner
reports it) and the studio's own part (edit, submit, result hand-over, drawing the plan,
IK-posing the robot). A second table times the display alone on the same plan document.
"""

from __future__ import annotations

import socket
import statistics
import time

SCENARIO = "stepping_stones-littledog"
REPEATS = 5


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run() -> str:
    import copy
    import os

    import viser

    from app.jobs import JobRunner
    from app.studio import Studio
    from app.warm import WARM_ENV

    os.environ.setdefault(WARM_ENV, SCENARIO)  # as `legstudio studio` does (app/warm.py)
    server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
    runner = JobRunner(max_workers=1)
    studio = Studio(server, runner, SCENARIO)
    rows, last_plan = [], None
    try:
        for i in range(REPEATS + 1):  # the first run warms the worker (imports), not counted
            version, handled = studio.scene_version, studio.jobs_handled
            t0 = time.perf_counter()
            s = copy.deepcopy(studio.scenario)
            s["goal"]["xy"][0] += 0.01 if i % 2 else -0.01
            studio._set_scenario(s, what="bench edit")
            job = studio.request_plan()
            assert job is not None
            first = None  # edit -> the anytime first plan drawn (scene_version moves)
            end = time.monotonic() + 900
            while time.monotonic() < end:
                if first is None and studio.scene_version > version:
                    first = time.perf_counter() - t0
                info = runner.get(job)
                if info.final:
                    break
                time.sleep(0.005)
            info = runner.wait(job, timeout=900)
            end = time.monotonic() + 60
            while time.monotonic() < end:
                if studio.jobs_handled > handled:
                    break
                time.sleep(0.002)
            total = time.perf_counter() - t0
            job_s = (info.finished or 0) - (info.started or info.created or 0)
            plan = info.result or {}
            last_plan = plan or last_plan
            status = plan.get("status", f"job {info.state}: {info.error}")
            if i > 0:
                rows.append((total, job_s, status, studio.scene_version > version, plan, first))
    finally:
        studio.close()
        runner.shutdown()

    disp = []
    if last_plan and last_plan.get("footsteps"):
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            studio.show_plan(last_plan)
            disp.append(time.perf_counter() - t0)
    server.stop()

    firsts = [r[5] for r in rows if r[5] is not None]
    med_first = statistics.median(firsts) if firsts else float("nan")
    med = statistics.median(r[0] for r in rows)
    med_job = statistics.median(r[1] for r in rows)
    p = rows[-1][4]
    n_steps = sum(1 for f in p.get("footsteps", []) if f["phase"] > 0)
    st = p.get("stats", {})
    lines = [
        "## Studio: replan latency",
        "",
        f"Default scenario `{SCENARIO}`: edit (goal moved 1 cm) → Plan → scene updated, real job "
        f"runner and pipeline, median of {REPEATS} (after one warm-up). Target ≤ 1 s.",
        "",
        "| edit → first plan drawn [s] | edit → final plan drawn [s] | of which the job [s] "
        "| studio's own part [s] | plan status | steps | footstep solve [s] | motion solve [s] "
        "| scene redrawn |",
        "|---:|---:|---:|---:|---|---:|---:|---:|---|",
        f"| {med_first:.2f} | {med:.2f} | {med_job:.2f} | {med - med_job:.3f} | {rows[-1][2]} "
        f"| {n_steps} | "
        f"{st.get('footstep_solve_s', 0):.2f} | {st.get('motion_solve_s', 0):.2f} | "
        f"{all(r[3] for r in rows)} |",
        "",
        "Every run [s]: " + ", ".join(f"{r[0]:.2f} ({r[2]})" for r in rows),
    ]
    if disp:
        lines += [
            "",
            "| display of that plan alone (draw layers, plots, IK pose at t = 0) [s], median |",
            "|---:|",
            f"| {statistics.median(disp):.3f} |",
        ]
    target = "meets" if med_first <= 1.0 else "misses"
    lines += [
        "",
        f"The studio {target} the 1 s target for the first plan drawn on this scenario; the "
        "final plan's latency is "
        f"{100 * med_job / med:.0f} % the planning job (stage 1 MIQP and stage 2), the rest is "
        "the studio.",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    print(run())
