"""The panel's texts about a plan: its status line, goal error, and advice when it fails (pure)."""

from __future__ import annotations


def goal_note(goal_error_m: float | None) -> str:
    """'final stance 9 cm from the goal' (mm under a centimetre); '' when not measured."""
    if goal_error_m is None:
        return ""
    e = float(goal_error_m)
    dist = f"{e * 100:.0f} cm" if e >= 0.01 else f"{e * 1000:.0f} mm"
    return f"final stance {dist} from the goal"


def plan_status(plan: dict, duration: float, *, stale: bool = False, interim: bool = False) -> str:
    """The panel's status of a shown plan (markdown): its status, steps and goal error on the
    first line (e.g. 'feasible, 84 steps in 21.0 s — final stance 9 cm from the goal'), its
    message on the next, then the solver's times."""
    st = plan["stats"]
    n = sum(1 for f in plan["footsteps"] if f["phase"] > 0)
    goal = goal_note(st.get("goal_error_m"))
    goal = f" — {goal}" if goal else ""
    if interim:
        head = (
            f"**first plan** ({st.get('first_solution_s') or 0.0:.2f} s), {n} steps{goal}; "
            "the MIQPs are improving it …"
        )
    else:
        head = f"**{plan['status']}**, {n} steps in {duration:.1f} s{goal}"
    lines = [head]
    if plan.get("message"):
        msg = plan["message"]
        lines.append(f"*{msg[:300] + (' …' if len(msg) > 300 else '')}*")
    if not interim:
        gap = f", gap {st['gap']:.1%}" if st.get("gap") is not None else ""
        margin = ""
        if plan.get("motion"):
            margin = f", min CWC margin {min(plan['motion']['cwc_margin']):.3g}"
        lines.append(
            f"{st.get('solver', '')}: footsteps {st['footstep_solve_s']:.2f} s{gap}, "
            f"motion {st['motion_solve_s']:.2f} s{margin}"
            + (" — *scenario edited since; press Plan*" if stale else "")
        )
    return "  \n".join(lines)


def _advice(plan: dict) -> str:
    """What to change when a plan is infeasible or failed, from its message."""
    msg = plan.get("message", "") or plan["status"]
    tips = []
    low = msg.lower()
    if "reach" in low or "region" in low:
        tips.append("add or enlarge regions where the robot must step, or move the goal closer")
    if "footstep" in low or "horizon" in low:
        tips.append("raise Max footsteps (Robot & settings)")
    if "time" in low and "limit" in low:
        tips.append("raise the solver time limit or lower Max footsteps")
    if "friction" in low or "margin" in low or "cwc" in low:
        tips.append("raise the friction mu or make the terrain less steep")
    if not tips:
        tips.append(
            "check the goal is reachable over the regions; raise Max footsteps or the time limit"
        )
    return f"{msg}. Try: " + "; ".join(tips) + "."
