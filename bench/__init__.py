"""Benchmarks (``make bench`` / ``python -m bench``): each section module has ``run() -> str``
returning a Markdown section (tables). ``BENCHMARKS.md`` keeps one block per section between
markers, so ``python -m bench --only motion`` refreshes one section and keeps the others.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import re

import numerics  # noqa: F401  (first: pins the floating-point kernels before numpy loads)

SECTIONS = (
    "footsteps",
    "anytime",
    "scip",
    "scip_model",
    "highs",
    "route",
    "polish",
    "motion",
    "studio",
    "rest",
    "sim",
    "terrain",
    "sweep",
)


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()}"


def stamp() -> str:
    return f"_{machine()}; {_dt.date.today().isoformat()}_"


def merge(existing: str, name: str, body: str) -> str:
    """Replace (or append) the ``name`` block of BENCHMARKS.md."""
    start, end = f"<!-- bench:{name} -->", f"<!-- /bench:{name} -->"
    block = f"{start}\n{body.rstrip()}\n\n{stamp()}\n{end}"
    pattern = re.compile(re.escape(start) + r".*?" + re.escape(end), re.S)
    if pattern.search(existing):
        return pattern.sub(lambda _m: block, existing)
    return existing.rstrip() + "\n\n" + block + "\n"
