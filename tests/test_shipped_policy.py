"""The policy shipped in metaloco/policies/gru/: its files agree with each other, and it walks."""

import json

import numpy as np
import onnxruntime as ort
import torch

from metaloco.deploy.play import play
from metaloco.learning.checkpoint import default_policy_path, load_checkpoint, policy_from_checkpoint

SHIPPED = default_policy_path().parent


def test_shipped_files_agree():
    data = torch.load(SHIPPED / "checkpoint.pt", weights_only=True)
    assert data["arch"] == "gru" and data["optimizer"] is None  # no optimizer state in git
    evaluation = json.loads((SHIPPED / "eval.json").read_text())
    assert evaluation["training"]["samples"] == data["progress"]["samples"]
    config = json.loads((SHIPPED / "config.json").read_text())
    assert config["policy"] == json.loads(json.dumps(data["config"]["policy"]))  # tuples read back as lists
    robots = json.loads((SHIPPED / "robots.json").read_text())
    assert [r["name"] for r in robots] == [r["name"] for r in data["robots"]]
    last = json.loads((SHIPPED / "metrics.jsonl").read_text().splitlines()[-1])
    assert last["samples"] == data["progress"]["samples"]
    sidecar = json.loads((SHIPPED / "policy.json").read_text())
    assert sidecar["obs_dim"] == 56 and sidecar["state_size"] == 16


def test_shipped_onnx_matches_the_checkpoint():
    policy, _ = policy_from_checkpoint(load_checkpoint(SHIPPED / "checkpoint.pt"))
    session = ort.InferenceSession(str(SHIPPED / "policy.onnx"), providers=["CPUExecutionProvider"])
    gen = torch.Generator().manual_seed(0)
    state_torch = torch.zeros(1, policy.actor_state_size)
    state_onnx = np.zeros((1, policy.actor_state_size), dtype=np.float32)
    for _ in range(20):
        obs = torch.randn(1, 56, generator=gen)
        with torch.no_grad():
            action, state_torch = policy.actor_step(obs, state_torch)
        outputs = dict(zip([o.name for o in session.get_outputs()],
                           session.run(None, {"obs": obs.numpy(), "state": state_onnx})))
        state_onnx = outputs["next_state"]
        np.testing.assert_allclose(outputs["action"], action.numpy(), atol=1e-5)
        np.testing.assert_allclose(state_onnx, state_torch.numpy(), atol=1e-5)


def test_shipped_policy_walks_a_template_it_never_trained_on():
    result = play("go2", SHIPPED / "checkpoint.pt", vx=0.3, wz=0.0, duration=3.0)
    assert result["survived"]
    assert 0.15 < result["mean_forward_speed"] < 0.45
