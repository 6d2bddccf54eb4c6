"""The terrain curriculum and the ground-following reference: level moves by the rule on constructed episodes,
slots' floors redrawn at their new levels, terrain slots' commands, a reference foothold on a constructed step,
the flat reference unchanged, warm starts, and evaluation on plane floors whatever the training terrain."""

from __future__ import annotations

import dataclasses
import math

import pytest
import torch

from metaloco import MetalocoError
from metaloco.config import preset
from metaloco.envs.config import EnvConfig, TerrainConfig
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.motion.reference import Command, ReferenceGenerator
from metaloco.robots.batch import RobotTensors
from metaloco.robots.spec import load_template
from metaloco.terrain.curriculum import TerrainCurriculum, next_levels, progress_along
from metaloco.terrain.scenes import FINE_HEIGHT_LEVELS, KINDS, TRAIN_GRID, TREAD, Terrain

GO1 = load_template("go1")


def test_levels_move_by_the_rule():
    level = torch.tensor([0, 2, 2, 2, 5, 3])
    top = torch.tensor([5, 5, 5, 5, 5, 3])
    fell = torch.tensor([False, False, True, False, False, False])
    progress = torch.tensor([0.9, 0.6, 0.95, 0.3, 1.2, 0.85])
    # up (0.9 >= 0.8), stays (0.5 <= 0.6 < 0.8), down (fell), down (0.3 < 0.5), top stays, top stays
    assert next_levels(level, top, fell, progress, 0.8, 0.5).tolist() == [1, 2, 1, 1, 5, 3]
    assert next_levels(torch.tensor([0]), torch.tensor([5]), torch.tensor([True]), torch.tensor([0.0]), 0.8,
                       0.5).tolist() == [0]


def test_progress_is_the_displacement_along_the_reference():
    actual = torch.tensor([[1.0, 0.0], [0.5, 0.5], [-1.0, 0.0]])
    reference = torch.tensor([[2.0, 0.0], [0.0, 1.0], [2.0, 0.0]])
    assert progress_along(actual, reference).tolist() == pytest.approx([0.5, 0.5, -0.5])


def test_slots_take_the_kinds_in_turn_and_report_their_levels():
    cur = TerrainCurriculum(KINDS, 16, 0, torch.device("cpu"))
    assert [cur.terrain(i).kind for i in range(8)] == [*KINDS, KINDS[0]]
    assert cur.top[:7].tolist() == [0, 4, 4, 5, 5, 5, 5]
    changed = cur.update(torch.arange(16), torch.zeros(16, dtype=torch.bool), torch.ones(16), 0.8, 0.5)
    assert sorted(changed.tolist()) == [i for i in range(16) if i % 7 != 0]  # flat has one level
    stats = cur.stats()
    assert stats["terrain/stairs_up/mean_level"] == 1.0 and "terrain/flat/mean_level" not in stats
    assert stats["terrain/share_level_1"] == pytest.approx(13 / 16)


def test_a_finer_ladder_moves_slots_through_its_own_levels_and_logs_their_values():
    cur = TerrainCurriculum(KINDS, 7, 0, torch.device("cpu"), height_levels=FINE_HEIGHT_LEVELS)
    stairs, slope = KINDS.index("stairs_up"), KINDS.index("slope_up")
    assert cur.top[stairs] == 9 and cur.top[slope] == 4  # 10 heights; slopes keep the field's 5
    for _ in range(3):
        cur.update(torch.arange(7), torch.zeros(7, dtype=torch.bool), torch.ones(7), 0.8, 0.5)
    assert cur.terrain(stairs) == Terrain("stairs_up", 0.2) and cur.terrain(slope) == Terrain("slope_up", 20.0)
    stats = cur.stats()
    assert stats["terrain/stairs_up/mean_level"] == 3.0
    assert stats["terrain/stairs_up/mean_level_value"] == pytest.approx(0.2)
    assert stats["terrain/slope_up/mean_level_value"] == pytest.approx(20.0)


