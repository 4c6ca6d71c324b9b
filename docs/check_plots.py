"""Plots of a check's recording: the simulated robot against the planned ghost.

``.venv/bin/python docs/check_plots.py`` writes ``docs/check_*.png``: a template crawl
(planner/templates.py, stage 2 over known footsteps) on flat ground, and the planner's plans
(``planner.pipeline.plan``) of built-in scenarios: rough μ = 0.5 with the CWC and the ZMP
motions over the same stage-1 footsteps, flat ground, the stepping stones.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from sim.document import CheckResult  # noqa: E402

DOCS = ROOT / "docs"


def _roll_pitch(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    w, x, y, z = q.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1, 1))
    return roll, pitch


def plot_check(result: CheckResult, path: str | Path, title: str = "") -> Path:
    """Trunk height and attitude, trunk x-y error, two feet's height and every foot's
    horizontal error against the plan, over the plan's time; contacts shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rec = result.recording
    if rec is None:
        raise ValueError("the check has no recording")
    t = np.asarray(rec.t)
    base, ghost = np.asarray(rec.base_position), np.asarray(rec.planned_base_position)
    feet, pfeet = np.asarray(rec.feet), np.asarray(rec.planned_feet)
    contact = np.asarray(rec.contacts)
    roll, pitch = _roll_pitch(np.asarray(rec.base_quaternion))
    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    verdict = "ok" if result.ok else "FAILED"
    ax[0].set_title(
        (title + "\n" if title else "")
        + f"{result.robot} ({result.motion}): {verdict}"
        + (f" -- {result.reason[:90]}" if result.reason else ""),
        fontsize=9,
    )
    ax[0].plot(t, base[:, 2], label="trunk z (sim)")
    ax[0].plot(t, ghost[:, 2], "--", label="trunk z (plan)")
    ax[0].set_ylabel("height [m]")
    a2 = ax[0].twinx()
    a2.plot(t, np.degrees(roll), ":", color="tab:red", label="roll")
    a2.plot(t, np.degrees(pitch), ":", color="tab:green", label="pitch")
    a2.set_ylabel("attitude [deg]")
    ax[0].legend(loc="upper left", fontsize=7)
    a2.legend(loc="upper right", fontsize=7)
    ax[1].plot(t, base[:, 0] - ghost[:, 0], label="trunk x - plan")
    ax[1].plot(t, base[:, 1] - ghost[:, 1], label="trunk y - plan")
    ax[1].set_ylabel("[m]")
    ax[1].legend(fontsize=7)
    for l in range(min(2, feet.shape[1])):
        (line,) = ax[2].plot(t, feet[:, l, 2], label=f"{rec.legs[l]} foot z (sim)")
        ax[2].plot(t, pfeet[:, l, 2], "--", color=line.get_color(), label=f"{rec.legs[l]} plan")
    ax[2].set_ylabel("foot centre z [m]")
    ax[2].legend(fontsize=7, ncol=2)
    for l in range(feet.shape[1]):
        err = np.linalg.norm(feet[:, l, :2] - pfeet[:, l, :2], axis=1)
        ax[3].plot(t, err, label=rec.legs[l])
    ax[3].axhline(result.settings.foothold_tolerance_m, color="k", lw=0.5, ls="--")
    ax[3].set_ylabel("foot x-y error [m]")
    ax[3].set_xlabel("plan time [s]")
    ax[3].legend(fontsize=7, ncol=3)
    lost = ~contact.all(axis=1)
    for a in ax:
        a.fill_between(t, 0, 1, where=lost, transform=a.get_xaxis_transform(), color="0.9")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def template_plan(robot_id: str, kind: str, cycles: int):
    """A plan of stage 2 and the ZMP baseline over a template walk (planner/templates.py),
    its goal the walk's final stance (so a perfect tracker reaches it)."""
    import robots
    from planner.motion import plan_motion
    from planner.motion.zmp import plan_zmp
    from planner.plan import Plan
    from planner.templates import case

    robot = robots.load(robot_id)
    sc, regions, steps = case(robot, kind, cycles=cycles)
    motion = plan_motion(sc, robot, regions, steps)
    if motion.motion is None:
        raise RuntimeError(f"stage 2 on the template {kind}: {motion.message}")
    zmp = plan_zmp(sc, robot, regions, steps)
    last = {f.leg: f.position for f in steps}
    end = np.mean([last[leg] for leg in robot.leg_names], axis=0)[:2]
    goal = end - robot.nominal_stance_W((0.0, 0.0), 0.0)[:, :2].mean(axis=0)
    sc = sc.model_copy(update={"goal": sc.goal.model_copy(update={"xy": goal.tolist()})})
    return Plan(status="feasible", message=f"template {kind}", robot=robot.id,
                legs=list(robot.leg_names), scenario=sc, footsteps=steps, motion=motion.motion,
                zmp=zmp.zmp)  # fmt: skip


def main() -> None:
    from planner.pipeline import plan
    from planner.scenario import Scenario
    from sim.check import check_plan
    from terrains import scenarios

    DOCS.mkdir(exist_ok=True)
    crawl = template_plan("littledog", "crawl", cycles=2)
    print(plot_check(check_plan(crawl), DOCS / "check_crawl_littledog.png",
                     "template crawl, flat ground, CWC motion"))  # fmt: skip
    rough = plan(Scenario.model_validate(scenarios.load("rough-littledog")))
    if rough.motion is not None and rough.zmp is not None:
        for mot in ("cwc", "zmp"):
            print(plot_check(check_plan(rough, motion=mot),
                             DOCS / f"check_rough_{mot}_littledog.png",
                             f"rough mu=0.5, stage 1 footsteps, {mot.upper()} motion"))  # fmt: skip
    trot = plan(Scenario.model_validate(scenarios.load("flat-littledog")))
    if trot.motion is not None:
        print(plot_check(check_plan(trot), DOCS / "check_planned_flat_littledog.png",
                         "stage 1 + stage 2 plan, flat ground"))  # fmt: skip
    # the thesis' contrast in physics: the same stage-1 footsteps, CWC against ZMP motion
    stones = plan(Scenario.model_validate(scenarios.load("stepping_stones-littledog")))
    if stones.motion is not None:
        for mot in ("cwc", "zmp"):
            print(plot_check(check_plan(stones, motion=mot),
                             DOCS / f"check_planned_stones_{mot}_littledog.png",
                             f"stepping stones, stage 1 + {mot.upper()} motion"))  # fmt: skip
    go2 = plan(Scenario.model_validate(scenarios.load("stepping_stones-go2")))
    if go2.motion is not None:
        print(plot_check(check_plan(go2), DOCS / "check_planned_stones_cwc_go2.png",
                         "go2 stepping stones, stage 1 + CWC motion"))  # fmt: skip


if __name__ == "__main__":
    main()
