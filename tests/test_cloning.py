"""Reference cloning: the reference played back as an action, the teachers' labels, the actor fitting them, and a
run that clones first and then trains with PPO (resumed in the middle)."""

from __future__ import annotations

import copy
import json

import pytest
import torch

from metaloco import MetalocoError
from metaloco.config import TrainConfig, preset
from metaloco.envs.config import EnvConfig, JoystickConfig
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.learning.checkpoint import load_checkpoint
from metaloco.learning.cloning import CloningConfig, ReferenceCloning, cloned_gaits
from metaloco.learning.policies import ActorCritic
from metaloco.learning.runner import Trainer
from metaloco.learning.storage import RolloutStorage
from metaloco.motion.gait import GAIT_NAMES
from metaloco.motion.reference import gait_index, reference_joint_angles
from metaloco.robots.spec import load_template

GO1 = load_template("go1")


def _gait_env(num_envs: int, swing_offset=(0.0, 0.0, 0.0)) -> LocomotionEnv:
    cfg = EnvConfig(num_envs=num_envs, threads=1, seed=3, observation="joystick", swing_offset=swing_offset,
                    joystick=JoystickConfig(stand_below=0.05, gaits=("walk", "pace", "bound", "pronk")))
    return LocomotionEnv([GO1, load_template("aliengo")], cfg)


def test_the_reference_action_sets_the_references_joint_angles_as_targets_when_they_act():
    env = _gait_env(2, swing_offset=(0.0, 0.24, -0.52))  # the action's zero moves with the phase
    env.set_commands(torch.tensor([0.3, 0.2]), torch.zeros(2), gait=torch.tensor([gait_index("walk")] * 2))
    env.reset()
    for _ in range(7):
        tau = (env.step_count - env.anchor_step).float() * env.cfg.policy_dt + env.cfg.policy_dt
        expected = reference_joint_angles(env.params, env.reference(env.params, env.cmd, tau))
        env.step(env.reference_action())
        assert torch.allclose(env.prev_targets, expected, atol=1e-5)
    env.close()


def test_a_played_back_stand_reference_keeps_the_robots_standing_where_they_are():
    env = _gait_env(2)
    env.set_commands(torch.zeros(2), torch.zeros(2))  # a zero command: the stand gait
    env.reset()
    for step in range(100):  # 2 s; the PD stance sags by a few cm in the first half second, then holds
        _, _, done, _ = env.step(env.reference_action())
        assert not done.any()
        if step == 49:
            settled = env.qpos[:, :3].clone()
    assert torch.linalg.vector_norm(env.qpos[:, :2] - settled[:, :2], dim=-1).max() < 0.01
    assert ((env.qpos[:, 2] - settled[:, 2]).abs() < 0.01).all()
    assert (env.qpos[:, 2] > 0.9 * env.params.nominal_height).all()
    env.close()


def test_rows_of_cloned_gaits_learn_the_reference_and_the_others_the_warm_start():
    env = _gait_env(4)
    gaits = torch.tensor([gait_index(g) for g in ("trot", "walk", "trot", "pace")])
    env.set_commands(torch.full((4,), 0.3), torch.zeros(4), gait=gaits)
    obs = env.reset()
    torch.manual_seed(0)
    policy = ActorCritic(preset("smoke").policy, env.cfg.obs_dim, 12)
    teacher = copy.deepcopy(policy)
    with torch.no_grad():
        for p in teacher.actor.parameters():
            p.add_(0.3 * torch.randn_like(p))  # acts unlike the student
    cloning = ReferenceCloning(policy, CloningConfig(), teacher)
    storage = RolloutStorage(8, 4, env.cfg.critic_obs_dim, 12, policy.state_size)
    cloning.collect(env, storage, obs, policy.initial_state(4), torch.ones(4, dtype=torch.bool), 0.95, 0.95)
    with torch.no_grad():
        taught, _ = teacher.sequence(storage.obs, teacher.initial_state(4), storage.starts)
    trot, other = gaits == gait_index("trot"), gaits != gait_index("trot")
    assert torch.allclose(storage.actions[:, trot], taught[:, trot], atol=1e-5)
    assert (storage.actions[:, other] - taught[:, other]).abs().amax() > 0.1
    env.close()
    # with no warm start every gait is cloned; a gait name must be the planner's
    assert cloned_gaits(CloningConfig(), warm_started=False).all()
    assert cloned_gaits(CloningConfig(), warm_started=True).tolist() == [g != "trot" for g in GAIT_NAMES]
    with pytest.raises(MetalocoError, match="unknown gait gallop to clone"):
        cloned_gaits(CloningConfig(gaits=("gallop",)), warm_started=True)


def _cloning_cfg(iterations: int, cloning_iterations: int) -> TrainConfig:
    cfg = preset("smoke", "gru")
    cfg.total_samples = cfg.samples_per_iteration * iterations
    cfg.cloning.samples = cfg.samples_per_iteration * cloning_iterations
    return cfg


def _metrics(run) -> list[dict]:
    return [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]


def test_cloning_fits_the_reference_then_ppo_trains_and_a_resumed_run_goes_on_cloning(tmp_path):
    run = tmp_path / "run"
    Trainer(_cloning_cfg(12, 14), run, log_tensorboard=False).train(progress=False)
    resumed = Trainer(_cloning_cfg(12, 14), run, resume=True, log_tensorboard=False,
                      total_samples=_cloning_cfg(16, 14).total_samples)
    assert resumed.cloning is not None and resumed.cloning.teacher is None  # no warm start: all cloned
    resumed.train(progress=False)
    lines = _metrics(run)
    assert [("loss/cloning_loss" in x, "loss/policy_loss" in x) for x in lines] == [(True, False)] * 14 + [
        (False, True)] * 2
    losses = [x["loss/cloning_loss"] for x in lines[:14]]
    assert sum(losses[-3:]) / 3 < 0.5 * sum(losses[:3]) / 3  # the actor learned the reference's actions
    assert load_checkpoint(run / "checkpoint.pt")["config"]["cloning"]["samples"] == _cloning_cfg(1, 14).cloning.samples
    done = Trainer(_cloning_cfg(16, 14), run, resume=True, log_tensorboard=False,
                   total_samples=_cloning_cfg(17, 14).total_samples)
    assert done.cloning is None  # past its cloning samples a run trains with PPO only
    done.close()