@pytest.mark.parametrize("ladder", [(), (0.1, 0.1), (0.2, 0.1), (0.0, 0.1), (0.5, 1.5)])
def test_a_ladder_must_rise_within_its_range(ladder):
    with pytest.raises(ValueError, match="height_levels must rise strictly"):
        TerrainConfig(height_levels=ladder)


def step_ground(edge: float, height: float):
    return lambda xy: torch.where(xy[..., 0] > edge, height, 0.0)


def test_a_reference_foothold_lies_on_the_surface_of_a_constructed_step():
    params = RobotTensors.from_specs([GO1] * 2)
    gen = ReferenceGenerator()
    cmd = Command.at_origin(torch.full((2,), 0.5), torch.zeros(2), gait_time0=torch.tensor([0.0, 0.1]))
    height = 0.1
    ground = step_ground(0.3, height)
    for tau in torch.linspace(0.0, 2.0, 41):
        ref = gen(params, cmd, tau.expand(2), ground)
        feet = ref.feet_pos
        stance = ref.contact > 0.5
        expect = params.foot_radius[:, None] + ground(feet[..., :2])
        assert torch.allclose(feet[..., 2][stance], expect[stance], atol=1e-6)  # stance feet on the surface
        assert (feet[..., 2][~stance] >= params.foot_radius[:, None].expand_as(stance)[~stance] - 1e-6).all()
        assert torch.allclose(ref.base_pos[:, 2], params.nominal_height + ref.support)
    late = gen(params, cmd, torch.full((2,), 2.0), ground)  # every foot past the edge: the base a step higher
    assert torch.allclose(late.support, torch.full((2,), height)) and (late.feet_pos[..., 0] > 0.3).all()


@pytest.mark.parametrize("height", [0.134, -0.134])  # 0.4 h0 of a Go1, up and down
def test_a_swing_clears_the_step_edge_it_passes(height):
    """A swing foot that crosses a step's edge in the middle half of its swing is above the higher tread there
    (rows start at 16 clocks through the trot, so the feet cross the edge at every point of their swings)."""
    n = 16
    params = RobotTensors.from_specs([GO1] * n)
    gen = ReferenceGenerator()
    cmd = Command.at_origin(torch.full((n,), 0.5), torch.zeros(n), gait_time0=torch.linspace(0.0, 0.5, n + 1)[:-1])
    edge = 0.3
    ground = step_ground(edge, height) if height > 0 else lambda xy: torch.where(xy[..., 0] > edge, 0.0, -height)
    fractions, previous = [], None
    for tau in torch.arange(0.0, 1.5, 0.002):
        ref = gen(params, cmd, tau.expand(n), ground)
        x = ref.feet_pos[..., 0]
        if previous is not None:
            crossing = (previous < edge) & (x >= edge) & (ref.contact < 0.5)
            s = ((ref.phase + math.pi) / math.pi)[crossing]
            middle = (s > 0.25) & (s < 0.75)
            bottom = ref.feet_pos[..., 2][crossing] - GO1.foot_radius
            assert (bottom[middle] >= abs(height) - 1e-6).all()
            fractions += s[middle].tolist()
        previous = x
    assert len(fractions) >= 20 and min(fractions) < 0.3 and max(fractions) > 0.7


def test_the_flat_reference_is_unchanged_by_a_ground_of_zeros():
    params = RobotTensors.from_specs([GO1, load_template("aliengo")])
    gen = ReferenceGenerator()
    cmd = Command.at_origin(torch.tensor([0.4, -0.3]), torch.tensor([0.2, 0.0]), gait_time0=torch.tensor([0.0, 0.3]))
    tau = torch.tensor([0.37, 1.21])
    flat, zeros = gen(params, cmd, tau), gen(params, cmd, tau, lambda xy: torch.zeros(xy.shape[:-1]))
    for name in ("base_pos", "feet_pos", "base_yaw", "phase", "contact", "support"):
        assert torch.equal(getattr(flat, name), getattr(zeros, name)), name


def terrain_env(num_envs: int = 7, **terrain) -> LocomotionEnv:
    cfg = EnvConfig(num_envs=num_envs, threads=1, terrain=TerrainConfig(enabled=True, **terrain))
    return LocomotionEnv([GO1], cfg)


