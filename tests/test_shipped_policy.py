"""The policies shipped in metaloco/policies/ (``gru``, the default, trained on every leg layout with domain
randomization; ``gru_sim2real``, the knees-back default before it; ``gru_nominal``, trained without randomization):
their files agree with each other, and they walk."""

import json

import numpy as np
import onnxruntime as ort
import pytest
import torch

from metaloco.config import preset
from metaloco.deploy.play import play
from metaloco.learning.checkpoint import default_policy_path, load_checkpoint, policy_from_checkpoint
from metaloco.learning.runner import training_robots
from metaloco.motion.commands import constant

POLICIES = default_policy_path().parent.parent
SHIPPED = [POLICIES / "gru", POLICIES / "gru_sim2real", POLICIES / "gru_nominal"]


def test_every_policy_is_shipped():
    assert all((d / "checkpoint.pt").is_file() for d in SHIPPED)


@pytest.mark.parametrize("shipped", SHIPPED, ids=lambda d: d.name)
def test_shipped_files_agree(shipped):
    data = torch.load(shipped / "checkpoint.pt", weights_only=True)
    assert data["arch"] == "gru" and data["optimizer"] is None  # no optimizer state in git
    evaluation = json.loads((shipped / "eval.json").read_text())
    assert evaluation["training"]["samples"] == data["progress"]["samples"]
    config = json.loads((shipped / "config.json").read_text())
    assert config["policy"] == json.loads(json.dumps(data["config"]["policy"]))  # tuples read back as lists
    robots = json.loads((shipped / "robots.json").read_text())
    assert [r["name"] for r in robots] == [r["name"] for r in data["robots"]]
    last = json.loads((shipped / "metrics.jsonl").read_text().splitlines()[-1])
    assert last["samples"] == data["progress"]["samples"]
    sidecar = json.loads((shipped / "policy.json").read_text())
    assert sidecar["obs_dim"] == 56 and sidecar["state_size"] == 16


@pytest.mark.parametrize("shipped", SHIPPED, ids=lambda d: d.name)
def test_shipped_onnx_matches_the_checkpoint(shipped):
    policy, _ = policy_from_checkpoint(load_checkpoint(shipped / "checkpoint.pt"))
    session = ort.InferenceSession(str(shipped / "policy.onnx"), providers=["CPUExecutionProvider"])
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


@pytest.mark.parametrize("shipped", SHIPPED, ids=lambda d: d.name)
def test_shipped_policy_walks_a_template_it_never_trained_on(shipped):
    result = play("go2", shipped / "checkpoint.pt", constant(0.3, 0.0), duration=3.0)
    assert result["survived"]
    assert 0.15 < result["mean_forward_speed"] < 0.45


def test_the_layouts_preset_generates_the_defaults_training_robots():
    shipped = json.loads((POLICIES / "gru" / "robots.json").read_text())
    assert json.loads(json.dumps([r.to_dict() for r in training_robots(preset("laptop_layouts"))])) == shipped
    assert {r["layout"] for r in shipped} == {"back", "forward", "facing", "apart"}
