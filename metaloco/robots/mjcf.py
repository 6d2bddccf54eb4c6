"""MJCF builder: a RobotSpec becomes a self-contained MuJoCo model (XML text, deterministic).

Names the environment relies on: free joint ``root``; bodies ``base``, ``{LEG}_hip``, ``{LEG}_thigh``,
``{LEG}_calf``, ``{LEG}_foot``; joints ``{LEG}_{hip,thigh,calf}_joint``; geoms ``floor`` and ``{LEG}_foot``;
sites ``{LEG}_foot_site`` and ``imu``; keyframe ``home``. Sensors, in this order: foot positions (4 x 3, world),
foot linear velocities (4 x 3, world), floor contacts inside each foot region (4; the site
``{LEG}_foot_region``, a sphere of the foot radius plus ``FOOT_REGION_MARGIN`` around the foot centre), floor
contacts of the whole robot (1), floor contacts of each leg's subtree from its hip body down (4), floor contacts
of each leg's subtree from its calf body down (4: what tells a shin from a thigh). The fall rule built on them is
``metaloco.envs.falls``. The importer adds the same sensors (``contract_sensors``).

MuJoCo's automatic reset on a diverging state is disabled: the environment detects the divergence itself
(non-finite or huge state), resets that environment alone and counts it.

MjData gets a 4 MB arena (``ARENA_BYTES``; MuJoCo sizes it at 14 MB by default): a stance uses 19 KB, but a
robot on terrain may lie with its shins on the steps (the fall rule lets them touch), and a model that overflows
its arena stops the whole process. ANYmal-C tumbled onto 0.5 h0 stairs uses up to 1.4 MB (736 contacts); 256 KB
ended a training run at 149 contacts. The batched step runs as fast with 4 MB as with 256 KB (docs/benchmarks.md).

Robot geoms collide with the floor only (contype 2 / conaffinity 1 against the floor's 1 / 2). Joints carry
damping and armature; dry friction loss is left to domain randomization because its 12 extra constraint
rows cost about 11% of the physics step (measured with mj_step on Go1).
"""

from __future__ import annotations

import mujoco

from metaloco import JOINTS, LEGS
from metaloco.robots.spec import RobotSpec, leg_signs
from metaloco.terrain.randomized import hfield_xml

SENSOR_LAYOUT = {"foot_pos": (0, 12), "foot_vel": (12, 24), "foot_contact": (24, 28), "robot_contact": (28, 29),
                 "leg_contact": (29, 33), "calf_contact": (33, 37)}
NSENSOR = 37
ARENA_BYTES = 4 * 1024 * 1024  # each MjData's arena: contacts, constraints and the solver's stack
FOOT_REGION_MARGIN = 0.03  # m beyond the foot radius: the foot region of the fall rule (metaloco.envs.falls)


def contract_sensors() -> list[tuple[str, dict[str, str]]]:
    """The sensors of the model contract, in ``SENSOR_LAYOUT`` order, as (MJCF tag, attributes)."""
    sensors = [("framepos", {"name": f"{leg}_foot_pos", "objtype": "site", "objname": f"{leg}_foot_site"})
               for leg in LEGS]
    sensors += [("framelinvel", {"name": f"{leg}_foot_vel", "objtype": "site", "objname": f"{leg}_foot_site"})
                for leg in LEGS]
    sensors += [("contact", {"name": f"{leg}_foot_contact", "site": f"{leg}_foot_region", "geom2": "floor",
                             "data": "found"}) for leg in LEGS]
    sensors.append(("contact", {"name": "robot_contact", "subtree1": "base", "geom2": "floor", "data": "found"}))
    sensors += [("contact", {"name": f"{leg}_leg_contact", "subtree1": f"{leg}_hip", "geom2": "floor",
                             "data": "found"}) for leg in LEGS]
    sensors += [("contact", {"name": f"{leg}_calf_contact", "subtree1": f"{leg}_calf", "geom2": "floor",
                             "data": "found"}) for leg in LEGS]
    return sensors


