"""The trunk's route (planner/footsteps/route.py): its cost on every built-in terrain and on
walks the straight line does not serve, and what it buys.

Per scenario, in a fresh process: the route's build time the first time a terrain is seen
(free-space layers computed) and on a replan (layers cached: only the lattice and Dijkstra),
the lattice's size, the route's length and cycles, and whether the goal is in sight. For the
detours (no ``max_footsteps``, no solver settings, as a user would write them) also the whole
stage 1 with the route and with every chunk aimed straight at the goal (the planner before
the route). ``python -m bench --only route``.
"""

from __future__ import annotations

import json
import subprocess
import sys

from terrains import scenarios


def _rect(x0, x1, y0, y1, z=0.0):
    return {"vertices": [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]]}


#: walks the straight line does not serve: name -> scenario document
DETOURS = {
    "detour (0.8 m hole, bridge beside it)": {
        "robot": "littledog",
        "regions": [
            _rect(-0.4, 0.6, -1.0, 0.5),
            _rect(0.6, 1.4, -1.0, -0.45),
            _rect(1.4, 2.4, -1.0, 0.5),
        ],  # fmt: skip
        "start": {"xy": [0.0, 0.0], "yaw": 0.0},
        "goal": {"xy": [2.0, 0.0], "yaw": 0.0},
    },
    "U-turn around a hole, goal facing back": {
        "robot": "littledog",
        "regions": [
            _rect(-0.4, 1.6, -0.4, 0.3),
            _rect(1.0, 1.6, 0.3, 0.9),
            _rect(-0.4, 1.6, 0.9, 1.6),
        ],  # fmt: skip
        "start": {"xy": [0.0, 0.0], "yaw": 0.0},
        "goal": {"xy": [0.0, 1.25], "yaw": 3.14159},
    },
}

_CHILD = r"""
import json, sys, time, warnings
warnings.simplefilter("ignore")
import robots
import planner.footsteps.plan as P
import planner.footsteps.route as R
from planner.scenario import Scenario
doc, mode = json.loads(sys.argv[1]), sys.argv[2]
sc = Scenario.model_validate(doc)
robot = robots.load(sc.robot)
if mode == "route":
    t0 = time.perf_counter()
    walk, _, _ = P._prepare(sc, robot, sc.region_objects(), None, True, P._noop)
    first = walk.route.build_time_s if walk.route else None
    t1 = time.perf_counter()
    walk2, _, _ = P._prepare(sc, robot, sc.region_objects(), None, True, P._noop)
    r = walk2.route
    print(json.dumps({"first": first, "again": r.build_time_s if r else None,
                      "nodes": int(r.space.free.size) if r else None,
                      "res": r.space.resolution if r else None,
                      "length": r.length_m if r else None, "cycles": r.cycles if r else None,
                      "straight": r.straight() if r else None,
                      "horizon": walk.N_total}))
else:
    if mode == "straight":
        R.plan_route = lambda *a, **k: R.NoRoute("off (benchmark)", None)
        P.plan_route = R.plan_route
    t0 = time.perf_counter()
    res = P.plan_footsteps(sc, robot, sc.region_objects())
    print(json.dumps({"total": time.perf_counter() - t0, "steps": len(res.footsteps),
                      "goal": res.extras["goal_distance_m"], "status": res.status,
                      "first": res.extras.get("first_solution_s")}))
"""


def _child(doc: dict, mode: str) -> dict:
    out = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(doc), mode],
                         capture_output=True, text=True, check=True)  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def run() -> str:
    rows = []
    docs = {name: scenarios.load(name) for name in scenarios.names()}
    docs.update(DETOURS)
    for name, doc in docs.items():
        r = _child(doc, "route")
        if r["first"] is None:
            rows.append(f"| {name} | no route | | | | | | |")
            continue
        rows.append(
            f"| {name} | {r['first']:.3f} | {r['again']:.3f} | {r['nodes'] / 1e3:.0f}k "
            f"| {r['res'] * 100:.1f} | {r['length']:.2f} | {r['cycles']:.1f} "
            f"| {'yes' if r['straight'] else 'no'} |"
        )
    head = (
        "## The trunk's route (issue 11, automatic horizon)\n\n"
        "*first*: the route's build time on a terrain seen for the first time (free-space "
        "layers: Minkowski sums per yaw and leg); *replan*: the same walk again (layers "
        "cached; lattice and Dijkstra only); *nodes*: lattice size (x, y, yaw); *cycles*: "
        "the route's cost, the automatic horizon's basis; *in sight*: the goal is visible "
        "from the start, so every chunk aims at the goal as before the route.\n\n"
        "| scenario | first [s] | replan [s] | nodes | cell [cm] | length [m] | cycles "
        "| in sight |\n|---|---:|---:|---:|---:|---:|---:|---|\n"
    )
    walks = []
    for name, doc in DETOURS.items():
        for mode in ("route", "straight"):
            w = _child(doc, "plan" if mode == "route" else "straight")
            label = "route (shipped)" if mode == "route" else "straight at the goal (before)"
            first = "—" if w["first"] is None else f"{w['first']:.2f}"
            walks.append(
                f"| {name} | {label} | {first} | {w['total']:.1f} | {w['steps']} "
                f"| {w['goal']:.3f} | {w['status']} |"
            )
    tail = (
        "\n\nWhole stage 1 on the walks the straight line does not serve, as a user would "
        "write them (no `max_footsteps`, no solver settings), with the route and with every "
        "chunk aimed straight at the goal; *goal*: the final stance's largest foot distance "
        "from the goal stance.\n\n"
        "| scenario | chunks aim | first plan [s] | stage 1 [s] | steps | goal [m] | status "
        "|\n|---|---|---:|---:|---:|---:|---|\n"
    )
    return head + "\n".join(rows) + tail + "\n".join(walks)
