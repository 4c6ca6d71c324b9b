"""Load a sweep's robots in the local engine's fork server (like app/warm.py for the studio).

Each case runs in a fresh worker process forked from the fork server (app/sweep/engine.py);
a robot model (``robots.load``: URDF, pinocchio, derived reach) took ~0.6 s in every one of
them. :func:`app.sweep.engine.run_local` sets :data:`WARM_ENV` to the sweep's robots before the
fork server starts, which imports this module: the workers inherit the loaded models.
Nothing here may stop the fork server: a failure is logged and ignored.
"""

from __future__ import annotations

import gc
import logging
import os

WARM_ENV = "LEGSTUDIO_SWEEP_ROBOTS"  # comma-separated robot ids
log = logging.getLogger(__name__)

if os.environ.get(WARM_ENV):
    try:
        import robots

        for rid in os.environ[WARM_ENV].split(","):
            if rid in robots.available():
                robots.load(rid)
    except Exception:  # never take the fork server down
        log.exception("loading the robots %s failed", os.environ.get(WARM_ENV))
    gc.freeze()  # the children neither scan nor copy the loaded models (app/warm.py)
