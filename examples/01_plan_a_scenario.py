"""Plan a scenario: footsteps, gait and CoM motion from a scenario file, saved as a plan.

The planner is pure: a :class:`planner.scenario.Scenario` goes in, a
:class:`planner.plan.Plan` document comes out (``legstudio.plan/1``, see docs/contract.md).
This is what ``legstudio plan SCENARIO.json -o PLAN.json`` does.

    python examples/01_plan_a_scenario.py                      # flat-littledog
    python examples/01_plan_a_scenario.py turn_90-hexapod -o turn.plan.json
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from app.io import load_scenario, save_document
from planner.pipeline import plan


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "scenario", nargs="?", default="flat-littledog", help="a scenario file or a built-in name"
    )
    ap.add_argument("-o", "--output", default="plan.json", help="plan file to write")
    args = ap.parse_args(argv)

    scenario = load_scenario(args.scenario)  # validated: bad input names the field
    horizon = scenario.max_footsteps or "an automatic number of"  # null: sized by the planner
    print(
        f"{scenario.name}: {scenario.robot}, {len(scenario.regions)} regions, "
        f"up to {horizon} footsteps"
    )

    result = plan(scenario, progress=lambda f, msg: print(f"  [{f:4.0%}] {msg}"))

    steps = [f for f in result.footsteps if f.phase > 0]
    print(
        f"status {result.status}: {len(steps)} steps in {max((f.phase for f in steps), default=0)}"
        f" phases; {result.message}"
    )
    if result.motion is not None:
        margin = min(result.motion.cwc_margin)
        print(
            f"motion: {len(result.motion.t)} knots over {result.motion.t[-1]:.2f} s, "
            f"smallest CWC margin {margin:.3f}"
        )
    out = save_document(Path(args.output), result)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
