"""Run a check: plan a scenario, then walk the plan in MuJoCo physics and read the verdict.

Both steps go through :class:`app.jobs.JobRunner`, the job runner the studio and the REST API
share: each job runs in its own worker process, reports progress, and can be cancelled. The
check document (``legstudio.check/1``) says whether the robot reached the goal, fell, put its
feet where planned and slipped. What ``legstudio check PLAN.json -o CHECK.json`` does.

    python examples/03_run_a_check.py                  # flat-littledog
    python examples/03_run_a_check.py turn_90-littledog -o turn.check.json
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from app.io import atomic_write_text, load_scenario
from app.jobs import JobInfo, JobRunner, check_available


def _show(info: JobInfo) -> None:
    print(f"  {info.kind} {info.state:8s} {info.progress:4.0%} {info.message}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="flat-littledog")
    ap.add_argument("-o", "--output", default="check.json", help="check file to write")
    args = ap.parse_args(argv)
    if not check_available():
        print("the MuJoCo check (sim.check) is not part of this build", file=sys.stderr)
        return 2

    scenario = load_scenario(args.scenario).model_dump(mode="json")
    with JobRunner(max_workers=1) as runner:
        planned = runner.wait(runner.submit("plan", scenario, on_update=_show))
        if planned.state != "done" or planned.result is None:
            print(f"plan job {planned.state}: {planned.error}", file=sys.stderr)
            return 1
        plan = planned.result
        print(f"plan: {plan['status']}, {len(plan['footsteps'])} footholds")
        if plan["motion"] is None:
            print(f"no motion to check: {plan['message']}", file=sys.stderr)
            return 1
        checked = runner.wait(runner.submit("check", plan, on_update=_show))
    if checked.state != "done" or checked.result is None:
        print(f"check job {checked.state}: {checked.error}", file=sys.stderr)
        return 1
    check = checked.result
    print(
        f"ok={check['ok']} reached_goal={check['reached_goal']} fell={check['fell']} "
        f"foothold error {check['max_foothold_error_m']:.3f} m, slip {check['max_slip_m']:.3f} m"
    )
    out = atomic_write_text(Path(args.output), json.dumps(check, indent=1) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
