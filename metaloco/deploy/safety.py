"""Safety layer between the policy and the motors: joint limits, a torque estimate check, a soft start, stops.

- Joint limits: targets are clipped into the joint ranges (less a margin).
- Torque estimate: a PD target asks for ``tau = kp (q* - q) - kd dq`` at the moment it is sent; targets are
  clipped so that estimate stays within the motors' limits (times a factor). The motor would saturate anyway;
  the check keeps a wild target from being sent at all and counts how often it happens.
- Soft start: from the pose the robot is in to the stance, on a smooth (cosine) path, then a hold while the
  estimator settles, with integral action that takes out the PD's sag; only then does the policy act.
- Stop: a non-finite reading or a base tilt beyond the limit ends the run in damping (kp 0, the robot's kd),
  the usual safe state of a legged robot's motors.
Numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from metaloco import MetalocoError
from metaloco.deploy.description import RobotDescription


@dataclass(frozen=True)
class SafetyConfig:
    soft_start: float = 1.0  # s from the measured pose to the stance
    settle: float = 0.5  # s holding the stance before the policy acts
    settle_gain: float = 5.0  # 1/s, integral action on the stance error while settling (0: plain PD sag)
    max_settle_offset: float = 0.3  # rad, bound of that integral offset
    max_tilt_deg: float = 50.0  # base tilt from upright that stops the robot
    joint_margin: float = 0.0  # rad kept inside each joint range
    torque_factor: float = 1.0  # allowed torque estimate, times the motors' limits

    def __post_init__(self) -> None:
        if not (self.soft_start >= 0 and self.settle >= 0 and 0 < self.max_tilt_deg <= 180):
            raise MetalocoError("safety: soft_start and settle must be >= 0 s and max_tilt_deg in (0, 180]")
        if not (self.settle_gain >= 0 and self.max_settle_offset >= 0):
            raise MetalocoError("safety: settle_gain and max_settle_offset must be >= 0")
        if not (self.joint_margin >= 0 and self.torque_factor > 0):
            raise MetalocoError("safety: joint_margin must be >= 0 and torque_factor > 0")


class Safety:
    """The checks of the module docstring for one robot; counts what it clipped."""

    def __init__(self, robot: RobotDescription, config: SafetyConfig | None = None):
        self.robot, self.config = robot, config or SafetyConfig()
        self.lower = robot.joint_lower + self.config.joint_margin
        self.upper = robot.joint_upper - self.config.joint_margin
        if not (self.lower < self.upper).all():
            raise MetalocoError(f"safety: joint margin {self.config.joint_margin} rad closes a joint range")
        self.tau = robot.torque_limit * self.config.torque_factor
        self.joint_clips = 0  # targets clipped by a joint limit
        self.torque_clips = 0  # targets clipped by the torque estimate

    def limit(self, targets: np.ndarray, joint_pos: np.ndarray, joint_vel: np.ndarray) -> np.ndarray:
        """Targets within the joint limits and the torque band around the measured state."""
        r = self.robot
        q = np.clip(np.asarray(targets, dtype=np.float64), self.lower, self.upper)
        self.joint_clips += int((q != targets).sum())
        lo = joint_pos + (-self.tau + r.kd * joint_vel) / r.kp
        hi = joint_pos + (self.tau + r.kd * joint_vel) / r.kp
        out = np.clip(q, lo, hi)
        self.torque_clips += int((out != q).sum())
        return out

    def soft_start_targets(self, start_pose: np.ndarray, elapsed: float) -> np.ndarray:
        """The soft start's target ``elapsed`` seconds in: from ``start_pose`` to the stance, then the stance."""
        duration = self.config.soft_start
        s = 1.0 if duration <= 0 else min(max(elapsed / duration, 0.0), 1.0)
        w = 0.5 - 0.5 * math.cos(math.pi * s)  # zero speed at both ends
        return np.clip((1 - w) * np.asarray(start_pose) + w * self.robot.stance_pose, self.lower, self.upper)

    def settle_targets(self, offset: np.ndarray, joint_pos: np.ndarray, dt: float) -> np.ndarray:
        """The settle's target: the stance plus ``offset``, which integrates the stance error (updated in place).

        PD alone leaves the robot sagging under its weight, lower and with bent knees, and the sag creeps on;
        the policy never started from there (training starts from the reference pose). The integral brings the
        joints to the stance itself before the policy takes over.
        """
        c = self.config
        offset += c.settle_gain * dt * (self.robot.stance_pose - np.asarray(joint_pos, dtype=np.float64))
        np.clip(offset, -c.max_settle_offset, c.max_settle_offset, out=offset)
        return np.clip(self.robot.stance_pose + offset, self.lower, self.upper)

    def stop_reason(self, joint_pos: np.ndarray, joint_vel: np.ndarray, gravity: np.ndarray) -> str | None:
        """Why the robot must stop now (None: it may go on)."""
        if not (np.isfinite(joint_pos).all() and np.isfinite(joint_vel).all() and np.isfinite(gravity).all()):
            return "non-finite sensor reading"
        if tilt_deg(gravity) > self.config.max_tilt_deg:
            return f"tilt beyond {self.config.max_tilt_deg:g} degrees"
        return None

    def damping(self, joint_pos: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Targets and gains of the stopped state: no stiffness, the robot's damping."""
        return np.asarray(joint_pos, dtype=np.float64), np.zeros(12), self.robot.kd


def tilt_deg(gravity: np.ndarray) -> float:
    """Angle (degrees) between the base's z axis and up, from the gravity direction in the base frame."""
    g = np.asarray(gravity, dtype=np.float64)
    return math.degrees(math.acos(float(np.clip(-g[2] / max(float(np.linalg.norm(g)), 1e-12), -1.0, 1.0))))
