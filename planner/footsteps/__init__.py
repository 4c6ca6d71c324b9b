"""Stage 1: the footstep and gait MIQP (thesis §3.2, §4.2.1), end to end from a scenario.

Module map (one constraint family per module, each naming its thesis equation):

* :mod:`.params` — the knobs (tuning guide); :mod:`.structure` — start/goal stances, indexing,
  region and yaw-segment pruning, big-M bounds (numpy only);
* :mod:`.variables` — the decision variables and Parameters;
* :mod:`.regions` (eq. 3.7–3.8), :mod:`.yaw` (eq. 3.9–3.12 + yaw rate), :mod:`.reach`
  (eq. 3.2–3.6 + left/right side), :mod:`.trim` (eq. 3.13), :mod:`.gait` (eq. 4.1–4.2 +
  support), :mod:`.terrain` (eq. 4.3–4.5, β of 4.7), :mod:`.objective` (eq. 3.14–3.16,
  4.6–4.7);
* :mod:`.builder` only assembles them (cached per structure); :mod:`.solver` is the one small
  solver function; :mod:`.plan` reads a solution out and runs receding-horizon chunks.

Public API: :func:`plan_footsteps`.
"""

from planner.footsteps.params import FootstepParams
from planner.footsteps.plan import plan_footsteps

__all__ = ["FootstepParams", "plan_footsteps"]
