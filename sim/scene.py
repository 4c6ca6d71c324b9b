"""The MuJoCo world of a scenario: terrain regions as solids plus the planner's robot.

Every convex footstep region becomes a convex prism: its polygon is the top face and each
vertex is extruded straight down by :data:`EXTRUDE_DEPTH` (a mesh geom; MuJoCo collides with its
convex hull, which is the prism itself). The region's friction coefficient μ (its own or the
scenario's) is the geom's sliding friction, and terrain geoms have contact priority so their
μ is the one MuJoCo uses against the feet. Gaps between regions are real gaps: the only other
solid is a floor :data:`FLOOR_DROP` below the lowest region, so a robot that steps into a gap
falls and the check sees it. When no region lies under the start pose the floor is raised to
z = 0 there instead (an unsupported start would otherwise be a fall by construction).

Frames: world z up; MuJoCo quaternions ``wxyz``. Units: m, kg, s.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from planner.scenario import Scenario
from robots.frames import yaw_quat_wxyz
from robots.mjcf import MjcfNames
from robots.model import RobotModel
from sim.gains import Gains, gains_for
from sim.model import TERRAIN_CONAFFINITY, TERRAIN_CONTYPE, robot_spec
from terrains.region import ConvexRegion

EXTRUDE_DEPTH = 0.2  # [m] how far each region's solid reaches below its top face
FLOOR_DROP = 0.5  # [m] the catch floor lies this far below the lowest region vertex
TIMESTEP = 0.001  # [s] MuJoCo integration step
#: stiff terrain contact (time constant 4 ms, critically damped; MuJoCo's default 20 ms lets a
#: foot sink ~4 mm under LittleDog's weight); the terrain's priority makes these the ones used
CONTACT_SOLREF = [0.004, 1.0]
CONTACT_SOLIMP = [0.95, 0.99, 0.001, 0.5, 2.0]


@dataclass
class Scene:
    """A compiled scenario world.

    Attributes:
        model: the compiled MuJoCo model.
        names: robot part names in the model.
        region_geoms: geom id of each scenario region (same order as ``scenario.regions``).
        floor_geom: geom id of the catch floor.
        floor_z: its height [m].
        trunk_body: body id of the trunk.
        foot_sites: site id per leg (contract order).
        foot_geoms: foot sphere geom id per leg.
        joint_qpos: qpos address per actuated joint (``names.joints`` order).
        joint_dof: dof address per actuated joint.
        actuators: actuator id per actuated joint.
        start_qpos: the robot at the start pose, nominal joints (``model.nq``,).
    """

    model: mujoco.MjModel
    names: MjcfNames
    region_geoms: list[int]
    floor_geom: int
    floor_z: float
    trunk_body: int
    foot_sites: list[int]
    foot_geoms: list[int]
    joint_qpos: np.ndarray
    joint_dof: np.ndarray
    actuators: np.ndarray
    start_qpos: np.ndarray


def prism_vertices(region: ConvexRegion, depth: float = EXTRUDE_DEPTH) -> np.ndarray:
    """The region polygon and its copy ``depth`` lower: the prism's vertices [m], (2n, 3)."""
    top = np.asarray(region.vertices, dtype=float)
    bottom = top - np.array([0.0, 0.0, depth])
    return np.vstack([top, bottom])


def terrain_height(regions: list[ConvexRegion], xy) -> float | None:
    """The highest region surface above horizontal point ``xy`` [m], None over a gap."""
    hs = [float(r.height_at(np.asarray(xy, float))) for r in regions if r.contains_xy(xy)]
    return max(hs) if hs else None


def add_terrain(
    spec: mujoco.MjSpec, regions: list[ConvexRegion], start_xy
) -> tuple[list[str], str, float]:
    """Add the region prisms and the catch floor to ``spec``; returns their geom names."""
    names = []
    for i, r in enumerate(regions):
        mesh = spec.add_mesh(name=f"region_{i}_mesh")
        mesh.uservert = prism_vertices(r).reshape(-1).tolist()
        g = spec.worldbody.add_geom(
            name=f"region_{i}",
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname=f"region_{i}_mesh",
            rgba=[0.55, 0.5, 0.45, 1.0],
        )
        g.friction = [r.mu, 0.005, 0.0001]
        g.priority = 1
        g.solref, g.solimp = CONTACT_SOLREF, CONTACT_SOLIMP
        g.contype, g.conaffinity = TERRAIN_CONTYPE, TERRAIN_CONAFFINITY
        names.append(g.name)
    under_start = terrain_height(regions, start_xy) is not None
    zmin = min(float(np.min(r.vertices[:, 2])) for r in regions)
    floor_z = zmin - FLOOR_DROP if under_start else 0.0
    add_floor(spec, floor_z, float(np.mean([r.mu for r in regions])))
    return names, "floor", floor_z


