"""A plan's fingerprint: its integer choices and footholds, rounded, as a small JSON document.

Issue 17: the same scenario must give the same plan on every machine. ``legstudio plan
--fingerprint FP.json`` writes one; the committed fingerprints of the built-in scenarios
(``tests/golden/fingerprints/``, regenerated with ``make fingerprints``) are compared with
fresh plans by the tests, so a change of results is a visible diff that names the scenario and
the first differing step, not a surprise.

Contents (``"format": "legstudio.fingerprint/1"``): the scenario name, the plan status and
what stopped stage 1 (``stats.stopped_by``), and one row per footstep in plan order:
``[leg, region, phase, x, y, z, yaw]`` with positions in units of 0.1 mm and yaw in units of
1e-4 rad (integers, so the file diffs cleanly). :func:`first_difference` compares integer
choices exactly and positions / yaws within ``tolerance`` units (default 2: 0.2 mm,
2e-4 rad), so a value that rounds to the other side of a 0.1 mm boundary is not a change.
"""

from __future__ import annotations

from typing import Any

from planner.plan import Plan

FINGERPRINT_FORMAT = "legstudio.fingerprint/1"
POSITION_UNIT = 1e-4  # [m] per unit of a fingerprint position
YAW_UNIT = 1e-4  # [rad] per unit of a fingerprint yaw


def fingerprint(plan: Plan) -> dict[str, Any]:
    """The fingerprint document of ``plan`` (see module docstring)."""
    rows = [
        [f.leg, int(f.region), int(f.phase)]
        + [round(float(x) / POSITION_UNIT) for x in f.position]
        + [round(float(f.yaw) / YAW_UNIT)]
        for f in plan.footsteps
    ]
    return {
        "format": FINGERPRINT_FORMAT,
        "scenario": plan.scenario.name,
        "robot": plan.robot,
        "status": plan.status,
        "stopped_by": plan.stats.stopped_by,
        "footsteps": rows,
    }


def dumps(fp: dict[str, Any]) -> str:
    """The fingerprint as JSON text with one footstep per line (so it diffs by step)."""
    import json

    head = {k: v for k, v in fp.items() if k != "footsteps"}
    lines = [json.dumps(r) for r in fp["footsteps"]]
    body = json.dumps(head, indent=1)[:-2]  # drop the closing "\n}"
    return body + ',\n "footsteps": [\n  ' + ",\n  ".join(lines) + "\n ]\n}\n"


def first_difference(expected: dict, actual: dict, tolerance: int = 2) -> str | None:
    """``None`` if the two fingerprints agree, else one sentence naming the scenario and the
    first differing field or step (integers exactly, positions and yaw within
    ``tolerance`` units)."""
    name = expected.get("scenario", "?")
    for key in ("robot", "status", "stopped_by"):
        if expected.get(key) != actual.get(key):
            return f"{name}: {key} {expected.get(key)!r} -> {actual.get(key)!r}"
    a, b = expected["footsteps"], actual["footsteps"]
    for i, (ra, rb) in enumerate(zip(a, b)):
        what = None
        if ra[:3] != rb[:3]:
            what = "leg/region/phase"
        elif any(abs(x - y) > tolerance for x, y in zip(ra[3:], rb[3:])):
            what = "foothold/yaw"
        if what:
            return (
                f"{name}: step {i} differs in {what}: expected {ra}, got {rb} "
                f"(positions in 0.1 mm, yaw in 1e-4 rad)"
            )
    if len(a) != len(b):
        return f"{name}: {len(a)} footsteps expected, {len(b)} planned"
    return None
