"""Scenario and plan files: load with field-named errors, save atomically, publish schemas."""

from __future__ import annotations

import json
import os
import stat
import tempfile
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from planner.errors import ScenarioError
from planner.plan import Plan
from planner.scenario import Scenario
from terrains import scenarios as builtin

M = TypeVar("M", bound=BaseModel)

SCHEMA_DIR = Path(__file__).resolve().parent.parent / "static" / "schemas"


def field_path(loc: tuple[Any, ...]) -> str:
    """pydantic ``loc`` → ``regions[3].vertices``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "(document)"


def scenario_error(e: ValidationError) -> ScenarioError:
    """The first validation error as a :class:`ScenarioError` naming its field."""
    err = e.errors()[0]
    msg = err["msg"].removeprefix("Value error, ")
    more = f" (and {len(e.errors()) - 1} more)" if len(e.errors()) > 1 else ""
    return ScenarioError(field_path(tuple(err["loc"])), msg + more)


def parse_document(model: type[M], doc: Any) -> M:
    """Validate a ``model`` document from a dict or JSON text; :class:`ScenarioError` names the
    field and the reason."""
    try:
        if isinstance(doc, str | bytes):
            return model.model_validate_json(doc)
        return model.model_validate(doc)
    except ValidationError as e:
        raise scenario_error(e) from None


def parse_scenario(doc: Any) -> Scenario:
    """Validate a scenario from a dict or JSON text; raises :class:`ScenarioError`."""
    return parse_document(Scenario, doc)


def load_scenario(path_or_name: str | os.PathLike) -> Scenario:
    """Load a scenario file, or a built-in scenario by name (e.g. ``stepping_stones-littledog``)."""
    p = Path(path_or_name)
    if not p.is_file():
        if p.suffix == "" and str(path_or_name) in builtin.names():
            return parse_scenario(builtin.load(str(path_or_name)))
        raise ScenarioError(
            "scenario",
            f"no file {str(p)!r} and no built-in scenario of that name "
            f"(built-in: {', '.join(builtin.names())})",
        )
    try:
        text = p.read_text()
    except OSError as e:
        raise ScenarioError("scenario", f"cannot read {p}: {e.strerror}") from None
    return parse_scenario(text)


def load_plan(path: str | os.PathLike) -> Plan:
    p = Path(path)
    try:
        return Plan.model_validate_json(p.read_text())
    except OSError as e:
        raise ScenarioError("plan", f"cannot read {p}: {e.strerror}") from None
    except ValidationError as e:
        err = scenario_error(e)
        raise ScenarioError(err.field, err.reason) from None


def _umask() -> int:
    """The process umask, read without changing it (``os.umask`` sets it, racing threads that
    create files meanwhile); the set-and-restore fallback where /proc is missing."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    old = os.umask(0o022)
    os.umask(old)
    return old


def _mode_for(p: Path) -> int:
    """The permission bits a saved file gets: the existing file's when overwriting, else what
    ``open()`` would give a new file (0666 less the umask) -- not mkstemp's 0600."""
    try:
        return stat.S_IMODE(os.stat(p).st_mode)
    except OSError:
        return 0o666 & ~_umask()


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (temp file in the same folder, fsync, rename).

    The file keeps the mode an ordinary write would give it: an existing file's own, else
    0666 less the umask (the temp file's 0600 is changed before the rename)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    mode = _mode_for(p)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "w") as f:
            os.fchmod(f.fileno(), mode)
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return p


def save_document(path: str | os.PathLike, doc: BaseModel | dict) -> Path:
    """Save a scenario / plan / check document as JSON, atomically."""
    text = (
        doc.model_dump_json(indent=1) if isinstance(doc, BaseModel) else json.dumps(doc, indent=1)
    )
    return atomic_write_text(path, text + "\n")


def with_robot_enum(schema: dict) -> dict:
    """``schema`` with ``robot`` an enum of the built-in robot ids wherever a Scenario or a
    Plan is defined in it (the document itself, ``$defs`` or OpenAPI's components), in place.

    The models keep ``robot: str`` checked by a validator (its message lists the robots); the
    published schema says the same, so clients and schema-driven fuzzers know the ids."""
    import robots

    ids = list(robots.available())
    defs = [schema, *schema.get("$defs", {}).values()]
    defs += list(schema.get("components", {}).get("schemas", {}).values())
    for d in defs:
        if d.get("title") in ("Scenario", "Plan", "TerrainRequest") and "robot" in d.get(
            "properties", {}
        ):
            d["properties"]["robot"]["enum"] = ids
    return schema


def schemas() -> dict[str, dict]:
    """JSON schemas of the published documents, by file name."""
    from app.sweep.spec import schema as sweep_schema
    from sim.document import CheckResult

    return {
        "scenario.schema.json": with_robot_enum(Scenario.model_json_schema()),
        "plan.schema.json": with_robot_enum(Plan.model_json_schema()),
        "check.schema.json": CheckResult.model_json_schema(),
        "sweep.schema.json": sweep_schema(),
    }


def write_schemas(directory: Path = SCHEMA_DIR) -> list[Path]:
    return [
        atomic_write_text(directory / name, json.dumps(s, indent=1) + "\n")
        for name, s in schemas().items()
    ]
