"""Stage-2 comparison plots (thesis fig. 5.7, 5.9, 5.10): CWC plan against the ZMP baseline.

``.venv/bin/python docs/motion_plots.py [--no-stage1]`` writes ``docs/motion_<case>.png``:
CWC margin per knot of both plans, |k_G|_1 of the CWC plan with its robust bound, the CoM
paths seen from above with the footholds, and the CoM heights.

Cases: ``flat_littledog`` and ``rough_littledog`` are the built-in ``flat-littledog`` and
``rough-littledog`` scenarios through the whole pipeline (stage-1 MIQP footsteps and gait,
~5-40 s of SCIP each) unless ``--no-stage1`` (then hand-made schedules);
``rough_littledog_handmade`` and ``rough_hexapod`` are the hand-made μ = 0.5 blocks with the
transition gait / tripod gait (planner/templates.py); ``flat_hexapod`` a hand-made
flat crawl.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import robots  # noqa: E402
from planner.motion import plan_motion  # noqa: E402
from planner.motion.zmp import plan_zmp  # noqa: E402
from planner.templates import case  # noqa: E402


def _stage1(name: str):
    import terrains.scenarios as S
    from planner.pipeline import plan
    from planner.scenario import Scenario

    sc = Scenario.model_validate(S.load(name))
    p = plan(sc)
    if p.motion is None or p.zmp is None:
        raise RuntimeError(f"pipeline gave no motion: {p.status} {p.message}")
    return f"{name} (stage-1 plan: {p.status}), μ = {sc.friction:g}", p.footsteps, p.motion, p.zmp


def _handmade(rid: str, kind: str, cycles: int):
    robot = robots.load(rid)
    sc, regions, fs = case(robot, kind, cycles=cycles)
    m = plan_motion(sc, robot, regions, fs)
    if m.motion is None:
        raise RuntimeError(m.message)
    z = plan_zmp(sc, robot, regions, fs)
    if z.zmp is None:
        raise RuntimeError(z.message)
    mu = sc.region_objects()[0].mu
    return f"{rid}, hand-made {kind}, μ = {mu:g}", fs, m.motion, z.zmp


def plot(title: str, footsteps, motion, zmp, out: Path) -> None:
    t = np.array(motion.t)
    cm, zm = np.array(motion.cwc_margin), np.array(zmp.cwc_margin)
    kG = np.abs(np.array(motion.angular_momentum)).sum(axis=1)
    s = np.array(motion.angular_momentum_bound)
    rc, rz = np.array(motion.com), np.array(zmp.com)
    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    a = ax[0, 0]
    a.plot(t, cm, "b.-", label="CWC plan")
    a.plot(t, zm, "r.-", label="ZMP plan")
    a.axhline(0, color="k", lw=0.8)
    neg = zm < 0
    if neg.any():
        a.plot(t[neg], zm[neg], "rx", ms=8, label=f"ZMP < 0 ({neg.sum()} knots)")
    a.set(xlabel="t [s]", ylabel="CWC margin ε [N, N m]", title="CWC margin (eq. 2.10)")
    a.legend()
    a = ax[0, 1]
    a.plot(t, kG, "b.-", label="|k_G|_1 (CWC plan)")
    a.plot(t, s, "c--", label="robust bound s")
    a.set(xlabel="t [s]", ylabel="[N m s]", title="centroidal angular momentum")
    a.legend()
    a = ax[1, 0]
    F = np.array([f.position for f in footsteps])
    a.plot(F[:, 0], F[:, 1], "ko", ms=4, mfc="none", label="footholds")
    a.plot(rc[:, 0], rc[:, 1], "b-", label="CoM, CWC plan")
    a.plot(rz[:, 0], rz[:, 1], "r-", label="CoM, ZMP plan")
    zp = np.array(zmp.zmp)
    a.plot(zp[:, 0], zp[:, 1], "r:", lw=0.8, label="ZMP")
    a.set(xlabel="x [m]", ylabel="y [m]", title="CoM paths (top view)", aspect="equal")
    a.legend(fontsize=8)
    a = ax[1, 1]
    a.plot(t, rc[:, 2], "b-", label="CWC plan")
    a.plot(t, rz[:, 2], "r-", label="ZMP plan")
    a.set(xlabel="t [s]", ylabel="CoM z [m]", title="CoM height")
    a.legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-stage1", action="store_true", help="hand-made schedules instead")
    args = ap.parse_args()
    docs = ROOT / "docs"
    hand = args.no_stage1
    cases = {
        "flat_littledog": (lambda: _handmade("littledog", "trot", 4))
        if hand
        else (lambda: _stage1("flat-littledog")),
        "rough_littledog": (lambda: _handmade("littledog", "rough", 6))
        if hand
        else (lambda: _stage1("rough-littledog")),
        "rough_littledog_handmade": lambda: _handmade("littledog", "rough", 6),
        "flat_hexapod": lambda: _handmade("hexapod", "crawl", 2),
        "rough_hexapod": lambda: _handmade("hexapod", "rough", 6),
    }
    for name, make in cases.items():
        title, fs, m, z = make()
        out = docs / f"motion_{name}.png"
        plot(title, fs, m, z, out)
        print(
            f"wrote {out.relative_to(ROOT)}: CWC min {min(m.cwc_margin):.3f}, "
            f"ZMP min {min(z.cwc_margin):.3f}"
        )


if __name__ == "__main__":
    main()
