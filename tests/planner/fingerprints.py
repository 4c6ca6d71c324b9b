"""Compare a fresh plan of a built-in scenario with its committed fingerprint (issue 17)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from planner.fingerprint import fingerprint, first_difference
from planner.plan import Plan

GOLDEN = Path(__file__).resolve().parent.parent / "golden" / "fingerprints"


def golden_path(name: str) -> Path:
    return GOLDEN / f"{name}.json"


def assert_matches_golden(plan: Plan, name: str, *, skip: bool = False) -> str | None:
    """Fail loudly, naming the scenario and the first differing step, if ``plan`` differs from
    the committed fingerprint of built-in ``name``; skip when either plan was stopped by a
    solver limit (a time-out incumbent depends on the machine's speed, not only on the maths):
    then return why (or, with ``skip``, skip the test saying so). Regenerate with
    ``make fingerprints`` and explain the change in the commit."""
    path = golden_path(name)
    assert path.exists(), f"{name}: no committed fingerprint {path} (run make fingerprints)"
    expected = json.loads(path.read_text())
    actual = fingerprint(plan)
    if expected.get("stopped_by") or actual.get("stopped_by"):
        why = (
            f"{name}: stage 1 stopped by a solver limit ({expected.get('stopped_by')} / "
            f"{actual.get('stopped_by')}), its result depends on the machine's speed"
        )
        if skip:
            pytest.skip(why)
        return why
    diff = first_difference(expected, actual)
    assert diff is None, f"plan differs from its committed fingerprint: {diff}"
    return None
