"""A simulated robot behind the deploy-loop interface (``read_sensors``, ``send_targets``), in plain MuJoCo.

Takes a canonical model (the MJCF builder's or the importer's contract: joints ``{LEG}_{hip,thigh,calf}_joint``,
position actuators ``{LEG}_{joint}``, foot geoms ``{LEG}_foot``, keyframe ``home``). It is also the loop's clock:
``sleep_until`` advances the physics, so simulated time stands in for the wall clock. Sensors are computed from
MjData (encoders from qpos/qvel, the IMU from the free joint, foot contact from the contact list) and passed
through a ``SensorModel``; targets act ``latency`` seconds after they are sent (rounded to physics steps).
``describe_model`` measures the ``RobotDescription`` the runtime needs from the same model.
"""

from __future__ import annotations

import copy
import dataclasses
from collections import deque

import mujoco
import numpy as np

from metaloco import JOINTS, LEGS, MetalocoError
from metaloco.deploy.controller import RobotState
from metaloco.deploy.description import RobotDescription
from metaloco.deploy.sensors import SENSOR_PRESETS, SensorConfig, SensorModel, SensorReading, quat_to_matrix
from metaloco.envs.falls import CAUSES, contacts_above_feet, fall_code
from metaloco.robots.mjcf import SENSOR_LAYOUT
from metaloco.terrain.floor import HeightField

GRAVITY = np.array([0.0, 0.0, -9.81])
STAND_SECONDS = 1.0  # of holding the stance before the loaded foot radius is measured


def _ids(model: mujoco.MjModel, kind: mujoco.mjtObj, names: list[str]) -> np.ndarray:
    ids = [mujoco.mj_name2id(model, kind, n) for n in names]
    missing = [n for n, i in zip(names, ids) if i < 0]
    if missing:
        raise MetalocoError(f"not a canonical metaloco model (import it first): it has no {', '.join(missing[:3])}")
    return np.array(ids)


def _joint_names() -> list[str]:
    return [f"{leg}_{joint}_joint" for leg in LEGS for joint in JOINTS]


def describe_model(model: mujoco.MjModel, name: str | None = None) -> RobotDescription:
    """The runtime's description of a canonical model: kinematics at zero angles, limits, gains, stance.

    The foot radius is the loaded one: the height of the foot centres over the floor once the robot has stood
    on its stance for a second, so feet of any shape, and soft contacts that let them sink (published models
    sink by up to 2 cm), fit the filter's flat-ground measurement. On hardware the same number comes from the
    standing height measured once.
    """
    joints = _ids(model, mujoco.mjtObj.mjOBJ_JOINT, _joint_names())
    actuators = _ids(model, mujoco.mjtObj.mjOBJ_ACTUATOR, [f"{leg}_{j}" for leg in LEGS for j in JOINTS])
    feet = _ids(model, mujoco.mjtObj.mjOBJ_GEOM, [f"{leg}_foot" for leg in LEGS])
    key = _ids(model, mujoco.mjtObj.mjOBJ_KEY, ["home"])[0]
    base = int(model.jnt_bodyid[np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)[0]])
    qadr = model.jnt_qposadr[joints]
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    data.qpos[qadr] = 0.0
    mujoco.mj_kinematics(model, data)
    origin, rot = data.xpos[base].copy(), data.xmat[base].reshape(3, 3).copy()
    anchors = (data.xanchor[joints] - origin) @ rot
    axes = data.xaxis[joints] @ rot
    stance = model.key_qpos[key][qadr].copy()
    height = float(model.key_qpos[key][2])
    if not model.actuator_forcelimited[actuators].all():
        raise MetalocoError("every leg actuator needs a force range (the safety layer checks torques against it)")
    torque = np.abs(model.actuator_forcerange[actuators]).max(axis=1)
    desc = RobotDescription(
        name=name or "robot", anchors=anchors.reshape(4, 3, 3), axes=axes.reshape(4, 3, 3),
        feet=(data.geom_xpos[feet] - origin) @ rot, foot_radius=1.0,  # measured below, from the stance
        joint_lower=model.jnt_range[joints, 0].copy(), joint_upper=model.jnt_range[joints, 1].copy(),
        torque_limit=torque, kp=model.actuator_gainprm[actuators, 0].copy(),
        kd=-model.actuator_biasprm[actuators, 2].copy(), stance_pose=stance, nominal_height=height,
    )
    robot = MujocoRobot(model)
    robot.send_targets(stance, desc.kp, desc.kd)
    robot.sleep_until(STAND_SECONDS)
    d = robot.data
    feet_z = desc.foot_positions(d.qpos[qadr]) @ quat_to_matrix(d.qpos[3:7])[2]
    return dataclasses.replace(desc, foot_radius=max(float(d.qpos[2] + feet_z.mean()), 0.0))


