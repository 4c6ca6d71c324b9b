"""REST load: 8 concurrent clients post plan jobs for the built-in scenarios to a live uvicorn.

Every client loops for ``DURATION_S``: take the next built-in scenario (clients start at
different ones), tag it with a unique token in ``description``, ``POST /jobs``, poll
``GET /jobs/{id}`` (state and progress, ``If-None-Match`` with the last ETag: 304 while nothing
changed) until the job is final, then ``GET /jobs/{id}/result`` and check it is the plan of
*that* scenario (name and token) — a job that never reaches a final state is "lost", a result
for another request is "mixed up". A ninth thread hits ``GET /health`` every 0.2 s throughout.
After the load window no new jobs are posted; jobs still unfinished after ``DRAIN_S`` are
cancelled (counted as such, not as lost).

Each scenario's solver limit is capped at ``SOLVER_LIMIT_S`` and each job's wall time at
``JOB_LIMIT_S`` so the run is bounded; jobs that overrun end "failed: time limit", which is a
clear error, not a loss.
"""

from __future__ import annotations

import collections
import copy
import threading
import time
import uuid

import httpx
import numpy as np

from app.jobs import JobRunner
from app.server import create_app, start_server_thread
from terrains import scenarios

CLIENTS = 8
DURATION_S = 60.0
DRAIN_S = 60.0
SOLVER_LIMIT_S = 5.0
JOB_LIMIT_S = 40.0
WORKERS = 2
POLL_S = 0.25
HEALTH_PERIOD_S = 0.2


