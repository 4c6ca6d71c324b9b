"""Stage-1 gait phase diagrams (thesis fig. 5.6 and 5.8): which legs swing in each phase.

``.venv/bin/python docs/gait_plots.py`` plans the built-in ``flat-<robot>`` and
``rough-<robot>`` scenarios (the rough one from x = 0.25 m, 64/96 steps, so the plot shows
the blocks) with the stage-1 MIQP and writes ``docs/gait_<flat|rough>_<robot>.png``: one row
per leg, a bar where the leg swings; red bars are swings whose foothold is more than γ_z
above or below the contact centre of the leg's previous stance (what the roughness binaries
δ_z mark); the top panel is the number of swing legs per phase.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import robots  # noqa: E402
from planner.footsteps import plan_footsteps  # noqa: E402
from planner.scenario import Scenario  # noqa: E402
from terrains import scenarios  # noqa: E402

CASES = {
    "flat": dict(start=None, steps=None),
    "rough": dict(start=[0.25, 0.0], steps={"littledog": 64, "hexapod": 96}),
}


def plan_case(scene: str, robot_id: str):
    doc = scenarios.load(f"{scene}-{robot_id}")
    case = CASES[scene]
    if case["start"] is not None:
        doc["start"] = {"xy": case["start"], "yaw": 0.0}
    if case["steps"] is not None:
        doc["max_footsteps"] = case["steps"][robot_id]
    doc["solver"]["time_limit_s"] = 300.0
    sc = Scenario.model_validate(doc)
    robot = robots.load(robot_id)
    res = plan_footsteps(sc, robot, sc.region_objects(), allow_partial=True)
    return sc, robot, res


def draw(sc, robot, res, path: Path) -> None:
    n = robot.n_legs
    names = list(robot.leg_names)
    gamma = sc.costs.roughness_threshold
    # plan order: leg k's j-th step is step k + j n; Δz against the contact centre of the
    # stance before the leg's previous step (thesis §4.2.1, what δ_z measures)
    per_leg: list[list] = [[] for _ in range(n)]
    for f in res.footsteps[n:]:
        per_leg[names.index(f.leg)].append(f)
    J = max((len(p) for p in per_leg), default=0)
    F = np.zeros((n + n * J, 3))
    for k in range(n):
        last = res.footsteps[k].position
        F[k] = last
        for j in range(J):
            if j < len(per_leg[k]):
                last = per_leg[k][j].position
            F[n + k + j * n] = last
    C = np.array([F[i : i + n].mean(axis=0) for i in range(n * J + 1)])
    swings = []  # (phase, leg index, rough?)
    for k in range(n):
        for j, f in enumerate(per_leg[k]):
            i = k + j * n
            swings.append((f.phase, k, abs(F[n + i, 2] - C[max(i - n, 0), 2]) > gamma))
    K = max((p for p, _, _ in swings), default=0)
    fig, (ax0, ax1) = plt.subplots(
        2, 1, figsize=(max(6.0, 0.28 * K + 2), 4.2), sharex=True,
        gridspec_kw={"height_ratios": [1, 2]},
    )  # fmt: skip
    count = np.zeros(K + 1)
    for p, k, rough in swings:
        count[p] += 1
        ax1.barh(k, 0.8, left=p - 0.4, height=0.7, color="tab:red" if rough else "tab:green")
    ax0.step(np.arange(1, K + 1), count[1:], where="mid", color="k")
    ax0.set_ylabel("swing legs")
    ax0.set_ylim(0, n - 1)
    ax0.set_title(
        f"{sc.name}: {len(swings)} steps, {K} phases, {res.status} "
        f"({res.solve_time_s:.1f} s, {res.extras['chunks']} chunks)",
        fontsize=9,
    )
    ax1.set_yticks(range(n))
    ax1.set_yticklabels(names)
    ax1.invert_yaxis()
    ax1.set_xlabel("gait phase (green: swing; red: swing with |Δz| > γ_z vs the stance's centre)")
    ax1.set_xlim(0.5, K + 0.5)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    for robot_id in ("littledog", "hexapod"):
        for scene in ("flat", "rough"):
            sc, robot, res = plan_case(scene, robot_id)
            out = ROOT / "docs" / f"gait_{scene}_{robot_id}.png"
            draw(sc, robot, res, out)
            print(out, res.status, res.message)


if __name__ == "__main__":
    main()
