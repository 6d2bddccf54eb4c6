"""The vectorized locomotion environment: observation frames, reward kernels, terminations, meta-episodes."""

import math

import numpy as np
import pytest
import torch

from metaloco.envs import EnvConfig, LocomotionEnv
from metaloco.envs.config import JoystickConfig, RewardSigmas, obs_dim
from metaloco.envs.rewards import RewardInputs, reward_terms, total_reward
from metaloco.motion.gait import get_gait
from metaloco.motion.reference import reference_joint_angles


def _env(robots, **kw):
    return LocomotionEnv(robots, EnvConfig(**{"num_envs": 8, "threads": 1, **kw}))


def _reference_action(env):
    tau = (env.step_count.float() + 1) * env.cfg.policy_dt
    q = reference_joint_angles(env.params, env.reference(env.params, env.cmd, tau))
    return (q - env.action_offset) / env.cfg.action_scale


def test_observation_layout_and_frames(train_robots):
    env = _env(train_robots)
    env.reset()
    env.step(torch.zeros(8, 12))  # the env steps in inference mode; its state stays editable afterwards
    roll, yaw = 0.3, math.pi / 2
    qw, qx = math.cos(roll / 2), math.sin(roll / 2)
    env.qpos[0, 3:7] = torch.tensor([qw, qx, 0.0, 0.0])  # rolled about x
    env.qpos[1, 3:7] = torch.tensor([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])  # facing world +y
    env.qvel[1, :3] = torch.tensor([1.0, 0.0, 0.2])
    env.qvel[1, 3:6] = torch.tensor([0.1, -0.2, 0.3])
    env.qpos[1, 2] = 0.31
    obs = env.observe()
    assert obs.shape == (8, obs_dim("forward")) == (8, 56)
    assert obs[0, 31:34] == pytest.approx([0.0, -math.sin(roll), -math.cos(roll)], abs=1e-6)
    assert obs[1, 24] == pytest.approx(0.31)
    assert obs[1, 25:28] == pytest.approx([0.0, -1.0, 0.2], abs=1e-6)  # world +x seen from a base facing +y
    assert obs[1, 28:31] == pytest.approx([0.1, -0.2, 0.3], abs=1e-6)
    assert obs[:, 34] == pytest.approx(env.cmd.vx.tolist()) and obs[:, 35] == pytest.approx(env.cmd.wz.tolist())
    phase = get_gait("trot").phase(env.cmd.gait_time0 + env.step_count.float() * env.cfg.policy_dt)
    assert torch.allclose(obs[:, 36:40], torch.cos(phase)) and torch.allclose(obs[:, 40:44], torch.sin(phase))
    assert torch.equal(obs[:, :12], env.qpos[:, 7:19]) and torch.equal(obs[:, 44:], env.prev_action)


def _inputs(b=3, **errors):
    z = torch.zeros
    x = RewardInputs(
        base_height=torch.full((b,), 0.3), ref_height=torch.full((b,), 0.3),
        base_vel_heading=z(b, 3), ref_vel_heading=z(b, 3), yaw_rate=z(b), ref_yaw_rate=z(b),
        feet_heading=z(b, 4, 3), ref_feet_heading=z(b, 4, 3), action=z(b, 12), prev_action=z(b, 12),
        feet_vel=z(b, 4, 2), ref_contact=torch.ones(b, 4), roll=z(b), pitch=z(b))
    for name, value in errors.items():
        getattr(x, name).add_(value)
    return x


def test_every_kernel_is_one_at_zero_error():
    terms = reward_terms(_inputs(), RewardSigmas())
    assert set(terms) == {"base_height", "base_vel", "feet_pos", "yaw_rate", "action_rate", "feet_slip",
                          "roll_pitch"}
    for value in terms.values():
        assert torch.allclose(value, torch.ones(3))
    assert torch.allclose(total_reward(terms), torch.ones(3))


