"""Small stage-1 scenarios with answers known by hand, shared by the footstep tests, and
:func:`solve_chunk`: one MIQP built and solved the way plan_footsteps does a chunk, its
variables open for the per-family tests (binaries included)."""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

import robots
from planner.footsteps import FootstepParams
from planner.footsteps.builder import compiled, set_parameters
from planner.footsteps.plan import edge_margin
from planner.footsteps.scip import precise_params
from planner.footsteps.solver import SolveOutcome, solve_miqp
from planner.footsteps.structure import Structure, build_structure, project_stance
from planner.footsteps.variables import Variables
from planner.scenario import Scenario
from terrains import builders, scenarios


def flat_scenario(robot: str, goal=(0.0, 0.0), yaw=0.0, steps=8, **extra) -> Scenario:
    doc = {
        "robot": robot,
        "regions": builders.flat(),
        "start": {"xy": [0.0, 0.0], "yaw": 0.0},
        "goal": {"xy": list(goal), "yaw": yaw},
        "max_footsteps": steps,
        "solver": {"time_limit_s": 120.0},
    }
    doc.update(extra)
    return Scenario.model_validate(doc)


def builtin(name: str, *, steps: int | None = None, chunk: int | None = None) -> Scenario:
    """A built-in scenario, optionally with a reduced horizon / chunk size for CI."""
    doc = copy.deepcopy(scenarios.load(name))
    if steps is not None:
        doc["max_footsteps"] = steps
    if chunk is not None:
        doc.setdefault("solver", {})["chunk_footsteps"] = chunk
    return Scenario.model_validate(doc)


@dataclass
class Chunk:
    """One solved footstep MIQP: its structure, its variables (read ``.value``) and the
    solver's outcome."""

    st: Structure
    v: Variables
    outcome: SolveOutcome

    def value(self, name: str) -> np.ndarray:
        """A variable's value, binaries rounded to 0/1."""
        x = np.asarray(getattr(self.v, name).value, dtype=float)
        return np.round(x) if name in _BINARIES else x

    def final(self, leg: int) -> np.ndarray:
        """Leg ``leg``'s last foothold (its start foothold if it never steps) [m]."""
        return np.asarray(self.v.F.value)[self.st.final_index(leg)]

    def phases(self) -> list[set[int]]:
        """Per used phase of each cycle (in order), the legs whose executed step it holds."""
        T, t = self.value("T"), self.value("t")
        out = []
        for m in range(self.st.M):
            rows = range(m * self.st.n, min((m + 1) * self.st.n, self.st.N))
            for j in range(self.st.phases):
                legs = {self.st.leg(i) for i in rows if t[i] == 0 and T[i, j] == 1}
                if legs:
                    out.append(legs)
        return out


_BINARIES = {"H", "seg", "seg_cos", "t", "T", "dz_up", "dz_down"}


def regions_scenario(robot: str, regions: list[dict], goal=(0.0, 0.0), yaw=0.0, steps=4,
                     **extra) -> Scenario:  # fmt: skip
    """:func:`flat_scenario` on the given regions (start at the origin, yaw 0)."""
    return flat_scenario(robot, goal=goal, yaw=yaw, steps=steps, regions=regions, **extra)


def first_structure(sc: Scenario, params: FootstepParams | None = None) -> Structure:
    """The structure of ``sc``'s whole horizon as one chunk, the way plan_footsteps builds its
    first chunk: start and goal stances projected on the regions, the regions inset by the
    edge margin."""
    params = params or FootstepParams()
    robot = robots.load(sc.robot)
    regions = sc.region_objects()
    start, sr = project_stance(robot, regions, sc.start.xy, sc.start.yaw, "start")
    goal, gr = project_stance(robot, regions, sc.goal.xy, sc.goal.yaw, "goal")
    margin = params.edge_margin if params.edge_margin is not None else edge_margin(robot)
    inset = [r.inset(margin) for r in regions]
    return build_structure(robot, inset, start, sr, sc.start.yaw, goal, gr, sc.goal.yaw,
                           sc.max_footsteps, params)  # fmt: skip


def solve_chunk(sc: Scenario, params: FootstepParams | None = None) -> Chunk:
    """The MIQP of ``sc``'s whole horizon as one chunk, the way plan_footsteps builds its
    first exact chunk (start and goal stances projected on the regions, the regions inset by
    the edge margin, the builder's compiled problem with its Parameters set), solved by the
    scenario's solver (SCIP's default separation, no polish: the families' own optimum).
    Fails the test unless the solver proves an optimum."""
    st = first_structure(sc, params)
    c = compiled(st, sc.costs)
    set_parameters(c, st, sc.costs)
    # SCIP's default separation: the tests read the MIQP's own point (scip.precise_params)
    out = solve_miqp(c.problem, sc.solver, scip_params=precise_params())
    assert out.status == "optimal", out.message
    return Chunk(st, c.v, out)
