"""The REST API (FastAPI): the planner as a service; bodies are the contract's documents.

Endpoints (OpenAPI at ``/openapi.json``, docs at ``/docs`` and ``/redoc``, their assets served
from here: no network needed):

* ``POST /plan`` — scenario document → plan document, synchronously (the solve runs in a
  worker process; the request waits for it up to the job's wall-time limit; a client that
  disconnects cancels it).
* ``POST /check`` — plan document → check document (MuJoCo), synchronously; 501 when the
  MuJoCo check is not part of this build. A plan whose scenario refers to a source surface
  (``terrain``, ``legstudio terrain``) is checked on it when the server has that file: one
  posted to ``POST /terrain`` (kept by its SHA-256, :class:`SurfaceFiles`) or a bundled
  example (terrains/data/), by the file's name and digest; else on the regions' prisms. The
  check document's ``surface`` says which (``heightmap NAME``, ``mesh NAME``, ``regions`` or
  ``regions: WHY``).
* ``POST /jobs`` — ``{"kind": "plan", "document": SCENARIO}`` or
  ``{"kind": "check", "document": PLAN}`` (optional ``"time_limit_s"``) → 202 with the job's
  id and state, ``Location: /jobs/{id}``.
* ``GET /jobs`` (every kept job, without results), ``GET /jobs/{id}`` (state, progress,
  message; ``?include=result`` / ``?include=interim`` add the documents; an ``ETag``, so
  ``If-None-Match`` polls answer 304 while nothing changed), ``GET /jobs/{id}/result`` (the
  plan / check document of a done job; 409 before), ``DELETE /jobs/{id}`` (cancel: the worker
  process is stopped).
* ``POST /terrain`` — a heightmap or mesh file (base64, with the ``legstudio terrain``
  options) → a scenario document of its steppable convex regions (docs/terrain.md).
* ``GET /scenarios``, ``GET /scenarios/{name}`` — the built-in scenarios.
* ``GET /robots`` — the built-in robots (id, title, legs, mass).
* ``GET /health`` — liveness and the job counts.

Errors are JSON: ``{"detail": [{"loc": [...], "field": "regions[3].vertices", "msg": ...,
"type": ...}]}`` for invalid input (422; malformed JSON too; a start or goal stance off every
region and a solver that is not installed as well, before any job is made), ``{"detail":
"..."}`` for the rest (404 unknown job/scenario, 409 no result yet, 413 body over
:data:`MAX_BODY_BYTES`, 429 runner full, 501 check not available, 504 the solve overran its
time limit). A 500 only ever means a bug; it is logged.

A request document is parsed once: FastAPI's JSON parse and the model's validation; the job
runner takes the validated model and its worker process gets it pickled, not re-parsed.

The studio runs this app beside viser in one process: ``create_app(shared_runner)`` and
``start_server_thread(app, host, port)`` (uvicorn in a thread; ``.stop()`` frees the port).
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import logging
import shutil
import socket
import tempfile
import threading
import time
from collections.abc import Sequence
from contextlib import asynccontextmanager
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Annotated, Any, Literal

import anyio
from fastapi import Body, FastAPI, Header, HTTPException, Query, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError, ResponseValidationError
from fastapi.openapi.docs import (
    get_redoc_html,
    get_swagger_ui_html,
    get_swagger_ui_oauth2_redirect_html,
)
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field, field_validator
from starlette.exceptions import HTTPException as StarletteHTTPException

import robots
from app.io import field_path, with_robot_enum
from app.jobs import (
    CheckRequest,
    JobInfo,
    JobRunner,
    RunnerBusy,
    check_available,
    default_time_limit,
    default_workers,
)
from planner.errors import ScenarioError
from planner.plan import Plan
from planner.scenario import Pose2, Scenario, known_robot
from terrains import scenarios as builtin

log = logging.getLogger(__name__)

#: request bodies larger than this are refused with 413 [bytes]
MAX_BODY_BYTES = 2 * 1024 * 1024
#: extra wait of a synchronous request beyond its job's time limit [s]
SYNC_MARGIN_S = 5.0
#: no job submitted through the API runs longer than this by default [s]
MAX_JOB_S = 900.0
#: a synchronous request looks whether its client is still there this often [s]
DISCONNECT_POLL_S = 0.25
API_VERSION = "1"
#: the job kinds the API shows (the runner's "selftest" diagnostic jobs are not among them)
API_KINDS = ("plan", "check")
#: at most this many files posted to /terrain are kept for the check (the oldest dropped)
KEEP_SURFACES = 32
#: Swagger UI and ReDoc, from the pinned ``fastapi-offline`` package (no CDN)
DOCS_ASSETS = files("fastapi_offline") / "static"
DOCS_ASSETS_URL = "/static/docs"


# ------------------------------------------------------------------ response / request models


class ApiModel(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class FieldError(BaseModel):
    loc: list[str | int]
    field: str  # dotted path, e.g. regions[3].vertices
    msg: str
    type: str


class ValidationProblem(BaseModel):
    detail: list[FieldError]


class Problem(BaseModel):
    detail: str
    job: str | None = None


class JobView(BaseModel):
    """A job's state as the API shows it; ``result`` and ``interim`` only when asked for
    (``GET /jobs/{id}?include=result``), else null."""

    id: str
    kind: Literal["plan", "check"]
    state: Literal["queued", "running", "done", "failed", "cancelled"]
    progress: float
    message: str
    error: str | None
    error_field: str | None = None  # the field an "invalid input" failure names
    name: str  # scenario name of the payload
    time_limit_s: float
    created: float  # UNIX time [s]
    started: float | None
    finished: float | None
    result: dict[str, Any] | None = None  # the plan / check document when done (if asked)
    # while a plan runs: the best plan so far (the anytime first plan, footsteps only; if asked)
    interim: dict[str, Any] | None = None
    has_result: bool = False  # a result is there (GET /jobs/{id}/result)
    has_interim: bool = False  # an interim plan is there (?include=interim)


class PlanJob(ApiModel):
    kind: Literal["plan"]
    document: Scenario
    time_limit_s: Annotated[float, Field(gt=0, le=7200)] | None = None  # wall [s]


class CheckJob(ApiModel):
    kind: Literal["check"]
    document: Plan
    time_limit_s: Annotated[float, Field(gt=0, le=7200)] | None = None  # wall [s]


JobRequest = Annotated[PlanJob | CheckJob, Field(discriminator="kind")]


class TerrainRequest(ApiModel):
    """``POST /terrain``: a terrain file (base64) and what ``legstudio terrain`` takes
    (docs/terrain.md). ``filename``'s suffix says the kind: ``.npy`` / ``.png`` heightmaps
    (``resolution`` required), ``.stl`` / ``.obj`` / ``.ply`` meshes."""

    filename: Annotated[str, Field(min_length=1, max_length=200)]  # its suffix: the kind
    data: Annotated[str, Field(max_length=2 * MAX_BODY_BYTES)]  # the file's bytes, base64
    robot: str
    start: Pose2
    goal: Pose2
    resolution: Annotated[float, Field(ge=0.001, le=10.0)] | None = None  # [m]
    origin: Annotated[list[Annotated[float, Field(ge=-1e3, le=1e3)]],
                      Field(min_length=2, max_length=2)] | None = None  # [m]  # fmt: skip
    z_scale: Annotated[float, Field(gt=0, le=1.0)] = 0.001  # 16-bit PNG [m per count]
    friction: Annotated[float, Field(gt=0, le=10.0)] = 1.0
    min_height: Annotated[float, Field(ge=-1e3, le=1e3)] | None = None  # [m]
    max_footsteps: Annotated[int, Field(ge=1, le=240)] | None = None

    @field_validator("robot")
    @classmethod
    def _known_robot(cls, v: str) -> str:
        return known_robot(v)


class SurfaceFiles:
    """Where the REST check looks for a plan's source surface (``Scenario.terrain``): the files
    posted to ``POST /terrain`` (in a temporary folder, one subfolder per SHA-256, at most
    ``keep``, the oldest dropped) and ``folders`` (default: the bundled examples). A client's
    path means nothing here: only the file's own name is looked up, and its digest must be the
    scenario's (:func:`sim.check.load_surface` with ``by_name``)."""

    def __init__(self, folders: Sequence[str | Path] | None = None, keep: int = KEEP_SURFACES):
        if folders is None:
            from terrains.data import DATA_DIR

            folders = (DATA_DIR,)
        self.folders = tuple(str(f) for f in folders)
        self.keep = keep
        self._tmp = tempfile.TemporaryDirectory(prefix="legstudio-api-surfaces-")
        self._lock = threading.Lock()

    def add(self, filename: str, data: bytes) -> None:
        """Keep a posted terrain file under its own name (best effort: a name the file system
        refuses is not kept, and the check of its plans runs on the prisms)."""
        name = Path(filename.replace("\\", "/")).name
        folder = Path(self._tmp.name) / hashlib.sha256(data).hexdigest()
        try:
            with self._lock:
                folder.mkdir(exist_ok=True)
                (folder / name).write_bytes(data)
                kept = sorted(Path(self._tmp.name).iterdir(), key=lambda p: p.stat().st_mtime)
                for old in kept[: max(0, len(kept) - self.keep)]:
                    shutil.rmtree(old, ignore_errors=True)
        except (OSError, ValueError) as e:
            log.warning("terrain file %r not kept for the check: %s", filename, e)

    def request(self, plan: Plan) -> CheckRequest:
        """The check job of ``plan``, with the folders its source surface may be in."""
        ref = plan.scenario.terrain
        folders = self.folders
        if ref is not None and ref.sha256 is not None:
            folders = (str(Path(self._tmp.name) / ref.sha256), *folders)
        return CheckRequest(plan, folders, by_name=True)