def test_kernels_match_their_formula_on_constructed_errors():
    s = RewardSigmas()
    e = 0.04
    cases = {
        "base_height": (dict(base_height=e), math.exp(-(e / s.base_height) ** 2)),
        "yaw_rate": (dict(yaw_rate=e), math.exp(-(e / s.yaw_rate) ** 2)),
        "roll_pitch": (dict(roll=e, pitch=2 * e), math.exp(-(5 * e**2) / s.roll_pitch**2)),
        "base_vel": (dict(base_vel_heading=torch.tensor([e, e, 0.0])),
                     math.exp(-((e / 0.3) ** 2 + (e / 0.1) ** 2))),
        "action_rate": (dict(action=torch.full((12,), e)), math.exp(-12 * (e / s.action_rate) ** 2)),
        "feet_slip": (dict(feet_vel=torch.tensor([e, 0.0])), math.exp(-4 * (e / s.feet_slip) ** 2)),
        # every foot 'e' too high: mean over feet of (e / 0.05)^2
        "feet_pos": (dict(feet_heading=torch.tensor([0.0, e, 0.0])), math.exp(-((e / 0.05) ** 2))),
    }
    for name, (errors, expected) in cases.items():
        terms = reward_terms(_inputs(**errors), s)
        assert float(terms[name][0]) == pytest.approx(expected, rel=1e-5), name
        others = [float(v[0]) for k, v in terms.items() if k != name]
        assert others == pytest.approx([1.0] * len(others))


def test_the_contact_schedule_kernel_charges_feet_down_in_their_swing():
    from metaloco.motion.gait import swing_lift

    phase = torch.tensor([[-math.pi / 2, -math.pi, -math.pi / 4, 1.0]])  # mid-swing, lift-off, late swing, stance
    lift = swing_lift(phase)
    assert lift[0].tolist() == pytest.approx([1.0, 0.0, 0.5, 0.0], abs=1e-6)
    s = RewardSigmas(swing_contact=0.5)
    x = _inputs(1)
    x.ref_lift, x.feet_contact = lift, torch.ones(1, 4)  # every foot on the ground
    terms = reward_terms(x, s)
    assert float(terms["swing_contact"][0]) == pytest.approx(math.exp(-1.5 / 0.5), rel=1e-6)
    x.feet_contact = torch.tensor([[0.0, 1.0, 0.0, 1.0]])  # the swinging feet up: nothing to pay
    assert float(reward_terms(x, s)["swing_contact"][0]) == pytest.approx(1.0)
    assert "swing_contact" not in reward_terms(x, RewardSigmas())  # off: SPEC 7's reward as it was


def test_the_stand_hold_kernel_charges_the_distance_from_where_the_robot_stood():
    x = _inputs(2)
    x.hold_error = torch.tensor([0.0, 0.02])
    terms = reward_terms(x, RewardSigmas(stand_hold=0.05))
    assert terms["stand_hold"].tolist() == pytest.approx([1.0, math.exp(-0.16)], rel=1e-6)
    assert "stand_hold" not in reward_terms(x, RewardSigmas())  # off: SPEC 7's reward as it was


def test_a_held_stand_has_its_own_height_width():
    x = _inputs(2)
    x.base_height = x.ref_height + 0.01  # both bases 1 cm high
    x.hold_error, x.held = torch.zeros(2), torch.tensor([True, False])
    terms = reward_terms(x, RewardSigmas(stand_hold=0.05, stand_height=0.01))
    assert terms["base_height"].tolist() == pytest.approx([math.exp(-1.0), math.exp(-0.04)], rel=1e-5)
    assert reward_terms(x, RewardSigmas(stand_hold=0.05))["base_height"].tolist() == pytest.approx(
        [math.exp(-0.04)] * 2, rel=1e-5)  # off: SPEC 7's width for every row
    with pytest.raises(ValueError, match="set stand_hold too"):
        RewardSigmas(stand_height=0.01)


def test_a_flying_gait_has_its_own_vertical_velocity_width():
    x = _inputs(2, base_vel_heading=torch.tensor([0.0, 0.5, 0.0]))
    x.flight = torch.tensor([True, False])
    terms = reward_terms(x, RewardSigmas(flight_vertical_vel=0.5))
    assert terms["base_vel"].tolist() == pytest.approx([math.exp(-1.0), math.exp(-25.0)], rel=1e-5)
    assert reward_terms(x, RewardSigmas())["base_vel"].tolist() == pytest.approx([math.exp(-25.0)] * 2, rel=1e-5)