def test_a_slot_that_got_there_moves_up_and_its_floor_is_redrawn():
    env = terrain_env()
    env.reset()
    ids = torch.arange(7)
    tau = torch.full((7,), 2.0)
    ref = env.reference(env.params, env.cmd, tau, env._ground_query(ids))
    qpos = env.qpos.clone()
    qpos[:, :2] = ref.base_pos[:, :2]  # every robot exactly where its reference went
    env._advance_curriculum(ids, torch.zeros(0, dtype=torch.long), torch.zeros(7, dtype=torch.bool), qpos, ref)
    assert env.curriculum.level.tolist() == [0, 1, 1, 1, 1, 1, 1]
    stairs = KINDS.index("stairs_up")
    x = env.cfg.terrain.start + 0.5 * TREAD  # the middle of the first tread, either way
    h = env.ground.height(torch.tensor([[[x, 0.0], [-x, 0.0]]] * 7))[stairs]
    assert h.tolist() == pytest.approx([0.1 * GO1.nominal_height] * 2, abs=1e-5)  # level 1 of stairs: 0.1 h0
    scene = Terrain("stairs_up", 0.1).heights(GO1.nominal_height, TRAIN_GRID, both_ways=True,
                                              start=env.cfg.terrain.start)
    assert torch.allclose(env.ground.heights[stairs], torch.as_tensor(scene, dtype=torch.float32), atol=1e-5)


def test_a_larger_scene_holds_longer_episodes_and_starts_as_the_default_does():
    env = terrain_env(half_size=(6.0, 4.0))
    big = env.cfg.terrain.grid
    assert env.ground.heights.shape[1:] == big.shape == (321, 481)
    env.reset()
    stairs = KINDS.index("stairs_up")
    x = torch.tensor([[[0.0, 0.0], [4.35, 3.5], [-5.5, -3.5]]] * 7)  # the start; 14 steps up; the landing
    assert env.ground.height(x)[stairs].tolist() == pytest.approx([0.0, 0.05 * GO1.nominal_height * 14,
                                                                    0.05 * GO1.nominal_height * 15], abs=1e-5)
    with pytest.raises(ValueError, match="half_size must reach past the start"):
        TerrainConfig(half_size=(0.2, 2.0))


def test_terrain_slots_walk_fast_enough_to_reach_their_feature():
    env = terrain_env(70)
    env.reset()
    on_terrain = ~env.curriculum.on_flat(torch.arange(70))
    assert (env.cmd.vx[on_terrain].abs() >= env.cfg.terrain.min_speed - 1e-6).all()
    assert (env.cmd.vx[~on_terrain].abs() < env.cfg.terrain.min_speed).any()


def test_a_resumed_run_goes_on_at_its_curricula(tmp_path):
    from metaloco.learning.runner import Trainer

    cfg = preset("smoke")
    cfg.env = dataclasses.replace(cfg.env, num_envs=14, terrain=TerrainConfig(enabled=True), hard_robot_share=0.5,
                                  randomization=dataclasses.replace(cfg.env.randomization, enabled=False))
    cfg.total_samples = cfg.samples_per_iteration
    trainer = Trainer(cfg, tmp_path / "run", log_tensorboard=False)
    trainer.train(progress=False)
    levels = torch.tensor([0, 0, 1, 2, 3, 4, 5] * 2)  # flat slots have one level; the others climbed
    levels = torch.minimum(levels, trainer.env.curriculum.top)
    trainer.env.curriculum.level.copy_(levels)
    rates = torch.linspace(0.0, 0.6, trainer.env.num_robots)
    trainer.env.robot_curriculum.fall_rate.copy_(rates)
    trainer.save()
    resumed = Trainer(cfg, tmp_path / "run", resume=True, log_tensorboard=False)
    env = resumed.env
    assert torch.equal(env.curriculum.level, levels) and torch.equal(env.robot_curriculum.fall_rate, rates)
    env.reset()  # the floors are drawn at the restored levels
    stairs = KINDS.index("stairs_up")
    x = env.cfg.terrain.start + 0.5 * TREAD
    robot = resumed.robots[int(env.env_robot[stairs])]
    step = env.curriculum.terrain(stairs).level
    assert float(env.ground.height(torch.tensor([[[x, 0.0]]] * 14))[stairs, 0]) == pytest.approx(
        step * robot.nominal_height, abs=1e-5)
    env.load_curricula_state({"terrain_level": torch.zeros(3, dtype=torch.long), "robot_fall_rate": torch.ones(2)})
    assert torch.equal(env.curriculum.level, levels)  # another number of slots or robots: not taken
    assert torch.equal(env.robot_curriculum.fall_rate, rates)
    env.load_curricula_state({"terrain_level": torch.full((14,), 99)})  # past a kind's top: at its top
    assert torch.equal(env.curriculum.level, env.curriculum.top)