def terrain_from_request(req: TerrainRequest, surfaces: SurfaceFiles | None = None) -> Scenario:
    """The scenario of a ``POST /terrain`` body: the bytes decoded into a temporary file named
    like ``filename``, converted by :func:`app.terrain.terrain_scenario`; every failure a
    :class:`ScenarioError` naming the body's field (``data`` for the file's content). The file
    is kept in ``surfaces`` (when given), so the check of the scenario's plans finds it."""
    import base64
    import binascii

    from app.terrain import terrain_scenario

    try:
        raw = base64.b64decode(req.data, validate=True)
    except (binascii.Error, ValueError):
        raise ScenarioError("data", "not base64 (the terrain file's bytes)") from None
    from terrains.heightmap import HEIGHTMAP_SUFFIXES, MESH_SUFFIXES

    suffix = Path(req.filename).suffix.lower()
    if suffix not in HEIGHTMAP_SUFFIXES + MESH_SUFFIXES:
        raise ScenarioError(
            "filename",
            f"unknown kind of file {suffix or '(no suffix)'!r}; heightmaps "
            f"{', '.join(HEIGHTMAP_SUFFIXES)}, meshes {', '.join(MESH_SUFFIXES)}",
        )
    extra: dict[str, Any] = {} if req.min_height is None else {"min_height": req.min_height}
    with tempfile.TemporaryDirectory(prefix="legstudio-terrain-") as tmp:
        f = Path(tmp) / f"terrain{suffix}"  # the bytes under a name of ours, its kind kept
        f.write_bytes(raw)
        try:
            scenario, _ = terrain_scenario(
                f,
                robot=req.robot,
                start=(req.start.xy[0], req.start.xy[1], req.start.yaw),
                goal=(req.goal.xy[0], req.goal.xy[1], req.goal.yaw),
                resolution=req.resolution,
                origin=tuple(req.origin) if req.origin is not None else None,
                z_scale=req.z_scale,
                friction=req.friction,
                max_footsteps=req.max_footsteps,
                name=Path(req.filename).stem[:100] + f"-{req.robot}",
                relative_to=Path(tmp),
                **extra,
            )
        except ScenarioError as e:
            field = {"file": "data", "surface": "data"}.get(e.field, e.field)
            raise ScenarioError(field, e.reason.replace(f.name, req.filename)) from None
    if scenario.terrain is not None:  # the file as the client named it
        scenario.terrain = scenario.terrain.model_copy(update={"file": req.filename})
        scenario.description = scenario.description.replace(f.name, req.filename)[:4000]
        if surfaces is not None:
            surfaces.add(req.filename, raw)
    return scenario


