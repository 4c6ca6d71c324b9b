"""The sweep document (``legstudio.sweep/1``) and the cases it expands to.

A sweep plans and MuJoCo-checks many scenarios: terrains drawn from the families of
:mod:`app.sweep.families` (``families``) and/or scenario files and built-in scenarios repeated
with perturbations (``scenarios``), for each robot of ``robots`` (a scenario entry keeps its
own robot), each plan checked once per motion of ``motions``. Every random draw comes from
``seed`` and the case's position in the document, so the same document gives the same cases
on any engine and in any order.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationInfo,
    field_validator,
    model_validator,
)

import robots
from app.sweep.families import FAMILIES, default_params, scenario_for
from planner.errors import ScenarioError
from sim.document import CheckSettings
from terrains import scenarios as builtin

SWEEP_FORMAT = "legstudio.sweep/1"
MAX_CASES = 1_000_000

Number = Annotated[float, Field(allow_inf_nan=False)]
Range = Annotated[list[Number], Field(min_length=2, max_length=2)]
Value = Number | Range  # a fixed number, or [lo, hi] drawn uniformly per case


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


def _check_range(v: Value, lo: float, hi: float, what: str) -> Value:
    vals = v if isinstance(v, list) else [v]
    for x in vals:
        if not lo <= x <= hi:
            raise ValueError(f"{what} must be in [{lo:g}, {hi:g}], got {x:g}")
    if isinstance(v, list) and v[0] > v[1]:
        raise ValueError(f"{what}: a range [lo, hi] needs lo <= hi, got {v}")
    return v


class Perturbation(_Strict):
    """Perturbations of every case: a pushed start and a scaled friction."""

    # initial trunk speed of the check [m/s] in a direction drawn per case (0: unpushed)
    push: Value = 0.0
    # every region's μ (and the scenario's friction) times this
    mu_scale: Value = 1.0

    @field_validator("push")
    @classmethod
    def _push(cls, v: Value) -> Value:
        return _check_range(v, 0.0, 1.0, "push [m/s]")

    @field_validator("mu_scale")
    @classmethod
    def _mu(cls, v: Value) -> Value:
        return _check_range(v, 0.05, 10.0, "mu_scale")


class FamilySpec(Perturbation):
    """``count`` terrains of one family, each parameter a number or a range ``[lo, hi]``."""

    family: Literal[
        "flat", "stepping_stones", "gaps", "rough", "stairs", "tilted_blocks", "detour", "plates",
        "zigzag", "turn",
    ]  # fmt: skip
    count: Annotated[int, Field(ge=1, le=MAX_CASES)] = 1
    params: dict[str, Value] = {}

    @field_validator("params")
    @classmethod
    def _params(cls, v: dict[str, Value], info: ValidationInfo) -> dict[str, Value]:
        family = info.data.get("family")
        if family is None:
            return v  # the family's own error is reported
        fam = FAMILIES[family]
        for name, value in v.items():
            if name not in fam.params:
                raise ValueError(
                    f"{name!r} is not a parameter of {family}; "
                    f"its parameters are {', '.join(fam.params)}"
                )
            p = fam.params[name]
            _check_range(value, p.lo, p.hi, name)
        return v


class ScenarioEntry(Perturbation):
    """A scenario file (relative to the sweep file) or a built-in scenario, run ``count``
    times with the perturbations drawn per repetition; it keeps its own robot."""

    scenario: Annotated[str, Field(min_length=1, max_length=1000)]
    count: Annotated[int, Field(ge=1, le=MAX_CASES)] = 1


class CheckSpec(_Strict):
    """The MuJoCo check of every plan."""

    # besides the one check per motion, this many pushed starts (sim.check.check_robustness;
    # issue 14 measures every case on 4); 0 for fast sweeps
    trials: Annotated[int, Field(ge=0, le=100)] = 4
    push_velocity: Annotated[float, Field(ge=0, le=1.0)] = 0.05  # of those trials [m/s]
    settings: CheckSettings = CheckSettings()


class Limits(_Strict):
    """Time limits."""

    # stage 1's wall time per plan (the scenario's solver.time_limit_s); null: the scene's
    plan_time_s: Annotated[float, Field(gt=0, le=3600)] | None = None
    # wall time of one (case, robot) in its worker: plan and every check; beyond it the
    # worker is stopped and the case recorded as "timeout"
    case_time_s: Annotated[float, Field(gt=0, le=86400)] = 900.0


class Sweep(_Strict):
    """A sweep document (``legstudio.sweep/1``)."""

    format: Literal["legstudio.sweep/1"] = SWEEP_FORMAT
    name: Annotated[str, Field(min_length=1, max_length=200)] = "sweep"
    description: Annotated[str, Field(max_length=4000)] = ""
    seed: Annotated[int, Field(ge=0, le=2**32 - 1)] = 0
    robots: Annotated[list[str], Field(min_length=1)] = ["littledog"]
    families: list[FamilySpec] = []
    scenarios: list[ScenarioEntry] = []
    motions: Annotated[list[Literal["cwc", "zmp"]], Field(min_length=1)] = ["cwc", "zmp"]
    check: CheckSpec = CheckSpec()
    limits: Limits = Limits()
    # stage 1's horizon of every case; null or "auto": the planner's automatic horizon (sized
    # from the trunk's route, as the families' scenes have); a number sets it
    max_footsteps: Annotated[int, Field(ge=1, le=240)] | Literal["auto"] | None = None

    @field_validator("robots")
    @classmethod
    def _robots(cls, v: list[str]) -> list[str]:
        for i, r in enumerate(v):
            if r not in robots.available():
                raise ValueError(
                    f"robots[{i}]: unknown robot {r!r}; built-in robots are "
                    f"{', '.join(robots.available())}"
                )
        if len(set(v)) != len(v):
            raise ValueError("a robot is listed twice")
        return v

    @field_validator("motions")
    @classmethod
    def _motions(cls, v: list[str]) -> list[str]:
        if len(set(v)) != len(v):
            raise ValueError("a motion is listed twice")
        return v

    @model_validator(mode="after")
    def _something(self) -> Sweep:
        if not self.families and not self.scenarios:
            raise ValueError("a sweep needs at least one entry in families or scenarios")
        n = sum(f.count for f in self.families) * len(self.robots)
        n += sum(s.count for s in self.scenarios)
        if n > MAX_CASES:
            raise ValueError(f"{n} cases; at most {MAX_CASES}")
        return self


# ------------------------------------------------------------------ cases


@dataclass
class Case:
    """One (case, robot): planned once, checked once per motion (picklable: the worker's job).

    ``diagnostic`` is a hidden test hook (never in a document): ``"exit"`` / ``"abort"`` end the
    worker abruptly, ``"sleep"`` outlasts any time limit, ``"abort_once:PATH"`` aborts unless
    PATH exists (and creates it): a worker lost once, then retried.
    """

    id: str  # unique in the sweep: "<case>-<robot>"
    case: str  # the terrain / repetition, shared by the robots of a family case
    source: str  # the family, or the scenario entry's name
    robot: str
    index: int  # the repetition within its entry
    seed: int  # of the case's draws (builder, push direction)
    params: dict[str, float]
    difficulty_name: str
    difficulty: float
    push: float
    mu_scale: float
    scenario: dict
    motions: list[str]
    check: dict
    time_limit_s: float
    diagnostic: str | None = field(default=None, compare=False)
    #: a plan document to check instead of planning (``legstudio sweep --plans-from``); used
    #: only when its scenario is the case's
    plan_from: str | None = field(default=None, compare=False)


def _draw(v: Value, rng: np.random.Generator) -> float:
    """A number as given, or one drawn uniformly from a range (one draw either way, so the
    stream does not depend on which parameters are ranges)."""
    u = float(rng.random())
    if isinstance(v, list):
        return float(v[0] + (v[1] - v[0]) * u)
    return float(v)


def _perturb(doc: dict, mu_scale: float) -> dict:
    if mu_scale != 1.0:
        doc["friction"] = min(10.0, doc.get("friction", 1.0) * mu_scale)
        for r in doc["regions"]:
            if r.get("mu") is not None:
                r["mu"] = min(10.0, r["mu"] * mu_scale)
    return doc


def _apply_limits(doc: dict, spec: Sweep) -> dict:
    if spec.max_footsteps == "auto":
        doc["max_footsteps"] = None
    elif spec.max_footsteps is not None:
        doc["max_footsteps"] = spec.max_footsteps
    if spec.limits.plan_time_s is not None:
        doc.setdefault("solver", {})["time_limit_s"] = spec.limits.plan_time_s
    return doc


def _load_entry(entry: str, base_dir: Path) -> dict:
    p = Path(entry)
    if not p.is_absolute():
        p = base_dir / p
    if p.is_file():
        doc = json.loads(p.read_text())
        ref = doc.get("terrain") if isinstance(doc, dict) else None
        if isinstance(ref, dict) and isinstance(ref.get("file"), str):
            # the source surface (legstudio terrain) is relative to the scenario file's folder:
            # made absolute, so every case's check finds it (sim.check.load_surface)
            ref["file"] = str((p.parent / ref["file"]).resolve())
        return doc
    if entry in builtin.names():
        return builtin.load(entry)
    raise ValueError(f"no file {str(p)!r} and no built-in scenario {entry!r}")


def expand(spec: Sweep, base_dir: str | os.PathLike = ".") -> list[Case]:
    """Every (case, robot) of the sweep, in document order (families, then scenarios).

    Raises :class:`ScenarioError` naming the entry when a scenario entry cannot be read or an
    entry's first case is not a valid scenario."""
    from app.io import parse_scenario

    out: list[Case] = []
    check = spec.check.model_dump(mode="json")
    for i, f in enumerate(spec.families):
        for k in range(f.count):
            rng = np.random.default_rng([spec.seed, 0, i, k])
            params = {n: _draw(v, rng) for n, v in sorted(f.params.items())}
            push, mu_scale = _draw(f.push, rng), _draw(f.mu_scale, rng)
            seed = int(rng.integers(0, 2**31 - 1))
            case = f"f{i}-{f.family}-{k:04d}"
            for robot in spec.robots:
                full = default_params(f.family, robot) | params
                doc = scenario_for(f.family, full, robot, seed, name=f"{case}-{robot}")
                doc = _apply_limits(_perturb(doc, mu_scale), spec)
                if k == 0:
                    _validate(doc, f"families[{i}]", parse_scenario)
                diff = FAMILIES[f.family].difficulty
                out.append(
                    Case(
                        id=f"{case}-{robot}",
                        case=case,
                        source=f.family,
                        robot=robot,
                        index=k,
                        seed=seed,
                        params=full,
                        difficulty_name=diff,
                        difficulty=full[diff],
                        push=push,
                        mu_scale=mu_scale,
                        scenario=doc,
                        motions=list(spec.motions),
                        check=check,
                        time_limit_s=spec.limits.case_time_s,
                    )
                )
    for i, s in enumerate(spec.scenarios):
        try:
            base = _load_entry(s.scenario, Path(base_dir))
        except (ValueError, OSError) as e:
            raise ScenarioError(f"scenarios[{i}].scenario", str(e)) from None
        stem = Path(s.scenario).stem
        for k in range(s.count):
            rng = np.random.default_rng([spec.seed, 1, i, k])
            push, mu_scale = _draw(s.push, rng), _draw(s.mu_scale, rng)
            seed = int(rng.integers(0, 2**31 - 1))
            doc = _apply_limits(_perturb(json.loads(json.dumps(base)), mu_scale), spec)
            case = f"s{i}-{stem}-{k:04d}"
            doc["name"] = case
            if k == 0:
                _validate(doc, f"scenarios[{i}]", parse_scenario)
            robot = str(doc.get("robot", ""))
            out.append(
                Case(
                    id=f"{case}-{robot}",
                    case=case,
                    source=stem,
                    robot=robot,
                    index=k,
                    seed=seed,
                    params={},
                    difficulty_name="push",
                    difficulty=push,
                    push=push,
                    mu_scale=mu_scale,
                    scenario=doc,
                    motions=list(spec.motions),
                    check=check,
                    time_limit_s=spec.limits.case_time_s,
                )
            )
    return out


def _validate(doc: dict, where: str, parse) -> None:
    try:
        parse(doc)
    except ScenarioError as e:
        raise ScenarioError(f"{where} (scenario {e.field})", e.reason) from None


def parse_sweep(doc: Any) -> Sweep:
    """Validate a sweep from a dict or JSON text; :class:`ScenarioError` names the field."""
    from app.io import parse_document

    return parse_document(Sweep, doc)


def load_sweep(path: str | os.PathLike) -> Sweep:
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as e:
        raise ScenarioError("sweep", f"cannot read {p}: {e.strerror}") from None
    return parse_sweep(text)


def schema() -> dict:
    """The JSON schema of the sweep document (static/schemas/sweep.schema.json)."""
    s = Sweep.model_json_schema()
    ids = list(robots.available())
    s["properties"]["robots"]["items"] = {"enum": ids, "type": "string"}
    return s
