"""The MuJoCo check: does the plan walk? (``sim.check.check_plan``; see docs/check.md).

``scene`` builds the terrain and the robot, ``reference`` reads the plan as functions of time,
``controller`` tracks it (IK + feed-forward forces + foot placement, gains in ``gains``),
``check`` runs it and measures the verdict (document in ``document``); the leg IK is
``robots.ik``. Hand-built test plans are a test fixture (tests/sim/handmade.py); the figures
of a recording are docs/check_plots.py.
"""

import numerics  # noqa: F401  (first: pins the floating-point kernels before numpy loads)