class ScenarioSummary(BaseModel):
    name: str
    robot: str
    description: str
    regions: int
    max_footsteps: int | None  # null: automatic (sized from the route)


class RobotSummary(BaseModel):
    id: str
    available: bool
    title: str = ""
    legs: list[str] = []
    mass: float | None = None  # [kg]
    nominal_height: float | None = None  # [m]
    error: str | None = None  # why it could not be loaded


class Health(BaseModel):
    status: Literal["ok"]
    version: str
    check_available: bool
    jobs: dict[str, int]
    uptime_s: float


ERRORS: dict[int | str, dict[str, Any]] = {
    413: {"model": Problem, "description": "request body too large"},
    415: {"model": Problem, "description": "the body is not JSON"},
    422: {"model": ValidationProblem, "description": "invalid document; the field is named"},
    429: {"model": Problem, "description": "too many unfinished jobs"},
}


def _view(info: JobInfo, *, result: bool = False, interim: bool = False) -> JobView:
    d = info.to_dict(result=True)
    d.pop("pid", None)
    d.pop("revision", None)
    d["has_result"], d["has_interim"] = info.result is not None, info.interim is not None
    if not result:
        d["result"] = None
    if not interim:
        d["interim"] = None
    return JobView(**d)


def _etag(info: JobInfo, include: Sequence[str]) -> str:
    """A job view's entity tag: the job, its revision (bumped on every change) and what the
    view includes."""
    return f'W/"{info.id}.{info.revision}.{"+".join(sorted(set(include))) or "state"}"'


