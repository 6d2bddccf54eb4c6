"""Export a checkpoint's actor to ONNX (normalizer, memory and action mapping inside) plus a JSON sidecar.

Graph inputs: ``obs`` (batch, D: 56 or 57 values, the policy's observation layout) and, for recurrent or history
policies, ``state`` (batch, S). Outputs:
``joint_targets`` (batch, 12) = offset + scale * action, ``action`` (batch, 12) = the clipped action mean
(what the next observation's ``prev_action`` holds) and, with a state, ``next_state`` (batch, S). The
sidecar (and the ONNX metadata key ``metaloco``) describes the observation layout, gait and rates. A policy
trained with a swing offset (``EnvConfig.swing_offset``) has it in the metadata: the runtime adds
``swing_offset * swing_lift(phase)`` per leg, at the observation's phase, to ``joint_targets``. A policy trained with
each robot's stance as its zero action (``EnvConfig.stance_offset``) has a zero offset in the graph: the runtime adds
the robot's stance pose (``RobotDescription.stance_pose``) to ``joint_targets``.
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path

import numpy as np
import torch
from torch import nn

from metaloco import LEGS, MetalocoError
from metaloco.config import TrainConfig
from metaloco.deploy.controller import FORMAT, FORMAT_STANCE
from metaloco.envs.config import ACTION_DIM
from metaloco.learning.checkpoint import load_checkpoint, policy_from_checkpoint
from metaloco.learning.policies import ActorCritic
from metaloco.motion.gait import get_gait

JOINT_CONVENTION = (
    "Joints per leg: hip abduction about base x, thigh and calf about the leg's y axis. Zero angles: leg "
    "straight down. Positive thigh swings the foot backward; the knee bends with a negative calf angle. "
    "Base frame: x forward, y left, z up. Legs FR, FL, RR, RL."
)
EXPORT_TOLERANCE = 1e-4
_SWING = "; the runtime adds swing_offset (per leg) * swing_lift(phase), sin(phase)^2 in swing, 0 in stance"
_TARGETS = "joint_targets = action_offset (per leg) + action_scale * clip(action, -action_clip, action_clip)" + _SWING
_TARGETS_STANCE = ("joint_targets = action_scale * clip(action, -action_clip, action_clip); the runtime adds the "
                   "robot's stance pose (12 joint angles)" + _SWING)


class _Actor(nn.Module):
    """The deterministic actor with the env's action clip and joint-target mapping (SPEC 7)."""

    def __init__(self, policy: ActorCritic, offset: tuple[float, ...], scale: float, clip: float):
        super().__init__()
        self.policy = policy
        self.register_buffer("offset", torch.tensor(offset * 4, dtype=torch.float32))
        self.scale, self.clip = scale, clip

    def forward(self, obs: torch.Tensor, state: torch.Tensor | None = None):
        if state is None:
            state = obs[:, :0]
        mean, next_state = self.policy.actor_step(obs, state)
        action = torch.clamp(mean, -self.clip, self.clip)
        targets = self.offset + self.scale * action
        if self.policy.actor_state_size == 0:
            return targets, action
        return targets, action, next_state


def policy_metadata(cfg: TrainConfig, state_size: int, source: str) -> dict:
    """What a runtime needs besides the weights: observation layout, gait, rates, action mapping."""
    env = cfg.env
    return {
        # a stance policy is a new format: a runtime that knows only the first would add the wrong offset
        "format": FORMAT_STANCE if env.stance_offset else FORMAT,
        "arch": cfg.policy.arch,
        "source_checkpoint": source,
        "observation": [{"name": name, "size": size} for name, size in env.layout],
        "obs_dim": env.obs_dim,
        "action_dim": ACTION_DIM,
        "legs": list(LEGS),
        "joints": ["hip", "thigh", "calf"],
        "joint_convention": JOINT_CONVENTION,
        "action_offset": None if env.stance_offset else list(env.action_offset),
        "action_scale": env.action_scale,
        "action_clip": env.action_clip,
        "swing_offset": list(env.swing_offset),
        "stance_offset": env.stance_offset,
        "targets": _TARGETS_STANCE if env.stance_offset else _TARGETS,
        "gait": get_gait(env.gait).to_dict(),
        "commands": command_metadata(env),
        "control_rate_hz": round(1.0 / env.policy_dt, 6),
        "physics_rate_hz": round(env.physics_steps / env.policy_dt, 6),
        "state_size": state_size,
        "inputs": ["obs", "state"] if state_size else ["obs"],
        "outputs": ["joint_targets", "action", "next_state"] if state_size else ["joint_targets", "action"],
    }