def test_uneven_ground_widens_the_vertical_kernels_and_counts_slip_of_touching_feet():
    e = 0.04
    x = _inputs(2, base_vel_heading=torch.tensor([e, e, 0.0]), feet_heading=torch.tensor([e, e, 0.0]),
                feet_vel=torch.tensor([e, 0.0]))
    x.uneven = torch.tensor([False, True])
    x.feet_contact = torch.tensor([[1.0, 1.0, 1.0, 1.0], [1.0, 0.0, 0.0, 0.0]])  # on terrain: three feet in the air
    s = RewardSigmas(uneven_vertical=3.0)
    terms = reward_terms(x, s)
    flat = reward_terms(x, RewardSigmas())
    for name in ("base_vel", "feet_pos", "feet_slip"):  # flat ground: SPEC 7's kernels exactly
        assert float(terms[name][0]) == float(flat[name][0]), name
    assert float(terms["base_vel"][1]) == pytest.approx(math.exp(-((e / 0.3) ** 2 + (e / 0.3) ** 2)), rel=1e-5)
    assert float(terms["feet_pos"][1]) == pytest.approx(math.exp(-((e / 0.3) ** 2 + (e / 0.15) ** 2)), rel=1e-5)
    assert float(terms["feet_slip"][1]) == pytest.approx(math.exp(-(e / s.feet_slip) ** 2), rel=1e-5)


def test_swing_clearance_charges_a_swing_foot_below_its_bump_on_uneven_ground_or_everywhere():
    x = _inputs(2)
    x.uneven = torch.tensor([False, True])
    x.ref_bump = torch.tensor([[0.08, 0.0, 0.08, 0.0]]).repeat(2, 1)  # a trot: two feet at their apex, two down
    x.feet_clearance = torch.tensor([[0.02, 0.0, 0.12, -0.05]]).repeat(2, 1)  # 6 cm short, above it; stance feet
    sigma = 0.05
    terms = reward_terms(x, RewardSigmas(swing_clearance=sigma))
    assert float(terms["swing_clearance"][0]) == 1.0  # flat ground: SPEC 7's reward
    # only the swing foot short of its bump counts: a higher foot is free, and a stance foot's bump is 0
    assert float(terms["swing_clearance"][1]) == pytest.approx(math.exp(-((0.06 / sigma) ** 2) / 4), rel=1e-5)
    assert "swing_clearance" not in reward_terms(x, RewardSigmas())
    with pytest.raises(ValueError, match="swing_clearance must be positive"):
        RewardSigmas(swing_clearance=0.0)
    # on flat ground too where asked: both rows charged alike
    everywhere = reward_terms(x, RewardSigmas(swing_clearance=sigma, swing_clearance_flat=True))["swing_clearance"]
    assert everywhere.tolist() == pytest.approx([math.exp(-((0.06 / sigma) ** 2) / 4)] * 2, rel=1e-5)
    with pytest.raises(ValueError, match="set swing_clearance too"):
        RewardSigmas(swing_clearance_flat=True)


def test_slip_counts_only_reference_stance_feet():
    x = _inputs(feet_vel=torch.tensor([0.5, 0.0]))
    x.ref_contact[:] = 0.0
    assert float(reward_terms(x, RewardSigmas())["feet_slip"][0]) == pytest.approx(1.0)


def test_started_from_the_reference_the_first_reward_is_high(train_robots):
    env = _env(train_robots, seed=1)
    env.set_commands(torch.full((8,), 0.3), torch.zeros(8))
    env.reset()
    _, reward, done, info = env.step(_reference_action(env))
    assert not done.any()
    for name in ("base_height", "feet_pos", "yaw_rate", "action_rate", "roll_pitch"):
        assert float(info["terms"][name].min()) > 0.85, name
    # The same robots started 0.6 rad off upright with the same action collect almost nothing.
    env.reset()
    tilted = env.qpos.clone()
    tilted[:, 3:7] = torch.tensor([math.cos(0.3), math.sin(0.3), 0.0, 0.0])
    env.backend.set_state(np.arange(8), tilted.double().numpy(), env.qvel.double().numpy())
    _, tilted_reward, _, _ = env.step(_reference_action(env))
    assert float(reward.mean()) > 20 * float(tilted_reward.mean())