class MujocoRobot:
    """One simulated robot, starting from its ``home`` keyframe; see the module docstring.

    ``ground_truth``: ``read_sensors`` returns the simulator's ``RobotState`` instead of a ``SensorReading``
    (the policy then sees what it saw in training). ``fell`` is the first fall cause of ``metaloco.envs.falls``
    seen at any physics step, or None.
    """

    def __init__(self, model: mujoco.MjModel, sensors: SensorConfig | None = None, seed: int = 0,
                 ground_truth: bool = False, nominal_height: float | None = None):
        if not (model.njnt and model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE):
            raise MetalocoError("not a canonical metaloco model (import it first): its first joint must be the free "
                                "joint of the base")
        model = copy.copy(model)  # send_targets writes the gains into it; the caller's model keeps its own
        self.model, self.data = model, mujoco.MjData(model)
        self.sensors = sensors or SENSOR_PRESETS["ideal"]
        self.noise = SensorModel(self.sensors, np.random.default_rng(seed))
        self.ground_truth = ground_truth
        joints = _ids(model, mujoco.mjtObj.mjOBJ_JOINT, _joint_names())
        self._qadr, self._dadr = model.jnt_qposadr[joints], model.jnt_dofadr[joints]
        self._act = _ids(model, mujoco.mjtObj.mjOBJ_ACTUATOR, [f"{leg}_{j}" for leg in LEGS for j in JOINTS])
        self._feet = _ids(model, mujoco.mjtObj.mjOBJ_GEOM, [f"{leg}_foot" for leg in LEGS])
        self._floor = _ids(model, mujoco.mjtObj.mjOBJ_GEOM, ["floor"])[0]
        self.ground = HeightField(model)
        key = _ids(model, mujoco.mjtObj.mjOBJ_KEY, ["home"])[0]
        mujoco.mj_resetDataKeyframe(model, self.data, key)
        mujoco.mj_forward(model, self.data)
        self.nominal_height = float(model.key_qpos[key][2]) if nominal_height is None else nominal_height
        self.latency_steps = round(self.sensors.latency / model.opt.timestep)
        self._pending: deque[tuple[int, np.ndarray, np.ndarray, np.ndarray]] = deque()
        self._step = 0
        self._acc_sum, self._acc_n = np.zeros(3), 0
        self.fell: str | None = None
        self.fell_at: float | None = None

    # ---- clock ---------------------------------------------------------------------------------------------
    def now(self) -> float:
        return float(self.data.time)

    def sleep_until(self, t: float) -> None:
        """Advance the physics until simulated time reaches ``t``."""
        while self.data.time < t - 1e-9:
            self._physics_step()

    # ---- robot interface -----------------------------------------------------------------------------------
    def read_sensors(self) -> SensorReading | RobotState:
        if self.ground_truth:
            return self.true_state()
        d = self.data
        quat = d.qpos[3:7].copy()
        # The accelerometer: mean specific force since the last reading (an IMU's delta-velocity output).
        acc = self._acc_sum / self._acc_n if self._acc_n else quat_to_matrix(quat).T @ -GRAVITY
        self._acc_sum, self._acc_n = np.zeros(3), 0
        exact = SensorReading(
            t=float(d.time), joint_pos=d.qpos[self._qadr].copy(), joint_vel=d.qvel[self._dadr].copy(),
            imu_quat=quat, imu_gyro=d.qvel[3:6].copy(), imu_acc=acc, foot_contact=self.foot_contact(),
        )
        return self.noise.measure(exact)

    def send_targets(self, q: np.ndarray, kp: np.ndarray, kd: np.ndarray) -> None:
        """Joint position targets with PD gains (12 each, canonical order), acting after the latency."""
        gains = [np.broadcast_to(np.asarray(g, dtype=np.float64), (12,)).copy() for g in (kp, kd)]
        self._pending.append((self._step + self.latency_steps, np.asarray(q, dtype=np.float64).copy(), *gains))
        self._apply_due()

    # ---- simulation ----------------------------------------------------------------------------------------
    def true_state(self) -> RobotState:
        d = self.data
        rot = quat_to_matrix(d.qpos[3:7])
        return RobotState(joint_pos=d.qpos[self._qadr].copy(), joint_vel=d.qvel[self._dadr].copy(),
                          base_height=self.base_height(), base_lin_vel=rot.T @ d.qvel[0:3],
                          base_ang_vel=d.qvel[3:6].copy(), gravity=-rot[2])

    def base_height(self) -> float:
        """Height of the base above the ground it stands on, the mean under its feet (the floor's z = 0 on a plane;
        as ``LocomotionEnv.base_height``)."""
        if self.ground.flat:
            return float(self.data.qpos[2])
        feet = self.data.sensordata[slice(*SENSOR_LAYOUT["foot_pos"])].reshape(4, 3)
        return float(self.data.qpos[2] - self.ground.height(feet[:, 0], feet[:, 1]).mean())

    def foot_contact(self) -> np.ndarray:
        """Whether each foot geom touches the floor now (4,)."""
        d = self.data
        pairs = np.stack([d.contact.geom1[:d.ncon], d.contact.geom2[:d.ncon]], axis=1)
        touching = pairs[(pairs == self._floor).any(axis=1)].reshape(-1)
        return np.isin(self._feet, touching)

    def _apply_due(self) -> None:
        while self._pending and self._pending[0][0] <= self._step:
            _, q, kp, kd = self._pending.popleft()
            m, a = self.model, self._act
            m.actuator_gainprm[a, 0] = kp
            m.actuator_biasprm[a, 1] = -kp
            m.actuator_biasprm[a, 2] = -kd
            self.data.ctrl[a] = q

    def _physics_step(self) -> None:
        d = self.data
        v0 = d.qvel[0:3].copy()
        mujoco.mj_step(self.model, d)
        self._step += 1
        if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            raise MetalocoError("the simulation diverged (non-finite state)")
        self._acc_sum += quat_to_matrix(d.qpos[3:7]).T @ ((d.qvel[0:3] - v0) / self.model.opt.timestep - GRAVITY)
        self._acc_n += 1
        if self.fell is None:
            base, legs = contacts_above_feet(d.sensordata, self.ground.uneven)
            code = int(fall_code(base, legs, d.qpos[3:7], self.base_height(), self.nominal_height))
            if code:
                self.fell, self.fell_at = CAUSES[code - 1], float(d.time)
        self._apply_due()
