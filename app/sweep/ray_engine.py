"""The Ray engine of ``legstudio sweep --engine ray`` (docs/sweeps.md).

Every (case, robot) is one Ray task running :func:`app.sweep.engine.run_case`, the local
engine's work, so the rows are the same for the same document (bar the run's own columns:
times, engine, worker). The task returns the case's documents as text and the driver writes
them into OUTDIR, so the cluster's nodes need no shared folder, only the legstudio package.

* A task whose worker process dies (a native crash, a lost node) is retried by Ray up to
  :data:`RETRIES` times; when every attempt died the case is recorded as ``crashed``.
* At most as many tasks as the cluster has CPUs are in flight; each gets the case's time
  limit from its submission, then is cancelled (``force=True``) and recorded as ``timeout``.
* Ctrl+C cancels the tasks in flight and shuts down a Ray instance the sweep started.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import time
from collections import deque
from collections.abc import Callable, Iterable
from typing import Any

from app.sweep.engine import CaseResult, failed_rows, run_case
from app.sweep.spec import Case

#: how often Ray runs a task again whose worker died
RETRIES = 2


def _task(case: Case, sweep: str) -> CaseResult:
    """One case on a Ray worker (the worker id: node, host and process)."""
    import ray

    node = ray.get_runtime_context().get_node_id()[:8]
    return run_case(case, sweep, "ray", f"{node}/{socket.gethostname()}:{os.getpid()}")


def run_ray(
    cases: Iterable[Case],
    sweep: str,
    workers: int,
    address: str | None,
    on_result: Callable[[Case, CaseResult], None],
) -> None:
    """Run the cases as Ray tasks: join ``address`` or start a local instance with
    ``workers`` CPUs; ``on_result`` as in :func:`app.sweep.engine.run_local`."""
    import ray

    started = not ray.is_initialized()
    if started:
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no reports over the network
        kw: dict[str, Any] = dict(include_dashboard=False, log_to_driver=False)
        if address:
            ray.init(address=address, **kw)
        else:
            # the project's packages travel with the driver's sys.path: Ray's workers are
            # started from this Python with this working directory
            ray.init(num_cpus=workers, **kw)
    remote = ray.remote(num_cpus=1, max_retries=RETRIES, retry_exceptions=False)(_task)
    capacity = max(1, int(ray.cluster_resources().get("CPU", workers)))
    pending = deque(cases)
    inflight: dict[Any, tuple[Case, float]] = {}
    try:
        while pending or inflight:
            while pending and len(inflight) < capacity:
                case = pending.popleft()
                inflight[remote.remote(case, sweep)] = (case, time.monotonic() + case.time_limit_s)
            now = time.monotonic()
            timeout = max(0.05, min(d for _c, d in inflight.values()) - now)
            ready, _ = ray.wait(list(inflight), num_returns=1, timeout=min(timeout, 1.0))
            for ref in ready:
                case, _d = inflight.pop(ref)
                on_result(case, _get(ray, ref, case, sweep))
            now = time.monotonic()
            for ref, (case, deadline) in list(inflight.items()):
                if now > deadline:
                    with contextlib.suppress(Exception):
                        ray.cancel(ref, force=True)
                    del inflight[ref]
                    why = f"time limit: the case ran longer than {case.time_limit_s:g} s"
                    on_result(case, _stub(case, sweep, "timeout", why))
    finally:
        for ref in inflight:
            with contextlib.suppress(Exception):
                ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


def _stub(case: Case, sweep: str, outcome: str, why: str, attempts: int = 1) -> CaseResult:
    rows = failed_rows(case, sweep, outcome, why, engine="ray", attempts=attempts)
    return CaseResult(rows, {"scenario.json": json.dumps(case.scenario, indent=1) + "\n"})


def _get(ray: Any, ref: Any, case: Case, sweep: str) -> CaseResult:
    """The task's result; a case whose workers all died is ``crashed``, a bug ``error``."""
    from ray.exceptions import RayTaskError, WorkerCrashedError

    try:
        result = ray.get(ref)
    except WorkerCrashedError:
        why = (
            f"the Ray worker process died in each of {RETRIES + 1} attempts without a result "
            "(a native crash in a solver or library, out of memory, or a lost node)"
        )
        return _stub(case, sweep, "crashed", why, RETRIES + 1)
    except RayTaskError as e:
        return _stub(case, sweep, "error", f"{type(e.cause).__name__}: {e.cause}")
    except Exception as e:  # e.g. a node lost with the object
        return _stub(case, sweep, "crashed", f"{type(e).__name__}: {e}")
    return result
