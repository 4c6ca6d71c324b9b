"""Post to the REST API: submit a scenario as a job, follow its progress, save the plan.

Any program that speaks HTTP can use legstudio: the request and response bodies are the
scenario and plan documents. Run against a server started with ``legstudio serve --port 8000``
(``--url http://127.0.0.1:8000``), or, without ``--url``, this script starts one in-process on
a free port for the duration of the run.

    python examples/02_post_to_rest_api.py                        # flat-littledog
    python examples/02_post_to_rest_api.py --url http://127.0.0.1:8000 --scenario turn_90-go2
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import time
from pathlib import Path

import httpx


@contextlib.contextmanager
def local_server():
    """A REST server in this process (uvicorn in a thread), for when no --url is given."""
    from app.jobs import JobRunner
    from app.server import create_app, start_server_thread

    runner = JobRunner(max_workers=1)
    handle = start_server_thread(create_app(runner), "127.0.0.1", 0)
    try:
        yield handle.url
    finally:
        handle.stop()
        runner.shutdown()


def plan_over_http(url: str, scenario_name: str, out: Path) -> dict:
    with httpx.Client(base_url=url, timeout=30) as http:
        # a built-in scenario from the server itself; any scenario document works the same way
        scenario = http.get(f"/scenarios/{scenario_name}").raise_for_status().json()

        r = http.post("/jobs", json={"kind": "plan", "document": scenario})
        if r.status_code == 422:  # an invalid document: the field is named
            for err in r.json()["detail"]:
                print(f"invalid {err['field']}: {err['msg']}")
            raise SystemExit(2)
        job = r.raise_for_status().json()
        print(f"job {job['id']} {job['state']}")

        while job["state"] in ("queued", "running"):
            time.sleep(0.5)
            job = http.get(f"/jobs/{job['id']}").raise_for_status().json()
            print(f"  {job['state']:8s} {job['progress']:4.0%} {job['message']}")

        if job["state"] != "done":
            raise SystemExit(f"job {job['state']}: {job['error']}")
        # polls carry state and progress only; the plan is fetched once, when it is there
        plan = http.get(f"/jobs/{job['id']}/result").raise_for_status().json()
        out.write_text(json.dumps(plan, indent=1) + "\n")
        steps = sum(1 for f in plan["footsteps"] if f["phase"] > 0)
        print(f"{plan['status']}: {steps} steps; wrote {out}")
        # (POST /plan does the same synchronously: http.post("/plan", json=scenario).json())
        return plan


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", help="a running legstudio server (default: start one here)")
    ap.add_argument("--scenario", default="flat-littledog", help="a built-in scenario name")
    ap.add_argument("-o", "--output", default="plan.json", help="plan file to write")
    args = ap.parse_args(argv)
    with contextlib.ExitStack() as stack:
        url = args.url or stack.enter_context(local_server())
        plan_over_http(url, args.scenario, Path(args.output))
    return 0


if __name__ == "__main__":
    sys.exit(main())