def test_trunk_on_the_floor_terminates_and_normal_stance_does_not(train_robots):
    env = _env(train_robots, seed=2)
    env.set_commands(torch.zeros(8), torch.zeros(8))
    env.reset()
    for _ in range(25):
        _, _, done, info = env.step(_reference_action(env))
        assert not info["fell"].any()
    low = env.qpos.clone()
    low[0, 2] = 0.03  # trunk box into the floor
    env.backend.set_state(np.arange(8), low.double().numpy(), env.qvel.double().numpy())
    _, reward, done, info = env.step(_reference_action(env))
    assert bool(info["fell"][0]) and bool(done[0]) and not bool(info["timeout"][0])
    assert not info["fell"][1:].any()


def test_fall_penalty_charges_the_falling_step_only(train_robots):
    env = _env(train_robots, seed=2, fall_penalty=0.7)
    env.set_commands(torch.zeros(8), torch.zeros(8))
    env.reset()
    for _ in range(5):
        _, reward, _, info = env.step(_reference_action(env))
    assert torch.allclose(reward, total_reward(info["terms"]))  # nobody fell: the kernels' product
    low = env.qpos.clone()
    low[0, 2] = 0.03
    env.backend.set_state(np.arange(8), low.double().numpy(), env.qvel.double().numpy())
    _, reward, _, info = env.step(_reference_action(env))
    assert bool(info["fell"][0]) and not info["fell"][1:].any()
    kernels = total_reward(info["terms"])
    assert float(reward[0]) == pytest.approx(float(kernels[0]) - 0.7, abs=1e-6)
    assert torch.equal(reward[1:], kernels[1:])
    with pytest.raises(ValueError, match="fall_penalty"):
        EnvConfig(fall_penalty=-1.0)


def test_time_out_after_episode_length(train_robots):
    env = _env(train_robots, episode_length=5)
    env.set_commands(torch.zeros(8), torch.zeros(8))
    env.reset()
    for _ in range(5):
        _, _, done, info = env.step(_reference_action(env))
    assert info["timeout"].all() and not info["fell"].any() and done.all()
    assert (env.step_count == 0).all()  # restarted


def test_staggered_episodes_time_out_at_their_drawn_limits_then_at_the_full_length(train_robots):
    length = 6
    env = _env(train_robots, episode_length=length, num_envs=16, seed=3)
    env.set_commands(torch.zeros(16), torch.zeros(16))
    env.reset()
    env.stagger_time_limits()
    limits = env.time_limit.clone()
    assert ((limits >= 1) & (limits <= length)).all() and len(limits.unique()) > 1
    first_end = torch.zeros(16, dtype=torch.long)
    second_end = torch.zeros(16, dtype=torch.long)
    for step in range(1, 2 * length + 1):
        _, _, done, info = env.step(_reference_action(env))
        assert not info["fell"].any()
        second_end[done & (first_end > 0)] = step
        first_end[done & (first_end == 0)] = step
    assert torch.equal(first_end, limits)  # the first episodes end at their drawn limits, not all at once
    assert torch.equal(second_end, limits + length)  # the next ones run the full length


def test_slot_keeps_its_robot_exactly_k_episodes(train_robots):
    k = 3
    env = _env(train_robots, episode_length=4, meta_episode_length=k, seed=5)
    env.reset()
    episodes = torch.zeros(8, dtype=torch.long)
    robot = env.env_robot.clone()
    for _ in range(4 * k * 4):
        _, _, done, info = env.step(_reference_action(env))
        episodes += done.long()
        meta = info["meta_reset"]
        assert (episodes[meta] == k).all()  # a meta reset comes exactly after k episodes
        assert torch.equal(env.env_robot[~meta], robot[~meta])  # the robot changes only at meta resets
        episodes[meta] = 0
        robot = env.env_robot.clone()
    assert (episodes < k).all()


def test_restarted_slots_start_on_the_reference_of_their_new_robot_and_command(train_robots):
    env = _env(train_robots, episode_length=3, meta_episode_length=1, seed=4)  # every episode draws a robot
    env.reset()
    for _ in range(3):
        obs, _, done, info = env.step(_reference_action(env))
    assert done.all() and info["meta_reset"].all() and (env.step_count == 0).all()
    params = env.robot_params.take(env.env_robot)
    ref = env.reference(params, env.cmd, torch.zeros(8))
    q = torch.from_numpy(env.backend.qpos).float()
    assert torch.allclose(q[:, 7:19], reference_joint_angles(params, ref), atol=1e-5)
    assert torch.allclose(q[:, :3], ref.base_pos, atol=1e-6)
    assert torch.allclose(obs[:, 36:40], torch.cos(ref.phase)) and torch.allclose(obs[:, 40:44], torch.sin(ref.phase))
    assert not torch.allclose(info["terminal_obs"][:, 36:40], obs[:, 36:40])  # the terminal one: the old phase


