"""The REST API (FastAPI): the planner as a service; bodies are the contract's documents.

Endpoints (OpenAPI at ``/openapi.json``, docs at ``/docs``):

* ``POST /plan`` — scenario document → plan document, synchronously (the solve runs in a
  worker process; the request waits for it up to the job's wall-time limit).
* ``POST /check`` — plan document → check document (MuJoCo), synchronously; 501 when the
  MuJoCo check is not part of this build.
* ``POST /jobs`` — ``{"kind": "plan", "document": SCENARIO}`` or
  ``{"kind": "check", "document": PLAN}`` (optional ``"time_limit_s"``) → 202 with the job's
  id and state, ``Location: /jobs/{id}``.
* ``GET /jobs`` (every kept job, without results), ``GET /jobs/{id}`` (state, progress,
  message, result), ``DELETE /jobs/{id}`` (cancel: the worker process is stopped).
* ``GET /scenarios``, ``GET /scenarios/{name}`` — the built-in scenarios.
* ``GET /robots`` — the built-in robots (id, title, legs, mass).
* ``GET /health`` — liveness and the job counts.

Errors are JSON: ``{"detail": [{"loc": [...], "field": "regions[3].vertices", "msg": ...,
"type": ...}]}`` for invalid input (422; malformed JSON too), ``{"detail": "..."}`` for the rest
(404 unknown job/scenario, 413 body over :data:`MAX_BODY_BYTES`, 429 runner full, 501 check not
available, 504 the solve overran its time limit). A 500 only ever means a bug; it is logged.

The studio runs this app beside viser in one process: ``create_app(shared_runner)`` and
``start_server_thread(app, host, port)`` (uvicorn in a thread; ``.stop()`` frees the port).
"""

from __future__ import annotations

import asyncio
import json
import logging
import socket
import threading
import time
from contextlib import asynccontextmanager
from dataclasses import dataclass
from typing import Annotated, Any, Literal

import anyio
from fastapi import Body, FastAPI, HTTPException, Request
from fastapi.exceptions import RequestValidationError, ResponseValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field

import robots
from app.io import field_path
from app.jobs import (
    JobInfo,
    JobRunner,
    RunnerBusy,
    check_available,
    default_time_limit,
    default_workers,
)
from planner.errors import ScenarioError
from planner.plan import Plan
from planner.scenario import Scenario
from terrains import scenarios as builtin

log = logging.getLogger(__name__)

#: request bodies larger than this are refused with 413 [bytes]
MAX_BODY_BYTES = 2 * 1024 * 1024
#: extra wait of a synchronous request beyond its job's time limit [s]
SYNC_MARGIN_S = 5.0
#: no job submitted through the API runs longer than this by default [s]
MAX_JOB_S = 900.0
API_VERSION = "1"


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
    """A job's state as the API shows it (``result`` only on ``GET /jobs/{id}``)."""

    id: str
    kind: Literal["plan", "check"]
    state: Literal["queued", "running", "done", "failed", "cancelled"]
    progress: float
    message: str
    error: str | None
    name: str  # scenario name of the payload
    time_limit_s: float
    created: float  # UNIX time [s]
    started: float | None
    finished: float | None
    result: dict[str, Any] | None = None  # the plan / check document when done
    # while a plan runs: the best plan so far (the anytime first plan, footsteps only)
    interim: dict[str, Any] | None = None


class PlanJob(ApiModel):
    kind: Literal["plan"]
    document: Scenario
    time_limit_s: Annotated[float, Field(gt=0, le=7200)] | None = None  # wall [s]


class CheckJob(ApiModel):
    kind: Literal["check"]
    document: Plan
    time_limit_s: Annotated[float, Field(gt=0, le=7200)] | None = None  # wall [s]


JobRequest = Annotated[PlanJob | CheckJob, Field(discriminator="kind")]


class ScenarioSummary(BaseModel):
    name: str
    robot: str
    description: str
    regions: int
    max_footsteps: int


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


def _view(info: JobInfo, *, result: bool) -> JobView:
    d = info.to_dict(result=result)
    d.pop("pid", None)
    return JobView(**d)


# ------------------------------------------------------------------ body limit / JSON guard


