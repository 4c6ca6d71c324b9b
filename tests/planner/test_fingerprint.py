"""Fingerprints (planner/fingerprint.py): known answers for the comparison, one committed
fingerprint per built-in scenario, and the built-ins the physics tests do not plan compared
with theirs here (the physics tests compare the ones they plan, tests/sim/)."""

from __future__ import annotations

import copy
import os

import pytest

from planner.fingerprint import FINGERPRINT_FORMAT, first_difference
from planner.footsteps import FootstepParams
from planner.scenario import Scenario
from terrains import scenarios
from tests.planner.fingerprints import assert_matches_golden, golden_path

#: built-ins planned (and compared, before any physics, so no xfail of a walk can hide a
#: mismatch) by tests/sim/test_sim_scenarios.py, through the run's shared plans
#: (tests/builtin_plans.py)
PLANNED_BY_SIM = {
    "flat-littledog", "flat-go2", "flat-hexapod", "rough-littledog",
    "stepping_stones-littledog", "tilted_blocks-littledog", "tilted_blocks-go2",
    "stepping_stones-go2",
}  # fmt: skip


def _doc(rows):
    return {"format": FINGERPRINT_FORMAT, "scenario": "s", "robot": "r", "status": "optimal",
            "stopped_by": None, "footsteps": rows}  # fmt: skip


def test_first_difference_known_answers():
    a = _doc([["LF", 0, 0, 1000, 2000, 0, 0], ["RF", 1, 1, 1500, -2000, 0, 5]])
    assert first_difference(a, copy.deepcopy(a)) is None
    b = copy.deepcopy(a)
    b["footsteps"][1][4] += 2  # 0.2 mm: within tolerance
    assert first_difference(a, b) is None
    b["footsteps"][1][4] += 1  # 0.3 mm: a change
    assert "step 1 differs in foothold/yaw" in first_difference(a, b)
    c = copy.deepcopy(a)
    c["footsteps"][1][1] = 2  # another region
    assert "step 1 differs in leg/region/phase" in first_difference(a, c)
    d = copy.deepcopy(a)
    d["footsteps"].append(["LH", 0, 2, 0, 0, 0, 0])
    assert "2 footsteps expected, 3 planned" in first_difference(a, d)
    e = copy.deepcopy(a)
    e["status"] = "feasible"
    assert first_difference(a, e).startswith("s: status")


def test_every_builtin_has_a_fingerprint():
    missing = [n for n in scenarios.names() if not golden_path(n).exists()]
    assert not missing, f"no committed fingerprint for {missing} (run make fingerprints)"


#: built-ins whose stage 1 alone takes 5-8 min on the 2-core machine (measured 2026-12-17:
#: 310-450 s each): compared only with ``LEGSTUDIO_FINGERPRINTS=all`` (docs/reproducibility.md),
#: so the suite stays within its ~15 min; stage 1's speed (issue 11) will bring them back
HEAVY = {
    "gaps-hexapod", "rough-hexapod", "stairs-hexapod", "stepping_stones-hexapod",
    "tilted_blocks-hexapod",
}  # fmt: skip
OTHERS = sorted(set(scenarios.names()) - PLANNED_BY_SIM)
#: built-ins whose plan is known to end short of the goal: the hexapod stalls at a gap of the
#: gaps scene whatever its horizon (docs/design-notes.md, "built-ins at the goal")
SHORT_OF_GOAL = {"gaps-hexapod"}
ALL = os.environ.get("LEGSTUDIO_FINGERPRINTS", "") == "all"


@pytest.mark.slow
@pytest.mark.parametrize("name", OTHERS)
def test_builtin_plan_matches_its_fingerprint(name):
    from planner.pipeline import plan

    if name in HEAVY and not ALL:
        pytest.skip(f"{name}: stage 1 takes minutes; LEGSTUDIO_FINGERPRINTS=all compares it")
    p = plan(Scenario.model_validate(scenarios.load(name)), motion=False)
    assert_matches_golden(p, name, skip=True)
    # the built-in does what its description says: its walk ends at the goal (9 of them ended
    # up to 1.7 m short on fixed step budgets before 2026-12-18; docs/design-notes.md)
    if name not in SHORT_OF_GOAL:
        assert p.stats.goal_error_m is not None
        assert p.stats.goal_error_m <= FootstepParams().goal_tolerance, p.message
