"""Deployment: ONNX export matches torch, the controller rebuilds the env's observation, play runs end to end."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from metaloco import MetalocoError
from metaloco.config import preset
from metaloco.deploy.controller import Controller, state_from_qpos_qvel
from metaloco.deploy.export import export_onnx
from metaloco.envs.config import EnvConfig, obs_layout
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.learning.checkpoint import load_checkpoint, policy_from_checkpoint, save_checkpoint
from metaloco.learning.policies import ActorCritic
from metaloco.robots.spec import load_template


def _checkpoint(path, arch: str, swing_offset=(0.0, 0.0, 0.0)):
    torch.manual_seed(0)
    cfg = preset("smoke", arch)
    cfg.env.swing_offset = swing_offset
    policy = ActorCritic(cfg.policy, 56, 12)
    with torch.no_grad():  # a non-trivial normalizer, so its presence in the graph is checked too
        policy.normalizer.mean.uniform_(-0.5, 0.5)
        policy.normalizer.var.uniform_(0.5, 2.0)
    save_checkpoint(path, policy, None, cfg, [load_template("go1")], {"iteration": 0, "samples": 0, "wall_time": 0.0})
    return path


def _env(v: float = 0.4, w: float = 0.1, swing_offset=(0.0, 0.0, 0.0)) -> LocomotionEnv:
    env = LocomotionEnv([load_template("go1")], EnvConfig(num_envs=1, threads=1, seed=3, swing_offset=swing_offset))
    env.set_commands(torch.tensor([v]), torch.tensor([w]))
    return env


@pytest.mark.parametrize("arch", ["gru", "mlp", "mlp_hist"])
def test_onnx_matches_torch_over_rollout(tmp_path, arch):
    import onnxruntime as ort

    info = export_onnx(_checkpoint(tmp_path / "c.pt", arch), tmp_path / "policy.onnx")
    sidecar = json.loads((tmp_path / "policy.json").read_text())
    assert sidecar["arch"] == arch and sidecar["legs"] == ["FR", "FL", "RR", "RL"]
    assert [(e["name"], e["size"]) for e in sidecar["observation"]] == list(obs_layout("forward"))
    assert sidecar["state_size"] == {"gru": 16, "mlp": 0, "mlp_hist": 16 * 56}[arch] == info["state_size"]
    assert sidecar["control_rate_hz"] == 50 and sidecar["physics_rate_hz"] == 200
    assert sidecar["gait"]["name"] == "trot" and sidecar["action_offset"] == [0.0, 0.75, -1.5]
    session = ort.InferenceSession(str(tmp_path / "policy.onnx"), providers=["CPUExecutionProvider"])
    assert [i.name for i in session.get_inputs()] == (["obs", "state"] if info["state_size"] else ["obs"])
    policy, cfg = policy_from_checkpoint(load_checkpoint(tmp_path / "c.pt"))
    offset = torch.tensor(cfg.env.action_offset * 4)
    env = _env()
    obs = env.reset()
    state = torch.zeros(1, policy.actor_state_size)
    onnx_state = np.zeros((1, policy.actor_state_size), dtype=np.float32)
    worst = 0.0
    with torch.no_grad():
        for _ in range(200):
            mean, state = policy.actor_step(obs, state)
            feed = {"obs": obs.numpy()} | ({"state": onnx_state} if info["state_size"] else {})
            out = session.run(None, feed)
            targets = (offset + 0.5 * mean).numpy()
            worst = max(worst, np.abs(out[0] - targets).max(), np.abs(out[1] - mean.numpy()).max())
            if info["state_size"]:
                worst = max(worst, np.abs(out[2] - state.numpy()).max())
                onnx_state = out[2]
            obs = env.step(mean)[0]
    env.close()
    assert worst < 1e-5


@pytest.mark.parametrize("swing_offset", [(0.0, 0.0, 0.0), (0.0, 0.24, -0.52)])
def test_controller_rebuilds_env_observations_and_targets(tmp_path, swing_offset, lockstep):
    export_onnx(_checkpoint(tmp_path / "c.pt", "gru", swing_offset), tmp_path / "policy.onnx")
    ctrl = Controller(tmp_path / "policy.onnx")
    env = _env(0.4, 0.1, swing_offset)
    obs = env.reset()
    ctrl.reset(gait_time=float(env.cmd.gait_time0[0]))
    ctrl.set_command(0.4, wz=0.1)
    _, lifted = lockstep(ctrl, env, obs, 60, 2e-5)
    env.close()
    assert lifted > 20 if any(swing_offset) else lifted == 0  # the trot has a leg near its apex half the time


def test_controller_imports_no_torch():
    code = ("import sys, metaloco.deploy.controller; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'torch' or m.startswith('metaloco.learning')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_controller_refuses_bad_input(tmp_path):
    with pytest.raises(MetalocoError, match="not found"):
        Controller(tmp_path / "missing.onnx")
    export_onnx(_checkpoint(tmp_path / "c.pt", "mlp"), tmp_path / "policy.onnx")
    ctrl = Controller(tmp_path / "policy.onnx")
    state = state_from_qpos_qvel(np.r_[0, 0, 0.3, 1, 0, 0, 0, np.zeros(12)], np.zeros(18))
    state.joint_pos = np.zeros(11)
    with pytest.raises(MetalocoError, match="joint_pos"):
        ctrl(state)


def test_export_refuses_bad_paths(tmp_path):
    with pytest.raises(MetalocoError, match="checkpoint not found"):
        export_onnx(tmp_path / "none.pt", tmp_path / "p.onnx")
    with pytest.raises(MetalocoError, match=".onnx"):
        export_onnx(tmp_path / "none.pt", tmp_path / "p.txt")


def test_play_imported_robot_writes_video(tmp_path, monkeypatch):
    import imageio.v2 as imageio

    from metaloco.deploy.play import play
    from metaloco.motion.commands import constant

    monkeypatch.setenv("MUJOCO_GL", "egl")
    ckpt = _checkpoint(tmp_path / "c.pt", "gru")
    info = play("tests/assets/anymal_like.xml", ckpt, constant(0.3, 0.0), 1.0, tmp_path / "play.mp4")
    assert info["steps"] == 50 and info["frames"] == 50 and info["robot"] == "anymal_like"
    assert info["survived"] and abs(info["mean_forward_speed"]) < 0.5
    reader = imageio.get_reader(tmp_path / "play.mp4")
    assert reader.count_frames() == 50
    assert reader.get_data(0).shape == (480, 640, 3)
