"""The memory probe: the ridge probe on constructed data, the ground's grade under constructed feet, the scene's
grade, a memoryless policy, the samples gathered on the field's rows, and the CLI."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from metaloco import MetalocoError
from metaloco.cli import app
from metaloco.evaluation import field
from metaloco.evaluation.memory_probe import (
    Memoryless,
    _Samples,
    ground_grade,
    probe_fit,
    ridge_r2,
    scene_grade,
)
from metaloco.terrain.scenes import Terrain


def test_the_ridge_probe_recovers_a_linear_target_and_not_noise():
    rng = np.random.default_rng(0)
    x_train, x_test = rng.normal(size=(800, 6)) * [1, 5, 0.1, 1, 1, 1], rng.normal(size=(400, 6)) * [1, 5, 0.1, 1, 1, 1]
    w = np.array([2.0, -0.3, 10.0, 0.0, 0.0, 1.0])
    assert ridge_r2(x_train, x_train @ w + 0.5, x_test, x_test @ w + 0.5, penalty=1e-8) == pytest.approx(1.0, abs=1e-6)
    assert ridge_r2(x_train, rng.normal(size=800), x_test, rng.normal(size=400)) < 0.02
    assert ridge_r2(x_train, x_train @ w, x_test, np.zeros(400)) is None  # nothing to explain


def test_the_scene_grade_of_stairs_slopes_and_flat_ground():
    assert scene_grade(Terrain("stairs_up", 0.2), 0.3) == pytest.approx(0.2 * 0.3 / 0.3)  # 6 cm over a 0.3 m tread
    assert scene_grade(Terrain("stairs_down", 0.1), 0.45) == pytest.approx(-0.045 / 0.3)
    assert scene_grade(Terrain("slope_down", 15.0), 0.3) == pytest.approx(-math.tan(math.radians(15)))
    assert scene_grade(Terrain("flat"), 0.3) == 0.0


def test_the_ground_grade_under_constructed_feet():
    """A ramp rising 0.2 m per metre along +x: feet 0.4 m apart along the heading read 0.2 facing +x, -0.2 facing
    -x, and 0 facing +y (across the ramp)."""
    ground = SimpleNamespace(height=lambda xy: 0.2 * xy[..., 0])
    feet, quats = [], []
    for yaw in (0.0, math.pi, math.pi / 2):
        c, s = math.cos(yaw), math.sin(yaw)
        offsets = [(0.2, -0.1), (0.2, 0.1), (-0.2, -0.1), (-0.2, 0.1)]  # FR, FL, RR, RL in the body frame
        feet.append([(1.0 + c * dx - s * dy, 0.5 + s * dx + c * dy, 0.0) for dx, dy in offsets])
        quats.append([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    qpos = torch.zeros(3, 19)
    qpos[:, 3:7] = torch.tensor(quats)
    env = SimpleNamespace(qpos=qpos, ground=ground)
    assert ground_grade(env, torch.tensor(feet)).tolist() == pytest.approx([0.2, -0.2, 0.0], abs=1e-6)
    crossed = torch.tensor(feet)[:1, [2, 3, 0, 1]]  # rear feet ahead of the front ones: no grade to read
    assert torch.isnan(ground_grade(SimpleNamespace(qpos=qpos[:1], ground=ground), crossed)).all()


def test_a_memoryless_policy_ignores_its_state(shipped_on_two_robots):
    policy = shipped_on_two_robots[0]
    obs = torch.randn(3, shipped_on_two_robots[1].env.obs_dim)
    s1, s2 = torch.randn(3, policy.actor_state_size), torch.randn(3, policy.actor_state_size)
    with torch.no_grad():
        assert not torch.allclose(policy.actor_step(obs, s1)[0], policy.actor_step(obs, s2)[0])
        blind = Memoryless(policy)
        assert torch.equal(blind.actor_step(obs, s1)[0], blind.actor_step(obs, s2)[0])
        assert torch.equal(blind.actor_step(obs, s1)[0], policy.actor_step(obs, torch.zeros_like(s1))[0])


def test_the_samples_on_the_field_rows_read_the_ground(shipped_on_two_robots):
    """On a 10 degree ramp the grade under feet that all stand on it is the ramp's; on flat ground exactly 0; the
    state and observation are the actor's own."""
    policy, cfg, robots, models = shipped_on_two_robots
    tasks = field.select_tasks(("terrain/flat", "terrain/slope_up/10"))
    samples = _Samples(tasks, np.array([r.nominal_height for r in robots]))
    field.run_field(policy, cfg.env, robots, models, field.scene_models(robots), per_row=2, tasks=tasks,
                    on_step=samples)
    data = samples.arrays()
    assert data["state"].shape[1] == policy.actor_state_size and data["obs"].shape[1] == cfg.env.obs_dim
    ramp = data["scene_grade"] > 0
    assert data["scene_grade"][ramp] == pytest.approx(math.tan(math.radians(10)))
    on_ramp = ramp & data["on_feature"]
    assert on_ramp.sum() > 20
    assert np.median(data["grade"][on_ramp]) == pytest.approx(math.tan(math.radians(10)), abs=0.01)
    assert (data["grade"][~ramp] == 0).all() and data["on_feature"][~ramp].all()
    assert set(data["robot"].tolist()) == {0, 1}
    fit = probe_fit(data)
    assert set(fit) == {"grade", "scene_grade"} and fit["grade"]["test_samples"] > 0


def test_cli_probe_writes_its_files_and_refuses_bad_input(tmp_path):
    out = tmp_path / "probe"
    result = CliRunner().invoke(app, ["probe", "--test-robots", "2", "--episodes", "2", "--rows",
                                      "terrain/slope_up/10", "--out", str(out), "--no-progress"])
    assert result.exit_code == 0, result.output
    data = json.loads((out / "probe.json").read_text())
    assert [r["name"] for r in data["rows"]] == ["terrain/slope_up/10"]
    assert (out / "probe.png").stat().st_size > 0 and "state zeroed" in (out / "probe.md").read_text()
    assert "grade: R^2" in result.output
    for args, message in ((["--test-robots", "1"], "needs two at least"),
                          (["--rows", "stand"], "flat ground, stairs and slopes"),
                          (["--rows", "terrain/rough/0.1"], "not terrain/rough/0.1"),
                          (["--rows", "stairs"], "no field row matches")):
        bad = CliRunner().invoke(app, ["probe", *args, "--no-progress", "--out", str(tmp_path / "bad")])
        assert bad.exit_code != 0
        text = bad.output + (str(bad.exception) if isinstance(bad.exception, MetalocoError) else "")
        assert message in text, text
