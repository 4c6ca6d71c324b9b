"""The MuJoCo check: does the plan walk? (``sim.check.check_plan``; see docs/check.md).

``scene`` builds the terrain and the robot, ``reference`` reads the plan as functions of time,
``controller`` tracks it (IK + feed-forward forces + foot placement, gains in ``gains``),
``check`` runs it and measures the verdict (document in ``document``), ``handmade`` builds test
plans without the optimisers, ``plots`` draws a recording.
"""

import numerics  # noqa: F401  (first: pins the floating-point kernels before numpy loads)
