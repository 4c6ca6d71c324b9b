"""``legstudio studio``: the viser server and the REST API in one process, one job runner."""

from __future__ import annotations

import os
import time
from pathlib import Path

import viser

from app.studio.base import json_dict
from terrains import scenarios as builtin


def run_studio(
    port: int = 8080,
    api_port: int | None = 8000,
    scenario: str = "stepping_stones-littledog",
    host: str = "127.0.0.1",
    *,
    block: bool = True,
    runner=None,
):
    """Start the studio and the REST API on ``api_port`` (one job runner); print the address.

    ``scenario`` is a built-in name or a scenario file (e.g. a sweep's failed case): a file is
    validated first (``ScenarioError`` names the field) and listed in the scenario dropdown as
    ``file: NAME``.

    With ``block=False`` returns ``(server, studio, runner)`` for tests and embedding.
    """
    doc: str | dict = scenario
    label = None
    if scenario not in builtin.names():
        from app.io import load_scenario

        doc = json_dict(load_scenario(scenario))  # a file (or a ScenarioError naming it)
        label = f"file: {Path(scenario).name}"
    if runner is None:
        from app.jobs import JobRunner
        from app.warm import WARM_ENV

        # the runner's fork server compiles this scenario's stage-1 problems before the first
        # job (app/warm.py): replans after moving start or goal then compile nothing
        if label is None:
            os.environ.setdefault(WARM_ENV, scenario)
        runner = JobRunner(max_workers=2)
    server = viser.ViserServer(host=host, port=port, verbose=False)
    from app.studio import Studio

    studio = Studio(server, runner, doc, label=label)
    api_note, api = "", None
    if api_port is not None:
        from app import server as rest

        api = rest.start_server_thread(rest.create_app(runner), host=host, port=api_port)
        api_note = f"; REST API on {api.url}"
    print(f"legstudio studio: open http://{host}:{port} in a browser{api_note}", flush=True)
    if not block:
        return server, studio, runner
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        studio.close()
        server.stop()
        if api is not None:
            api.stop()
        if hasattr(runner, "shutdown"):
            runner.shutdown()
    return None
