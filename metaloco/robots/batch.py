"""Robot parameters the batched environment math needs, as torch tensors stacked over robots."""

from __future__ import annotations

from dataclasses import dataclass, fields

import torch

from metaloco.robots.spec import RobotSpec, leg_signs


@dataclass
class RobotTensors:
    """Per-robot stance and kinematic parameters; leading dimension = robots (or environments after ``take``)."""

    hip_pos: torch.Tensor  # (R, 4, 3) hip joints on the base
    hip_offset: torch.Tensor  # (R, 4) signed lateral hip-to-thigh offset (left +)
    thigh_length: torch.Tensor  # (R,)
    calf_length: torch.Tensor  # (R,)
    foot_radius: torch.Tensor  # (R,)
    nominal_height: torch.Tensor  # (R,)
    swing_height: torch.Tensor  # (R,)
    foot_stance: torch.Tensor  # (R, 4, 3) foot centres in the base frame at the stance pose
    stance_pose: torch.Tensor  # (R, 12)
    knee: torch.Tensor  # (R, 4) each leg's knee direction: -1 backward, +1 forward (spec.KNEE_LAYOUTS)
    mass: torch.Tensor  # (R,) kg, the whole robot's
    kp: torch.Tensor  # (R,) N m / rad, the joints' PD stiffness

    @classmethod
    def from_specs(cls, robots: list[RobotSpec], device: torch.device | str = "cpu") -> RobotTensors:
        def t(values):
            return torch.tensor(values, dtype=torch.float32, device=device)

        return cls(
            hip_pos=t([r.hip_positions() for r in robots]),
            hip_offset=t([[sy * r.hip_offset for _, sy in leg_signs()] for r in robots]),
            thigh_length=t([r.thigh_length for r in robots]),
            calf_length=t([r.calf_length for r in robots]),
            foot_radius=t([r.foot_radius for r in robots]),
            nominal_height=t([r.nominal_height for r in robots]),
            swing_height=t([r.swing_height for r in robots]),
            foot_stance=t([r.foot_stance_positions() for r in robots]),
            stance_pose=t([list(r.stance_pose) for r in robots]),
            knee=t([list(r.knees) for r in robots]),
            mass=t([r.total_mass for r in robots]),
            kp=t([r.kp for r in robots]),
        )

    @property
    def joint_mirror(self) -> torch.Tensor:
        """(R, 12): 1 on every joint of a knees-back leg and on every hip, -1 on a knees-forward leg's thigh and calf
        (the factor that mirrors knees-back angles onto that leg, ``spec.mirror``)."""
        ones = torch.ones_like(self.knee)
        return torch.stack((ones, -self.knee, -self.knee), dim=-1).reshape(self.knee.shape[0], 12)

    def take(self, index: torch.Tensor) -> RobotTensors:
        """The parameters of robots ``index`` (e.g. one row per environment)."""
        return RobotTensors(**{f.name: getattr(self, f.name)[index] for f in fields(self)})

    def cat(self, other: RobotTensors) -> RobotTensors:
        """These rows followed by ``other``'s."""
        return RobotTensors(**{f.name: torch.cat((getattr(self, f.name), getattr(other, f.name)))
                               for f in fields(self)})
