"""The benchmarks run end to end on tiny sizes and report consistent fields (speed is not asserted)."""

import json

import mujoco
import numpy as np
from typer.testing import CliRunner

from metaloco.benchmarks import bench_env, primitive_quadruped_xml
from metaloco.cli import app


def test_primitive_quadruped_stands_under_its_pd():
    model = mujoco.MjModel.from_xml_string(primitive_quadruped_xml())
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_step(model, data, nstep=400)  # 2 s
    assert model.nu == 12 and model.nq == 19
    assert data.qpos[2] > 0.15 and abs(data.qpos[3]) > 0.95  # trunk up, nearly level
    assert np.isfinite(data.qpos).all()


def test_bench_env_reports_consistent_rates():
    result = bench_env(robots=2, envs=4, steps=5, threads=1)
    assert result["envs"] == 4 and result["steps"] == 5
    for key in ("env_steps_per_s", "physics_only_steps_per_s", "primitive_model_physics_steps_per_s"):
        assert result[key] > 0
    env, physics = result["env_steps_per_s"], result["physics_only_steps_per_s"]
    # the rates are rounded to whole steps/s and the ratio to 3 digits: agree within what that rounding allows
    assert abs(result["ratio"] - env / physics) <= 5e-4 + env / physics * (0.5 / env + 0.5 / physics)


def test_cli_bench_env_json():
    out = CliRunner().invoke(app, ["bench", "env", "--robots", "2", "--envs", "4", "--steps", "3", "--threads", "1",
                                   "--json"])
    assert out.exit_code == 0, out.output
    assert json.loads(out.output)["envs"] == 4


def test_bench_env_on_terrain():
    out = CliRunner().invoke(app, ["bench", "env", "--robots", "2", "--envs", "7", "--steps", "3", "--threads", "1",
                                   "--terrain", "--json"])
    assert out.exit_code == 0, out.output
    result = json.loads(out.output)
    assert result["terrain"] is True and result["env_steps_per_s"] > 0


def test_gradient_noise_takes_one_actor_gradient_per_rollout_at_the_checkpoints_std(tmp_path, monkeypatch):
    from pathlib import Path

    import torch

    from metaloco.config import preset
    from metaloco.learning.runner import Trainer

    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parent.parent / "benchmarks"))
    from gradient_noise import cosine, rollout_gradients

    cfg = preset("smoke", "gru")
    cfg.total_samples = cfg.samples_per_iteration
    cfg.init_std = 0.3  # recorded in the run's config; the benchmark must not reset the checkpoint's std to it
    trainer = Trainer(cfg, tmp_path / "run", log_tensorboard=False)
    trainer.train(progress=False)
    actor = sum(p.numel() for name, p in trainer.policy.named_parameters() if not name.startswith("critic"))
    grads, samples, std = rollout_gradients(tmp_path / "run", tmp_path / "run" / "checkpoint.pt", 3, envs=8)
    assert torch.allclose(std, torch.exp(trainer.policy.log_std.detach()))
    assert not torch.allclose(std, torch.tensor(0.3))
    assert samples == 8 * cfg.ppo.rollout_steps and len(grads) == 3
    assert all(g.shape == (actor,) and torch.isfinite(g).all() and g.norm() > 0 for g in grads)
    assert abs(cosine(grads[0], grads[1])) < 0.999  # consecutive rollouts are new draws
