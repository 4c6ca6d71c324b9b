"""Controller and actuator gains: ONE set per robot, never per scenario.

Tuning guide. ``kp``/``kd`` are the joint PD of every leg joint (MuJoCo position actuators,
integrated implicitly, so stiff values are stable at a 1-2 ms step). The planned contact
forces enter as feed-forward torques, so ``kp`` only has to reject tracking errors: raise it
if stance feet sag or the trunk lags the planned CoM; lower it (or raise ``kd``) if the legs
chatter. ``armature`` (reflected rotor inertia) and ``damping`` are the joints' own, from the
robot description where it has them. The generated robots (``littledog``, ``hexapod``) take
their actuator numbers from ``robots/<id>/description.py`` (``kp``, ``kv``, ``armature``,
``damping``); ``go2`` uses the usual Go2 simulation gains.

Units: kp [N m/rad], kd [N m s/rad], armature [kg m^2], damping [N m s/rad].
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco


@dataclass(frozen=True)
class Gains:
    """The gains of one robot (see the module docstring for tuning).

    Attributes:
        kp: joint stiffness [N m/rad].
        kd: joint damping of the PD [N m s/rad].
        armature: rotor inertia added to every leg joint [kg m^2].
        damping: passive joint damping [N m s/rad].
        effort: torque limit [N m] used when the URDF gives none (0 = take the URDF's).
        base_kp: stiffness of the trunk-position correction added to the stance forces
            [N/m] (virtual spring on the CoM error, shared by the stance feet).
        base_kd: its damping [N s/m].
    """

    kp: float
    kd: float
    armature: float
    damping: float
    effort: float = 0.0
    base_kp: float = 0.0
    base_kd: float = 0.0

    def effort_limit(self, joint: str, model: mujoco.MjModel, jid: int) -> float:
        """Torque limit of ``joint`` [N m]: the URDF's effort if MuJoCo read one, else ours."""
        lo, hi = model.jnt_actfrcrange[jid]
        if bool(model.jnt_actfrclimited[jid]) and hi > lo:
            return float(max(abs(lo), abs(hi)))
        if self.effort > 0:
            return self.effort
        return 1e3  # [N m] effectively unlimited


def _from_description(robot_id: str, base_kp: float, base_kd: float) -> Gains:
    from robots.generate import description

    d = description(robot_id)
    return Gains(
        kp=d.kp,
        kd=d.kv,
        armature=d.armature,
        damping=d.damping,
        base_kp=base_kp,
        base_kd=base_kd,
    )


def gains_for(robot_id: str) -> Gains:
    """The one set of gains of a built-in robot."""
    if robot_id == "littledog":
        return _from_description("littledog", base_kp=300.0, base_kd=20.0)
    if robot_id == "hexapod":
        return _from_description("hexapod", base_kp=200.0, base_kd=15.0)
    if robot_id == "go2":
        return Gains(kp=40.0, kd=1.0, armature=0.01, damping=0.1, effort=23.7,
                     base_kp=1500.0, base_kd=100.0)  # fmt: skip
    raise KeyError(f"no gains for robot {robot_id!r}")
