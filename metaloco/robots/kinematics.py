"""Leg kinematics in the canonical convention (SPEC 3), batched in torch.

One leg: abduction ``q_h`` about base x at the hip joint, then a lateral offset ``d`` (left +, right -) to
the thigh joint, thigh ``q_t`` and calf ``q_c`` about the leg's y axis, links of length ``l1`` and ``l2``.
Zero angles: leg straight down; positive thigh angle swings the foot backward; the knee bends with a
negative calf angle. All functions broadcast over leading batch dimensions.
"""

from __future__ import annotations

import torch


def leg_fk(q: torch.Tensor, offset: torch.Tensor, l1: torch.Tensor, l2: torch.Tensor) -> torch.Tensor:
    """Foot position relative to the hip joint, in the base frame. ``q``: (..., 3) -> (..., 3)."""
    qh, qt, qc = q.unbind(-1)
    x = -l1 * torch.sin(qt) - l2 * torch.sin(qt + qc)
    z_leg = -l1 * torch.cos(qt) - l2 * torch.cos(qt + qc)
    y = offset * torch.cos(qh) - z_leg * torch.sin(qh)
    z = offset * torch.sin(qh) + z_leg * torch.cos(qh)
    return torch.stack((x, y, z), dim=-1)


def leg_ik(p: torch.Tensor, offset: torch.Tensor, l1: torch.Tensor, l2: torch.Tensor,
           knee: torch.Tensor | float = -1.0) -> torch.Tensor:
    """Joint angles that put the foot at ``p`` relative to the hip joint, on the knee branch ``knee``: -1 the knee
    bent backward (calf < 0, the canonical layout), +1 forward (calf > 0); broadcast like ``l1``.

    The solution has the foot below the thigh joint in the leg's plane (the locomotion workspace; a folded
    leg with the foot above the hip has a second solution this never returns). Unreachable targets are
    clamped to the nearest reachable configuration (leg fully stretched or folded).
    """
    px, py, pz = p.unbind(-1)
    r_yz2 = py * py + pz * pz
    z_leg = -torch.sqrt(torch.clamp(r_yz2 - offset * offset, min=1e-12))
    qh = torch.atan2(pz, py) - torch.atan2(z_leg, offset)
    qh = torch.atan2(torch.sin(qh), torch.cos(qh))
    r2 = px * px + z_leg * z_leg
    cos_knee = torch.clamp((r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0)
    qc = torch.sign(torch.as_tensor(knee, dtype=cos_knee.dtype)) * torch.acos(cos_knee)
    # Foot in the thigh frame before the thigh rotation is (a, b) = (-l2 sin qc, -(l1 + l2 cos qc)); the thigh
    # rotation turns the (x, z) plane by -qt.
    a = -l2 * torch.sin(qc)
    b = -(l1 + l2 * torch.cos(qc))
    qt = torch.atan2(b, a) - torch.atan2(z_leg, px)
    qt = torch.atan2(torch.sin(qt), torch.cos(qt))
    return torch.stack((qh, qt, qc), dim=-1)
