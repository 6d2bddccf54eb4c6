"""Batched rotations for the environment math (quaternions w, x, y, z as MuJoCo stores them)."""

from __future__ import annotations

import torch


def quat_rotate_inverse(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """``R(q)^T v``: world vectors in the body frame. q (B, 4), v (B, 3) or (B, N, 3)."""
    q = q.view(q.shape[0], *([1] * (v.dim() - 2)), 4)
    w, xyz = q[..., :1], q[..., 1:]
    t = 2.0 * torch.linalg.cross(xyz, v)
    return v - w * t + torch.linalg.cross(xyz, t)


def roll_pitch_yaw(q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    w, x, y, z = q.unbind(-1)
    roll = torch.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = torch.asin(torch.clamp(2 * (w * y - z * x), -1.0, 1.0))
    yaw = torch.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def yaw_quat(yaw: torch.Tensor) -> torch.Tensor:
    half = 0.5 * yaw
    zero = torch.zeros_like(yaw)
    return torch.stack((torch.cos(half), zero, zero, torch.sin(half)), dim=-1)


def to_heading(v: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
    """World vectors (B, ..., 3) into the heading frame, reordered (forward, vertical, sideways)."""
    while yaw.dim() < v.dim() - 1:
        yaw = yaw[..., None]
    c, s = torch.cos(yaw), torch.sin(yaw)
    fwd = c * v[..., 0] + s * v[..., 1]
    side = -s * v[..., 0] + c * v[..., 1]
    return torch.stack((fwd, v[..., 2], side), dim=-1)
