"""Built-in scenarios planned once per test run and shared by every module that needs one.

Several modules test the same built-in plan from different sides (its motion's torque limits,
its swings, its MuJoCo walk, its footstep fingerprint), and stage 1 + stage 2 of one built-in
takes 5-30 s on the 2-core CI machine. :func:`builtin_plan` plans each built-in once per run:
the first caller (on either xdist worker) plans it under a file lock and stores it in the
run's temporary folder, which tests/conftest.py sets (:data:`FOLDER`, shared by the run's
workers, removed with pytest's old temporary folders); later callers load it. Each caller gets
its own copy. The plan is ``planner.pipeline.plan`` of the built-in document as it is, so a
shared plan is the plan each test computed for itself before (the pipeline is deterministic:
the committed fingerprints, tests/golden/fingerprints/, hold it to that).
"""

from __future__ import annotations

import pickle
import tempfile
from pathlib import Path

from filelock import FileLock

from planner.plan import Plan
from planner.scenario import Scenario
from terrains import scenarios

#: where the run's plans are stored (tests/conftest.py points it at the run's temporary folder)
FOLDER: Path | None = None
_memo: dict[str, Plan] = {}


def _folder() -> Path:
    global FOLDER
    if FOLDER is None:  # outside pytest
        FOLDER = Path(tempfile.mkdtemp(prefix="legstudio-test-plans-"))
    FOLDER.mkdir(parents=True, exist_ok=True)
    return FOLDER


def builtin_plan(name: str) -> Plan:
    """Stage 1 + stage 2 of the built-in scenario ``name`` (planned once per test run)."""
    if name not in _memo:
        _memo[name] = _load_or_plan(name)
    return _memo[name].model_copy(deep=True)


def _load_or_plan(name: str) -> Plan:
    from planner.pipeline import plan

    path = _folder() / f"{name}.pickle"
    with FileLock(str(path) + ".lock"):
        if path.exists():
            p = pickle.loads(path.read_bytes())
        else:
            p = plan(Scenario.model_validate(scenarios.load(name)))
            tmp = path.with_suffix(".tmp")
            tmp.write_bytes(pickle.dumps(p))
            tmp.replace(path)
    return p