def foot_region_site(leg: str, foot_radius: float) -> dict[str, str]:
    """Attributes of the foot-region site, a child of the body ``{leg}_foot`` centred on the foot."""
    return {"name": f"{leg}_foot_region", "type": "sphere", "size": f"{foot_radius + FOOT_REGION_MARGIN:.6g}",
            "group": "5"}


def _attrs(attrs: dict[str, str]) -> str:
    return " ".join(f'{k}="{v}"' for k, v in attrs.items())


def _f(*values: float) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def cuboid_inertia(mass: float, lx: float, ly: float, lz: float) -> tuple[float, float, float]:
    """Principal inertia of a solid cuboid in its own frame, ``m/12 * (ly^2+lz^2, lx^2+lz^2, lx^2+ly^2)``.

    The paper prints off-diagonal terms ``m*l_x*l_y``; in the cuboid's own frame the products of inertia
    vanish, and with those terms the matrix is not positive definite, so the diagonal form is used.
    """
    return (mass / 12 * (ly**2 + lz**2), mass / 12 * (lx**2 + lz**2), mass / 12 * (lx**2 + ly**2))


def robot_xml(robot: RobotSpec, terrain_height: float = 0.0) -> str:
    """The MJCF text of ``robot`` with a floor, PD position actuators and a ``home`` keyframe.

    The floor is a plane, or with ``terrain_height`` > 0 a height field of that elevation (m) whose heights
    the environment draws per slot (``metaloco.terrain.randomized``)."""
    bx, by, bz = robot.base_size
    legs = []
    for i, (leg, (sx, sy), hip) in enumerate(zip(LEGS, leg_signs(), robot.hip_positions())):
        legs.append(_leg_xml(robot, leg, sx, sy, hip, robot.leg_joint_range(i)))
    actuators = []
    for leg in LEGS:
        for j, joint in enumerate(JOINTS):
            actuators.append(
                f'    <position name="{leg}_{joint}" joint="{leg}_{joint}_joint" kp="{robot.kp:.6g}" '
                f'kv="{robot.kd:.6g}" forcerange="{_f(-robot.torque_limit[j], robot.torque_limit[j])}"/>'
            )
    sensors = [f"    <{tag} {_attrs(attrs)}/>" for tag, attrs in contract_sensors()]
    pose = robot.stance_pose
    qpos = _f(0, 0, robot.nominal_height, 1, 0, 0, 0, *pose)
    friction = _f(robot.foot_friction, 0.02, 0.01)
    hfield_asset, floor_shape = hfield_xml(terrain_height) if terrain_height > 0 else ("", 'type="plane" size="0 0 0.05"')
    floor_xml = (f'    <geom name="floor" {floor_shape} material="grid" contype="1" conaffinity="2" friction="{friction}"/>\n'
                 '    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true"/>\n')
    base_inertia = cuboid_inertia(robot.base_mass, bx, by, bz)
    return f"""<mujoco model="{robot.name}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="implicitfast"><flag autoreset="disable"/></option>
  <size memory="{ARENA_BYTES}"/>
  <visual><global offwidth="1280" offheight="720"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".25 .3 .35" rgb2=".35 .4 .45" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
{hfield_asset}  </asset>
  <default>
    <geom contype="2" conaffinity="1" condim="3" friction="{friction}"/>
  </default>
  <worldbody>
{floor_xml}    <body name="base" pos="0 0 {robot.nominal_height:.6g}">
      <freejoint name="root"/>
      <inertial pos="{robot.base_com_x:.6g} 0 0" mass="{robot.base_mass:.6g}" diaginertia="{_f(*base_inertia)}"/>
      <geom name="base" type="box" size="{_f(bx / 2, by / 2, bz / 2)}" rgba=".8 .5 .2 1"/>
      <site name="imu" pos="0 0 0"/>
{"".join(legs)}    </body>
  </worldbody>
  <actuator>
{chr(10).join(actuators)}
  </actuator>
  <sensor>
{chr(10).join(sensors)}
  </sensor>
  <keyframe>
    <key name="home" qpos="{qpos}" ctrl="{_f(*pose)}"/>
  </keyframe>
</mujoco>
"""


