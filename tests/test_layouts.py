"""Every leg layout: knees back, forward, facing each other or apart, in the spec, the generator, the IK and the
reference, the environment's action offset, the runtime controller, the importer and the test sets."""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest
import torch

from metaloco import LEGS, MetalocoError
from metaloco.envs.config import EnvConfig, RandomizationConfig
from metaloco.envs.falls import contacts_above_feet, fall_code
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.evaluation.robots import TEST_SETS, unseen_robot_set
from metaloco.motion.reference import Command, ReferenceGenerator, feet_in_base, gait_index, reference_joint_angles
from metaloco.robots.batch import RobotTensors
from metaloco.robots.generator import generate_robot, generate_robots
from metaloco.robots.importer import import_robot
from metaloco.robots.kinematics import leg_fk
from metaloco.robots.mjcf import build_model, robot_xml
from metaloco.robots.spec import KNEE_LAYOUTS, load_template

GO1 = load_template("go1")
CORPUS = "tests/assets/corpus"


def _with_layout(robot, layout):
    return dataclasses.replace(robot, layout=layout)


def test_a_knees_forward_leg_mirrors_the_knees_back_stance_and_ranges():
    for layout, knees in KNEE_LAYOUTS.items():
        robot = _with_layout(GO1, layout)
        pose = np.reshape(robot.stance_pose, (4, 3))
        back = np.reshape(GO1.stance_pose, (4, 3))
        for leg, knee in enumerate(knees):
            sign = 1 if knee < 0 else -1  # thigh and calf negated on a knees-forward leg
            assert pose[leg] == pytest.approx(back[leg] * (1, sign, sign)), (layout, leg)
            rng = robot.leg_joint_range(leg)
            assert rng["calf"][0] <= pose[leg][2] <= rng["calf"][1]
            assert rng["thigh"][0] <= pose[leg][1] <= rng["thigh"][1]
        assert robot.nominal_height == GO1.nominal_height
    assert _with_layout(GO1, "facing").base_com_x == 0.0  # legs ahead and behind balance
    assert _with_layout(GO1, "forward").base_com_x == pytest.approx(-GO1.base_com_x)
    with pytest.raises(MetalocoError, match="unknown leg layout 'x'"):
        _with_layout(GO1, "x").validate()


def test_the_anymal_template_stands_at_its_measured_height():
    anymal = load_template("anymal_c")
    assert anymal.layout == "facing" and anymal.total_mass == pytest.approx(44.96, abs=0.01)  # robot_facts.md: 44.9652
    assert anymal.nominal_height == pytest.approx(0.549, abs=0.002)  # legged_gym's default pose: 0.5488


@pytest.mark.parametrize("layout", list(KNEE_LAYOUTS))
def test_fk_of_the_reference_ik_returns_the_reference_feet_on_every_layout(layout):
    robots = [_with_layout(r, layout) for r in generate_robots(["go1", "aliengo"], 4, seed=5)]
    params = RobotTensors.from_specs(robots)
    cmd = Command.at_origin(torch.tensor([0.5, -0.3, 0.2, 0.0]), torch.tensor([0.3, 0.0, -0.6, 0.5]))
    gen = ReferenceGenerator()
    for t in np.linspace(0, 1.0, 11):
        ref = gen(params, cmd, torch.full((4,), float(t)))
        q = reference_joint_angles(params, ref).reshape(4, 4, 3)
        feet = leg_fk(q, params.hip_offset, params.thigh_length[:, None], params.calf_length[:, None])
        assert torch.allclose(feet + params.hip_pos, feet_in_base(ref), atol=1e-5)
        assert torch.equal(torch.sign(q[..., 2]), params.knee)  # each leg on its own knee branch


def _home(robot) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A generated robot's model and data at its home pose (keyframe 0)."""
    model = build_model(robot)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    return model, data