def add_floor(spec: mujoco.MjSpec, z: float, mu: float) -> None:
    """The catch floor ``"floor"``: a plane at height ``z`` [m] with friction ``mu`` and the
    terrain's contact settings."""
    f = spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 0.05],
        pos=[0, 0, z],
        rgba=[0.25, 0.27, 0.3, 1.0],
    )
    f.friction = [mu, 0.005, 0.0001]
    f.priority = 1
    f.solref, f.solimp = CONTACT_SOLREF, CONTACT_SOLIMP
    f.contype, f.conaffinity = TERRAIN_CONTYPE, TERRAIN_CONAFFINITY


def add_surface(spec: mujoco.MjSpec, regions: list[ConvexRegion], surface, mu: float):
    """The height field ``surface`` (:func:`sim.hfield.add_heightfield`) and the catch floor
    :data:`FLOOR_DROP` below its lowest point (and the regions'); returns the geom names as
    :func:`add_terrain` does."""
    from sim.hfield import add_heightfield  # (it imports this module's contact settings)

    name = add_heightfield(spec, surface, mu)
    h = surface.heights
    floor_z = float(np.nanmin(h)) - FLOOR_DROP
    if regions:
        floor_z = min(floor_z, min(float(np.min(r.vertices[:, 2])) for r in regions) - FLOOR_DROP)
    add_floor(spec, floor_z, mu)
    return [name], "floor", floor_z


def build_scene(
    scenario: Scenario, robot: RobotModel, gains: Gains | None = None, *, surface=None
) -> Scene:
    """Compile the scenario's terrain and ``robot`` standing at the start pose.

    ``gains`` (joint PD of the position actuators) default to :func:`sim.gains.gains_for`.
    ``surface`` (a :class:`terrains.heightmap.HeightMap`, e.g. the source of a segmented
    scenario, ``Scenario.terrain``): the terrain is that height field instead of the region
    prisms (:func:`sim.hfield.add_heightfield`; ``region_geoms`` then holds its one geom).
    """
    gains = gains or gains_for(robot)
    spec, names = robot_spec(robot, gains.kp, gains.kd)
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    regions = scenario.region_objects()
    if surface is None:
        region_names, floor_name, floor_z = add_terrain(spec, regions, scenario.start.xy)
    else:
        region_names, floor_name, floor_z = add_surface(spec, regions, surface, scenario.friction)
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    model = spec.compile()

    def gid(n: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n)

    jids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in names.joints]
    scene = Scene(
        model=model,
        names=names,
        region_geoms=[gid(n) for n in region_names],
        floor_geom=gid(floor_name),
        floor_z=floor_z,
        trunk_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, names.trunk),
        foot_sites=[
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in names.foot_sites
        ],
        foot_geoms=[gid(g) for g in names.foot_geoms],
        joint_qpos=np.array([model.jnt_qposadr[j] for j in jids]),
        joint_dof=np.array([model.jnt_dofadr[j] for j in jids]),
        actuators=np.array(
            [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in names.actuators]
        ),
        start_qpos=np.zeros(model.nq),
    )
    scene.start_qpos = start_qpos(scene, scenario, robot, regions)
    return scene


def start_qpos(
    scene: Scene, scenario: Scenario, robot: RobotModel, regions: list[ConvexRegion]
) -> np.ndarray:
    """The robot at the start pose: nominal joints, trunk at nominal height over the terrain."""
    q = scene.model.qpos0.copy()
    yaw = scenario.start.yaw
    feet = robot.nominal_stance_W(scenario.start.xy, yaw)
    hs = [terrain_height(regions, f[:2]) for f in feet]
    ground = (
        float(np.mean([h for h in hs if h is not None])) if any(h is not None for h in hs) else 0.0
    )
    q[0:2] = scenario.start.xy
    q[2] = ground + robot.nominal_height + 1e-3
    q[3:7] = yaw_quat_wxyz(yaw)
    for name, adr in zip(scene.names.joints, scene.joint_qpos):
        q[adr] = robot.q_nominal.get(name, 0.0)
    return q
