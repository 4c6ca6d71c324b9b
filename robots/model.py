"""The planner-facing description of a legged robot.

Every built-in robot is a data folder under ``robots/<id>/`` (description, URDF/MJCF or the
generator's parameters, README with provenance). Loading one gives a :class:`RobotModel`, the
only thing the planner sees of a robot. Numbers that the kinematic model can tell (hip
offsets, nominal stance, reach, mass, inertia) are derived from it, not typed by hand.

Frames: ``B`` is the trunk (base) frame, x forward, y left, z up, origin at the base link
origin. ``W`` is the world frame, z up. Units: metres, radians, kilograms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from robots.frames import rot2


@dataclass(frozen=True)
class LegGeometry:
    """One leg as the planner sees it.

    Attributes:
        name: contract leg name (``LF RF LH RH`` or ``L1 R1 L2 R2 L3 R3``).
        hip_B: hip (first leg joint) position in the base frame [m], shape (3,).
        nominal_foot_B: nominal foot position in the base frame when standing at
            ``RobotModel.nominal_height`` [m], shape (3,); its z is ``-nominal_height``
            plus the hip/base offset, i.e. the foot lies on the ground.
        reach_radius: radius of the largest horizontal disc centred at the nominal foot,
            at nominal height, that lies inside the sampled foot workspace [m] (thesis §3.2.1:
            "polígono inscrito en el mayor círculo ... contenido en el espacio de trabajo").
        reach_box_B: (lo, hi) corners, relative to ``nominal_foot_B``, of the largest
            axis-aligned box (base frame, x-y at nominal height) inside the sampled
            workspace [m], each shape (2,).
        side: +1 for a left leg, -1 for a right leg (the sign of its hip's y).
        max_reach: radius of a ball around ``reach_centre_B`` of foot-centre positions the
            leg reaches [m] (the leg-length bound of stage 2; 0: unknown, no bound;
            :func:`robots.derive.reach_ball`).
        reach_centre_B: its centre in the base frame [m], (3,) (None: ``hip_B``).
        joint_names: the leg's joint names in the kinematic model, hip to foot.
        foot_frame: name of the foot frame in the kinematic model.
    """

    name: str
    hip_B: np.ndarray
    nominal_foot_B: np.ndarray
    reach_radius: float
    reach_box_B: tuple[np.ndarray, np.ndarray]
    side: int
    joint_names: tuple[str, ...] = ()
    max_reach: float = 0.0
    reach_centre_B: np.ndarray | None = None

    @property
    def reach_centre(self) -> np.ndarray:
        """``reach_centre_B`` or, when unset, ``hip_B`` [m]."""
        return self.hip_B if self.reach_centre_B is None else self.reach_centre_B

    foot_frame: str = ""


@dataclass(frozen=True)
class RobotModel:
    """A legged robot: legs in contract order, mass properties and limits.

    Attributes:
        id: built-in id (``littledog``, ``hexapod``, ``go2``).
        title: human-readable name.
        legs: the legs in contract order (quadruped ``LF RF LH RH``; hexapod
            ``L1 R1 L2 R2 L3 R3``).
        mass: total mass [kg].
        inertia_B: composite rotational inertia about the CoM, base axes [kg m^2], (3, 3).
        com_B: CoM position in the base frame at the nominal stance [m], (3,).
        nominal_height: base origin height above the ground at the nominal stance [m].
        dz_max: largest height change of one foot between consecutive footholds [m]
            (thesis eq. 3.6).
        swing_height: default swing apex above the higher of lift-off and touch-down [m].
        foot_radius: radius of the spherical foot [m].
        urdf_path: URDF of the robot (generated or shipped), or None.
        package_dirs: directories to resolve ``package://`` URIs of the URDF.
        q_nominal: joint positions of the nominal stance, keyed by joint name [rad].
        provenance: where the numbers come from (one line; the folder README has more).
    """

    id: str
    title: str
    legs: tuple[LegGeometry, ...]
    mass: float
    inertia_B: np.ndarray
    com_B: np.ndarray
    nominal_height: float
    dz_max: float
    swing_height: float
    foot_radius: float
    urdf_path: Path | None = None
    package_dirs: tuple[Path, ...] = ()
    q_nominal: dict[str, float] = field(default_factory=dict)
    provenance: str = ""

    @property
    def swing_duration(self) -> float:
        """Default swing time of one gait phase [s]: ``2 sqrt(h / g)`` (h the nominal height)
        rounded to 0.1 s, at most the thesis' 0.4 s -- LittleDog and the hexapod 0.2 s, go2
        0.4 s. In two-foot support the CoM is an inverted pendulum about the support line with
        time constant ``sqrt(h / g)`` (0.12 s for LittleDog), so a tracking error grows
        ~e^(T / sqrt(h/g)) over a swing of T (docs/design-notes.md, "swing_duration")."""
        return float(min(0.4, round(2.0 * (self.nominal_height / 9.81) ** 0.5, 1)))

    @property
    def leg_names(self) -> tuple[str, ...]:
        return tuple(leg.name for leg in self.legs)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Every leg joint, legs in contract order, hip to foot (MuJoCo's actuated joints)."""
        return tuple(j for leg in self.legs for j in leg.joint_names)

    @property
    def n_legs(self) -> int:
        return len(self.legs)

    def leg(self, name: str) -> LegGeometry:
        for leg in self.legs:
            if leg.name == name:
                return leg
        raise KeyError(f"robot {self.id!r} has no leg {name!r}; legs are {self.leg_names}")

    def reach_model(self, disc_sides: int) -> str:
        """``"box"`` or ``"disc"``: the reach region with the larger mean area over the legs,
        the robot's ``reach_box_B`` or the regular ``disc_sides``-gon inscribed in its
        ``reach_radius`` (stage 1's ``reach_model="auto"``, stage 2's reach polygons)."""
        lo = np.array([leg.reach_box_B[0] for leg in self.legs], dtype=float)
        hi = np.array([leg.reach_box_B[1] for leg in self.legs], dtype=float)
        rad = np.array([leg.reach_radius for leg in self.legs], dtype=float)
        box_area = float(np.mean(np.prod(hi - lo, axis=1)))
        disc_area = float(np.mean(0.5 * disc_sides * rad**2 * math.sin(2 * math.pi / disc_sides)))
        return "box" if box_area >= disc_area else "disc"

    def nominal_stance_W(self, xy: tuple[float, float] | np.ndarray, yaw: float) -> np.ndarray:
        """Nominal foot positions in the world for a base at ``xy`` with ``yaw`` [m], (n_legs, 3).

        The z component is relative to the ground (0); callers put the feet on terrain.
        """
        R = rot2(yaw)
        feet = np.array([leg.nominal_foot_B[:2] for leg in self.legs])
        xy_W = feet @ R.T + np.asarray(xy, dtype=float)
        return np.column_stack([xy_W, np.zeros(len(self.legs))])


class UnknownRobotError(ValueError):
    """The robot id is not one of the built-in robots."""