def test_the_curriculum_and_randomized_bumps_are_exclusive():
    cfg = preset("laptop_sim2real").env
    with pytest.raises(ValueError, match="both draw the floor"):
        LocomotionEnv([GO1], dataclasses.replace(cfg, num_envs=2, terrain=TerrainConfig(enabled=True)))
    with pytest.raises(ValueError, match="unknown terrain kinds: lava"):
        TerrainConfig(kinds=("flat", "lava"))


def test_a_warm_start_takes_the_source_policy(tmp_path):
    from metaloco.learning.checkpoint import default_policy_path, deployed_weights, load_checkpoint
    from metaloco.learning.runner import Trainer

    cfg = preset("smoke")
    cfg.init_from = str(default_policy_path())
    trainer = Trainer(cfg, tmp_path / "run", log_tensorboard=False)
    source = deployed_weights(load_checkpoint(default_policy_path()))
    assert all(torch.equal(v, source[k]) for k, v in trainer.policy.state_dict().items())
    trainer.close()
    cfg.init_std = 0.2
    reset = Trainer(cfg, tmp_path / "run_std", log_tensorboard=False)
    assert torch.allclose(torch.exp(reset.policy.log_std), torch.full((12,), 0.2))
    assert all(torch.equal(v, source[k]) for k, v in reset.policy.state_dict().items() if k != "log_std")
    cfg.init_std, cfg.ppo.gamma = None, 0.99  # the source's 0.95: its values are rescaled to the longer horizon
    longer = Trainer(cfg, tmp_path / "run_gamma", log_tensorboard=False)
    obs = torch.randn(5, cfg.env.critic_obs_dim)
    critic_state = torch.randn(5, reset.policy.critic.memory.state_size)
    assert torch.allclose(longer.policy.value_step(obs, critic_state),
                          5.0 * reset.policy.value_step(obs, critic_state), rtol=1e-5, atol=1e-5)
    assert all(torch.equal(v, source[k]) for k, v in longer.policy.state_dict().items()
               if not k.startswith(f"critic.mlp.{len(longer.policy.critic.mlp) - 1}."))
    reset.close()
    longer.close()
    cfg.ppo.gamma = 0.95
    cfg.policy.arch = "mlp"
    with pytest.raises(MetalocoError, match="a gru policy cannot start a mlp run"):
        Trainer(cfg, tmp_path / "run_mlp", log_tensorboard=False)


def test_evaluation_runs_on_plane_floors_whatever_the_training_terrain():
    from metaloco.evaluation.protocols import Job, run_episodes
    from metaloco.learning.checkpoint import default_policy_path, load_checkpoint, policy_from_checkpoint
    from metaloco.robots.mjcf import build_model

    policy, cfg = policy_from_checkpoint(load_checkpoint(default_policy_path()))
    jobs = [Job(0, 0.3), Job(0, -0.2)]
    plain = run_episodes(policy, cfg.env, [GO1], [build_model(GO1)], jobs, 30)
    terrain_cfg = dataclasses.replace(cfg.env, terrain=TerrainConfig(enabled=True))
    same = run_episodes(policy, terrain_cfg, [GO1], [build_model(GO1)], jobs, 30)
    assert (plain.returns == same.returns).all()