def _assert_the_stance_holds(robot, model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """2 s under PD alone at the home targets without a fall."""
    for _ in range(400):
        mujoco.mj_step(model, data)
        base, legs = contacts_above_feet(data.sensordata)
        code = int(fall_code(base, legs, data.qpos[3:7], np.float64(data.qpos[2]), robot.nominal_height))
        assert code == 0, f"{robot.name} ({robot.layout}, knee {robot.knee_angle:.2f}) fell holding its stance"


def test_generated_layouts_keep_the_shapes_and_hold_their_stance():
    plain = generate_robots(["go1", "aliengo", "anymal_c", "spot"], 40, seed=7)
    drawn = generate_robots(["go1", "aliengo", "anymal_c", "spot"], 40, seed=7, layouts=tuple(KNEE_LAYOUTS))
    assert [dataclasses.replace(r, layout="x") for r in plain] == [dataclasses.replace(r, layout="x") for r in drawn]
    assert {r.layout for r in drawn if r.template != "anymal_c"} == set(KNEE_LAYOUTS)
    assert {r.layout for r in drawn if r.template == "spot"} == set(KNEE_LAYOUTS)  # Spot's heavy legs too
    assert {r.layout for r in drawn if r.template == "anymal_c"} == {"facing"}  # the template's own
    with pytest.raises(MetalocoError, match="unknown leg layouts sideways"):
        generate_robot("go1", 1, 0, ("sideways",))
    for robot in drawn:
        model, data = _home(robot)
        for leg in LEGS:  # the home pose: feet under the thigh joints, on the floor
            assert data.site(f"{leg}_foot_site").xpos[:2] == pytest.approx(data.body(f"{leg}_thigh").xpos[:2], abs=1e-5)
        _assert_the_stance_holds(robot, model, data)


def test_a_knee_spread_varies_the_stance_and_every_drawn_stance_holds():
    plain = generate_robots(["go1", "aliengo", "anymal_c"], 24, seed=5, layouts=tuple(KNEE_LAYOUTS))
    spread = generate_robots(["go1", "aliengo", "anymal_c"], 24, seed=5, layouts=tuple(KNEE_LAYOUTS), knee_spread=0.4)
    same = [dataclasses.replace(r, knee_angle=0.0) for r in plain]
    assert same == [dataclasses.replace(r, knee_angle=0.0) for r in spread]  # shapes and layouts kept
    offsets = [s.knee_angle - p.knee_angle for p, s in zip(plain, spread)]
    assert max(abs(o) for o in offsets) <= 0.4 and max(offsets) > 0.2 and min(offsets) < -0.2
    assert len({round(s.nominal_height, 6) for s in spread}) == len(spread)
    for robot in spread:
        model, data = _home(robot)
        assert float(data.qpos[2]) == pytest.approx(robot.nominal_height, abs=1e-4)  # the home pose at its height
        _assert_the_stance_holds(robot, model, data)


def test_train_draws_the_knee_spread_it_is_given_and_refuses_a_negative_one(tmp_path):
    import json

    from typer.testing import CliRunner

    from metaloco.cli import app

    args = ["train", "--preset", "smoke", "--envs", "8", "--samples", "256", "--threads", "1", "--no-progress"]
    bad = CliRunner().invoke(app, [*args, "--out", str(tmp_path / "bad"), "--knee-spread", "-0.1"])
    assert bad.exit_code != 0 and "--knee-spread must be >= 0" in bad.output
    run = CliRunner().invoke(app, [*args, "--out", str(tmp_path / "run"), "--knee-spread", "0.3"])
    assert run.exit_code == 0, run.output
    robots = json.loads((tmp_path / "run" / "robots.json").read_text())
    offsets = [r["knee_angle"] - load_template(r["template"]).knee_angle for r in robots]
    assert all(abs(o) <= 0.3 for o in offsets) and any(abs(o) > 1e-3 for o in offsets)
    assert json.loads((tmp_path / "run" / "config.json").read_text())["knee_spread"] == 0.3


def test_a_repeated_template_or_layout_weighs_more():
    robots = generate_robots(["go1", "anymal_c", "go1"], 300, seed=11, layouts=("back", "back", "forward"))
    assert sum(r.template == "go1" for r in robots) == 200  # used in turn
    back = sum(r.layout == "back" for r in robots) / 200  # drawn uniformly from the list
    assert 0.58 < back < 0.75


def test_zero_action_is_each_layouts_stance_and_the_reference_start_rewards_well():
    robots = [_with_layout(GO1, layout) for layout in KNEE_LAYOUTS]
    env = LocomotionEnv(robots, EnvConfig(num_envs=4, threads=1, seed=1), robot_assignment=[0, 1, 2, 3])
    stance = torch.tensor([r.stance_pose for r in robots], dtype=torch.float32)
    offset = torch.tensor(env.cfg.action_offset * 4)
    mirror = torch.tensor([[m for k in r.knees for m in (1, -k, -k)] for r in robots], dtype=torch.float32)
    assert torch.equal(env.action_offset, offset * mirror)
    assert (torch.sign(env.action_offset[:, 2::3]) == torch.sign(stance[:, 2::3])).all()
    env.set_commands(torch.full((4,), 0.3), torch.zeros(4))
    env.reset()
    # started on the reference and sent its next joint angles, every layout follows it: the kernels that the
    # layout's own IK and offset decide are high, as for the knees-back robot
    tau = torch.full((4,), env.cfg.policy_dt)
    q = reference_joint_angles(env.params, env.reference(env.params, env.cmd, tau))
    _, _, done, info = env.step((q - env.action_offset) / env.cfg.action_scale)
    assert not done.any()
    for name in ("base_height", "feet_pos", "yaw_rate", "action_rate", "roll_pitch"):
        assert float(info["terms"][name].min()) > 0.85, name
    env.close()


def test_a_stance_offset_makes_each_robots_own_stance_its_zero_action():
    """Under ``stance_offset`` a zero action targets each robot's stance exactly, an action of the shared convention
    converts to the same targets, and an ANYmal-C robot held by zero actions keeps its own knees (the shared offset
    bends them to -1.5) and stands higher."""
    anymal = load_template("anymal_c")
    robots = [GO1, _with_layout(GO1, "facing"), anymal]
    stance = torch.tensor([r.stance_pose for r in robots], dtype=torch.float32)
    knees, heights = {}, {}
    for own in (False, True):
        cfg = EnvConfig(num_envs=3, threads=1, seed=1, stance_offset=own, randomization=RandomizationConfig())
        env = LocomotionEnv(robots, cfg, robot_assignment=[0, 1, 2])
        env.set_commands(torch.zeros(3), torch.zeros(3))
        env.reset()
        if own:
            assert torch.equal(env.action_offset, stance)
            shared = EnvConfig()  # the same offset and scale: only the stance tells the conventions apart
            action = 0.2 * torch.randn(3, 12)
            wanted = env.params.joint_mirror * torch.tensor(shared.action_offset * 4) + shared.action_scale * action
            converted = env.convert_action(action, shared)
            assert not torch.allclose(converted, action, atol=1e-3)
            assert torch.allclose(stance + env.cfg.action_scale * converted, wanted, atol=1e-6)
            env.step(converted)  # a policy of the shared convention reads back its own action
            assert torch.allclose(env.observed_action(shared), action, atol=1e-5)
            assert torch.allclose(env.prev_action, converted, atol=1e-6)
        for _ in range(50):  # 1 s
            env.step(torch.zeros(3, 12))
        knees[own] = env.qpos[2, 7 + 2::3].clone()  # the ANYmal-C robot's four calf angles
        heights[own] = float(env.qpos[2, 2])
        env.close()
    calf = stance[2, 2::3]
    assert (calf.abs() < 1.3).all()  # ANYmal-C's own knees are straighter than the shared offset's 1.5
    assert ((knees[True] - calf).abs() < 0.1).all()
    assert ((knees[False].abs() - 1.5).abs() < 0.15).all()  # and gravity bends them a little further
    assert heights[True] > heights[False] + 0.05  # 8.7 cm higher, 2.0 cm below its nominal height
    assert abs(heights[True] - anymal.nominal_height) < 0.03


def test_a_stance_offset_policy_runs_through_the_controller_with_the_robots_stance(tmp_path, lockstep):
    """Exported with ``stance_offset`` (a format of its own, no shared offset), the graph has no offset and the
    controller adds the description's stance, its knees and swing offset mirrored by the stance's calf angles: a
    facing ANYmal-C model driven side by side with the environment gets the same targets in a gait; without a
    stance, with knees that disagree with it or in a format it does not know, the controller says what is wrong."""
    import onnx

    from metaloco.config import preset
    from metaloco.deploy.controller import Controller
    from metaloco.deploy.export import export_onnx
    from metaloco.deploy.sim_robot import describe_model
    from metaloco.learning.checkpoint import save_checkpoint
    from metaloco.learning.policies import ActorCritic

    anymal = load_template("anymal_c")
    cfg = preset("smoke")
    cfg.env = dataclasses.replace(preset("laptop_joystick").env, num_envs=1, threads=1, stance_offset=True,
                                  randomization=RandomizationConfig(), episode_length=100, seed=2)
    cfg.env.joystick = dataclasses.replace(cfg.env.joystick, change_share=0.0)
    torch.manual_seed(0)
    save_checkpoint(tmp_path / "c.pt", ActorCritic(cfg.policy, cfg.env.obs_dim, 12), None, cfg, [anymal],
                    {"iteration": 0, "samples": 0, "wall_time": 0.0})
    meta = export_onnx(tmp_path / "c.pt", tmp_path / "p.onnx")
    assert meta["stance_offset"] is True and "stance pose" in meta["targets"]
    assert meta["format"] == "metaloco-onnx-2" and meta["action_offset"] is None  # older runtimes fail, not walk
    desc = describe_model(build_model(anymal))
    assert desc.stance_pose == pytest.approx(anymal.stance_pose, abs=1e-6) and desc.knees == (-1, -1, 1, 1)
    with pytest.raises(MetalocoError, match="stance=RobotDescription.stance_pose"):
        Controller(tmp_path / "p.onnx", knees=desc.knees)
    with pytest.raises(MetalocoError, match="stance must be 12 finite"):
        Controller(tmp_path / "p.onnx", stance=np.zeros(11))
    with pytest.raises(MetalocoError, match="disagree with the stance"):
        Controller(tmp_path / "p.onnx", knees=(-1, -1, -1, -1), stance=desc.stance_pose)
    model = onnx.load(str(tmp_path / "p.onnx"))
    model.metadata_props[0].value = model.metadata_props[0].value.replace("metaloco-onnx-2", "metaloco-onnx-9")
    onnx.save(model, str(tmp_path / "future.onnx"))
    with pytest.raises(MetalocoError, match="format 'metaloco-onnx-9'"):
        Controller(tmp_path / "future.onnx", stance=desc.stance_pose)
    env = LocomotionEnv([anymal], cfg.env, robot_assignment=[0])
    env.set_commands(torch.tensor([0.2]), torch.tensor([0.0]), gait=torch.tensor([gait_index("pace")]))
    obs = env.reset()
    ctrl = Controller(tmp_path / "p.onnx", stance=desc.stance_pose)  # the knees from the stance
    ctrl.reset(gait_time=float(env.cmd.gait_time0[0]))
    ctrl.set_command(0.2, gait="pace")
    steps, lifted = lockstep(ctrl, env, obs, 30, 5e-5, until_fall=True)
    env.close()
    assert steps >= 15 and lifted >= steps // 3  # the swing offset, mirrored on the hind legs, is exercised


def test_the_controller_mirrors_the_offset_on_knees_forward_legs(tmp_path):
    from metaloco.config import preset
    from metaloco.deploy.controller import Controller, state_from_qpos_qvel
    from metaloco.deploy.export import export_onnx
    from metaloco.learning.checkpoint import save_checkpoint
    from metaloco.learning.policies import ActorCritic

    cfg = preset("smoke")
    save_checkpoint(tmp_path / "c.pt", ActorCritic(cfg.policy, 56, 12), None, cfg, [GO1],
                    {"iteration": 0, "samples": 0, "wall_time": 0.0})
    export_onnx(tmp_path / "c.pt", tmp_path / "p.onnx")
    facing = _with_layout(GO1, "facing")
    state = state_from_qpos_qvel(np.r_[0, 0, 0.3, 1, 0, 0, 0, facing.stance_pose], np.zeros(18))
    back, mirrored = Controller(tmp_path / "p.onnx"), Controller(tmp_path / "p.onnx", knees=facing.knees)
    offset = np.tile([0.0, 0.75, -1.5], 4)
    expect = offset.copy()
    expect[[7, 8, 10, 11]] = [-0.75, 1.5, -0.75, 1.5]  # the hind legs' thigh and calf negated
    for ctrl, want in ((back, offset), (mirrored, expect)):
        targets = ctrl(state)  # targets = offset + scale * action, and the action is what prev_action holds now
        assert targets - ctrl.action_scale * ctrl.prev_action == pytest.approx(want, abs=1e-5)
    with pytest.raises(MetalocoError, match="knees must be four"):
        Controller(tmp_path / "p.onnx", knees=(1, 0, 1, 1))


def test_the_controller_follows_a_facing_robot_started_in_a_gait_with_the_swing_offset(tmp_path, lockstep):
    from metaloco.config import preset
    from metaloco.deploy.controller import Controller
    from metaloco.deploy.export import export_onnx
    from metaloco.learning.checkpoint import save_checkpoint
    from metaloco.learning.policies import ActorCritic

    cfg = preset("smoke")
    cfg.env = dataclasses.replace(preset("laptop_joystick").env, num_envs=1, threads=1, episode_length=100,
                                  randomization=RandomizationConfig(), seed=2)
    cfg.env.joystick = dataclasses.replace(cfg.env.joystick, change_share=0.0)
    torch.manual_seed(0)
    save_checkpoint(tmp_path / "c.pt", ActorCritic(cfg.policy, cfg.env.obs_dim, 12), None, cfg, [GO1],
                    {"iteration": 0, "samples": 0, "wall_time": 0.0})
    export_onnx(tmp_path / "c.pt", tmp_path / "p.onnx")
    facing = _with_layout(GO1, "facing")
    env = LocomotionEnv([facing], cfg.env, robot_assignment=[0])
    env.set_commands(torch.tensor([0.2]), torch.tensor([0.0]), gait=torch.tensor([gait_index("pace")]))
    obs = env.reset()
    ctrl = Controller(tmp_path / "p.onnx", knees=facing.knees)
    ctrl.reset(gait_time=float(env.cmd.gait_time0[0]))
    ctrl.set_command(0.2, gait="pace")  # before the first action: in the pace at once, as the episode is
    assert ctrl.gait.name == "pace"
    steps, lifted = lockstep(ctrl, env, obs, 30, 5e-5, until_fall=True)
    env.close()
    assert steps >= 15 and lifted >= steps // 3


# ---- the importer -----------------------------------------------------------------------------------------------
def _go1_with_knees(tmp_path, legs):
    root = ET.fromstring(robot_xml(GO1))
    for tag in ("sensor", "keyframe", "actuator"):
        root.remove(root.find(tag))
    for joint in root.iter("joint"):  # a mirrored leg: thigh and calf ranges negated
        if joint.get("name") in [f"{leg}_{j}_joint" for leg in legs for j in ("thigh", "calf")]:
            lo, hi = (float(v) for v in joint.get("range").split())
            joint.set("range", f"{-hi} {-lo}")
    path = tmp_path / f"knees_{''.join(legs)}.xml"
    path.write_text(ET.tostring(root, encoding="unicode"))
    return path


@pytest.mark.parametrize("legs, layout", [((), "back"), (("FR", "FL", "RR", "RL"), "forward"),
                                          (("RR", "RL"), "facing"), (("FR", "FL"), "apart")])
def test_the_importer_takes_every_layout(tmp_path, legs, layout):
    result = import_robot(_go1_with_knees(tmp_path, legs))
    robot = result.spec
    assert robot.layout == layout
    plain = import_robot(_go1_with_knees(tmp_path, ())).spec  # the same robot with every knee back
    for role in ("hip", "thigh", "calf"):  # the spec's ranges are in knees-back terms whatever the layout
        assert robot.joint_range[role] == pytest.approx(plain.joint_range[role])
    calf = np.array(robot.stance_pose[2::3])
    assert (np.sign(calf) == np.array(robot.knees)).all()
    data = mujoco.MjData(result.model)
    mujoco.mj_resetDataKeyframe(result.model, data, 0)
    assert data.qpos[7:19] == pytest.approx(robot.stance_pose)  # canonical angles in the canonical model
    lo, hi = result.model.jnt_range[1:, 0], result.model.jnt_range[1:, 1]
    assert ((lo <= data.qpos[7:19] + 1e-9) & (data.qpos[7:19] <= hi + 1e-9)).all()


@pytest.mark.parametrize("name", ["tq_knees_inward.xml", "tq_anymal_style.xml", "tq_anymal_b_style.urdf"])
def test_anymal_style_descriptions_import_with_knees_facing(name):
    robot = import_robot(f"{CORPUS}/{name}").spec  # that they stand: tests/test_corpus.py
    assert robot.layout == "facing" and robot.knees == (-1, -1, 1, 1)


def test_anymal_style_geometry_maps_onto_the_template():
    robot = import_robot(f"{CORPUS}/tq_anymal_style.xml").spec
    assert robot.thigh_length == pytest.approx(0.285)
    assert robot.calf_length == pytest.approx(np.hypot(0.088, 0.315), abs=1e-4)  # the shank's foot offset
    assert robot.hip_offset == pytest.approx(0.084 + 0.1 + 0.013, abs=1e-6)  # thigh and shank step outward
    assert robot.total_mass == pytest.approx(19.2 + 4 * (2.78 + 3.07 + 0.34 + 0.25), abs=1e-6)


def test_an_anymal_b_style_urdf_maps_its_fixed_foot_chain_onto_the_template():
    """Legs written hind first, HAA/HFE/KFE with +-9.42 rad 'limits', visuals on meshes that are not shipped, and
    the foot at the end of shank -> adapter -> foot fixed joints: the calf runs from the knee to the foot sphere's
    centre (0.1 m ahead of the knee in front, behind it at the rear; 0.32 - 0.023 m down)."""
    result = import_robot(f"{CORPUS}/tq_anymal_b_style.urdf")
    robot = result.spec
    assert robot.thigh_length == pytest.approx(0.255)
    assert robot.calf_length == pytest.approx(np.hypot(0.1, 0.32 - 0.023), abs=1e-6)
    assert robot.hip_offset == pytest.approx(0.043 + 0.105 - 0.02, abs=1e-6)
    assert robot.total_mass == pytest.approx(17.4 + 4 * (1.45 + 1.62 + 0.21 + 0.14 + 0.05), abs=1e-6)
    assert [result.mapping["legs"][leg]["foot"] for leg in ("FR", "FL", "RR", "RL")] == [
        "RF_FOOT", "LF_FOOT", "RH_FOOT", "LH_FOOT"]


# ---- test sets ----------------------------------------------------------------------------------------------------
def test_the_layout_test_sets_are_unseen_and_hold_what_they_say():
    training = [r.to_dict() for r in generate_robots(["go1", "aliengo"], 32, 1)]
    layouts = unseen_robot_set(training, 40, TEST_SETS["layouts"].templates, TEST_SETS["layouts"].seed,
                               TEST_SETS["layouts"].layouts)
    mixed = unseen_robot_set(training, 40, TEST_SETS["mixed"].templates, TEST_SETS["mixed"].seed,
                             TEST_SETS["mixed"].layouts)
    assert "back" not in {r.layout for r in layouts} and {r.template for r in layouts} == {"go1", "aliengo", "anymal_c"}
    assert {r.layout for r in mixed} == set(KNEE_LAYOUTS)
    seeds = [s.seed for s in TEST_SETS.values()]
    assert len(set(seeds)) == len(seeds) and 1 not in seeds
    default = unseen_robot_set(training)  # the paper's 40 robots are what they were
    assert {r.layout for r in default} == {"back"} and default == generate_robots(["go1", "aliengo"], 40, 1000)


def test_training_statistics_split_by_leg_layout():
    robots = [_with_layout(GO1, layout) for layout in KNEE_LAYOUTS]
    assignment = [0, 1, 2, 3, 3, 2, 1, 0]
    env = LocomotionEnv(robots, EnvConfig(num_envs=8, threads=1, seed=3), robot_assignment=assignment)
    env.reset()
    per_slot, falls = torch.zeros(8), torch.zeros(8)
    for _ in range(12):
        _, reward, _, info = env.step(0.3 * torch.randn(8, 12))
        per_slot += reward
        falls += info["fell"].float()
    sums = env.pop_stats().group_sums
    for i, layout in enumerate(KNEE_LAYOUTS):
        mine = torch.tensor([a == i for a in assignment])
        assert sums[f"layout/steps/{layout}"] == 24
        assert sums[f"layout/reward/{layout}"] == pytest.approx(float(per_slot[mine].sum()), rel=1e-5, abs=1e-7)
        assert sums[f"layout/falls/{layout}"] == float(falls[mine].sum())
    env.close()


def test_layout_statistics_follow_the_robot_that_stepped_across_robot_switches():
    # K = 1: every episode end draws the slot a new robot before the step is recorded; the step still counts for
    # the robot that took it
    robots = [_with_layout(GO1, layout) for layout in KNEE_LAYOUTS]
    env = LocomotionEnv(robots, EnvConfig(num_envs=8, threads=1, seed=5, episode_length=3, meta_episode_length=1))
    env.reset()
    steps, rewards = torch.zeros(4), torch.zeros(4)
    for _ in range(12):
        stepping = env.robot_layout[env.env_robot].clone()
        _, reward, _, _ = env.step(0.3 * torch.randn(8, 12))
        steps.index_add_(0, stepping, torch.ones(8))
        rewards.index_add_(0, stepping, reward)
    sums = env.pop_stats().group_sums
    assert [sums[f"layout/steps/{name}"] for name in KNEE_LAYOUTS] == steps.tolist()
    assert [sums[f"layout/reward/{name}"] for name in KNEE_LAYOUTS] == pytest.approx(rewards.tolist(), rel=1e-5)
    env.close()