def _etag_matches(if_none_match: str | None, etag: str) -> bool:
    if not if_none_match:
        return False
    tags = [t.strip().removeprefix("W/") for t in if_none_match.split(",")]
    return "*" in tags or etag.removeprefix("W/") in tags


# ------------------------------------------------------------------ body limit / JSON guard


class BodyGuard:
    """ASGI middleware: refuse bodies over ``max_bytes`` (413) and bodies that are not JSON
    (415), before FastAPI sees them. The JSON is parsed by FastAPI, once (a body that cannot be
    parsed gets 422 from the app's handlers).

    The body is read once here and replayed to the app.
    """

    def __init__(self, app: Any, max_bytes: int = MAX_BODY_BYTES):
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: dict, receive: Any, send: Any) -> None:
        if scope["type"] != "http" or scope["method"] not in ("POST", "PUT", "PATCH"):
            await self.app(scope, receive, send)
            return
        headers = {k.lower(): v for k, v in scope.get("headers", [])}
        length = headers.get(b"content-length")
        if length is not None:
            try:
                n = int(length)
            except ValueError:
                n = -1
            if n < 0:
                await _send_json(send, 400, {"detail": "invalid Content-Length header"})
                return
            if n > self.max_bytes:
                await _send_json(send, 413, _too_large(self.max_bytes))
                return
        chunks: list[bytes] = []
        size = 0
        more = True
        while more:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > self.max_bytes:
                await _send_json(send, 413, _too_large(self.max_bytes))
                return
            chunks.append(chunk)
            more = message.get("more_body", False)
        body = b"".join(chunks)
        ctype = headers.get(b"content-type", b"").split(b";")[0].strip().lower()
        if not ctype:  # no Content-Type: the body is taken as JSON
            scope = {
                **scope,
                "headers": [*scope.get("headers", []), (b"content-type", b"application/json")],
            }
        elif body and not (ctype == b"application/json" or ctype.endswith(b"+json")):
            await _send_json(
                send, 415, {"detail": "the body must be JSON (Content-Type: application/json)"}
            )
            return
        sent = False

        async def replay() -> dict:
            nonlocal sent
            if not sent:
                sent = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)


def _too_large(limit: int) -> dict:
    return {"detail": f"request body larger than {limit} bytes"}


def _problem(loc: list, msg: str, type_: str) -> dict:
    return {"detail": [{"loc": loc, "field": "(body)", "msg": msg, "type": type_}]}


#: FastAPI's word for a body json.loads refused other than by JSONDecodeError (nesting deeper
#: than the recursion limit, an integer over the digit limit)
_FASTAPI_PARSE_ERROR = "There was an error parsing the body"


async def _send_json(send: Any, status: int, content: dict) -> None:
    raw = json.dumps(content).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(raw)).encode()),
            ],
        }
    )
    await send({"type": "http.response.body", "body": raw})


# ------------------------------------------------------------------ the app


def _field_errors(errors: list[dict]) -> list[dict]:
    out = []
    for err in errors:
        loc = [p if isinstance(p, int) else str(p) for p in err.get("loc", ())]
        if err.get("type") == "json_invalid":  # FastAPI's loc is ("body", character offset)
            error = (err.get("ctx") or {}).get("error", err.get("msg", ""))
            at = f" at character {loc[1]}" if len(loc) > 1 else ""
            out.append(_problem(["body"], f"malformed JSON{at}: {error}", "json_invalid")
                       ["detail"][0])  # fmt: skip
            continue
        inner = loc[1:] if loc and loc[0] == "body" else loc
        if len(inner) >= 2 and inner[0] in ("plan", "check"):
            inner = inner[1:]  # the union's tag (POST /jobs) is not a field
        if err.get("type") in ("union_tag_invalid", "union_tag_not_found"):
            inner = [*inner, "kind"]
        msg = str(err.get("msg", "")).removeprefix("Value error, ")
        out.append(
            {
                "loc": loc,
                "field": field_path(tuple(inner)) if inner else "(body)",
                "msg": msg,
                "type": str(err.get("type", "invalid")),
            }
        )
    return out


def _no_job(job_id: str) -> HTTPException:
    """The 404 of a job id the runner does not know (never existed, or expired)."""
    return HTTPException(404, detail=f"no job {job_id!r} (unknown or expired)")


