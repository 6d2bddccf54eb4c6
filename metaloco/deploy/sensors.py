"""What a robot measures each tick (``SensorReading``) and simulated sensor models: IMU noise and bias, encoder
noise and quantization, control latency (numpy only).

Units SI; joints in canonical order (SPEC 3); IMU vectors in the base frame. The IMU's orientation is the
base's attitude in a gravity-aligned frame whose yaw is the IMU's own (it drifts on a real robot; nothing
downstream depends on it). The accelerometer gives the specific force ``R^T (a - g)``: about (0, 0, 9.81)
for a robot at rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from metaloco import MetalocoError


@dataclass
class SensorReading:
    """One sample of a robot's sensors, stamped with the robot's clock."""

    t: float  # s
    joint_pos: np.ndarray  # (12,) rad, encoders
    joint_vel: np.ndarray  # (12,) rad/s
    imu_quat: np.ndarray  # (4,) w, x, y, z: base attitude (world z up)
    imu_gyro: np.ndarray  # (3,) rad/s, base frame
    imu_acc: np.ndarray  # (3,) m/s^2 specific force, base frame
    foot_contact: np.ndarray | None = None  # (4,) bool, where the robot senses contact; None: it does not

    @property
    def rotation(self) -> np.ndarray:
        """Base-to-world rotation matrix of ``imu_quat``."""
        return quat_to_matrix(self.imu_quat)

    @property
    def gravity(self) -> np.ndarray:
        """Unit gravity direction in the base frame ((0, 0, -1) when level), as the policy observes it."""
        return -self.rotation[2]


@dataclass(frozen=True)
class SensorConfig:
    """Noise (standard deviations), biases (standard deviations of a per-episode draw), resolution and latency.

    All zero: the ideal sensors, which read the simulator's state exactly.
    """

    gyro_noise: float = 0.0  # rad/s per sample
    gyro_bias: float = 0.0  # rad/s
    acc_noise: float = 0.0  # m/s^2 per sample
    acc_bias: float = 0.0  # m/s^2
    attitude_noise: float = 0.0  # rad per sample, roll and pitch of the IMU's orientation
    attitude_bias: float = 0.0  # rad, roll and pitch
    encoder_noise: float = 0.0  # rad per sample
    encoder_resolution: float = 0.0  # rad per count (0: continuous)
    joint_vel_noise: float = 0.0  # rad/s per sample
    latency: float = 0.0  # s from reading the sensors to the targets acting on the motors
    foot_contact: bool = False  # whether the robot reports foot contact

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if name != "foot_contact" and not (math.isfinite(value) and value >= 0):
                raise MetalocoError(f"sensor setting {name} must be a finite number >= 0, got {value}")


SENSOR_PRESETS = {
    "ideal": SensorConfig(),
    # A MEMS IMU with its onboard attitude filter, 14-bit joint encoders after the gearbox, velocities
    # differentiated from motor-side encoders, 10 ms from sensors to motors (half a policy step); no contact sensing.
    "realistic": SensorConfig(
        gyro_noise=0.02, gyro_bias=0.01, acc_noise=0.2, acc_bias=0.1, attitude_noise=0.003, attitude_bias=0.01,
        encoder_noise=2e-4, encoder_resolution=2 * math.pi / 2**14, joint_vel_noise=0.05, latency=0.01,
    ),
}


def sensor_config(name: str) -> SensorConfig:
    if name not in SENSOR_PRESETS:
        raise MetalocoError(f"unknown sensor preset '{name}'; known: {', '.join(SENSOR_PRESETS)}")
    return SENSOR_PRESETS[name]


class SensorModel:
    """Turns exact readings into measured ones: per-episode biases (drawn at construction), per-sample noise."""

    def __init__(self, config: SensorConfig, rng: np.random.Generator):
        self.config, self.rng = config, rng
        self.gyro_bias = rng.normal(0.0, config.gyro_bias, 3)
        self.acc_bias = rng.normal(0.0, config.acc_bias, 3)
        self.attitude_bias = np.r_[rng.normal(0.0, config.attitude_bias, 2), 0.0]

    def measure(self, exact: SensorReading) -> SensorReading:
        c, rng = self.config, self.rng
        q = exact.joint_pos + rng.normal(0.0, c.encoder_noise, 12)
        if c.encoder_resolution > 0:
            q = np.round(q / c.encoder_resolution) * c.encoder_resolution
        tilt = self.attitude_bias + np.r_[rng.normal(0.0, c.attitude_noise, 2), 0.0]
        return SensorReading(
            t=exact.t, joint_pos=q, joint_vel=exact.joint_vel + rng.normal(0.0, c.joint_vel_noise, 12),
            # The attitude error is a small rotation of the base frame (roll, pitch about the base axes).
            imu_quat=quat_multiply(exact.imu_quat, quat_from_rotvec(tilt)),
            imu_gyro=exact.imu_gyro + self.gyro_bias + rng.normal(0.0, c.gyro_noise, 3),
            imu_acc=exact.imu_acc + self.acc_bias + rng.normal(0.0, c.acc_noise, 3),
            foot_contact=exact.foot_contact if c.foot_contact else None,
        )


# ---- quaternions (w, x, y, z) ------------------------------------------------------------------------------
def quat_to_matrix(quat: np.ndarray) -> np.ndarray:
    w, x, y, z = np.asarray(quat, dtype=np.float64) / np.linalg.norm(quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw])


def quat_from_rotvec(v: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(v))
    if angle < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.r_[math.cos(angle / 2), np.sin(angle / 2) * np.asarray(v) / angle]