def test_same_seed_same_observations(train_robots):
    def run():
        env = _env(train_robots, seed=11, episode_length=6, meta_episode_length=2)
        obs = [env.reset()]
        gen = torch.Generator().manual_seed(0)
        for _ in range(20):
            obs.append(env.step(0.3 * torch.randn(8, 12, generator=gen))[0])
        env.close()
        return torch.stack(obs)
    assert torch.equal(run(), run())


def test_forced_divergence_resets_only_that_environment(train_robots):
    env = _env(train_robots, seed=3)
    env.reset()
    env.step(_reference_action(env))
    env.pop_stats()
    qvel = env.qvel.clone()
    qvel[3, 6:] = 1e9  # blows the physics up
    env.backend.set_state(np.arange(8), env.qpos.double().numpy(), qvel.double().numpy())
    steps_before = env.step_count.clone()
    obs, reward, done, info = env.step(_reference_action(env))
    assert bool(info["diverged"][3]) and int(info["diverged"].sum()) == 1
    assert bool(done[3]) and float(reward[3]) == 0.0
    assert torch.isfinite(obs).all() and torch.isfinite(reward).all()
    assert int(env.step_count[3]) == 0 and (env.step_count[np.r_[0:3, 4:8]] == steps_before[np.r_[0:3, 4:8]] + 1).all()
    assert env.pop_stats().divergences == 1


def test_gymnasium_wrapper_passes_check_env():
    from gymnasium.utils.env_checker import check_env

    from metaloco.envs.gym_wrapper import LocomotionGymEnv

    env = LocomotionGymEnv()
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    obs2, reward, terminated, truncated, info = env.step(np.zeros(12, dtype=np.float32))
    assert obs.shape == (56,) and 0.0 <= reward <= 1.0 and set(info["terms"]) >= {"base_height"}
    env.close()


def test_the_roll_may_have_its_own_width():
    x = _inputs(2)
    x.roll, x.pitch = torch.tensor([0.1, 0.0]), torch.tensor([0.0, 0.1])
    terms = reward_terms(x, RewardSigmas(roll=0.2))
    assert terms["roll_pitch"].tolist() == pytest.approx([math.exp(-0.25), math.exp(-0.04)], rel=1e-6)
    assert reward_terms(x, RewardSigmas())["roll_pitch"].tolist() == pytest.approx([math.exp(-0.04)] * 2, rel=1e-6)
    with pytest.raises(ValueError, match="roll must be positive"):
        RewardSigmas(roll=0.0)


def test_an_averaged_base_velocity_kernel_compares_the_averages_not_the_instants():
    # the base heaves and sways where the reference's instant moves forward and sideways
    x = _inputs(2, base_vel_heading=torch.tensor([0.0, 0.3, 0.3]), ref_vel_heading=torch.tensor([0.2, 0.0, 0.1]))
    x.base_vel_average = torch.tensor([[0.05, 0.0, 0.0], [0.1, 0.02, 0.0]])
    x.ref_vel_average = torch.tensor([[0.05, 0.0, 0.0]] * 2)
    terms = reward_terms(x, RewardSigmas(base_vel_average=1.0))
    assert terms["base_vel"].tolist() == pytest.approx([1.0, math.exp(-((0.05 / 0.3) ** 2 + (0.02 / 0.1) ** 2))],
                                                       rel=1e-5)
    instants = math.exp(-((0.2 / 0.3) ** 2 + (0.3 / 0.1) ** 2 + (0.2 / 0.3) ** 2))  # off: SPEC 7's kernel
    assert reward_terms(x, RewardSigmas())["base_vel"].tolist() == pytest.approx([instants] * 2, rel=1e-5)
    x.ref_vel_average = None
    with pytest.raises(ValueError, match="needs the averaged velocities"):
        reward_terms(x, RewardSigmas(base_vel_average=1.0))


