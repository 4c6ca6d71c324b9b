"""Sweep throughput (``legstudio sweep``, issue 13): cases per minute and Ray's overhead.

One small sweep document (:func:`bench_spec`: ``BENCH_SWEEP_CASES`` short flat LittleDog walks,
default 8, each planned and MuJoCo-checked with the CWC motion) run four times into fresh
folders: the local engine with 1 and 2 worker processes, and a local Ray instance with 1 and 2
CPUs. Reported: wall time of the sweep, cases per minute, the mean wall time of one case in its
worker (``case_wall_s``, the same work on every engine), and Ray's overhead per case against the
local engine at the same worker count, less the start-up of the local Ray instance (measured
on its own): ``(wall_ray - wall_local - startup) / cases``. Negative means Ray's kept worker
processes cost less than the local engine's one process per case.

The estimate of a 10,000-case study on a 32-core cluster scales the mean case time of the
committed baseline study (docs/studies/, real terrains) if it exists, else this bench's:
``10000 x case_s / 32 + 10000 x overhead / 32``; it ignores the cluster's start-up and the
imbalance of the last cases. ``python -m bench --only sweep``.
"""

from __future__ import annotations

import csv
import os
import statistics
import tempfile
import time
from pathlib import Path

BASELINE = Path(__file__).resolve().parent.parent / "docs" / "studies" / "baseline-littledog"


def bench_spec(cases: int):
    """The bench's sweep document: ``cases`` flat LittleDog walks of 0.3-0.4 m, CWC only."""
    from app.sweep.spec import Sweep

    return Sweep.model_validate({
        "name": "bench",
        "seed": 0,
        "robots": ["littledog"],
        "families": [{"family": "flat", "count": cases, "params": {"goal_x": [0.3, 0.4]}}],
        "motions": ["cwc"],
        "check": {"trials": 0},
    })  # fmt: skip


def time_sweeps(cases: int) -> dict[str, dict[str, float]]:
    """Per configuration ``"local-1"``, ``"local-2"``, ``"ray-1"``, ``"ray-2"``: ``wall_s``,
    ``cases_per_min``, ``case_s`` (mean in-worker wall time of a case); plus ``"ray"``:
    ``startup_s`` (``ray.init`` of a local instance and its shutdown)."""
    from app.sweep.engine import run_sweep

    spec = bench_spec(cases)
    out: dict[str, dict[str, float]] = {}
    for engine, workers in (("local", 1), ("local", 2), ("ray", 1), ("ray", 2)):
        with tempfile.TemporaryDirectory() as tmp:
            s = run_sweep(spec, Path(tmp) / "out", engine=engine, workers=workers,
                          report=False, progress=False)  # fmt: skip
        walls = [float(r["case_wall_s"]) for r in s.rows if r.get("case_wall_s") is not None]
        out[f"{engine}-{workers}"] = {
            "wall_s": s.wall_s,
            "cases_per_min": 60.0 * s.cases / s.wall_s,
            "case_s": statistics.fmean(walls) if walls else float("nan"),
            "ok": float(sum(1 for r in s.rows if r.get("outcome") == "ok")),
        }
    import ray

    t0 = time.perf_counter()
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    ray.shutdown()
    out["ray"] = {"startup_s": time.perf_counter() - t0}
    return out


def baseline_case_s() -> float | None:
    """Mean in-worker wall time of one (case, robot) of the committed baseline study [s]."""
    path = BASELINE / "results.csv"
    if not path.exists():
        return None
    walls: dict[str, float] = {}
    with path.open() as f:
        for row in csv.DictReader(f):
            if row.get("case_wall_s"):
                walls[row["case_id"]] = float(row["case_wall_s"])
    return statistics.fmean(walls.values()) if walls else None


def run() -> str:
    n = int(os.environ.get("BENCH_SWEEP_CASES", "8"))
    r = time_sweeps(n)
    lines = [
        "## Sweeps (issue 13)\n",
        f"`legstudio sweep` over {n} flat LittleDog walks of 0.3-0.4 m (plan + MuJoCo check of "
        "the CWC motion each; `bench/sweep.py`). `case` is the mean wall time of one case in "
        "its worker; Ray's overhead per case is its wall time minus the local engine's at the "
        "same worker count less Ray's start-up, over the cases (negative: Ray's kept worker "
        "processes cost less than the local engine's process per case).\n",
        "| engine | workers | sweep wall [s] | cases / min | case [s] | passed "
        "| overhead / case [s] |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    startup = r["ray"]["startup_s"]
    for key in ("local-1", "local-2", "ray-1", "ray-2"):
        e, w = key.split("-")
        x = r[key]
        over = "–"
        if e == "ray":
            over = f"{(x['wall_s'] - r[f'local-{w}']['wall_s'] - startup) / n:.2f}"
        lines.append(
            f"| {e} | {w} | {x['wall_s']:.1f} | {x['cases_per_min']:.1f} | {x['case_s']:.1f} "
            f"| {x['ok']:.0f}/{n} | {over} |"
        )
    lines.append(f"\nA local Ray instance starts and stops in {r['ray']['startup_s']:.1f} s.\n")
    over2 = max(0.0, (r["ray-2"]["wall_s"] - r["local-2"]["wall_s"] - startup) / n)
    base = baseline_case_s()
    case_s = base if base is not None else r["local-1"]["case_s"]
    where = (
        "the baseline study's mean case (docs/studies/baseline-littledog, real terrains)"
        if base is not None
        else "this bench's flat walks (no baseline study committed)"
    )
    est = 10000 * (case_s + over2) / 32
    lines.append(
        f"Estimate, 10,000 cases on a 32-core Ray cluster (one case per core): "
        f"10,000 x ({case_s:.1f} s + {over2:.2f} s overhead) / 32 = **{est / 3600:.1f} h**, "
        f"from {where}; cluster start-up and the last, unbalanced cases not included.\n"
    )
    return "\n".join(lines)
