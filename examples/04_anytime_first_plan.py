"""Plan anytime: a complete footstep plan first, then the exact MIQPs improving it.

The default stage-1 strategy (``solver.strategy: "anytime"``, docs/footsteps.md) plans the
whole walk from first answers (integers chosen without branching, one QP per chunk) and hands
that plan to ``on_first`` while the exact MIQPs run; the returned plan is the exact one, with
every plan found in ``stats.incumbents``. This is what the studio draws first and what
``GET /jobs/{id}?include=interim`` shows as ``interim``.

    python examples/04_anytime_first_plan.py                   # flat-littledog
    python examples/04_anytime_first_plan.py stepping_stones-littledog
"""

from __future__ import annotations

import argparse
import sys

from app.io import load_scenario
from planner.pipeline import plan


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "scenario", nargs="?", default="flat-littledog", help="a scenario file or a built-in name"
    )
    args = ap.parse_args(argv)
    scenario = load_scenario(args.scenario)

    def first(p) -> None:  # runs while the exact MIQPs have not started yet
        st = p.stats
        n = sum(1 for f in p.footsteps if f.phase > 0)
        print(f"first plan after {st.first_solution_s:.2f} s: {n} steps, objective "
              f"{st.objective:.6g}, {st.goal_error_m:.3f} m from the goal")  # fmt: skip

    result = plan(scenario, motion=False, on_first=first)
    st = result.stats
    n = sum(1 for f in result.footsteps if f.phase > 0)
    print(f"final plan after {st.footstep_solve_s:.2f} s: {result.status}, {n} steps, "
          f"{st.goal_error_m:.3f} m from the goal, gap {st.gap}")  # fmt: skip
    for i in st.incumbents:
        gap = "none (not proven)" if i["gap"] is None else f"{i['gap']:.1e}"
        print(f"  incumbent at {i['t']:.2f} s: objective {i['objective']:.6g}, gap {gap}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
