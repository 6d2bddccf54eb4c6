"""What the runtime knows of one robot: leg kinematics (numpy FK and Jacobians), joint and torque limits, gains.

Each leg is a chain of three hinges in the canonical order (hip, thigh, calf; SPEC 3), described at the
reference pose where every joint angle is zero: each joint's anchor point and unit axis, and the foot centre,
all in the base frame (m). Forward kinematics is the product of exponentials of those screws, so the same
description fits the template's straight links and an imported robot's offsets and tilted axes alike.

A description is plain JSON (``save``/``load``), readable without torch or MuJoCo; ``metaloco.deploy.sim_robot``
measures one from a canonical MuJoCo model. Arrays are in leg order FR, FL, RR, RL.
"""

from __future__ import annotations

import functools
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from metaloco import LEGS, MetalocoError

FORMAT = "metaloco-robot-1"


def knees_of(stance_pose: np.ndarray) -> tuple[int, ...]:
    """Each leg's knee direction from a stance's 12 joint angles: -1 backward (a negative calf angle), +1 forward."""
    return tuple(1 if stance_pose[3 * i + 2] > 0 else -1 for i in range(4))


@dataclass(frozen=True)
class RobotDescription:
    """Leg kinematics, limits and gains of one robot (base frame, m, rad, N m)."""

    name: str
    anchors: np.ndarray  # (4, 3, 3) joint anchor points at the zero pose, per leg and joint
    axes: np.ndarray  # (4, 3, 3) unit joint axes at the zero pose (positive angle: right-hand rule)
    feet: np.ndarray  # (4, 3) foot centres at the zero pose
    foot_radius: float  # m, the foot sphere: its centre is this high over the ground in stance
    joint_lower: np.ndarray  # (12,) rad
    joint_upper: np.ndarray  # (12,) rad
    torque_limit: np.ndarray  # (12,) N m
    kp: np.ndarray  # (12,) N m / rad, the PD stiffness the robot runs with
    kd: np.ndarray  # (12,) N m s / rad
    stance_pose: np.ndarray  # (12,) rad, the pose the soft start ends in
    nominal_height: float  # m, base height of the stance pose on flat ground

    @property
    def knees(self) -> tuple[int, ...]:
        """Each leg's knee direction from its stance (``knees_of``)."""
        return knees_of(self.stance_pose)

    def __post_init__(self) -> None:
        shapes = {"anchors": (4, 3, 3), "axes": (4, 3, 3), "feet": (4, 3), "joint_lower": (12,),
                  "joint_upper": (12,), "torque_limit": (12,), "kp": (12,), "kd": (12,), "stance_pose": (12,)}
        for name, shape in shapes.items():
            value = np.asarray(getattr(self, name), dtype=np.float64)
            if value.shape != shape or not np.isfinite(value).all():
                raise MetalocoError(f"robot description '{self.name}': {name} must be {shape} finite numbers, "
                                    f"got shape {value.shape}")
            object.__setattr__(self, name, value)
        norms = np.linalg.norm(self.axes, axis=-1)
        if not np.allclose(norms, 1.0, atol=1e-6):
            raise MetalocoError(f"robot description '{self.name}': joint axes must be unit vectors")
        if not (self.joint_lower < self.joint_upper).all():
            raise MetalocoError(f"robot description '{self.name}': every joint needs lower < upper limit")
        if not ((self.torque_limit > 0).all() and (self.kp > 0).all() and (self.kd >= 0).all()):
            raise MetalocoError(f"robot description '{self.name}': torque limits and kp must be positive, kd >= 0")
        if not (self.foot_radius >= 0 and self.nominal_height > 0):
            raise MetalocoError(f"robot description '{self.name}': foot radius >= 0 and nominal height > 0 needed")

    # ---- kinematics ------------------------------------------------------------------------------------
    def foot_positions(self, joint_pos: np.ndarray) -> np.ndarray:
        """Foot centres in the base frame (4, 3) for joint angles (12,) in canonical order."""
        return self.kinematics(joint_pos)[0]

    def kinematics(self, joint_pos: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Foot centres (4, 3), their Jacobians d foot / d (hip, thigh, calf) (4, 3, 3) and the joint axes
        (4, 3, 3) at these angles, base frame. The foot's angular velocity relative to the base is
        ``sum_k axes[:, k] * dq_k``.

        Product of exponentials from the base outward: joint k turns everything below it about its axis,
        where the joints above it have carried that axis. Column k of the Jacobian is ``axis_k x (foot - anchor_k)``.
        """
        q = np.asarray(joint_pos, dtype=np.float64).reshape(4, 3)
        cos, sin = np.cos(q), np.sin(q)
        skew, outer = self._screws
        rot = np.broadcast_to(np.eye(3), (4, 3, 3))
        shift = np.zeros((4, 3))  # the accumulated rigid motion x -> rot x + shift
        axes, anchors = np.empty((4, 3, 3)), np.empty((4, 3, 3))
        for k in range(3):
            axes[:, k] = _apply(rot, self.axes[:, k])
            anchors[:, k] = _apply(rot, self.anchors[:, k]) + shift
            c, s = cos[:, k, None, None], sin[:, k, None, None]
            turn = c * np.eye(3) + s * skew[:, k] + (1 - c) * outer[:, k]  # Rodrigues
            # Compose with the turn about joint k's zero-pose screw: x -> a + turn (x - a).
            a = self.anchors[:, k]
            shift = shift + _apply(rot, a - _apply(turn, a))
            rot = rot @ turn
        feet = _apply(rot, self.feet) + shift
        jac = cross(axes, feet[:, None, :] - anchors).transpose(0, 2, 1)
        return feet, jac, axes

    @functools.cached_property
    def _screws(self) -> tuple[np.ndarray, np.ndarray]:
        """Per joint, the cross-product matrix of its axis and the axis's outer product (both (4, 3, 3, 3))."""
        x, y, z = self.axes[..., 0], self.axes[..., 1], self.axes[..., 2]
        zero = np.zeros_like(x)
        skew = np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2)
        return skew, self.axes[..., :, None] * self.axes[..., None, :]

    # ---- serialization -----------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        legs = {leg: {"anchors": self.anchors[i].tolist(), "axes": self.axes[i].tolist(), "foot": self.feet[i].tolist()}
                for i, leg in enumerate(LEGS)}
        return {
            "format": FORMAT, "name": self.name, "legs": legs, "foot_radius": self.foot_radius,
            "joint_lower": self.joint_lower.tolist(), "joint_upper": self.joint_upper.tolist(),
            "torque_limit": self.torque_limit.tolist(), "kp": self.kp.tolist(), "kd": self.kd.tolist(),
            "stance_pose": self.stance_pose.tolist(), "nominal_height": self.nominal_height,
        }

    @classmethod
    def from_dict(cls, d: dict) -> RobotDescription:
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise MetalocoError(f"not a robot description (expected format '{FORMAT}')")
        try:
            legs = [d["legs"][leg] for leg in LEGS]
            return cls(
                name=str(d["name"]), anchors=np.array([leg["anchors"] for leg in legs], dtype=np.float64),
                axes=np.array([leg["axes"] for leg in legs], dtype=np.float64),
                feet=np.array([leg["foot"] for leg in legs], dtype=np.float64),
                foot_radius=float(d["foot_radius"]), joint_lower=np.array(d["joint_lower"], dtype=np.float64),
                joint_upper=np.array(d["joint_upper"], dtype=np.float64),
                torque_limit=np.array(d["torque_limit"], dtype=np.float64), kp=np.array(d["kp"], dtype=np.float64),
                kd=np.array(d["kd"], dtype=np.float64), stance_pose=np.array(d["stance_pose"], dtype=np.float64),
                nominal_height=float(d["nominal_height"]),
            )
        except (KeyError, TypeError, ValueError) as err:
            raise MetalocoError(f"robot description is incomplete or malformed: {err!r}") from err

    def save(self, path: Path | str) -> None:
        path = Path(path)
        tmp = path.with_name(f".{path.name}.tmp")
        tmp.write_text(json.dumps(self.to_dict(), indent=2) + "\n")
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: Path | str) -> RobotDescription:
        path = Path(path)
        try:
            data = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as err:
            raise MetalocoError(f"cannot read robot description {path}: {err}") from err
        return cls.from_dict(data)



def _apply(mats: np.ndarray, vecs: np.ndarray) -> np.ndarray:
    """``mats @ vecs`` for stacks of matrices (..., 3, 3) and vectors (..., 3)."""
    return (mats @ vecs[..., None])[..., 0]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (broadcasting); numpy's ``np.cross`` costs several times more for 3-vectors."""
    a, b = np.broadcast_arrays(a, b)
    out = np.empty(a.shape)
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out
