"""The asymmetric critic: a height scan only the critic reads, the actor blind to it (growing a critic to it:
tests/test_joystick.py)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import torch

from metaloco.config import preset
from metaloco.envs.config import PRIVILEGED, SCAN_X, SCAN_Y, EnvConfig
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.learning.policies import ActorCritic
from metaloco.robots.mjcf import robot_xml
from metaloco.robots.spec import load_template
from metaloco.terrain.floor import set_heights, with_field
from metaloco.terrain.scenes import TRAIN_GRID

GO1 = load_template("go1")
STEP_X, STEP_H = 0.3, 0.08  # m: a step across the whole floor, 0.3 m ahead of the start


def _on_a_step() -> LocomotionEnv:
    model = with_field(mujoco.MjSpec.from_string(robot_xml(GO1)), TRAIN_GRID)
    xs, _ = TRAIN_GRID.coordinates()
    heights = np.where(xs[None, :] >= STEP_X, STEP_H, 0.0) * np.ones(TRAIN_GRID.shape)
    set_heights(model, heights)
    cfg = EnvConfig(num_envs=1, threads=1, privileged=("height_scan",))
    return LocomotionEnv([GO1], cfg, models=[model], robot_assignment=[0])


def test_the_critic_sees_a_step_the_policy_does_not():
    env = _on_a_step()
    env.set_commands(torch.zeros(1), torch.zeros(1))
    obs = env.reset()
    assert obs.shape == (1, env.obs_dim + PRIVILEGED["height_scan"])
    scan = obs[0, env.obs_dim:].reshape(len(SCAN_X), len(SCAN_Y))
    x = torch.tensor(SCAN_X)[:, None] + env.qpos[0, 0]
    far, near = x >= STEP_X + TRAIN_GRID.cell, x <= STEP_X - TRAIN_GRID.cell  # away from the interpolated edge
    assert torch.allclose(scan[far.expand_as(scan)], torch.tensor(STEP_H), atol=1e-5)
    assert torch.allclose(scan[near.expand_as(scan)], torch.tensor(0.0), atol=1e-5)
    flat = LocomotionEnv([GO1], EnvConfig(num_envs=2, threads=1, privileged=("height_scan",)))
    assert (flat.reset()[:, flat.obs_dim:] == 0).all()  # the plane floor: zeros, no interpolation
    env.close()
    flat.close()


def test_the_actor_ignores_the_privileged_inputs_and_the_critic_reads_them():
    cfg = preset("smoke")
    torch.manual_seed(0)
    policy = ActorCritic(cfg.policy, 56, 12, privileged_dim=77)
    obs = torch.randn(4, 56 + 77)
    other = obs.clone()
    other[:, 56:] = torch.randn(4, 77)
    state = policy.initial_state(4)
    with torch.no_grad():
        (mean_a, value_a, _), (mean_b, value_b, _) = policy.step(obs, state), policy.step(other, state)
        assert torch.equal(mean_a, mean_b) and not torch.allclose(value_a, value_b)
        deployed, _ = policy.actor_step(obs[:, :56], state[:, :policy.actor_state_size])
        assert torch.equal(deployed, mean_a)  # export and deployment give the actor the observation alone


def test_the_terrain_preset_trains_and_exports_with_the_scan(tmp_path):
    from metaloco.deploy.export import export_onnx
    from metaloco.learning.checkpoint import load_checkpoint, policy_from_checkpoint
    from metaloco.learning.runner import Trainer

    cfg = preset("laptop_terrain")
    cfg.num_robots, cfg.env.num_envs, cfg.total_samples = 2, 16, 16 * 32
    trainer = Trainer(cfg, tmp_path / "run", log_tensorboard=False)
    trainer.train(progress=False)
    policy, loaded = policy_from_checkpoint(load_checkpoint(tmp_path / "run" / "checkpoint.pt"))
    assert loaded.env.privileged == ("height_scan",) and policy.normalizer.mean.shape == (56 + 77,)
    meta = export_onnx(tmp_path / "run" / "checkpoint.pt", tmp_path / "p.onnx")
    assert meta["obs_dim"] == 56 and meta["max_abs_error"] < 1e-4
    with pytest.raises(ValueError, match="unknown privileged inputs"):
        EnvConfig(privileged=("lidar",))