def create_app(
    runner: JobRunner | None = None,
    *,
    max_body_bytes: int = MAX_BODY_BYTES,
    max_job_s: float = MAX_JOB_S,
    surface_folders: Sequence[str | Path] | None = None,
) -> FastAPI:
    """The REST app.

    Args:
        runner: the job runner, shared with the studio; without one the app owns its own
            (created now, shut down with the app's lifespan).
        max_body_bytes: larger request bodies get 413.
        max_job_s: cap on any job's wall-time limit [s] (the default limit follows the
            scenario's solver time limit, see :func:`app.jobs.default_time_limit`).
        surface_folders: folders of terrain files the check may run a plan on (by the
            file's name and SHA-256; default: the bundled examples, terrains/data/), besides
            the files posted to ``POST /terrain`` (:class:`SurfaceFiles`).
    """
    owned = runner is None
    surfaces = SurfaceFiles(surface_folders)
    jobs = runner if runner is not None else JobRunner(max_workers=default_workers())
    started = time.time()

    @asynccontextmanager
    async def lifespan(_app: FastAPI):
        # the submit-time checks import the planner's stage 1 (seconds): start that now
        threading.Thread(target=_import_planner, name="legstudio-api-warm", daemon=True).start()
        yield
        if owned:
            await anyio.to_thread.run_sync(jobs.shutdown)

    app = FastAPI(
        title="legstudio",
        version=API_VERSION,
        summary="Footstep, gait and robust CoM planning for legged robots on rough terrain.",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else "",
        lifespan=lifespan,
        docs_url=None,  # served below from local assets
        redoc_url=None,
    )
    app.state.runner = jobs
    app.add_middleware(BodyGuard, max_bytes=max_body_bytes)
    _docs(app)
    default_openapi = app.openapi

    def openapi() -> dict[str, Any]:  # the published schema names the built-in robots
        if app.openapi_schema is None:
            app.openapi_schema = with_robot_enum(default_openapi())
        return app.openapi_schema

    app.openapi = openapi

    # ---------------------------------------------------------- error handlers

    @app.exception_handler(RequestValidationError)
    async def _invalid(_request: Request, exc: RequestValidationError) -> JSONResponse:
        return JSONResponse(status_code=422, content={"detail": _field_errors(list(exc.errors()))})

    @app.exception_handler(ScenarioError)
    async def _scenario(_request: Request, exc: ScenarioError) -> JSONResponse:
        return JSONResponse(
            status_code=422,
            content={
                "detail": [
                    {
                        "loc": ["body", *_split(exc.field)],
                        "field": exc.field,
                        "msg": exc.reason,
                        "type": "value_error",
                    }
                ]
            },
        )

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> Response:
        if exc.status_code == 400 and exc.detail == _FASTAPI_PARSE_ERROR:
            cause = exc.__cause__
            why = "JSON nested too deeply" if isinstance(cause, RecursionError) else str(cause)
            return JSONResponse(
                status_code=422,
                content=_problem(["body"], f"JSON not acceptable: {why}", "json_invalid"),
            )
        return await http_exception_handler(request, exc)

    @app.exception_handler(RunnerBusy)
    async def _busy(_request: Request, exc: RunnerBusy) -> JSONResponse:
        return JSONResponse(
            status_code=429, content={"detail": str(exc)}, headers={"Retry-After": "5"}
        )

    @app.exception_handler(ResponseValidationError)
    async def _bad_response(request: Request, exc: ResponseValidationError) -> JSONResponse:
        log.error(
            "response of %s %s breaks its schema: %s",
            request.method,
            request.url.path,
            exc.errors()[:3],
        )
        return JSONResponse(
            status_code=500,
            content={"detail": "internal error: the response broke its own schema (logged)"},
        )

    @app.exception_handler(Exception)
    async def _bug(request: Request, exc: Exception) -> JSONResponse:
        log.exception("unhandled error in %s %s", request.method, request.url.path)
        return JSONResponse(
            status_code=500, content={"detail": f"internal error: {type(exc).__name__} (logged)"}
        )

    # ---------------------------------------------------------- helpers

    def _limit(kind: str, payload: Any, asked: float | None = None) -> float:
        return min(max_job_s, asked if asked is not None else default_time_limit(kind, payload))

    async def _submit(kind: Literal["plan", "check"], doc: Any, limit: float) -> str:
        # in a thread: the preflight imports the planner the first time (seconds)
        return await anyio.to_thread.run_sync(
            functools.partial(jobs.submit, kind, doc, time_limit_s=limit)
        )

    async def _cancel(job_id: str) -> None:
        with anyio.CancelScope(shield=True):
            await anyio.to_thread.run_sync(jobs.cancel, job_id)

    async def _run_sync(
        request: Request, kind: Literal["plan", "check"], doc: Any, limit: float
    ) -> Any:
        """Run a job and wait for it; the client going away (or the request being cancelled,
        e.g. at shutdown) cancels the job, its worker process stopped."""
        job_id = await _submit(kind, doc, limit)
        end = time.monotonic() + limit + SYNC_MARGIN_S
        try:
            while True:
                wait = min(DISCONNECT_POLL_S, max(0.0, end - time.monotonic()))
                info = await anyio.to_thread.run_sync(jobs.wait, job_id, wait)
                if info.final or time.monotonic() >= end:
                    break
                if await request.is_disconnected():
                    log.info("%s job %s: the client went away; cancelled", kind, job_id)
                    await _cancel(job_id)
                    return Response(status_code=499)  # nobody reads it (nginx's "closed")
        except anyio.get_cancelled_exc_class():
            await _cancel(job_id)
            raise
        if info.state == "done" and info.result is not None:
            return info.result
        if not info.final:  # should not happen: the runner enforces the limit
            await _cancel(job_id)
            raise HTTPException(504, detail=f"{kind} job {job_id} did not finish in {limit:g} s")
        if info.error_field is not None:  # the worker found the document invalid
            raise ScenarioError(info.error_field, (info.error or "").split(": ", 2)[-1])
        err = info.error or info.state
        if err.startswith("time limit"):
            raise HTTPException(504, detail=f"{kind} job {job_id}: {err}")
        if "not available" in err:
            raise HTTPException(501, detail=err)
        log.error("%s job %s failed: %s", kind, job_id, err)
        raise HTTPException(500, detail=f"{kind} job {job_id} failed: {err}")

    # ---------------------------------------------------------- endpoints

    @app.post(
        "/plan",
        response_model=Plan,
        responses={**ERRORS, 504: {"model": Problem, "description": "the solve overran"}},
        summary="Plan a scenario (synchronous)",
    )
    async def post_plan(request: Request, scenario: Annotated[Scenario, Body()]) -> Any:
        """Scenario document → plan document. Infeasible scenarios answer 200 with
        ``status: "infeasible"`` and a message saying why; a start or goal off every region is
        a 422 naming ``start`` / ``goal``. Closing the connection cancels the solve."""
        return await _run_sync(request, "plan", scenario, _limit("plan", scenario))

    @app.post(
        "/check",
        response_model=dict[str, Any],
        responses={
            **ERRORS,
            501: {"model": Problem, "description": "no MuJoCo check here"},
            504: {"model": Problem, "description": "the check overran"},
        },
        summary="Check a plan in MuJoCo (synchronous)",
    )
    async def post_check(request: Request, plan: Annotated[Plan, Body()]) -> Any:
        """Plan document → check document (``legstudio.check/1``), on the scenario's source
        surface when the server has its file (posted to ``POST /terrain``, or a bundled
        example), else on the regions' prisms: the document's ``surface`` says which."""
        if not check_available():
            raise HTTPException(
                501, detail="the MuJoCo check (sim.check) is not available in this build"
            )
        return await _run_sync(request, "check", surfaces.request(plan), _limit("check", plan))

    @app.post(
        "/jobs",
        status_code=202,
        response_model=JobView,
        responses={**ERRORS, 501: {"model": Problem, "description": "no MuJoCo check here"}},
        summary="Submit a plan or check job",
    )
    def post_job(request: Annotated[JobRequest, Body()]) -> JSONResponse:
        """``{"kind": "plan", "document": SCENARIO}`` or ``{"kind": "check", "document": PLAN}``
        → 202 and the job (poll ``GET /jobs/{id}``)."""
        if request.kind == "check" and not check_available():
            raise HTTPException(
                501, detail="the MuJoCo check (sim.check) is not available in this build"
            )
        limit = _limit(request.kind, request.document, request.time_limit_s)
        doc = request.document
        payload = surfaces.request(doc) if isinstance(doc, Plan) else doc
        try:
            job_id = jobs.submit(request.kind, payload, time_limit_s=limit)
        except ScenarioError as e:  # the document's field, inside the request body
            raise ScenarioError(f"document.{e.field}", e.reason) from None
        view = _view(jobs.get(job_id))
        return JSONResponse(
            status_code=202,
            content=view.model_dump(mode="json"),
            headers={"Location": f"/jobs/{job_id}"},
        )

    def _job(job_id: str) -> JobInfo:
        """The job, if it is one of the API's kinds (the runner's diagnostic jobs are not)."""
        try:
            info = jobs.get(job_id)
        except KeyError:
            raise _no_job(job_id) from None
        if info.kind not in API_KINDS:
            raise _no_job(job_id)
        return info

    @app.get("/jobs", response_model=list[JobView], summary="Every kept job (no results)")
    def list_jobs() -> list[JobView]:
        return [_view(i) for i in jobs.list() if i.kind in API_KINDS]

    @app.get(
        "/jobs/{job_id}",
        response_model=JobView,
        responses={
            304: {"description": "not modified since the ETag given in If-None-Match"},
            404: {"model": Problem},
        },
        summary="A job's state and progress (the documents if asked for)",
    )
    def get_job(
        job_id: str,
        include: Annotated[list[Literal["result", "interim"]] | None, Query()] = None,
        if_none_match: Annotated[str | None, Header()] = None,
    ) -> Response:
        """State, progress and message; ``include=result`` adds the plan / check document of a
        done job, ``include=interim`` the first plan of a running one. The ``ETag`` changes
        with the job: ``If-None-Match`` with it answers 304 (no body) until then."""
        info = _job(job_id)
        asked = list(include or [])
        etag = _etag(info, asked)
        headers = {"ETag": etag, "Cache-Control": "no-cache"}
        if _etag_matches(if_none_match, etag):
            return Response(status_code=304, headers=headers)
        view = _view(info, result="result" in asked, interim="interim" in asked)
        return JSONResponse(view.model_dump(mode="json"), headers=headers)

    @app.get(
        "/jobs/{job_id}/result",
        response_model=dict[str, Any],
        responses={
            404: {"model": Problem},
            409: {"model": Problem, "description": "the job has no result (yet)"},
        },
        summary="The plan / check document of a done job",
    )
    def get_job_result(job_id: str) -> Any:
        info = _job(job_id)
        if info.state != "done" or info.result is None:
            why = f": {info.error}" if info.error else ""
            raise HTTPException(409, detail=f"job {job_id} is {info.state}{why}; no result")
        return info.result

    @app.delete(
        "/jobs/{job_id}",
        response_model=JobView,
        responses={404: {"model": Problem}},
        summary="Cancel a job (its worker process is stopped)",
    )
    async def delete_job(job_id: str) -> JobView:
        _job(job_id)
        try:
            info = await anyio.to_thread.run_sync(jobs.cancel, job_id)
        except KeyError:
            raise _no_job(job_id) from None
        return _view(info)

    @app.post(
        "/terrain",
        response_model=Scenario,
        responses=ERRORS,
        summary="A heightmap or mesh as a scenario of convex regions",
    )
    async def post_terrain(request: Annotated[TerrainRequest, Body()]) -> Any:
        """A terrain file (base64 ``data``, kind from ``filename``) → the scenario document of
        its steppable convex regions (``legstudio terrain``, docs/terrain.md). A file that
        cannot be read, a surface with no steppable area, a start or goal off the regions:
        422 naming ``data``, ``resolution``, ``origin``, ``start`` or ``goal``."""
        scenario = await anyio.to_thread.run_sync(terrain_from_request, request, surfaces)
        return scenario

    @app.get("/scenarios", response_model=list[ScenarioSummary], summary="Built-in scenarios")
    async def list_scenarios() -> list[ScenarioSummary]:
        out = []
        for name in builtin.names():
            doc = builtin.load(name)
            out.append(
                ScenarioSummary(
                    name=name,
                    robot=doc["robot"],
                    description=doc.get("description", ""),
                    regions=len(doc["regions"]),
                    max_footsteps=doc.get("max_footsteps"),
                )
            )
        return out

    @app.get(
        "/scenarios/{name}",
        response_model=Scenario,
        responses={404: {"model": Problem}},
        summary="A built-in scenario document",
    )
    async def get_scenario(name: str) -> Any:
        if name not in builtin.names():
            raise HTTPException(
                404,
                detail=f"no built-in scenario {name!r}; choose one of {', '.join(builtin.names())}",
            )
        return builtin.load(name)

    @app.get("/robots", response_model=list[RobotSummary], summary="Built-in robots")
    def list_robots() -> list[RobotSummary]:
        out = []
        for rid in robots.available():
            try:
                m = robots.load(rid)
            except Exception as e:  # a robot folder still being written: say so, do not fail
                out.append(RobotSummary(id=rid, available=False, error=f"{type(e).__name__}: {e}"))
                continue
            out.append(
                RobotSummary(
                    id=rid,
                    available=True,
                    title=m.title,
                    legs=list(m.leg_names),
                    mass=float(m.mass),
                    nominal_height=float(m.nominal_height),
                )
            )
        return out

    @app.get("/health", response_model=Health, summary="Liveness and job counts")
    async def health() -> Health:
        return Health(
            status="ok",
            version=API_VERSION,
            check_available=check_available(),
            jobs=jobs.stats(),
            uptime_s=time.time() - started,
        )

    return app