def _pct(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


def _client(url: str, index: int, names: list[str], stop: threading.Event, out: dict) -> None:
    lock: threading.Lock = out["lock"]
    k = index
    with httpx.Client(base_url=url, timeout=60) as http:
        while not stop.is_set():
            name = names[k % len(names)]
            k += 1
            doc = copy.deepcopy(scenarios.load(name))
            token = uuid.uuid4().hex
            doc["description"] = f"bench {token}"
            doc["solver"] = {"time_limit_s": SOLVER_LIMIT_S}
            t0 = time.monotonic()
            r = http.post(
                "/jobs", json={"kind": "plan", "document": doc, "time_limit_s": JOB_LIMIT_S}
            )
            submit_s = time.monotonic() - t0
            if r.status_code != 202:
                with lock:
                    out["rejected"].append((name, r.status_code, r.text[:200]))
                time.sleep(1.0)
                continue
            job_id = r.json()["id"]
            with lock:
                out["submit_s"].append(submit_s)
                out["submitted"][job_id] = name
            info = None
            drain_end = None
            etag = None
            while True:
                if stop.is_set() and drain_end is None:
                    drain_end = time.monotonic() + out["drain_s"]
                g = http.get(f"/jobs/{job_id}", headers={"If-None-Match": etag} if etag else {})
                if g.status_code == 200:
                    etag = g.headers.get("etag")
                    info = g.json()
                    if info["state"] in ("done", "failed", "cancelled"):
                        break
                elif g.status_code != 304:  # (304: nothing changed since the last poll)
                    info = {"state": "lost", "error": f"GET /jobs/{job_id} -> {g.status_code}"}
                    break
                if drain_end is not None and time.monotonic() > drain_end:
                    info = http.delete(f"/jobs/{job_id}").json()
                    info["cancelled_at_end"] = True
                    break
                time.sleep(POLL_S)
            latency = time.monotonic() - t0
            assert info is not None
            plan = http.get(f"/jobs/{job_id}/result").json() if info["state"] == "done" else None
            with lock:
                out["final"][job_id] = info.get("state")
                if plan is not None:
                    ok = (
                        plan["scenario"]["name"] == name
                        and plan["scenario"]["description"] == f"bench {token}"
                        and info["name"] == name
                    )
                    if not ok:
                        out["mixed"].append(job_id)
                    out["done_s"].append(latency)
                    out["plan_status"][plan["status"]] += 1
                    if plan["status"] == "error":
                        out["plan_errors"][plan["message"][:70]] += 1
                    out["by_scenario"][name].append(latency)
                elif info.get("state") == "failed":
                    out["errors"][str(info.get("error", ""))[:70]] += 1
                elif info.get("state") == "cancelled":
                    out["cancelled"] += 1


def _health(url: str, stop: threading.Event, out: dict) -> None:
    with httpx.Client(base_url=url, timeout=30) as http:
        while not stop.is_set():
            t0 = time.monotonic()
            try:
                ok = http.get("/health").status_code == 200
            except httpx.HTTPError:
                ok = False
            dt = time.monotonic() - t0
            out["health_s"].append(dt)
            if not ok:
                out["health_fail"] += 1
            time.sleep(max(0.0, HEALTH_PERIOD_S - dt))


def measure(
    duration_s: float = DURATION_S,
    clients: int = CLIENTS,
    workers: int = WORKERS,
    drain_s: float = DRAIN_S,
) -> dict:
    names = scenarios.names()
    out: dict = {
        "lock": threading.Lock(),
        "submit_s": [],
        "done_s": [],
        "health_s": [],
        "health_fail": 0,
        "submitted": {},
        "final": {},
        "mixed": [],
        "rejected": [],
        "cancelled": 0,
        "errors": collections.Counter(),
        "plan_status": collections.Counter(),
        "plan_errors": collections.Counter(),
        "by_scenario": collections.defaultdict(list),
        "drain_s": drain_s,
    }
    runner = JobRunner(max_workers=workers, max_jobs=1024)
    handle = start_server_thread(create_app(runner), "127.0.0.1", 0)
    stop_clients, stop_health = threading.Event(), threading.Event()
    try:
        health = threading.Thread(target=_health, args=(handle.url, stop_health, out))
        health.start()
        threads = [
            threading.Thread(target=_client, args=(handle.url, i, names, stop_clients, out))
            for i in range(clients)
        ]
        t0 = time.monotonic()
        for t in threads:
            t.start()
        time.sleep(duration_s)
        stop_clients.set()
        for t in threads:
            t.join()
        out["wall_s"] = time.monotonic() - t0
        stop_health.set()
        health.join()
    finally:
        stop_clients.set()
        stop_health.set()
        handle.stop()
        runner.shutdown()
    out["lost"] = [j for j in out["submitted"] if out["final"].get(j) in (None, "lost")]
    out["workers"], out["clients"], out["duration_s"] = workers, clients, duration_s
    return out


def measure_api(duration_s: float = 5.0, clients: int = CLIENTS) -> dict[str, dict]:
    """Requests/s and latency of cheap endpoints (no solving) from ``clients`` threads:
    ``GET /health``, ``GET /scenarios/{name}``, and ``POST /plan`` with an invalid scenario
    (validated, refused with 422, never reaches a worker)."""
    runner = JobRunner(max_workers=1)
    handle = start_server_thread(create_app(runner), "127.0.0.1", 0)
    bad = {**scenarios.load("stepping_stones-littledog"), "friction": True}
    calls = {
        "`GET /health`": lambda h: h.get("/health"),
        "`GET /scenarios/{name}`": lambda h: h.get("/scenarios/stepping_stones-littledog"),
        "`POST /plan` invalid → 422": lambda h: h.post("/plan", json=bad),
    }
    results: dict[str, dict] = {}
    try:
        for label, call in calls.items():
            lat: list[float] = []
            codes: collections.Counter = collections.Counter()
            lock = threading.Lock()
            end = time.monotonic() + duration_s

            def worker(call=call, lat=lat, codes=codes, lock=lock, end=end) -> None:
                with httpx.Client(base_url=handle.url, timeout=30) as http:
                    while time.monotonic() < end:
                        t0 = time.monotonic()
                        code = call(http).status_code
                        with lock:
                            lat.append(time.monotonic() - t0)
                            codes[code] += 1

            threads = [threading.Thread(target=worker) for _ in range(clients)]
            t0 = time.monotonic()
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            results[label] = {"lat": lat, "codes": dict(codes), "wall": time.monotonic() - t0}
    finally:
        handle.stop()
        runner.shutdown()
    return results


def run() -> str:
    api = measure_api()
    m = measure()
    n_sub = len(m["submitted"])
    n_done = len(m["done_s"])
    n_failed = sum(m["errors"].values())
    lines = [
        "## REST API under load",
        "",
        f"{m['clients']} concurrent clients posting `POST /jobs` for the {len(scenarios.names())}"
        f" built-in scenarios (round robin) for {m['duration_s']:.0f} s, each polling "
        f"`GET /jobs/{{id}}` every {POLL_S} s; {m['workers']} solver worker processes; solver "
        f"limit {SOLVER_LIMIT_S:g} s and job wall limit {JOB_LIMIT_S:g} s per job; a health "
        f"probe every {HEALTH_PERIOD_S} s. Live uvicorn on localhost (`bench/rest.py`). The "
        "machine's 2 cores were shared with other work while this ran.",
        "",
        "| jobs posted | done | failed (clear error) | cancelled at end | lost | mixed up | "
        "rejected posts | wall [s] | throughput [done/s] |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        f"| {n_sub} | {n_done} | {n_failed} | {m['cancelled']} | {len(m['lost'])} | "
        f"{len(m['mixed'])} | {len(m['rejected'])} | {m['wall_s']:.0f} | "
        f"{n_done / m['wall_s']:.3f} |",
        "",
        "| latency [s] | n | p50 | p90 | p99 | max |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for label, vals in (
        ("`POST /jobs` → 202", m["submit_s"]),
        ("job posted → done (queue + solve)", m["done_s"]),
        ("`GET /health` during the load", m["health_s"]),
    ):
        lines.append(
            f"| {label} | {len(vals)} | {_pct(vals, 50):.3f} | {_pct(vals, 90):.3f} | "
            f"{_pct(vals, 99):.3f} | {max(vals, default=float('nan')):.3f} |"
        )
    lines += ["", f"Health probes failed: {m['health_fail']} of {len(m['health_s'])}."]
    if m["plan_status"]:
        lines.append(
            "Plan statuses of the done jobs: "
            + ", ".join(f"{k} {v}" for k, v in sorted(m["plan_status"].items()))
            + "."
        )
    if m["plan_errors"]:
        lines += [
            "",
            '| plan status "error": message (first 70 characters) | plans |',
            "|---|---:|",
        ]
        lines += [f"| {k.replace('|', '/')} | {v} |" for k, v in m["plan_errors"].most_common()]
    if m["errors"]:
        lines += ["", "| failure (first 70 characters) | jobs |", "|---|---:|"]
        lines += [f"| {k.replace('|', '/')} | {v} |" for k, v in m["errors"].most_common()]
    lines += [
        "",
        f"Without solving ({CLIENTS} clients, 5 s each, one uvicorn worker process):",
        "",
        "| request | requests/s | p50 [ms] | p90 [ms] | p99 [ms] | status codes |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for label, r in api.items():
        lat = r["lat"]
        lines.append(
            f"| {label} | {len(lat) / r['wall']:.0f} | {_pct(lat, 50) * 1e3:.1f} | "
            f"{_pct(lat, 90) * 1e3:.1f} | {_pct(lat, 99) * 1e3:.1f} | "
            + ", ".join(f"{k}: {v}" for k, v in sorted(r["codes"].items()))
            + " |"
        )
    if m["by_scenario"]:
        lines += ["", "| scenario | done | median posted → done [s] |", "|---|---:|---:|"]
        lines += [
            f"| {k} | {len(v)} | {_pct(v, 50):.2f} |" for k, v in sorted(m["by_scenario"].items())
        ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(run())