def _leg_xml(robot: RobotSpec, leg: str, sx: int, sy: int, hip: tuple[float, float, float],
             rng: dict[str, tuple[float, float]]) -> str:
    l1, l2 = robot.thigh_length, robot.calf_length
    tlx, tly, _ = robot.thigh_size
    clx, cly, _ = robot.calf_size
    r = robot.foot_radius
    damp = robot.joint_damping
    dyn = f'armature="{robot.joint_armature:.6g}"'
    hip_inertia = cuboid_inertia(robot.hip_mass, 2 * robot.hip_radius, robot.hip_width, 2 * robot.hip_radius)
    thigh_inertia = cuboid_inertia(robot.thigh_mass, tlx, tly, l1)
    calf_inertia = cuboid_inertia(robot.calf_mass, clx, cly, l2)
    foot_inertia = 0.4 * robot.foot_mass * r**2
    # The thigh's collision box stops short of the knee so a deeply bent knee is not a ground contact.
    thigh_geom_len = 0.8 * l1
    calf_geom_len = max(l2 - 2.5 * r, 0.5 * l2)
    return f"""      <body name="{leg}_hip" pos="{_f(*hip)}">
        <joint name="{leg}_hip_joint" axis="1 0 0" range="{_f(*rng["hip"])}" damping="{damp[0]:.6g}" {dyn}/>
        <inertial pos="0 0 0" mass="{robot.hip_mass:.6g}" diaginertia="{_f(*hip_inertia)}"/>
        <geom name="{leg}_hip" type="cylinder" size="{_f(robot.hip_radius, robot.hip_width / 2)}" zaxis="0 1 0" rgba=".3 .3 .3 1"/>
        <body name="{leg}_thigh" pos="{_f(0, sy * robot.hip_offset, 0)}">
          <joint name="{leg}_thigh_joint" axis="0 1 0" range="{_f(*rng["thigh"])}" damping="{damp[1]:.6g}" {dyn}/>
          <inertial pos="{_f(0, 0, -l1 / 2)}" mass="{robot.thigh_mass:.6g}" diaginertia="{_f(*thigh_inertia)}"/>
          <geom name="{leg}_thigh" type="box" pos="{_f(0, 0, -thigh_geom_len / 2)}" size="{_f(tlx / 2, tly / 2, thigh_geom_len / 2)}" rgba=".7 .7 .7 1"/>
          <body name="{leg}_calf" pos="{_f(0, 0, -l1)}">
            <joint name="{leg}_calf_joint" axis="0 1 0" range="{_f(*rng["calf"])}" damping="{damp[2]:.6g}" {dyn}/>
            <inertial pos="{_f(0, 0, -l2 / 2)}" mass="{robot.calf_mass:.6g}" diaginertia="{_f(*calf_inertia)}"/>
            <geom name="{leg}_calf" type="box" pos="{_f(0, 0, -calf_geom_len / 2)}" size="{_f(clx / 2, cly / 2, calf_geom_len / 2)}" rgba=".5 .5 .5 1"/>
            <body name="{leg}_foot" pos="{_f(0, 0, -l2)}">
              <inertial pos="0 0 0" mass="{robot.foot_mass:.6g}" diaginertia="{_f(foot_inertia, foot_inertia, foot_inertia)}"/>
              <geom name="{leg}_foot" type="sphere" size="{r:.6g}" rgba=".1 .1 .1 1"/>
              <site name="{leg}_foot_site" pos="0 0 0"/>
              <site {_attrs(foot_region_site(leg, r))}/>
            </body>
          </body>
        </body>
      </body>
"""


def build_model(robot: RobotSpec, terrain_height: float = 0.0) -> mujoco.MjModel:
    """The compiled MuJoCo model of ``robot`` (in memory, no files); see ``robot_xml`` for the floor."""
    return mujoco.MjModel.from_xml_string(robot_xml(robot, terrain_height))