def test_the_velocity_averages_follow_each_gaits_period_start_on_the_reference_and_carry_across_changes(train_robots):
    from metaloco.motion.reference import gait_index

    cfg = EnvConfig(num_envs=2, threads=1, observation="joystick", sigmas=RewardSigmas(base_vel_average=0.96),
                    joystick=JoystickConfig(gaits=("walk",)))
    env = LocomotionEnv(train_robots, cfg)
    env.set_commands(torch.tensor([0.3, 0.2]), torch.zeros(2), gait=torch.tensor([gait_index("trot"),
                                                                                  gait_index("walk")]))
    env.reset()
    start = env.reference(env.params, env.cmd, torch.zeros(2)).heading_vel[:, (0, 2, 1)]
    assert torch.allclose(env.vel_average[:, 0], start, atol=1e-7) and torch.allclose(env.vel_average[:, 1], start,
                                                                                     atol=1e-7)
    # constructed velocities from averages of zero: rate dt / (0.96 T + dt), trot T = 0.5 s (0.04), walk 0.8 s
    env.vel_average.zero_()
    base, ref = torch.tensor([[1.0, 0.0, -0.5]] * 2), torch.tensor([[0.5, 0.25, 0.0]] * 2)
    out = env._averaged_velocities(base, ref)
    walk_rate = 0.02 / (0.96 * 0.8 + 0.02)
    assert torch.allclose(out["base_vel_average"], torch.tensor([[0.04, 0.0, -0.02],
                                                                 [walk_rate, 0.0, -0.5 * walk_rate]]), atol=1e-7)
    assert torch.allclose(out["ref_vel_average"], torch.tensor([[0.02, 0.01, 0.0],
                                                                [0.5 * walk_rate, 0.25 * walk_rate, 0.0]]), atol=1e-7)
    carried = env.vel_average.clone()
    env.change_commands(torch.tensor([0]), torch.tensor([0.1]), torch.zeros(1))  # a change inside the episode
    assert torch.equal(env.vel_average, carried)
    env.restart_episodes(torch.tensor([1]))  # a new episode starts on its reference again; the other row runs on
    restarted = env.reference(env.params, env.cmd, torch.zeros(2)).heading_vel[1, (0, 2, 1)]
    assert torch.equal(env.vel_average[0], carried[0])
    assert torch.allclose(env.vel_average[1], restarted.expand(2, 3), atol=1e-7)
    assert LocomotionEnv(train_robots, EnvConfig(num_envs=2, threads=1))._averaged_velocities(base, ref) == {}  # off


def test_each_step_moves_the_averages_once_at_its_gaits_rate_across_a_gait_change(train_robots):
    from metaloco.envs.math import roll_pitch_yaw, to_heading
    from metaloco.motion.reference import gait_index

    cfg = EnvConfig(num_envs=2, threads=1, observation="joystick", sigmas=RewardSigmas(base_vel_average=1.0),
                    joystick=JoystickConfig(gaits=("walk",)))
    env = LocomotionEnv(train_robots, cfg)
    env.set_commands(torch.full((2,), 0.2), torch.zeros(2), gait=torch.full((2,), gait_index("walk")))
    env.reset()
    env.change_commands(torch.tensor([0]), torch.tensor([0.2]), torch.zeros(1), gait=torch.tensor([gait_index("trot")]))
    period = env.reference.gaits.period
    gaits_seen = set()
    for _ in range(40):
        before, gait = env.vel_average.clone(), env.cmd.gait.clone()
        _, _, done, info = env.step(_reference_action(env))
        assert not done.any()
        gaits_seen.add(int(gait[0]))
        yaw = roll_pitch_yaw(env.qpos[:, 3:7])[2]
        base = to_heading(env.qvel[:, None, :3], yaw)[:, 0]
        rate = (cfg.policy_dt / (period[gait] + cfg.policy_dt))[:, None]
        assert torch.allclose(env.vel_average[:, 0], before[:, 0] + rate * (base - before[:, 0]), atol=1e-6)
        kernel = torch.exp(-(((env.vel_average[:, 0] - env.vel_average[:, 1]) / torch.tensor(cfg.sigmas.base_vel))
                             ** 2).sum(-1))
        assert torch.allclose(info["terms"]["base_vel"], kernel, atol=1e-6)
    assert gaits_seen == {gait_index("walk"), gait_index("trot")}  # the walk switched to the trot on the way
    assert int(env.cmd.gait[1]) == gait_index("walk")