class BodyGuard:
    """ASGI middleware: refuse bodies over ``max_bytes`` (413) and JSON that cannot be parsed
    safely (too deep, integers too long: 422), before FastAPI sees them.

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
        if body:
            problem = _json_problem(body)
            if problem is not None:
                await _send_json(send, 422, problem)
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


def _json_problem(body: bytes) -> dict | None:
    """A 422 body if ``body`` is not parseable JSON, else None (parse errors named by place)."""
    try:
        json.loads(body)
    except json.JSONDecodeError as e:
        return _problem(
            ["body"], f"malformed JSON at line {e.lineno} column {e.colno}: {e.msg}", "json_invalid"
        )
    except RecursionError:
        return _problem(["body"], "JSON nested too deeply", "json_invalid")
    except (ValueError, UnicodeDecodeError) as e:  # e.g. integers over the digit limit
        return _problem(["body"], f"JSON not acceptable: {e}", "json_invalid")
    return None


def _problem(loc: list, msg: str, type_: str) -> dict:
    return {"detail": [{"loc": loc, "field": "(body)", "msg": msg, "type": type_}]}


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
) -> FastAPI:
    """The REST app.

    Args:
        runner: the job runner, shared with the studio; without one the app owns its own
            (created now, shut down with the app's lifespan).
        max_body_bytes: larger request bodies get 413.
        max_job_s: cap on any job's wall-time limit [s] (the default limit follows the
            scenario's solver time limit, see :func:`app.jobs.default_time_limit`).
    """
    owned = runner is None
    jobs = runner if runner is not None else JobRunner(max_workers=default_workers())
    started = time.time()

    @asynccontextmanager
    async def lifespan(_app: FastAPI):
        yield
        if owned:
            await anyio.to_thread.run_sync(jobs.shutdown)

    app = FastAPI(
        title="legstudio",
        version=API_VERSION,
        summary="Footstep, gait and robust CoM planning for legged robots on rough terrain.",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else "",
        lifespan=lifespan,
    )
    app.state.runner = jobs
    app.add_middleware(BodyGuard, max_bytes=max_body_bytes)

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

    async def _wait(job_id: str, timeout: float) -> JobInfo:
        return await anyio.to_thread.run_sync(jobs.wait, job_id, timeout)

    def _limit(kind: str, payload: dict, asked: float | None = None) -> float:
        return min(max_job_s, asked if asked is not None else default_time_limit(kind, payload))

    async def _run_sync(kind: Literal["plan", "check"], payload: dict, limit: float) -> dict:
        job_id = jobs.submit(kind, payload, time_limit_s=limit)
        try:
            info = await _wait(job_id, limit + SYNC_MARGIN_S)
        except asyncio.CancelledError:  # the client went away: stop the solve
            await anyio.to_thread.run_sync(jobs.cancel, job_id)
            raise
        if info.state == "done" and info.result is not None:
            return info.result
        if not info.final:  # should not happen: the runner enforces the limit
            jobs.cancel(job_id)
            raise HTTPException(504, detail=f"{kind} job {job_id} did not finish in {limit:g} s")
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
    async def post_plan(scenario: Annotated[Scenario, Body()]) -> Any:
        """Scenario document → plan document. Infeasible scenarios answer 200 with
        ``status: "infeasible"`` and a message saying why."""
        payload = scenario.model_dump(mode="json")
        return await _run_sync("plan", payload, _limit("plan", payload))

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
    async def post_check(plan: Annotated[Plan, Body()]) -> Any:
        """Plan document → check document (``legstudio.check/1``)."""
        if not check_available():
            raise HTTPException(
                501, detail="the MuJoCo check (sim.check) is not available in this build"
            )
        payload = plan.model_dump(mode="json")
        return await _run_sync("check", payload, _limit("check", payload))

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
        payload = request.document.model_dump(mode="json")
        limit = _limit(request.kind, payload, request.time_limit_s)
        job_id = jobs.submit(request.kind, payload, time_limit_s=limit)
        view = _view(jobs.get(job_id), result=False)
        return JSONResponse(
            status_code=202,
            content=view.model_dump(mode="json"),
            headers={"Location": f"/jobs/{job_id}"},
        )

    @app.get("/jobs", response_model=list[JobView], summary="Every kept job (no results)")
    def list_jobs() -> list[JobView]:
        return [_view(i, result=False) for i in jobs.list()]

    @app.get(
        "/jobs/{job_id}",
        response_model=JobView,
        responses={404: {"model": Problem}},
        summary="A job's state, progress and result",
    )
    def get_job(job_id: str) -> JobView:
        try:
            return _view(jobs.get(job_id), result=True)
        except KeyError:
            raise _no_job(job_id) from None

    @app.delete(
        "/jobs/{job_id}",
        response_model=JobView,
        responses={404: {"model": Problem}},
        summary="Cancel a job (its worker process is stopped)",
    )
    async def delete_job(job_id: str) -> JobView:
        try:
            info = await anyio.to_thread.run_sync(jobs.cancel, job_id)
        except KeyError:
            raise _no_job(job_id) from None
        return _view(info, result=False)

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
                    max_footsteps=doc.get("max_footsteps", 24),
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


def run_server(port: int = 8000, host: str = "127.0.0.1", *, workers: int | None = None) -> None:
    """``legstudio serve``: the REST API alone, in the foreground (Ctrl-C stops it)."""
    import uvicorn

    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    runner = JobRunner(max_workers=workers or default_workers())
    try:
        uvicorn.run(create_app(runner), host=host, port=port, log_level="info")
    finally:
        runner.shutdown()