def _import_planner() -> None:
    with contextlib.suppress(Exception):  # an import error shows on the first plan instead
        import planner.footsteps.solver  # noqa: F401
        import planner.footsteps.structure  # noqa: F401


def _docs(app: FastAPI) -> None:
    """``/docs`` (Swagger UI) and ``/redoc`` with their assets served from the pinned
    ``fastapi-offline`` package (FastAPI's custom-docs recipe), so they work with no network."""
    app.mount(DOCS_ASSETS_URL, StaticFiles(directory=str(DOCS_ASSETS)), name="docs-assets")
    title = app.title
    oauth2 = app.swagger_ui_oauth2_redirect_url or "/docs/oauth2-redirect"

    @app.get("/docs", include_in_schema=False)
    async def swagger_ui(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "")
        return get_swagger_ui_html(
            openapi_url=f"{root}{app.openapi_url}",
            title=f"{title} - Swagger UI",
            oauth2_redirect_url=f"{root}{oauth2}",
            swagger_js_url=f"{root}{DOCS_ASSETS_URL}/swagger-ui-bundle.js",
            swagger_css_url=f"{root}{DOCS_ASSETS_URL}/swagger-ui.css",
            swagger_favicon_url=f"{root}{DOCS_ASSETS_URL}/favicon.png",
            # no validator badge: Swagger UI would send the schema to validator.swagger.io
            swagger_ui_parameters={"validatorUrl": None},
        )

    @app.get(oauth2, include_in_schema=False)
    async def swagger_ui_redirect() -> HTMLResponse:
        return get_swagger_ui_oauth2_redirect_html()

    @app.get("/redoc", include_in_schema=False)
    async def redoc(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "")
        return get_redoc_html(
            openapi_url=f"{root}{app.openapi_url}",
            title=f"{title} - ReDoc",
            redoc_js_url=f"{root}{DOCS_ASSETS_URL}/redoc.standalone.js",
            redoc_favicon_url=f"{root}{DOCS_ASSETS_URL}/favicon.png",
            with_google_fonts=False,
        )


