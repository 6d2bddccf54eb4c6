"""Evaluation: protocols on policies of known behaviour, the mass curriculum, test-set disjointness, CLI, report,
render and bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from metaloco import MetalocoError
from metaloco.cli import app
from metaloco.config import preset
from metaloco.evaluation import protocols
from metaloco.evaluation.evaluate import evaluate_checkpoint, evaluate_run, select_robots
from metaloco.evaluation.protocols import MASS_SCALES, ROLL_SPEEDS, WALK_SPEEDS, Job, run_episodes, run_protocols
from metaloco.evaluation.robots import TEST_SEED, robot_key, unseen_robot_set
from metaloco.learning.checkpoint import save_checkpoint
from metaloco.learning.policies import ActorCritic, PolicyConfig
from metaloco.learning.runner import Trainer, training_robots
from metaloco.robots.generator import generate_robots
from metaloco.robots.io import write_robot_set
from metaloco.robots.mjcf import build_model

ENV_CFG = preset("smoke", "gru").env


def make_policy(arch: str = "gru", bias: torch.Tensor | float | None = 0.0) -> ActorCritic:
    """A policy whose action is the constant ``bias`` (0: targets at the fixed offset, the robot stands)."""
    policy = ActorCritic(PolicyConfig(arch=arch), 56, 12)
    last = policy.actor.mlp[-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.zero_()
        last.bias += bias
    return policy.eval()


def save_policy(path: Path, arch: str = "gru", bias=0.0) -> Path:
    cfg = preset("smoke", arch)
    save_checkpoint(path, make_policy(arch, bias), None, cfg, training_robots(cfg),
                    {"iteration": 0, "samples": 0, "wall_time": 0.0})
    return path


CROUCH = torch.tensor([2.0, 3.0, 3.0] * 4)  # far outside the stance: every robot collapses


@pytest.fixture(scope="module")
def test_robots():
    robots = generate_robots(["go1", "aliengo"], 2, TEST_SEED)
    return robots, [build_model(r) for r in robots]


@pytest.fixture(scope="module")
def gru_ckpt(tmp_path_factory) -> Path:
    return save_policy(tmp_path_factory.mktemp("ckpt") / "checkpoint.pt")


# ---- protocols on known behaviour -------------------------------------------------------------------------------
def test_walk_standing_policy(test_robots):
    robots, models = test_robots
    walk = run_protocols(make_policy(), ENV_CFG, robots, models, ["walk"], episodes=8)["walk"]
    assert [r["speed"] for r in walk["rows"]] == list(WALK_SPEEDS)
    for row in walk["rows"]:
        assert row["episodes"] == 2
        assert 0.0 <= row["mer"] <= walk["steps"]
        assert row["survival"] == 1.0  # standing on the stance targets does not fall
        # It stands still, so it misses the command by the command.
        assert row["tracking_error"] == pytest.approx(row["speed"], abs=0.05)
    mers = [r["mer"] for r in walk["rows"]]
    assert mers == sorted(mers, reverse=True)  # standing still costs more reward at higher commands


def test_walk_collapsing_policy(test_robots):
    robots, models = test_robots
    walk = run_protocols(make_policy(bias=CROUCH), ENV_CFG, robots, models, ["walk"], episodes=8)["walk"]
    for row in walk["rows"]:
        assert row["survival"] == 0.0
        assert 0.0 <= row["mer"] < 1.0


def test_episode_results_are_deterministic_and_bounded(test_robots):
    robots, models = test_robots
    jobs = [Job(0, 0.3), Job(1, -0.3), Job(0, 0.1)]
    a = run_episodes(make_policy(bias=0.3), ENV_CFG, robots, models, jobs, 60, seed=3, batch_size=2)
    b = run_episodes(make_policy(bias=0.3), ENV_CFG, robots, models, jobs, 60, seed=3, batch_size=2)
    np.testing.assert_array_equal(a.returns, b.returns)
    assert np.all(a.alive_steps <= 60) and np.all(a.returns <= a.alive_steps)


def test_roll_tables(test_robots):
    robots, models = test_robots
    roll = run_protocols(make_policy(), ENV_CFG, robots, models, ["roll"])["roll"]
    assert [r["speed"] for r in roll["rows"]] == list(ROLL_SPEEDS)
    assert all(r["episodes"] == len(robots) for r in roll["rows"])
    assert [r["robot"] for r in roll["per_robot"]] == [r.name for r in robots]
    values = [r["roll_rmse_deg"] for r in roll["rows"]]
    assert all(0.0 <= v < 10.0 for v in values)
    assert roll["mean_roll_rmse_deg"] == pytest.approx(np.mean(values))


# ---- the mass curriculum -----------------------------------------------------------------------------------------
def test_trunk_factor_schedule():
    f = protocols.trunk_factor
    assert [f(1.2, t) for t in (0, 99)] == [1.0, 1.0]
    assert f(1.2, 100) == 1.2 and f(1.2, 199) == 1.2
    assert f(1.2, 200) == 1.2**2 and f(1.2, 399) == 1.2**3


def test_mass_curriculum_scales_trunk_at_2_4_6_s(test_robots, monkeypatch):
    robots, models = test_robots
    body = protocols.trunk_body(models[0])
    nominal = [(m.body_mass[body], m.body_inertia[body].copy()) for m in models]
    seen: list[list[tuple[float, np.ndarray]]] = []

    class RecordingEnv(protocols.LocomotionEnv):
        def step(self, action):
            seen.append([(self.backend.model(i).body_mass[body], self.backend.model(i).body_inertia[body].copy())
                         for i in range(self.num_envs)])
            return super().step(action)

    monkeypatch.setattr(protocols, "LocomotionEnv", RecordingEnv)
    jobs = [Job(0, 0.3, 0.8), Job(1, -0.3, 1.2)]
    run_episodes(make_policy(), ENV_CFG, robots, models, jobs, protocols.MASS_STEPS)
    assert len(seen) == 400
    for t, slots in enumerate(seen):
        for job, (mass, inertia) in zip(jobs, slots):
            factor = job.mass_scale ** (t // 100)
            m0, i0 = nominal[job.robot]
            assert mass == m0 * factor
            np.testing.assert_array_equal(inertia, i0 * factor)
    # The robots' own models are untouched: each slot scaled a copy.
    assert [(m.body_mass[body], *m.body_inertia[body]) for m in models] == [(m, *i) for m, i in nominal]


def test_mass_rows(test_robots):
    robots, models = test_robots
    mass = run_protocols(make_policy(), ENV_CFG, robots, models, ["mass"], episodes=8)["mass"]
    assert [r["s_m"] for r in mass["rows"]] == list(MASS_SCALES)
    assert all(0.0 <= r["mer"] <= 400 and 0.0 <= r["survival"] <= 1.0 for r in mass["rows"])


def test_walk_and_mass_tables_split_by_leg_layout_and_template_when_the_test_set_mixes_them():
    import dataclasses

    from metaloco.evaluation.report import eval_markdown
    from metaloco.robots.spec import load_template

    go1 = load_template("go1")
    robots = [go1, dataclasses.replace(go1, name="go1_forward", layout="forward"),
              dataclasses.replace(go1, name="other_facing", layout="facing", template="other")]
    jobs = protocols.walk_jobs(3, 24)  # 6 per speed: robots 0, 0, 1, 1, 2, 2
    res = protocols.EpisodeResults.empty(len(jobs))
    res.alive_steps[:] = 10.0
    res.vx_error_sum[:] = [1.0 if j.robot == 1 else 0.5 for j in jobs]  # 0.1 and 0.05 m/s
    res.fell[:] = [j.robot == 2 and j.v > 0 for j in jobs]  # the facing robot falls going forward
    res.fall_code[:] = np.where(res.fell, 1 + protocols.FALL_NAMES.index("tilt"), 0)
    tables = protocols.walk_tables(jobs, res, robots)
    by_layout = tables["layouts"]
    assert list(by_layout) == ["back", "forward", "facing"]
    assert [r["robots"] for r in by_layout["back"]] == [1] * 4 and [r["episodes"] for r in by_layout["back"]] == [2] * 4
    assert [r["survival"] for r in by_layout["facing"]] == [0.5] * 4
    assert [r["tracking_error"] for r in by_layout["forward"]] == pytest.approx([0.1] * 4)
    assert [r["tracking_error"] for r in by_layout["back"]] == pytest.approx([0.05] * 4)
    by_template = tables["templates"]
    assert list(by_template) == ["go1", "other"] and [r["survival"] for r in by_template["go1"]] == [1.0] * 4
    assert [r["robots"] for r in by_template["go1"]] == [2] * 4
    assert "layouts" not in protocols.walk_tables(jobs, res, [go1] * 3)  # one layout, one template: no split
    md = eval_markdown({"arch": "gru", "policy": "p.pt", "training": {"samples": 1, "num_robots": 1},
                        "settings": {"episodes": 24},
                        "test_set": {"source": "generated", "robots": [r.name for r in robots], "templates": ["go1"],
                                     "seed": 0},
                        "protocols": {"walk": tables}})
    assert "| facing | 1 | 0.500 / 0.050 / 0.0 |" in md and "Walk test (4 s) per leg layout" in md
    assert "| other | 1 | 0.500 / 0.050 / 0.0 |" in md and "Walk test (4 s) per template" in md
    # the one robot that fell, with its episodes, its falls and the commands it fell at
    assert tables["fallen_robots"] == [{"robot": "other_facing", "template": "other", "layout": "facing",
                                        "episodes": 8, "falls": 4, "causes": {"tilt": 4},
                                        "commands": [0.1, 0.2, 0.3, 0.4]}]
    assert "| other_facing | other | facing | 4 / 8 | 4 tilt | +0.1, +0.2, +0.3, +0.4 |" in md
    # backward beside forward: the facing robot's falls going forward show on the forward side only
    assert "Walk test (4 s) per direction" in md and "| 0.4 | 1.000 / 0.067 / 0.0 | 0.667 / 0.067 / 0.0 |" in md


# ---- test set ----------------------------------------------------------------------------------------------------
def test_test_set_disjoint_from_training():
    training = [r.to_dict() for r in training_robots(preset("laptop"))]
    robots = unseen_robot_set(training)
    assert len(robots) == 40 and {r.template for r in robots} == {"go1", "aliengo"}
    assert not {robot_key(r) for r in robots} & {robot_key(t) for t in training}
    assert not {r.name for r in robots} & {t["name"] for t in training}


def test_overlapping_test_set_refused():
    training = [r.to_dict() for r in training_robots(preset("laptop"))]
    with pytest.raises(MetalocoError, match="test seed 1 was used"):
        unseen_robot_set(training, seed=1)
    # Same parameters under another seed label still count as the same robot.
    relabeled = [{**r.to_dict(), "seed": 77, "name": "x"} for r in generate_robots(["go1", "aliengo"], 4, TEST_SEED)]
    with pytest.raises(MetalocoError, match="equal training robots"):
        unseen_robot_set(relabeled, count=4)


def test_test_templates_and_robot_folder(tmp_path):
    training = [r.to_dict() for r in training_robots(preset("smoke"))]
    robots, models, info = select_robots(training, 3, ("go2", "a1", "b1"))
    assert [r.template for r in robots] == ["go2", "a1", "b1"] and len(models) == 3
    assert info["source"] == "generated"
    folder = tmp_path / "set"
    write_robot_set(training_robots(preset("smoke"))[:2], folder)
    robots, _, info = select_robots(training, robots_dir=folder)
    assert info["seen_in_training"] == [r.name for r in robots]  # listed, not refused


# ---- CLI, report, render -------------------------------------------------------------------------------------------
def invoke(*args: str):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_cli_eval_all(gru_ckpt, tmp_path):
    out = tmp_path / "eval"
    result = invoke("eval", "--policy", gru_ckpt, "--test-robots", 2, "--episodes", 8, "--out", out, "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    saved = json.loads((out / "eval.json").read_text())
    assert saved["protocols"] == data["protocols"]
    assert set(saved["protocols"]) == {"walk", "mass", "roll"}
    assert saved["test_set"]["seed"] == TEST_SEED and len(saved["test_set"]["robots"]) == 2
    md = (out / "eval.md").read_text()
    assert "Walk test" in md and "103.8" in md and "Roll RMSE per test robot" in md


def test_cli_eval_one_robot(gru_ckpt, tmp_path):
    robot = tmp_path / "set"
    write_robot_set(generate_robots(["go2"], 1, 5), robot)
    result = invoke("eval", "--policy", gru_ckpt, "--robot", robot / "go2_s5_000.xml", "--episodes", 4,
                    "--out", tmp_path / "eval", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert list(data["protocols"]) == ["walk"]  # --robot defaults to the walk test
    assert data["test_set"] == {"source": "robot", "path": str(robot / "go2_s5_000.xml"), "robots": ["go2_s5_000"]}


def test_report_from_two_tiny_runs(tmp_path):
    runs = []
    for arch in ("gru", "mlp"):
        cfg = preset("smoke", arch)
        cfg.total_samples = 64 * 32 * 2
        cfg.ppo.epochs = 1  # the report needs runs, not learning
        run_dir = tmp_path / arch
        Trainer(cfg, run_dir, log_tensorboard=False).train(progress=False)
        runs.append(run_dir)
    evaluate_run(runs[0], episodes=8, test_robots=2)
    evaluate_run(runs[1], protocols=("walk",), episodes=8, test_robots=2)
    out = tmp_path / "report"
    result = invoke("report", *runs, "--out", out, "--no-evaluate", "--json")
    assert result.exit_code == 0, result.output
    md = (out / "report.md").read_text()
    for text in ("GRU-4 MER", "MLP-4 MER", "paper MLP+hist", "183.8", "3.87", "Budgets", "4,096"):
        assert text in md
    assert {p.name for p in out.glob("*.png")} == {"learning_curves.png", "roll_per_robot.png", "mer_groups.png"}


def test_run_labels_tell_the_layouts_studys_arms_and_the_field_runs_apart():
    from metaloco.evaluation.report import Run

    def label(templates, env=None, **layouts):
        config = {"policy": {"arch": "gru"}, "env": {"meta_episode_length": 5, "randomization": {"enabled": True},
                                                     **(env or {})}, "templates": templates, **layouts}
        return Run(Path("run"), config, [], {"training": {"num_robots": 48}}).label

    knees_back = ["go1", "aliengo"]
    # configs saved before layouts existed read as knees back
    assert label(knees_back) == label(knees_back, layouts=None) == label(knees_back, layouts=["back"]) == "GRU-48 DR"
    assert label(knees_back + ["anymal_c"], layouts=["back", "forward", "facing", "apart"]) == "GRU-48 DR layouts"
    assert label(["anymal_c"], layouts=None) == "GRU-48 DR layouts"  # ANYmal-C's own knees face each other
    # the terrain curriculum and the joystick's commands are other experiments too
    assert label(knees_back, {"terrain": {"enabled": True}}) == "GRU-48 DR terrain"
    assert label(knees_back, {"terrain": {"enabled": False}, "observation": "forward"}) == "GRU-48 DR"
    assert label(knees_back, {"observation": "joystick"}) == "GRU-48 DR joystick"


def test_report_refuses_unevaluated_run(tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "config.json").write_text("{}")
    result = invoke("report", run_dir, "--out", tmp_path / "r", "--no-evaluate")
    assert result.exit_code == 2 and "not evaluated" in result.output


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_render_video(gru_ckpt, tmp_path, suffix):
    import imageio.v2 as imageio

    out = tmp_path / f"walk{suffix}"
    result = invoke("render", "--policy", gru_ckpt, "--robots", 2, "--duration", 0.4, "--out", out, "--json")
    assert result.exit_code == 0, result.output
    frames = [frame for frame in imageio.get_reader(out)]  # list() would ask the ffmpeg reader for a length
    assert len(frames) == 10 and frames[0].shape == (240, 640, 3)
    assert json.loads(result.stdout)["frames"] == 10
    assert not list(tmp_path.glob(".*"))  # no temporary file left


# ---- bad input ---------------------------------------------------------------------------------------------------
def test_missing_checkpoint(tmp_path):
    with pytest.raises(MetalocoError, match="checkpoint not found"):
        evaluate_checkpoint(tmp_path / "none.pt")
    result = invoke("eval", "--policy", tmp_path / "none.pt", "--out", tmp_path / "e")
    assert isinstance(result.exception, MetalocoError)


def test_checkpoint_of_another_architecture(tmp_path):
    path = save_policy(tmp_path / "mlp.pt", "mlp")
    with pytest.raises(MetalocoError, match="holds a 'mlp' policy, not 'gru'"):
        evaluate_checkpoint(path, arch="gru")


def test_empty_robot_folder(gru_ckpt, tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(MetalocoError, match="no robots in"):
        evaluate_checkpoint(gru_ckpt, robots_dir=tmp_path / "empty")


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"protocols": ("jump",)}, "unknown protocol 'jump'"),
    ({"episodes": 0}, "--episodes must be positive"),
    ({"test_templates": ("go2",), "robots_dir": Path(".")}, "does not apply"),
])
def test_bad_settings(gru_ckpt, kwargs, message):
    with pytest.raises(MetalocoError, match=message):
        evaluate_checkpoint(gru_ckpt, **kwargs)


def test_learning_curves_are_trailing_means_that_skip_missing_rewards():
    from metaloco.evaluation.report import _moving_mean

    nan = float("nan")
    y = np.array([[1.0, 2.0, 3.0, 4.0, nan, 6.0], [nan, nan, 3.0, 5.0, 7.0, 9.0]])
    np.testing.assert_array_equal(_moving_mean(y, 2), [[1.0, 1.5, 2.5, 3.5, 4.0, 6.0], [nan, nan, 3.0, 4.0, 6.0, 8.0]])
    np.testing.assert_array_equal(_moving_mean(y[:1], 1), y[:1])


def test_render_bad_output(gru_ckpt, tmp_path):
    result = invoke("render", "--policy", gru_ckpt, "--robots", 1, "--out", tmp_path / "walk.avi")
    assert isinstance(result.exception, MetalocoError) and "must end in .mp4 or .gif" in str(result.exception)
    for args, message in ((("--vy", 0.2), "no lateral command"), (("--gait", "walk"), "not trained on walk"),
                          (("--gait", "gallop"), "unknown gait")):
        result = invoke("render", "--policy", gru_ckpt, "--robots", 1, *args, "--out", tmp_path / "walk.gif")
        assert isinstance(result.exception, MetalocoError) and message in str(result.exception), args


# ---- beyond the paper: the whole command range and robustness ----------------------------------------------------
def test_speed_rows_count_commands_beyond_reach_apart():
    from dataclasses import replace

    from metaloco.robots.spec import load_template

    go1 = load_template("go1")
    short = replace(go1, name="short_legs", thigh_size=(*go1.thigh_size[:2], 0.1), calf_size=(*go1.calf_size[:2], 0.1))
    robots = [go1, short]
    reach = protocols.reachable_speed(protocols.RobotTensors.from_specs(robots), protocols.get_gait("trot"))
    assert reach[0] > 1.0 > reach[1] > 0.5  # Go1 reaches every command, the short-legged one not the fastest
    jobs = protocols.speed_jobs(2, 16)
    res = protocols.EpisodeResults.empty(len(jobs))
    res.alive_steps[:] = 200
    res.fell[[i for i, j in enumerate(jobs) if j.robot == 1 and j.v == 1.0]] = True  # it fell where it can't reach
    rows = {r["speed"]: r for r in protocols.speed_tables(jobs, res, robots)["rows"]}
    assert rows[1.0]["beyond_reach"]["episodes"] == 1 and rows[1.0]["episodes"] == 1
    assert rows[1.0]["survival"] == 1.0  # the fall beyond reach is not counted as the row's
    assert rows[1.0]["beyond_reach"]["survival"] == 0.0
    assert rows[0.1]["beyond_reach"]["episodes"] == 0 and rows[0.1]["episodes"] == 2


def test_env_limits_a_command_beyond_reach():
    from dataclasses import replace

    from metaloco.envs import EnvConfig, LocomotionEnv
    from metaloco.robots.spec import load_template

    go1 = load_template("go1")
    short = replace(go1, name="short_legs", thigh_size=(*go1.thigh_size[:2], 0.1), calf_size=(*go1.calf_size[:2], 0.1))
    env = LocomotionEnv([short], EnvConfig(num_envs=2, threads=1))
    env.set_commands(torch.tensor([1.0, -1.0]), torch.zeros(2))
    env.reset()
    limit = float(env.reachable[0, 0])  # robot 0 at the trot
    assert env.cmd.vx.tolist() == pytest.approx([limit, -limit])
    env.close()


def test_robust_protocol_runs_every_setting(test_robots):
    robots, models = test_robots
    robust = run_protocols(make_policy(), ENV_CFG, robots, models, ["robust"], episodes=8)["robust"]
    names = [r["name"] for r in robust["rows"]]
    assert names == list(protocols.robust_settings())
    assert names[:2] == ["all", "friction"] and names[-1] == "push 1 m/s"
    for row in robust["rows"]:
        assert row["episodes"] == 8 and 0.0 <= row["survival"] <= 1.0
        assert 0.0 <= row["mer"] <= robust["steps"]
        assert sum(row["falls"].values()) == round((1 - row["survival"]) * row["episodes"])


def test_robots_of_different_structures_run_in_batches_of_their_own():
    from pathlib import Path

    from metaloco.robots.importer import load_robot_model
    from metaloco.sim.backend import MujocoCpuBackend

    corpus = Path(__file__).parent / "assets" / "corpus"
    specs, models = zip(*[load_robot_model(corpus / name) for name in ("tq_heavy.xml", "tq_go_style.xml")])
    with pytest.raises(protocols.MetalocoError, match="one structure"):
        MujocoCpuBackend(list(models))
    policy = make_policy()
    jobs = [Job(0, 0.3), Job(1, 0.3), Job(0, -0.3)]
    mixed = run_episodes(policy, ENV_CFG, list(specs), list(models), jobs, 40)
    alone = run_episodes(policy, ENV_CFG, [specs[1]], [models[1]], [Job(0, 0.3)], 40, seed=1)
    assert mixed.returns[1] == alone.returns[0]  # the second structure's batch is batch 1, seeded seed + 1
