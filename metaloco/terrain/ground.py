"""The ground under every environment slot, as torch tensors: what the fall rule, the base-height reward and the
observation's base height are measured from.

Built from the slots' models (``floor.HeightField``): slots whose floor is the plane read exactly 0, and when no
slot has a height field no interpolation runs at all, so flat-ground results are what they were before terrain
existed. ``uneven`` marks the slots whose floor has relief, where the fall rule lets a shin touch. ``update``
follows the slots that take new models (a new robot, new randomized bumps).
"""

from __future__ import annotations

import mujoco
import torch

from metaloco import MetalocoError
from metaloco.terrain.floor import HeightField, ground_height


class Ground:
    def __init__(self, models: list[mujoco.MjModel], device: torch.device | str = "cpu"):
        fields = [HeightField(m) for m in models]
        self.device = torch.device(device)
        self.flat = all(f.flat for f in fields)
        self.uneven = torch.tensor([f.uneven for f in fields], dtype=torch.bool, device=self.device)  # (B,)
        if self.flat:
            return
        shapes = {f.shape for f in fields if not f.flat}
        if len(shapes) > 1:
            raise MetalocoError(f"the slots' height fields differ in size ({sorted(shapes)}); one batch needs one size")
        shape = shapes.pop()
        n = len(models)
        self.heights = torch.zeros(n, *shape, device=self.device)
        self.origin = torch.zeros(n, 2, device=self.device)
        self.cell = torch.ones(n, 2, device=self.device)
        self._write(range(n), fields)

    def update(self, ids: torch.Tensor, models: list[mujoco.MjModel]) -> None:
        """Slots ``ids`` now hold ``models``."""
        fields = [HeightField(m) for m in models]
        if self.flat:
            if any(not f.flat for f in fields):
                raise MetalocoError("a height-field floor arrived in a batch built flat")
            return
        self._write(ids.tolist(), fields)

    def _write(self, ids, fields: list[HeightField]) -> None:
        for i, f in zip(ids, fields):
            self.uneven[i] = f.uneven
            if f.flat:  # a plane among height fields: a map of zeros of the same size
                self.heights[i] = 0.0
            else:
                self.heights[i] = torch.as_tensor(f.heights, dtype=torch.float32, device=self.device)
                self.origin[i] = torch.as_tensor(f.origin, dtype=torch.float32, device=self.device)
                self.cell[i] = torch.as_tensor(f.cell, dtype=torch.float32, device=self.device)

    def height(self, xy: torch.Tensor, slots: torch.Tensor | None = None) -> torch.Tensor:
        """Ground height under points ``xy`` (R, ..., 2), (R, ...): row r in slot ``slots[r]`` (default: row r in
        slot r)."""
        if self.flat:
            return torch.zeros(xy.shape[:-1], device=xy.device)
        return ground_height(self.heights, self.origin, self.cell, xy[..., 0], xy[..., 1], slots)

    def support(self, feet: torch.Tensor) -> torch.Tensor:
        """The ground a robot stands on: the mean ground height under its four feet ``feet`` (B, 4, >= 2), (B,)."""
        if self.flat:
            return torch.zeros(feet.shape[0], device=feet.device)
        return self.height(feet[..., :2]).mean(-1)


def heights_above(ground: Ground, points: torch.Tensor) -> torch.Tensor:
    """Height of ``points`` (B, ..., 3) above the ground under them (B, ...)."""
    return points[..., 2] - ground.height(points[..., :2])