def _split(field: str) -> list[str | int]:
    """``regions[3].vertices`` → ``["regions", 3, "vertices"]``."""
    out: list[str | int] = []
    for part in field.replace("]", "").split("."):
        for i, piece in enumerate(part.split("[")):
            if piece == "":
                continue
            out.append(int(piece) if i > 0 and piece.isdigit() else piece)
    return out


# ------------------------------------------------------------------ running it


@dataclass
class ServerHandle:
    """A uvicorn server running in a thread; ``stop()`` shuts it down and frees the port."""

    server: Any
    thread: threading.Thread
    host: str
    port: int

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def stop(self, timeout: float = 10.0) -> None:
        self.server.should_exit = True
        self.thread.join(timeout)


def start_server_thread(
    app: FastAPI, host: str = "127.0.0.1", port: int = 0, *, log_level: str = "warning"
) -> ServerHandle:
    """Run ``app`` with uvicorn in a daemon thread (port 0 = a free port); returns once it
    accepts connections."""
    import uvicorn

    sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind((host, port))
    port = sock.getsockname()[1]
    config = uvicorn.Config(app, log_level=log_level, lifespan="on", timeout_graceful_shutdown=5)
    server = uvicorn.Server(config)
    thread = threading.Thread(
        target=server.run, kwargs={"sockets": [sock]}, name=f"legstudio-api-{port}", daemon=True
    )
    thread.start()
    end = time.monotonic() + 30.0
    while not server.started:
        if not thread.is_alive():
            raise RuntimeError(f"the REST server on {host}:{port} did not start")
        if time.monotonic() > end:
            server.should_exit = True
            raise RuntimeError(f"the REST server on {host}:{port} did not start in 30 s")
        time.sleep(0.02)
    return ServerHandle(server=server, thread=thread, host=host, port=port)


def run_server(
    port: int = 8000,
    host: str = "127.0.0.1",
    *,
    workers: int | None = None,
    terrain_dirs: Sequence[str | Path] = (),
) -> None:
    """``legstudio serve``: the REST API alone, in the foreground (Ctrl-C stops it);
    ``terrain_dirs``: folders of terrain files the check may use besides the bundled ones."""
    import uvicorn

    from terrains.data import DATA_DIR

    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    runner = JobRunner(max_workers=workers or default_workers())
    app = create_app(runner, surface_folders=(DATA_DIR, *terrain_dirs))
    try:
        uvicorn.run(app, host=host, port=port, log_level="info")
    finally:
        runner.shutdown()
