"""The field test: its scores on constructed traces (exact values), command changes inside an episode, the
protocol on the shipped policy (rows, JSON, report), command timelines and ``play --terrain/--commands``."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from metaloco import MetalocoError
from metaloco.cli import app
from metaloco.envs.config import EnvConfig
from metaloco.evaluation import field
from metaloco.evaluation.field import Task, Traces
from metaloco.motion.commands import Entry, command_at, constant, parse_timeline
from metaloco.terrain.scenes import Terrain

DT = 0.02


def traces(steps: int, episodes: int = 1, **arrays) -> Traces:
    """Traces of ``steps`` samples: a robot standing at the origin, alive throughout, unless ``arrays`` say else."""
    base = {"xy": np.zeros((episodes, steps, 2)), "vx": np.zeros((episodes, steps)), "wz": np.zeros((episodes, steps)),
            "height": np.full((episodes, steps), 0.3), "feet_clearance": np.zeros((episodes, steps, 4)),
            "v_cmd": np.zeros((episodes, steps)), "w_cmd": np.zeros((episodes, steps)),
            "vy": np.zeros((episodes, steps)), "vy_cmd": np.zeros((episodes, steps)),
            "contact": np.ones((episodes, steps, 4)), "ref_contact": np.ones((episodes, steps, 4)),
            "alive": np.ones((episodes, steps), dtype=bool), "fall_code": np.zeros(episodes, dtype=np.int64)}
    base.update(arrays)
    return Traces(DT, **base)


# ---- scores on constructed traces ----------------------------------------------------------------------------
def test_terrain_success_and_speed_made_good():
    steps = 1000
    t = DT * np.arange(1, steps + 1)
    xy = np.zeros((3, steps, 2))
    xy[0, :, 0] = 0.4 * t  # on command: 4 m at 10 s
    xy[1, :, 0] = 0.2 * t  # half speed: 4 m at 20 s, the last sample
    xy[2, :, 0] = 0.4 * t  # falls at 5 s, 2 m ahead
    alive = np.ones((3, steps), dtype=bool)
    alive[2, 250:] = False
    tr = traces(steps, 3, xy=xy, v_cmd=np.full((3, steps), 0.4), alive=alive, fall_code=np.array([0, 0, 1]))
    success, ratio = field.terrain_scores(tr)
    assert success.tolist() == [True, True, False]
    assert ratio == pytest.approx([1.0, 0.5, 1.0])


def test_yaw_error_is_the_mean_after_one_second():
    steps = 250
    wz = np.full((1, steps), 0.5)
    wz[0, :49] = 0.0  # the first second (samples at 0.02..0.98 s) is not scored
    tr = traces(steps, wz=wz, w_cmd=np.full((1, steps), 0.6))
    assert field.yaw_errors(tr) == pytest.approx([0.1])


def test_stand_drift_lift_offs_and_height_error():
    steps = 650
    xy = np.zeros((1, steps, 2))
    xy[0, 149:, 0] = np.linspace(0.0, 0.03, steps - 149)  # 3 cm over the measured window (from 3 s)
    clearance = np.zeros((1, steps, 4))
    clearance[0, 200:205, 0] = 0.02  # one lift-off of foot FR
    clearance[0, 300:305, 2] = 0.02  # and one of RR
    clearance[0, 400:402, 1] = 0.005  # below the 1 cm threshold: not a lift-off
    clearance[0, 100:110, 3] = 0.05  # before the window: not counted
    s = field.stand_scores(traces(steps, xy=xy, feet_clearance=clearance, height=np.full((1, steps), 0.31)),
                           np.array([0.3]))
    assert s["drift"] == pytest.approx([0.03])
    assert s["lift_offs"].tolist() == [2]
    assert s["height_error"] == pytest.approx([0.01])
    assert s["lifted_share"] == pytest.approx([10 / (4 * (steps - 149))])


def test_settle_time_of_a_step_response():
    timeline = (Entry(0.0, 0.0, 0.0), Entry(2.0, 0.5, 0.0), Entry(4.0, 0.5, 0.6))
    steps = 300
    t = DT * np.arange(1, steps + 1)
    v_cmd = np.array([command_at(timeline, x - DT / 2).vx for x in t])[None]
    w_cmd = np.array([command_at(timeline, x - DT / 2).wz for x in t])[None]
    vx = np.where(t > 2.3 + 1e-9, 0.5, 0.0)[None]  # reaches the speed 0.3 s after the change
    wz = np.where(t > 5.0 + 1e-9, 0.6, 0.0)[None]  # the turn takes 1 s
    settle = field.settle_times(traces(steps, vx=vx, wz=wz, v_cmd=v_cmd, w_cmd=w_cmd), timeline, period=DT)
    assert settle[0] == pytest.approx([0.3, 1.0])
    never = field.settle_times(traces(steps, vx=np.zeros((1, steps)), v_cmd=v_cmd, w_cmd=w_cmd), timeline, DT)
    assert np.isnan(never[0]).all()


def test_centred_mean_cancels_an_oscillation_without_lag():
    x = np.sin(2 * np.pi * np.arange(200) / 25)  # a period of 25 samples
    smooth = field.centred_mean(x, 25)
    assert np.abs(smooth[13:-13]).max() < 1e-9
    step = field.centred_mean(np.r_[np.zeros(50), np.ones(50)], 25)
    assert step[49] < 0.5 < step[50]


# ---- command changes in the env -------------------------------------------------------------------------------
def test_a_command_change_reanchors_the_reference_and_keeps_the_gait_clock():
    from metaloco.envs.config import EnvConfig
    from metaloco.envs.locomotion import LocomotionEnv
    from metaloco.robots.spec import load_template

    env = LocomotionEnv([load_template("go1")], EnvConfig(num_envs=2, threads=1), robot_assignment=[0, 0])
    env.set_commands(torch.tensor([0.5, 0.3]), torch.tensor([0.0, 0.4]))
    env.reset()
    for _ in range(30):
        env.step(torch.zeros(2, 12))
    ids = torch.arange(2)
    tau = (env.step_count - env.anchor_step).float() * env.cfg.policy_dt
    before = env.reference(env.params, env.cmd.take(ids), tau)
    env.change_commands(ids, torch.tensor([-0.2, 0.0]), torch.tensor([0.6, 0.0]))
    after = env.reference(env.params, env.cmd, torch.zeros(2))
    assert torch.allclose(after.base_pos, before.base_pos, atol=1e-6)
    assert torch.allclose(after.base_yaw, before.base_yaw, atol=1e-6)
    assert torch.allclose(after.phase, before.phase, atol=1e-5)
    assert env.cmd.vx.tolist() == pytest.approx([-0.2, 0.0]) and env.cmd.wz.tolist() == pytest.approx([0.6, 0.0])
    obs, *_ = env.step(torch.zeros(2, 12))
    assert obs[:, 34].tolist() == pytest.approx([-0.2, 0.0]) and obs[:, 35].tolist() == pytest.approx([0.6, 0.0])


# ---- the protocol on the shipped policy --------------------------------------------------------------------------
def test_field_rows_on_the_shipped_policy(shipped_on_two_robots):
    policy, cfg, robots, models = shipped_on_two_robots
    names = {"terrain/flat", "terrain/stairs_up/0.5", "yaw/+0.3", "lateral/+0.2", "stand", "sequence"}
    tasks = [t for t in field.field_tasks() if t.name in names]
    result = field.run_field(policy, cfg.env, robots, models, field.scene_models(robots), per_row=2, tasks=tasks)
    rows = {r["name"]: r for r in result["rows"]}
    assert set(rows) == names
    for row in rows.values():
        assert {"name", "survival", "success", "score", "falls"} <= set(row)
    assert rows["terrain/flat"]["success"] == 1.0 and rows["terrain/flat"]["score"] > 0.8
    stairs = rows["terrain/stairs_up/0.5"]  # half the robot's height per step: the flat-ground policy falls
    assert stairs["success"] == 0.0 and sum(stairs["falls"].values()) == 2
    assert stairs["feature_height_m"] == pytest.approx(0.5 * np.mean([r.nominal_height for r in robots]))
    assert rows["yaw/+0.3"]["survival"] == 1.0 and rows["yaw/+0.3"]["score"] < 0.1
    assert rows["lateral/+0.2"]["supported"] is False and rows["lateral/+0.2"]["episodes"] == 0
    assert rows["stand"]["lift_offs"] > 0  # the shipped policy trots in place at a zero command
    assert len(rows["sequence"]["segments"]) == len(field.SEQUENCE)
    fallen = {r["robot"]: r for r in result["fallen_robots"]}
    assert set(fallen) == {r.name for r in robots}
    assert all(r["rows"]["terrain/stairs_up/0.5"] == 1 for r in fallen.values())
    assert sum(r["falls"] for r in fallen.values()) == sum(sum(row["falls"].values()) for row in rows.values())
    assert result["proportions"][robots[0].name] == pytest.approx(robots[0].support_ratios, abs=1e-4)
    json.dumps(result)  # JSON-able

    from metaloco.evaluation.field_report import field_summary_lines, field_tables

    evaluation = {"protocols": {"field": result}}
    md = field_tables({"GRU": [evaluation]})
    assert "terrain/stairs_up/0.5" in md and "not supported" in md and "Standing" in md
    assert any("stand" in line for line in field_summary_lines(result))


def test_field_jobs_cover_each_row_with_the_robots_in_turn():
    from metaloco.config import preset

    tasks = field.field_tasks()
    forward_only = EnvConfig()  # trot only, no lateral input: the policies trained before the joystick
    jobs = field.field_jobs(tasks, 3, forward_only, per_row=4)
    supported = [i for i, t in enumerate(tasks) if t.group != "lateral"
                 and all(e.gait in (None, "trot") for e in t.timeline)]
    assert sorted({j.task for j in jobs}) == supported
    assert [j.robot for j in jobs if j.task == 0] == [0, 1, 2, 0]
    assert len({j.seed for j in jobs}) == len(jobs)
    one = field.field_jobs(tasks, 40, forward_only)
    assert all(sum(j.task == i for j in one) == 40 for i in supported)
    joystick = field.field_jobs(tasks, 3, preset("laptop_joystick").env)
    assert sorted({j.task for j in joystick}) == list(range(len(tasks)))  # a joystick policy runs every row
    assert field.supported(tasks[supported[0]], forward_only) is None
    assert "no lateral command" in field.supported(next(t for t in tasks if t.group == "lateral"), forward_only)
    assert "not trained on walk" in field.supported(next(t for t in tasks if t.name == "gait/walk/0.2"), forward_only)


def test_the_switch_timeline_takes_every_ordered_pair_of_gaits_once():
    timeline = field.switch_timeline()
    pairs = [(a.gait, b.gait) for a, b in zip(timeline, timeline[1:])]
    gaits = field.MOVING_GAITS
    assert sorted(pairs) == sorted((a, b) for a in gaits for b in gaits if a != b)
    assert timeline[0].gait == timeline[-1].gait == "trot"
    assert [e.t for e in timeline] == pytest.approx([k * field.SWITCH_SEGMENT_S for k in range(len(timeline))])


def test_tracking_and_contact_schedule_scores_on_constructed_traces():
    steps = 100  # 2 s: the scores count the samples after 1 s
    vy = np.full((1, steps), 0.25)
    vy[0, :49] = 5.0  # before the settling second (samples end at t = 0.02, 0.04, ...): ignored
    tr = traces(steps, vy=vy, vy_cmd=np.full((1, steps), 0.2))
    assert field.tracking_errors(tr, "vy") == pytest.approx([0.05])
    contact = np.ones((1, steps, 4))
    contact[0, 60:70, 0] = 0.0  # foot 0 off the ground for 10 of the 51 samples counted
    schedule = traces(steps, contact=contact)
    assert field.contact_match(schedule) == pytest.approx([1 - 10 / (51 * 4)])


def test_fallen_robots_count_the_episodes_a_row_counts(tmp_path):
    from metaloco.evaluation.field_report import field_fallen_table, plot_gait_falls
    from metaloco.robots.spec import load_template

    go1, aliengo = load_template("go1"), load_template("aliengo")
    tasks = [Task("gait/pace/0.5", "gait", constant(0.5, 0.0, gait="pace"), 2.0),
             Task("stand", "stand", constant(0.0, 0.0), 2.0)]
    jobs = [field.Job(0, 0, 0), field.Job(0, 1, 1), field.Job(1, 0, 2), field.Job(1, 1, 3), field.Job(0, 0, 4)]

    def episode(code: int, v_cmd: float) -> Traces:
        return traces(10, fall_code=np.array([code]), v_cmd=np.full((1, 10), v_cmd))

    # go1 falls in the pace twice and stands; aliengo's pace was limited to its reach (0.3 m/s), so its fall there
    # is no pace fall, and it falls standing
    parts = [episode(1, 0.5), episode(1, 0.3), episode(0, 0.0), episode(2, 0.0), episode(1, 0.5)]
    fallen = field.fallen_robots(tasks, jobs, parts, [go1, aliengo])
    assert [(r["robot"], r["falls"], r["episodes"], r["rows"]) for r in fallen] == [
        (go1.name, 2, 3, {"gait/pace/0.5": 2}), (aliengo.name, 1, 1, {"stand": 1})]
    assert fallen[0]["height_over_half_wheelbase"] == pytest.approx(go1.nominal_height / 0.1881, abs=1e-4)
    assert fallen[0]["height_over_half_track"] == pytest.approx(go1.nominal_height / (0.04675 + 0.08), abs=1e-4)
    table = {"rows": [{"name": "gait/pace/0.5", "group": "gait", "gait": "pace", "supported": True, "episodes": 2}],
             "fallen_robots": fallen, "proportions": {r.name: list(r.support_ratios) for r in (go1, aliengo)}}
    md = field_fallen_table(table)
    assert f"| {go1.name} | go1 |" in md and "gait/pace/0.5 x2" in md and "| 2 / 3 |" in md
    assert plot_gait_falls(table, tmp_path / "falls.png") and (tmp_path / "falls.png").stat().st_size > 5_000
    assert not plot_gait_falls({**table, "proportions": None}, tmp_path / "none.png")
    assert field_fallen_table({"rows": []}) == ""


def test_the_field_plot(tmp_path):
    from metaloco.evaluation.field_report import plot_field_terrain

    rows = [{"name": f"terrain/{t.name}", "kind": t.kind, "level": t.level, "success": 1.0 / (1 + t.level)}
            for t in (Terrain(k, lv) for k in ("slope_up", "slope_down", "stairs_up", "stairs_down", "rough", "boxes")
                      for lv in ((5.0, 10.0) if k.startswith("slope") else (0.1, 0.2)))]
    assert plot_field_terrain({"GRU": [{"protocols": {"field": {"rows": rows}}}]}, tmp_path / "f.png")
    assert (tmp_path / "f.png").stat().st_size > 10_000
    assert not plot_field_terrain({"GRU": [{"protocols": {}}]}, tmp_path / "none.png")


# ---- timelines and play --------------------------------------------------------------------------------------
def test_parse_timeline_text_and_file(tmp_path):
    assert parse_timeline("0:0,0;2:0.5,0;5:0.5,0.6") == ((0, 0, 0, 0, None), (2, 0.5, 0, 0, None),
                                                         (5, 0.5, 0.6, 0, None))
    path = tmp_path / "drive.txt"
    path.write_text("# stand, then walk sideways, then walk\n0:stand\n2:0.1,0.3,0  # lateral\n4:0.4,0,walk\n")
    assert parse_timeline(str(path)) == ((0, 0, 0, 0, "stand"), (2, 0.1, 0, 0.3, None), (4, 0.4, 0, 0, "walk"))
    at = command_at(parse_timeline("0:0,0;2:0.5,0.1"), 1.99)
    assert (at.vx, at.wz) == (0, 0) and command_at(constant(1, 2), 9)[1:3] == (1, 2)
    for text, message in (("1:0,0", "must start at 0"), ("0:0,0;2:1,0;2:0,0", "must increase"),
                          ("0:0", "is not t:vx,wz"), ("0:2,0", "out of range"), ("", "no commands"),
                          ("0:0,1.5,0", "lateral speed 1.5 is out of range"), ("0:0.3,0,stand", "stand gait takes"),
                          ("0:0.3,0,0,0", "is not t:vx,wz")):
        with pytest.raises(MetalocoError, match=message):
            parse_timeline(text)


def test_play_on_terrain_with_a_timeline(tmp_path):
    result = CliRunner().invoke(app, ["play", "--robot", "go1", "--terrain", "boxes:0.05", "--commands",
                                      "0:0,0;0.5:0.3,0", "--duration", "1.5", "--json"])
    assert result.exit_code == 0, result.output
    info = json.loads(result.stdout)
    assert info["terrain"] == "boxes/0.05"
    assert [(c["t"], c["vx"], c["wz"]) for c in info["commands"]] == [(0, 0, 0), (0.5, 0.3, 0)]
    assert info["survived"] and info["mean_forward_speed"] > 0.05
    bad = CliRunner().invoke(app, ["play", "--robot", "go1", "--terrain", "steps:0.1"])
    assert isinstance(bad.exception, MetalocoError) and "unknown terrain 'steps'" in str(bad.exception)


def test_field_protocol_refuses_the_warp_backend(shipped_on_two_robots):
    from metaloco.evaluation.protocols import run_protocols

    policy, cfg, robots, models = shipped_on_two_robots
    with pytest.raises(MetalocoError, match="CPU backend"):
        run_protocols(policy, cfg.env, robots, models, ["field"], backend="warp")


def test_field_task_names_are_unique():
    names = [t.name for t in field.field_tasks()]
    assert len(names) == len(set(names))
    assert Task("x", "stand", constant(0, 0), 1.0).terrain == Terrain("flat")


def test_cli_field_test_of_one_robot_file(tmp_path):
    """The whole protocol on a corpus model through the importer, one episode per row."""
    out = tmp_path / "eval"
    result = CliRunner().invoke(app, ["eval", "--robot", "tests/assets/corpus/tq_go_style.xml", "--protocol", "field",
                                      "--episodes", "1", "--out", str(out), "--no-progress", "--json"])
    assert result.exit_code == 0, result.output
    rows = json.loads((out / "eval.json").read_text())["protocols"]["field"]["rows"]
    assert [r["name"] for r in rows] == [t.name for t in field.field_tasks()]
    supported = [r for r in rows if r["supported"]]
    unsupported = len(field.LATERAL_SPEEDS) + 4 * len(field.GAIT_SPEEDS) + 1  # no lateral, trot only, no switches
    assert all(r["episodes"] == 1 for r in supported) and len(supported) == len(rows) - unsupported
    assert rows[0]["name"] == "terrain/flat" and rows[0]["success"] == 1.0
    assert (out / "field_terrain.png").exists() and "field_terrain.png" in (out / "eval.md").read_text()
    assert (out / "field_gait_falls.png").exists() and "field_gait_falls.png" in (out / "eval.md").read_text()
    assert json.loads(result.stdout)["protocols"]["field"]["rows"] == rows


def test_terrain_rows_through_the_deployment_path():
    from metaloco.deploy.field import deployed_terrain_rows
    from metaloco.learning.checkpoint import default_policy_path
    from metaloco.robots.mjcf import build_model
    from metaloco.robots.spec import load_template

    robots = [load_template("go1")]
    tasks = [t for t in field.field_tasks() if t.name in ("terrain/flat", "terrain/stairs_up/0.5")]
    result = deployed_terrain_rows(default_policy_path(), robots, [build_model(robots[0])], field.scene_models(robots),
                                   "ideal", 1, tasks=tasks)
    rows = {r["name"]: r for r in result["rows"]}
    assert result["sensors"] == "ideal" and set(rows) == {"terrain/flat", "terrain/stairs_up/0.5"}
    assert rows["terrain/flat"]["success"] == 1.0 and rows["terrain/flat"]["score"] > 0.7
    assert rows["terrain/stairs_up/0.5"]["success"] == 0.0 and sum(rows["terrain/stairs_up/0.5"]["falls"].values()) == 1


def test_eval_sensors_need_the_field_test():
    result = CliRunner().invoke(app, ["eval", "--protocol", "walk", "--sensors", "realistic", "--test-robots", "1",
                                      "--episodes", "2", "--no-progress"])
    assert isinstance(result.exception, MetalocoError) and "add --protocol field" in str(result.exception)
    bad = CliRunner().invoke(app, ["eval", "--protocol", "field", "--sensors", "perfect"])
    assert bad.exit_code == 2 and "unknown sensors 'perfect'" in bad.output


def test_field_rows_are_selected_by_group_row_or_prefix():
    names = [t.name for t in field.select_tasks(("stand", "yaw/+0.3", "terrain/stairs_up", "gait/walk/"))]
    stairs = [t.name for t in field.field_tasks() if t.name.startswith("terrain/stairs_up/")]
    # report order; a row's name is also the prefix of its variants (standing and at vx 0.4)
    assert names == [*stairs, "yaw/+0.3", "yaw/+0.3/vx0.4", "gait/walk/0.2", "gait/walk/0.5", "stand"]
    assert [t.group for t in field.select_tasks(("gait",))] == ["gait"] * 10  # gait_switch is its own group
    assert field.select_tasks(None) == field.field_tasks()
    for bad in (("stairs",), ("yaw/+0.4",), ()):
        with pytest.raises(MetalocoError, match="no field row matches"):
            field.select_tasks(bad)


def test_cli_field_rows_run_and_report_only_those_rows(tmp_path):
    out = tmp_path / "eval"
    result = CliRunner().invoke(app, ["eval", "--protocol", "field", "--field-rows", "stand,yaw/+0.3/vx0.4",
                                      "--test-robots", "1", "--episodes", "1", "--out", str(out), "--no-progress"])
    assert result.exit_code == 0, result.output
    evaluation = json.loads((out / "eval.json").read_text())
    assert [r["name"] for r in evaluation["protocols"]["field"]["rows"]] == ["yaw/+0.3/vx0.4", "stand"]
    assert evaluation["settings"]["field_rows"] == ["stand", "yaw/+0.3/vx0.4"]
    md = (out / "eval.md").read_text()
    assert "Standing" in md and "Turning" in md and "Terrain" not in md and not (out / "field_terrain.png").exists()
    assert "stand    surv" in result.output and "success by terrain" not in result.output
    for args, message in ((["--protocol", "walk", "--field-rows", "stand"], "add --protocol field"),
                          (["--protocol", "field", "--field-rows", "stairs"], "no field row matches 'stairs'"),
                          (["--protocol", "field", "--field-rows", "stand", "--sensors", "ideal"],
                           "--field-rows selects none")):
        bad = CliRunner().invoke(app, ["eval", *args, "--test-robots", "1", "--episodes", "1", "--no-progress"])
        assert isinstance(bad.exception, MetalocoError) and message in str(bad.exception), bad.output


def test_rows_split_at_the_real_robots_proportions():
    from metaloco.evaluation.field_report import field_proportions_table
    from metaloco.robots.generator import generate_robots
    from metaloco.robots.spec import load_template, real_proportions, template_names, within_real_proportions

    # the templates are real robots: every one lies within, and each bound is one template's ratio
    assert all(within_real_proportions(load_template(name)) for name in template_names())
    wheelbase, track = real_proportions()
    assert wheelbase == pytest.approx(load_template("go1").support_ratios[0])
    assert track == pytest.approx(load_template("spot").support_ratios[1])
    like, tall = generate_robots(["go1"], 2, 1000)  # 1.26 / 2.73, and 1.98 / 2.45: taller than any for its wheelbase
    assert within_real_proportions(like) and not within_real_proportions(tall)
    pace = Task("gait/pace/0.2", "gait", constant(0.2, 0.0, gait="pace"), 2.0)
    moving = np.full((1, 100), 0.2)
    # the robot within falls once in three, the tall one every time
    robots = [like, tall, tall, like, like, tall, like]
    episodes = [traces(100, fall_code=np.array([code]), v_cmd=moving, vx=moving) for code in (0, 1, 1, 0, 1, 1)]
    slow = np.full((1, 100), 0.1)
    episodes.append(traces(100, v_cmd=slow, vx=slow))  # limited to its robot's reach: not counted
    split = field.real_proportions_row(pace, episodes, robots, 0.5)
    assert split["robots"] == 1 and split["episodes"] == 3 and split["beyond_reach"] == 1
    assert split["survival"] == pytest.approx(2 / 3) and split["tracking_error"] == pytest.approx(0.0)
    assert field.real_proportions_row(pace, episodes[:1] + episodes[3:5], [like] * 3, 0.5) is None  # one side only
    terrain = Task("terrain/flat", "terrain", constant(0.4, 0.0), 2.0)
    assert field.real_proportions_row(terrain, episodes, robots, 0.5) is None  # a group not split
    row = {**field.gait_row(pace, Traces.concat(episodes), np.zeros(7), 0.5), "real_proportions": split}
    md = field_proportions_table({"rows": [row]})
    assert "on the 1 test robots proportioned like real ones" in md
    assert "| gait/pace/0.2 | contact schedule matched | 6 | 0.333 | 1.000 | 0.333 | 3 | 0.667 | 1.000 | 0.667 |" in md
    assert field_proportions_table({"rows": [{k: v for k, v in row.items() if k != "real_proportions"}]}) == ""


def test_feet_down_mid_swing_counts_the_middle_half_of_whole_swings():
    steps = 100  # 2 s: swings count from 1 s on
    ref_contact, contact = np.ones((2, steps, 4)), np.ones((2, steps, 4))
    ref_contact[0, 60:68, 0] = 0.0  # a whole swing of 8 samples: its middle half is samples 62-65
    contact[0, 60:68, 0] = 0.0
    contact[0, 62:64, 0] = 1.0  # down for half of its middle, up at its ends
    ref_contact[0, 95:, 1] = 0.0  # a swing cut by the trace's end
    ref_contact[0, 10:18, 2] = 0.0  # a swing in the settling second
    tr = traces(steps, 2, ref_contact=ref_contact, contact=contact)  # episode 1: no swing at all
    down = field.feet_down_mid_swing(tr)
    assert down[0] == pytest.approx(0.5) and np.isnan(down[1])
    alive = np.ones((2, steps), dtype=bool)
    alive[0, 66:] = False  # a fall inside the swing: not a whole swing any more
    assert np.isnan(field.feet_down_mid_swing(traces(steps, 2, ref_contact=ref_contact, contact=contact,
                                                     alive=alive))[0])
