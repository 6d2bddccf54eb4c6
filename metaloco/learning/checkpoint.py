"""Checkpoints: state dicts and a JSON-able record only (``torch.load(..., weights_only=True)``), atomic."""

from __future__ import annotations

import os
import pickle
import zipfile
from pathlib import Path

import torch

from metaloco import MetalocoError, __version__
from metaloco.config import TrainConfig
from metaloco.envs.config import ACTION_DIM
from metaloco.learning.policies import ActorCritic
from metaloco.robots.spec import RobotSpec

FORMAT = "metaloco-checkpoint-1"


def save_checkpoint(path: Path, policy: ActorCritic, optimizer: torch.optim.Optimizer | None, cfg: TrainConfig,
                    robots: list[RobotSpec], progress: dict, average: dict | None = None,
                    curricula: dict | None = None) -> None:
    """Write to a temporary file, then rename: a checkpoint is whole or absent, never half-written. ``average``:
    the run's weight average (``learning.averaging``), the policy that acts; ``policy`` is the iterate that trains.
    ``curricula``: the environment's curricula (``LocomotionEnv.curricula_state``), which a resume goes on from."""
    payload = {
        "format": FORMAT,
        "code_version": __version__,
        "arch": cfg.policy.arch,
        "config": cfg.to_dict(),
        "robots": [r.to_dict() for r in robots],
        "progress": progress,
        "policy": policy.state_dict(),
        "optimizer": optimizer.state_dict() if optimizer is not None else None,
    }
    if average is not None:
        payload["average"] = average
    if curricula is not None:
        payload["curricula"] = curricula
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    torch.save(payload, tmp)
    os.replace(tmp, path)


def load_checkpoint(path: Path | str) -> dict:
    path = Path(path)
    if not path.exists():
        raise MetalocoError(f"checkpoint not found: {path}")
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except (RuntimeError, pickle.UnpicklingError, zipfile.BadZipFile, EOFError, OSError) as err:
        raise MetalocoError(f"{path} is not a readable metaloco checkpoint ({type(err).__name__})") from err
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise MetalocoError(f"{path} is not a metaloco checkpoint (format {FORMAT} expected)")
    return data


def deployed_weights(data: dict) -> dict:
    """The weights a checkpoint's policy acts with: the run's weight average where it kept one
    (``TrainConfig.weight_average``), else the weights it trained."""
    return data["average"] if data.get("average") is not None else data["policy"]


def policy_from_checkpoint(data: dict, expect_arch: str | None = None) -> tuple[ActorCritic, TrainConfig]:
    cfg = TrainConfig.from_dict(data["config"])
    if expect_arch is not None and cfg.policy.arch != expect_arch:
        raise MetalocoError(f"checkpoint holds a '{cfg.policy.arch}' policy, not '{expect_arch}'")
    policy = ActorCritic(cfg.policy, cfg.env.obs_dim, ACTION_DIM, cfg.env.critic_obs_dim - cfg.env.obs_dim)
    try:
        policy.load_state_dict(deployed_weights(data))
    except RuntimeError as err:
        first = str(err).strip().splitlines()[0]
        raise MetalocoError(f"checkpoint weights do not fit a '{cfg.policy.arch}' policy: {first}") from err
    policy.eval()
    return policy, cfg


SHIPPED_POLICY = Path(__file__).resolve().parent.parent / "policies" / "gru" / "checkpoint.pt"


def default_policy_path() -> Path:
    """The universal GRU policy shipped with the package (used when a command is given no --policy)."""
    if not SHIPPED_POLICY.exists():
        raise MetalocoError(f"no shipped policy at {SHIPPED_POLICY}; pass --policy CKPT "
                            "(train one with `metaloco train`)")
    return SHIPPED_POLICY
