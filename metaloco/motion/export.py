"""The reference motion of one robot as arrays, an .npz file and a plot (the ``metaloco reference`` command)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import torch

from metaloco import LEGS
from metaloco.motion.gait import get_gait
from metaloco.motion.reference import Command, ReferenceGenerator, reference_joint_angles
from metaloco.robots.batch import RobotTensors
from metaloco.robots.spec import RobotSpec

RATE_HZ = 50


def reference_arrays(robot: RobotSpec, vx: float, wz: float, duration: float, gait: str = "trot",
                     vy: float = 0.0) -> dict:
    n = int(round(duration * RATE_HZ))
    t = torch.arange(n, dtype=torch.float32) / RATE_HZ
    params = RobotTensors.from_specs([robot]).take(torch.zeros(n, dtype=torch.long))
    get_gait(gait)  # a clear error for an unknown name
    cmd = Command.at_origin(torch.full((n,), vx), torch.full((n,), wz), torch.full((n,), vy), gait)
    ref = ReferenceGenerator()(params, cmd, t)
    q = reference_joint_angles(params, ref)
    return {"t": t.numpy(), "base_pos": ref.base_pos.numpy(), "base_yaw": ref.base_yaw.numpy(),
            "base_vel": ref.base_vel.numpy(), "feet_pos": ref.feet_pos.numpy(), "contact": ref.contact.numpy(),
            "phase": ref.phase.numpy(), "joint_pos": q.numpy()}


def save_reference(arrays: dict, out: Path) -> None:
    tmp = Path(str(out) + ".tmp.npz")
    np.savez(tmp, **arrays)
    os.replace(tmp, out)


def save_reference_plot(arrays: dict, robot: RobotSpec, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, feet, contact = arrays["t"], arrays["feet_pos"], arrays["contact"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), gridspec_kw={"height_ratios": [2, 2, 1]})
    for i, leg in enumerate(LEGS):
        axes[0].plot(feet[:, i, 0], feet[:, i, 1], label=leg)
        axes[1].plot(t, feet[:, i, 2], label=leg)
        axes[2].fill_between(t, i + 0.1, i + 0.9, where=contact[:, i] > 0.5, step="post", color=f"C{i}")
    axes[0].plot(arrays["base_pos"][:, 0], arrays["base_pos"][:, 1], "k--", label="base")
    axes[0].set(xlabel="x (m)", ylabel="y (m)", title=f"{robot.name}: feet paths (top view)")
    axes[0].axis("equal")
    axes[0].legend(ncol=5, fontsize=8)
    axes[1].set(xlabel="time (s)", ylabel="foot height (m)")
    axes[2].set(xlabel="time (s)", yticks=[0.5, 1.5, 2.5, 3.5], yticklabels=list(LEGS), title="stance (filled)")
    fig.tight_layout()
    tmp = Path(str(out) + ".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, out)