def command_metadata(env) -> dict:
    """The commands a policy was trained on (the runtime's set_command checks against them): ranges, gaits and
    the stand threshold, each gait's planner parameters."""
    from metaloco.motion.gait import GAITS

    j = env.joystick
    return {
        "vx_range": list(env.v_cmd_range), "vy_range": list(j.vy_range), "wz_range": list(env.w_cmd_range),
        "stand_below": j.stand_below, "default_gait": env.gait,
        "gaits": {name: GAITS[name].to_dict() for name in env.trained_gaits},
        "gait_switch": "a new gait takes effect at the running gait's next instant with every foot on the ground "
                       "and starts from its own such instant nearest the clock",
    }


def export_onnx(checkpoint_path: Path | str, out_path: Path | str) -> dict:
    """Write ``out_path`` (ONNX) and ``out_path`` with suffix ``.json`` (sidecar); verify with onnxruntime.

    Returns the metadata plus the written paths and the largest torch-vs-onnxruntime difference seen.
    """
    import onnx
    import onnxruntime as ort

    out_path = Path(out_path)
    if out_path.suffix != ".onnx":
        raise MetalocoError(f"export target must end in .onnx, got {out_path}")
    if not out_path.parent.is_dir():
        raise MetalocoError(f"the folder of {out_path} does not exist")
    policy, cfg = policy_from_checkpoint(load_checkpoint(checkpoint_path))
    s = policy.actor_state_size
    meta = policy_metadata(cfg, s, str(checkpoint_path))
    offset = (0.0, 0.0, 0.0) if cfg.env.stance_offset else cfg.env.action_offset
    actor = _Actor(policy, offset, cfg.env.action_scale, cfg.env.action_clip).eval()
    obs = torch.zeros(2, cfg.env.obs_dim)
    args = (obs, torch.zeros(2, s)) if s else (obs,)
    axes = {name: {0: "batch"} for name in meta["inputs"] + meta["outputs"]}
    tmp = out_path.with_name(f".{out_path.name}.tmp")
    try:
        with warnings.catch_warnings():
            # The GRU exporter warns that batch sizes other than the example's may misbehave; the batch axis is
            # declared dynamic and the check below runs another batch size.
            warnings.simplefilter("ignore")
            torch.onnx.export(actor, args, str(tmp), input_names=meta["inputs"], output_names=meta["outputs"],
                              dynamic_axes=axes, opset_version=17, dynamo=False)
        model = onnx.load(str(tmp))
        entry = model.metadata_props.add()
        entry.key, entry.value = "metaloco", json.dumps(meta)
        onnx.save(model, str(tmp))
        meta["max_abs_error"] = _verify(actor, str(tmp), s, cfg.env.obs_dim, ort)
        if not meta["max_abs_error"] <= EXPORT_TOLERANCE:
            raise MetalocoError(f"exported ONNX differs from the torch policy by {meta['max_abs_error']:.3g}")
        os.replace(tmp, out_path)
    finally:
        tmp.unlink(missing_ok=True)
    sidecar = out_path.with_suffix(".json")
    tmp_json = sidecar.with_name(f".{sidecar.name}.tmp")
    tmp_json.write_text(json.dumps(meta, indent=2) + "\n")
    os.replace(tmp_json, sidecar)
    return {**meta, "onnx": str(out_path), "sidecar": str(sidecar)}


@torch.no_grad()
def _verify(actor: _Actor, path: str, state_size: int, obs_dim: int, ort) -> float:
    """Largest difference between torch and onnxruntime over a short random rollout (batch 3, state carried)."""
    session = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
    gen = torch.Generator().manual_seed(0)
    state = torch.zeros(3, state_size)
    worst = 0.0
    for _ in range(5):
        obs = torch.randn(3, obs_dim, generator=gen)
        feed = {"obs": obs.numpy()}
        if state_size:
            feed["state"] = state.numpy()
        got = session.run(None, feed)
        want = actor(obs, state) if state_size else actor(obs)
        worst = max(worst, *(float(np.abs(g - w.numpy()).max()) for g, w in zip(got, want)))
        if state_size:
            state = want[2]
    return worst
