"""Shared fixtures: small robot sets, a fixed torch thread count."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
# Idle OpenMP workers yield instead of spinning, so tests beside another torch process do not starve it.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import pytest  # noqa: E402
import torch  # noqa: E402

torch.set_num_threads(1)


@pytest.fixture(scope="session")
def hundred_robots():
    from metaloco.robots.generator import generate_robots

    return generate_robots(["go1", "aliengo", "go2", "a1", "b1"], 100, 7)


@pytest.fixture(scope="session")
def shipped_on_two_robots():
    """The shipped policy, its config, and two unseen test robots with their models."""
    from metaloco.evaluation.evaluate import select_robots
    from metaloco.learning.checkpoint import default_policy_path, load_checkpoint, policy_from_checkpoint

    data = load_checkpoint(default_policy_path())
    policy, cfg = policy_from_checkpoint(data)
    robots, models, _ = select_robots(data["robots"], 2)
    return policy, cfg, robots, models


@pytest.fixture(scope="session")
def train_robots():
    from metaloco.robots.generator import generate_robots

    return generate_robots(["go1", "aliengo"], 4, 1)


@pytest.fixture(scope="session")
def lockstep():
    """``run(ctrl, env, obs, steps, atol, until_fall=False)``: a runtime Controller and a one-slot env driven side
    by side, the env stepping with the controller's actions; each step's observation and joint targets must
    agree. Returns the steps run and how many of them had a leg lifted by the swing offset. A fall ends the run
    where ``until_fall`` allows one, and fails it elsewhere."""
    import numpy as np

    from metaloco.deploy.controller import state_from_qpos_qvel

    def run(ctrl, env, obs, steps: int, atol: float, until_fall: bool = False) -> tuple[int, int]:
        lifted = 0
        for step in range(steps):
            state = state_from_qpos_qvel(env.qpos[0].numpy(), env.qvel[0].numpy())
            np.testing.assert_allclose(ctrl.observation(state), obs[0].numpy(), atol=atol, err_msg=f"step {step}")
            targets = ctrl(state)
            lifted += bool(np.abs(ctrl._swing_shift).max() > 0.1)
            obs, _, done, _ = env.step(torch.from_numpy(ctrl.prev_action)[None].float())
            np.testing.assert_allclose(targets, env.prev_targets[0].numpy(), atol=atol, err_msg=f"step {step}")
            if done.any():
                assert until_fall, f"fell at step {step}"
                return step + 1, lifted
        return steps, lifted

    return run
