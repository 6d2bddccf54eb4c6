"""State estimator: base height and base linear velocity from stance-leg kinematics fused with the IMU (numpy only).

A linear Kalman filter over the base position and velocity and the four foot positions, all in the IMU's
gravity-aligned world frame (the usual legged-robot filter, as on the MIT Cheetah 3), and the accelerometer's
bias in the base frame (it also takes up a constant attitude error's leak of gravity):

- predict with the accelerometer less its bias, rotated by the IMU's attitude, plus gravity; the bias walks
  slowly; feet stay put, loosely in stance (slip) and freely in swing;
- correct with, per foot, its position relative to the base from the joint encoders (forward kinematics of
  ``RobotDescription``), and for feet in stance the base velocity it implies, ``v = -R (w x p + J dq)`` less
  the roll of the round foot about its contact point, and, on flat ground (``flat_ground``), its height: the
  foot centre one (loaded) foot radius above the ground at z = 0.

Stance comes from the gait phase (``phi`` in ``[0, pi)``; trust ramps up after touch-down and down before
lift-off, where the real contact is least certain) and, where the robot reports it, foot contact (no contact,
no trust). A stance measurement's variance is divided by its trust. Before the gait clock runs (standing, the
soft start) every foot is in stance.

Inputs: a ``SensorReading`` per tick (any rate; the filter uses the readings' time stamps). Outputs: base
height above the ground (m) and base linear velocity in the base frame (m/s), as the policy observes them.

On flat ground the height is the filter's base height above z = 0. On ground that is not (``flat_ground`` False:
stairs, slopes) no foot is assumed at z = 0; the height is the base's above its stance feet's sphere bottoms
(trust-weighted), what training measures it from (the mean ground under the feet), and the vertical position
itself may drift without changing it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from metaloco import MetalocoError
from metaloco.deploy.description import RobotDescription, cross
from metaloco.deploy.sensors import SensorReading

GRAVITY = np.array([0.0, 0.0, -9.81])
MIN_TRUST = 1e-3  # below this a foot's stance rows are left out of the update
NX = 21  # base position (3), base velocity (3), four feet (12), accelerometer bias (3)


@dataclass(frozen=True)
class EstimatorConfig:
    """Noise densities of the filter (standard deviations; process terms per square root of a second)."""

    acc_noise: float = 0.1  # m/s^2 / sqrt(s): accelerometer noise on the velocity
    acc_bias_noise: float = 0.05  # m/s^2 / sqrt(s): drift of the accelerometer bias
    acc_bias_prior: float = 0.2  # m/s^2: the bias before any measurement
    base_noise: float = 0.01  # m / sqrt(s): base position beyond v dt
    stance_foot_noise: float = 0.1  # m / sqrt(s): slip of a foot in stance, and stance off the gait schedule
    swing_foot_noise: float = 5.0  # m / sqrt(s): a foot in swing goes where its leg takes it
    kinematics_noise: float = 0.005  # m: foot position from encoders and link lengths
    foot_vel_noise: float = 0.3  # m/s: base velocity from one stance foot (joint velocity noise, contact transients)
    foot_height_noise: float = 0.01  # m: a stance foot's centre over flat ground
    touchdown_ramp: float = 0.3  # fraction of the stance phase over which trust rises after touch-down
    liftoff_ramp: float = 0.2  # fraction of the stance phase over which trust falls before lift-off
    flat_ground: bool = True  # stance feet rest on z = 0; False: any ground, the height above the stance feet

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if name == "flat_ground":
                continue
            if not (math.isfinite(value) and value > 0):
                raise MetalocoError(f"estimator setting {name} must be positive, got {value}")
        if self.touchdown_ramp + self.liftoff_ramp > 1:
            raise MetalocoError("touchdown_ramp + liftoff_ramp must not exceed the stance (1), got "
                                f"{self.touchdown_ramp} + {self.liftoff_ramp}")


@dataclass(frozen=True)
class Estimate:
    base_height: float  # m above the ground
    base_lin_vel: np.ndarray  # (3,) m/s, base frame
    trust: np.ndarray  # (4,) stance trust used for this update, per foot


class StateEstimator:
    """Kalman filter of the module docstring. ``update`` once per reading; ``reset`` when the robot is placed anew."""

    def __init__(self, robot: RobotDescription, config: EstimatorConfig | None = None):
        self.robot, self.config = robot, config or EstimatorConfig()
        c = self.config
        # Measurement rows: relative foot positions (12), stance foot velocities (12), stance foot heights (4).
        h = np.zeros((28, NX))
        for i in range(4):
            h[3 * i:3 * i + 3, 6 + 3 * i:9 + 3 * i] = np.eye(3)
            h[3 * i:3 * i + 3, 0:3] = -np.eye(3)
            h[12 + 3 * i:15 + 3 * i, 3:6] = np.eye(3)
            h[24 + i, 8 + 3 * i] = 1.0
        self._h = h
        self._base_var = np.concatenate([np.full(12, c.kinematics_noise**2), np.full(12, c.foot_vel_noise**2),
                                         np.full(4, c.foot_height_noise**2)])
        self._process = np.concatenate([np.full(3, c.base_noise**2), np.full(3, c.acc_noise**2), np.zeros(12),
                                        np.full(3, c.acc_bias_noise**2)])
        self._f = np.eye(NX)
        self._f_noise = np.array([c.swing_foot_noise**2, c.stance_foot_noise**2])
        self.reset()

    def reset(self) -> None:
        """Forget the state: the next reading initializes it (all feet on the ground, base at rest)."""
        self.x = np.zeros(NX)
        self.p = np.eye(NX)
        self.t: float | None = None
        self.last: Estimate | None = None

    def stance_trust(self, phase: np.ndarray | None, contact: np.ndarray | None) -> np.ndarray:
        """Per-foot trust in [0, 1] that a foot is in stance, from the gait phase (None: standing) and contact."""
        if phase is None:
            trust = np.ones(4)
        else:
            frac = np.asarray(phase, dtype=np.float64) / math.pi  # stance: [0, 1)
            c = self.config
            trust = np.where(frac >= 0, np.clip(np.minimum(frac / c.touchdown_ramp, (1.0 - frac) / c.liftoff_ramp),
                                                0.0, 1.0), 0.0)
        if contact is not None:
            trust = trust * (np.asarray(contact) > 0)
        return trust

    def update(self, reading: SensorReading, phase: np.ndarray | None = None) -> Estimate:
        """Fuse one reading; ``phase`` is the gait phase per leg at ``reading.t`` (None while standing)."""
        rot = reading.rotation
        feet, jac, axes = self.robot.kinematics(reading.joint_pos)
        feet_world = feet @ rot.T
        trust = self.stance_trust(phase, reading.foot_contact)
        if self.t is None:
            self._initialize(feet_world)
        else:
            dt = float(reading.t) - self.t
            if not dt >= 0:
                raise MetalocoError(f"sensor readings must come in time order (got t={reading.t} after {self.t})")
            self._predict(dt, rot, np.asarray(reading.imu_acc, dtype=np.float64), trust)
        self.t = float(reading.t)
        dq = np.asarray(reading.joint_vel, dtype=np.float64).reshape(4, 3)
        omega = np.asarray(reading.imu_gyro, dtype=np.float64)
        # A stance foot rolls: its contact point rests, its centre moves with the foot's spin about that point.
        spin = omega + (dq[:, None, :] @ axes)[:, 0]
        centre_vel = cross(spin, self.robot.foot_radius * rot[2])  # rot[2]: world up in the base frame
        foot_vel = cross(omega, feet) + (jac @ dq[..., None])[..., 0] - centre_vel  # relative to the base
        z = np.concatenate([feet_world.reshape(-1), (-foot_vel @ rot.T).reshape(-1),
                            np.full(4, self.robot.foot_radius)])
        var = self._base_var.copy()
        stance = np.repeat(trust, 3)
        var[12:24] /= np.maximum(stance, MIN_TRUST)
        var[24:28] /= np.maximum(trust, MIN_TRUST)
        heights = trust if self.config.flat_ground else np.zeros(4)
        rows = np.flatnonzero(np.concatenate([np.ones(12), stance, heights]) >= MIN_TRUST)
        self._correct(self._h[rows], z[rows], var[rows])
        self.last = Estimate(base_height=self._height(trust), base_lin_vel=rot.T @ self.x[3:6], trust=trust)
        return self.last

    def _height(self, trust: np.ndarray) -> float:
        """The base height the policy observes: above z = 0 on flat ground, else above the stance feet (all four
        when none is in stance)."""
        if self.config.flat_ground:
            return float(self.x[2])
        weight = trust if trust.sum() >= MIN_TRUST else np.ones(4)
        feet = self.x[6:18].reshape(4, 3)[:, 2] - self.robot.foot_radius
        return float(self.x[2] - weight @ feet / weight.sum())

    def _initialize(self, feet_world: np.ndarray) -> None:
        height = float(np.mean(self.robot.foot_radius - feet_world[:, 2]))
        self.x = np.zeros(NX)
        self.x[2] = height
        self.x[6:18] = (self.x[0:3] + feet_world).reshape(-1)
        self.p = np.diag(np.concatenate([np.full(3, 1e-4), np.full(3, 1e-2), np.full(12, 1e-4),
                                         np.full(3, self.config.acc_bias_prior**2)]))

    def _predict(self, dt: float, rot: np.ndarray, acc: np.ndarray, trust: np.ndarray) -> None:
        acc_world = rot @ (acc - self.x[18:21]) + GRAVITY
        self.x[0:3] += self.x[3:6] * dt + 0.5 * acc_world * dt * dt
        self.x[3:6] += acc_world * dt
        f = self._f
        f[0:3, 3:6] = np.eye(3) * dt
        f[0:3, 18:21] = -0.5 * rot * dt * dt
        f[3:6, 18:21] = -rot * dt
        q = self._process.copy()
        q[6:18] = np.repeat(self._f_noise[(trust > 0).astype(int)], 3)
        self.p = f @ self.p @ f.T
        self.p[np.diag_indices(NX)] += q * dt

    def _correct(self, h: np.ndarray, z: np.ndarray, var: np.ndarray) -> None:
        ph = self.p @ h.T
        s = h @ ph
        s[np.diag_indices(len(var))] += var
        gain = np.linalg.solve(s, ph.T).T
        self.x += gain @ (z - h @ self.x)
        self.p = self.p - gain @ ph.T
        self.p = 0.5 * (self.p + self.p.T)
