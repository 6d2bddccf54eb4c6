"""The joystick: lateral and turning commands in the reference, the stand gait, gaits as a command and their
switches, the training draws, the grown observation, and the runtime controller following the environment."""

from __future__ import annotations

import math
import sys
from dataclasses import replace

import numpy as np
import pytest
import torch

from metaloco import MetalocoError
from metaloco.config import preset
from metaloco.deploy.controller import Controller, state_from_qpos_qvel
from metaloco.deploy.export import export_onnx
from metaloco.envs.config import EnvConfig, JoystickConfig, RandomizationConfig, RewardSigmas, obs_dim
from metaloco.envs.joystick import STAND, draw_commands
from metaloco.envs.locomotion import LAYOUT_NAMES, LocomotionEnv
from metaloco.learning.checkpoint import save_checkpoint
from metaloco.learning.policies import ActorCritic, PolicyConfig, grow_observation, grow_width
from metaloco.motion.gait import GAIT_NAMES, GAITS, start_clock, switch_due
from metaloco.motion.reference import Command, ReferenceGenerator, feet_in_base, gait_index, limit_to_reach
from metaloco.robots.batch import RobotTensors
from metaloco.robots.spec import load_template

GO1 = load_template("go1")
MOVING = [g for g in GAIT_NAMES if g != "stand"]


def _joystick_env(num_envs: int = 2, **joystick) -> LocomotionEnv:
    cfg = EnvConfig(num_envs=num_envs, threads=1, seed=4, observation="joystick",
                    joystick=JoystickConfig(stand_below=0.05, gaits=tuple(MOVING[1:]), **joystick))
    return LocomotionEnv([GO1, load_template("aliengo")], cfg)


# ---- the reference ---------------------------------------------------------------------------------------------
def test_the_base_covers_the_lateral_command_exactly_and_turns_with_it():
    params = RobotTensors.from_specs([GO1] * 2)
    cmd = Command.at_origin(torch.tensor([0.3, 0.2]), torch.tensor([0.0, 0.8]), vy=torch.tensor([-0.25, 0.3]))
    gen = ReferenceGenerator()
    ref = gen(params, cmd, torch.full((2,), 2.0))
    assert ref.base_pos[0, :2].tolist() == pytest.approx([0.6, -0.5], abs=1e-6)  # (vx t, vy t) without turning
    # turning: the base velocity (vx, vy) in the heading frame, integrated numerically
    ts = np.linspace(0, 2.0, 20001)
    yaw = 0.8 * ts
    vx_w, vy_w = 0.2 * np.cos(yaw) - 0.3 * np.sin(yaw), 0.2 * np.sin(yaw) + 0.3 * np.cos(yaw)
    expect = [np.trapezoid(vx_w, ts), np.trapezoid(vy_w, ts)]
    assert ref.base_pos[1, :2].tolist() == pytest.approx(expect, abs=1e-5)
    assert ref.base_vel[1, :2].tolist() == pytest.approx([vx_w[-1], vy_w[-1]], abs=1e-5)


def test_a_lateral_step_lands_under_the_thigh_joint_at_mid_stance():
    params = RobotTensors.from_specs([GO1])
    cmd = Command.at_origin(torch.tensor([0.0]), torch.tensor([0.0]), vy=torch.tensor([0.3]))
    ref = ReferenceGenerator()(params, cmd, torch.tensor([0.375]))  # FR's mid-stance (trot, clock 0)
    assert feet_in_base(ref)[0, 0, :2].tolist() == pytest.approx(list(GO1.foot_stance_positions()[0][:2]), abs=1e-6)


def test_the_stand_reference_holds_every_foot_under_its_thigh_joint_and_the_base_still():
    params = RobotTensors.from_specs([GO1])
    zero = torch.zeros(1)
    cmd = Command.at_origin(zero, zero, gait="stand", gait_time0=torch.tensor([0.13]))
    gen = ReferenceGenerator()
    refs = [gen(params, cmd, torch.tensor([float(t)])) for t in np.linspace(0, 3, 31)]
    stance = torch.tensor(GO1.foot_stance_positions(), dtype=torch.float32)
    for ref in refs:
        assert ref.contact.tolist() == [[1.0] * 4] and ref.phase[0].tolist() == pytest.approx([math.pi / 2] * 4)
        assert torch.allclose(ref.feet_pos, refs[0].feet_pos) and torch.allclose(ref.base_pos, refs[0].base_pos)
        assert torch.allclose(feet_in_base(ref)[0, :, :2], stance[:, :2], atol=1e-6)
        assert ref.feet_pos[0, :, 2].tolist() == pytest.approx([GO1.foot_radius] * 4)
    assert refs[0].base_pos[0].tolist() == pytest.approx([0.0, 0.0, GO1.nominal_height], abs=1e-6)


def test_per_row_gaits_follow_the_planner():
    params = RobotTensors.from_specs([GO1] * len(GAIT_NAMES))
    gait = torch.arange(len(GAIT_NAMES))
    cmd = Command(torch.full((len(gait),), 0.2), torch.zeros(len(gait)), torch.zeros(len(gait)), gait,
                  torch.zeros(len(gait), 2), torch.zeros(len(gait)), torch.full((len(gait),), 0.05))
    gen = ReferenceGenerator()
    for t in np.linspace(0, 1.6, 41):
        ref = gen(params, cmd, torch.full((len(gait),), float(t)))
        for i, name in enumerate(GAIT_NAMES):
            planner = GAITS[name]
            assert ref.phase[i].tolist() == pytest.approx(planner.phase(np.array(0.05 + t)).tolist(), abs=1e-5)
            assert ref.contact[i].tolist() == planner.contact(np.array(0.05 + t)).tolist()


def test_the_pronk_flies_a_ballistic_arc_and_every_other_gait_keeps_its_height():
    """Only the pronk has every leg in the air at once: through its swing the base falls at exactly g from a
    take-off at g T_f / 2 and lands at its nominal height; through its stance it dips and comes back with position
    and speed continuous at both ends; the speed is the position's derivative throughout."""
    assert [name for name in GAIT_NAMES if GAITS[name].flight] == ["pronk"]
    params = RobotTensors.from_specs([GO1] * len(GAIT_NAMES))
    n = len(GAIT_NAMES)
    cmd = Command(torch.full((n,), 0.2), torch.zeros(n), torch.zeros(n), torch.arange(n), torch.zeros(n, 2),
                  torch.zeros(n), torch.zeros(n))
    gen = ReferenceGenerator()
    dt = 1e-3
    ts = torch.arange(0.0, 0.8, dt, dtype=torch.float64)
    z, vz = [], []
    for t in ts.tolist():
        ref = gen(params, cmd, torch.full((n,), t))
        z.append(ref.base_pos[:, 2].double() - GO1.nominal_height)
        vz.append(ref.base_vel[:, 2].double())
    z, vz = torch.stack(z, 1), torch.stack(vz, 1)
    pronk = gait_index("pronk")
    others = [i for i in range(n) if i != pronk]
    assert z[others].abs().max() < 1e-6 and vz[others].abs().max() == 0.0
    pronk_gait = GAITS["pronk"]
    t_flight, t_stance = (1 - pronk_gait.duty) * pronk_gait.period, pronk_gait.duty * pronk_gait.period
    takeoff = 9.81 * t_flight / 2
    cycle = (ts / pronk_gait.period) % 1.0
    airborne = (cycle > 0.02) & (cycle < (1 - pronk_gait.duty) - 0.02)
    accel = (vz[pronk, 2:] - vz[pronk, :-2]) / (2 * dt)
    assert accel[airborne[1:-1]].tolist() == pytest.approx([-9.81] * int(airborne[1:-1].sum()), abs=0.05)
    assert float(vz[pronk, 0]) == pytest.approx(takeoff, abs=1e-4)  # the clock starts at a take-off
    assert float(z[pronk].max()) == pytest.approx(9.81 * t_flight**2 / 8, abs=1e-4)
    assert float(z[pronk].min()) == pytest.approx(-takeoff * t_stance / math.pi, abs=1e-4)
    slope = (z[pronk, 1:] - z[pronk, :-1]) / dt  # continuous position, speed its derivative
    assert slope.tolist() == pytest.approx(((vz[pronk, 1:] + vz[pronk, :-1]) / 2).tolist(), abs=5e-3)


def _support_margin(xy: np.ndarray, feet: np.ndarray) -> float:
    """Signed distance of point ``xy`` inside the convex polygon of ``feet`` (k, 2), k >= 3: > 0 inside."""
    centre = feet.mean(0)
    order = np.argsort(np.arctan2(feet[:, 1] - centre[1], feet[:, 0] - centre[0]))
    ring = feet[order]
    margins = []
    for a, b in zip(ring, np.roll(ring, -1, axis=0)):
        edge = b - a
        inward = np.array([-edge[1], edge[0]]) / np.linalg.norm(edge)  # counter-clockwise ring: left is inside
        margins.append(float(inward @ (xy - a)))
    return min(margins)


def _walk_margins(gait_name: str, robot, vx: float) -> tuple[np.ndarray, np.ndarray]:
    """Gait clock fractions with three feet down over two cycles, and the reference base's margin inside them."""
    params = RobotTensors.from_specs([robot])
    gen = ReferenceGenerator()
    period = GAITS[gait_name].period
    clocks, margins = [], []
    for c in np.linspace(0.0, 2.0, 401)[:-1]:
        ref = gen(params, Command.at_origin(torch.tensor([vx]), torch.zeros(1), gait=gait_name),
                  torch.tensor([float(c * period)]))
        down = ref.contact[0] > 0
        if int(down.sum()) == 3:
            clocks.append(c % 1.0)
            margins.append(_support_margin(ref.base_pos[0, :2].numpy(), ref.feet_pos[0, down, :2].numpy()))
    return np.array(clocks), np.array(margins)


@pytest.mark.parametrize("template", ["go1", "anymal_c"])
@pytest.mark.parametrize("vx, inside", [(0.0, 0.01), (0.2, 0.005)])
def test_the_walks_base_sways_over_the_three_feet_down(template, vx, inside, monkeypatch):
    """Static stability of the walk's reference: with three feet down the base is never outside their triangle,
    and through the middle half of each swing inside it by ``inside`` (m; less when walking: the feet stay
    behind while the base moves on). Held on the centre line it lay on the triangle's edge throughout, and
    outside it when walking. (A lift-off and the touch-down before it change which side of the diagonal the
    base must be on; with the walk's duty of 0.75 there is no four-foot phase between them.)"""
    robot = load_template(template)
    clocks, margins = _walk_margins("walk", robot, vx)
    assert margins.min() > -1e-6
    swing = (clocks % 0.25) / 0.25
    assert margins[(swing > 0.25) & (swing < 0.75)].min() > inside
    monkeypatch.setitem(GAITS, "walk", replace(GAITS["walk"], sway=0.0))
    assert _walk_margins("walk", robot, vx)[1].max() < 1e-6  # never inside (outside, walking)


def test_the_sway_moves_the_base_and_its_velocity_together_and_leaves_the_trot_level():
    params = RobotTensors.from_specs([GO1] * 2)
    gen = ReferenceGenerator()
    cmd = Command.at_origin(torch.tensor([0.2, 0.2]), torch.tensor([0.5, 0.5]), vy=torch.tensor([0.1, 0.1]))
    cmd.gait = torch.tensor([gait_index("walk"), gait_index("trot")])
    dt = 1e-4
    for t in (0.05, 0.2, 0.37, 0.61):
        a, b = gen(params, cmd, torch.full((2,), t - dt)), gen(params, cmd, torch.full((2,), t + dt))
        ref = gen(params, cmd, torch.full((2,), t))
        slope = (b.base_pos[:, :2] - a.base_pos[:, :2]) / (2 * dt)
        assert slope.flatten().tolist() == pytest.approx(ref.base_vel[:, :2].flatten().tolist(), abs=2e-3)
        c, s = math.cos(float(ref.base_yaw[0])), math.sin(float(ref.base_yaw[0]))
        heading = [c * ref.base_vel[0, 0] + s * ref.base_vel[0, 1], -s * ref.base_vel[0, 0] + c * ref.base_vel[0, 1]]
        assert ref.heading_vel[0, :2].tolist() == pytest.approx([float(v) for v in heading], abs=1e-6)
        assert ref.heading_vel[1].tolist() == [pytest.approx(0.2), pytest.approx(0.1), 0.0]  # the trot: the command
    half_width = float(params.foot_stance[0, :, 1].abs().mean())
    for name in ("walk", "pace"):  # at a quarter cycle the right legs are up: the base is to the left
        gait = GAITS[name]
        peak = gen(RobotTensors.from_specs([GO1]), Command.at_origin(torch.zeros(1), torch.zeros(1), gait=name),
                   torch.tensor([0.25 * gait.period]))
        assert float(peak.base_pos[0, 1]) == pytest.approx(gait.sway * half_width, rel=1e-5), name


@pytest.mark.parametrize("name", MOVING)
def test_at_every_switch_point_every_foot_is_on_the_ground(name):
    gait = GAITS[name]
    params = RobotTensors.from_specs([GO1])
    gen = ReferenceGenerator()
    assert gait.switch_points
    for p in gait.switch_points:
        cmd = Command.at_origin(torch.tensor([0.3]), torch.zeros(1), gait=name)
        ref = gen(params, cmd, torch.tensor([p * gait.period]))
        assert ref.feet_pos[0, :, 2].tolist() == pytest.approx([GO1.foot_radius] * 4, abs=1e-6)


def test_switch_due_and_start_clock_on_constructed_clocks():
    trot = GAITS["trot"]
    assert switch_due(trot, np.array([0.45, 0.5, 0.96, 0.1]), np.array([0.5, 0.54, 1.01, 0.2])).tolist() == [1, 0, 1, 0]
    assert switch_due(GAITS["stand"], np.array(0.3), np.array(0.31)) == 1
    assert start_clock(trot, np.array([0.2, 0.3, 1.9])).tolist() == [0.0, 0.5, 2.0]
    # the walk changes where its sway is zero, half a cycle apart
    assert GAITS["walk"].switch_points == (0.0, 0.5) and float(GAITS["walk"].lateral_sway(np.array(0.25))) > 0.29
    assert start_clock(GAITS["walk"], np.array(0.3)) == 0.5 and start_clock(GAITS["stand"], np.array(0.3)) == 0.3


def test_reach_limits_the_speed_in_its_direction():
    reach = torch.tensor([1.0, 1.0, 0.5])
    vx, vy = limit_to_reach(torch.tensor([3.0, 0.3, -2.0]), torch.tensor([4.0, 0.0, 0.0]), reach)
    assert vx.tolist() == pytest.approx([0.6, 0.3, -0.5]) and vy.tolist() == pytest.approx([0.8, 0.0, 0.0])
    same = limit_to_reach(torch.tensor([0.4]), torch.tensor([0.0]), torch.tensor([math.inf]))
    assert same[0].tolist() == pytest.approx([0.4])


# ---- the environment -------------------------------------------------------------------------------------------
def test_a_zero_command_stands_and_a_command_from_standing_walks_at_once():
    env = _joystick_env()
    env.set_commands(torch.zeros(2), torch.zeros(2))
    env.reset()
    assert env.cmd.gait.tolist() == [STAND, STAND]
    for _ in range(10):
        env.step(torch.zeros(2, 12))
    assert (env.phase == math.pi / 2).all()
    ids = torch.arange(2)
    env.change_commands(ids, torch.tensor([0.3, 0.0]), torch.tensor([0.0, 0.0]), vy=torch.tensor([0.0, 0.2]))
    assert env.cmd.gait.tolist() == [gait_index("trot")] * 2 and (env.pending_gait == -1).all()
    assert env.cmd.vy.tolist() == pytest.approx([0.0, 0.2])
    clock = (env.cmd.gait_time0 / GAITS["trot"].period).tolist()
    assert all(min(abs(c - p) for p in (0.0, 0.5, 1.0)) < 1e-6 for c in clock)  # started at a switch point
    env.close()


def test_a_standing_robot_is_held_where_it_stood_after_settling_and_is_not_pushed():
    env = _joystick_env()
    env.cfg.sigmas = replace(env.cfg.sigmas, stand_hold=0.05)
    env.set_commands(torch.tensor([0.0, 0.4]), torch.zeros(2))  # slot 0 stands, slot 1 trots
    env.reset()
    for _ in range(50):  # the first second: settling, not held
        _, _, _, info = env.step(torch.zeros(2, 12))
        assert info["terms"]["stand_hold"].tolist() == [1.0, 1.0]
    settled = env.qpos[0, :2].clone()
    assert torch.equal(env.hold_xy[0], settled)  # taken at 1 s
    for _ in range(10):
        _, _, _, info = env.step(torch.zeros(2, 12))
    moved = float(torch.linalg.vector_norm(env.qpos[0, :2] - settled))
    assert float(info["terms"]["stand_hold"][0]) == pytest.approx(math.exp(-((moved / 0.05) ** 2)), rel=1e-4)
    assert float(info["terms"]["stand_hold"][1]) == 1.0  # walking: not held
    assert env._stand_hold(env.qpos, env.feet_pos)["held"].tolist() == [True, False]
    env.close()
    pushed = LocomotionEnv([GO1], replace(env.cfg, randomization=RandomizationConfig(
        enabled=True, families=("pushes",), push_velocity=(1.0, 1.0), push_interval_s=(0.02, 0.02))))
    pushed.set_commands(torch.tensor([0.0, 0.4]), torch.zeros(2))
    pushed.reset()
    pushed.step(torch.zeros(2, 12))
    vel = torch.linalg.vector_norm(pushed.qvel[:, :2], dim=-1)
    assert float(vel[0]) < 0.2 < float(vel[1])  # the trotting slot took its 1 m/s push, the standing one none
    pushed.close()


def test_a_held_stand_is_asked_to_stand_over_the_centre_of_its_feet():
    env = _joystick_env()
    env.cfg.sigmas = replace(env.cfg.sigmas, stand_hold=0.05, stand_centre=0.01)
    env.set_commands(torch.tensor([0.0, 0.4]), torch.zeros(2))  # slot 0 stands, slot 1 trots
    env.reset()
    for _ in range(60):
        _, _, _, info = env.step(torch.zeros(2, 12))
    feet = env.feet_pos.clone()
    centre = torch.linalg.vector_norm(feet[0, :, :2].mean(0) - env.qpos[0, :2])
    assert float(info["terms"]["stand_centre"][0]) == pytest.approx(math.exp(-((float(centre) / 0.01) ** 2)), rel=1e-4)
    assert float(info["terms"]["stand_centre"][1]) == 1.0  # walking: not asked
    shifted = feet.clone()
    shifted[0, :, 0] += 0.03  # every foot 3 cm ahead of where it is
    error = env._stand_hold(env.qpos, shifted)["centre_error"][0]
    assert float(error) == pytest.approx(float(torch.linalg.vector_norm(shifted[0, :, :2].mean(0) - env.qpos[0, :2])))
    env.close()
    with pytest.raises(ValueError, match="set stand_hold too"):
        RewardSigmas(stand_centre=0.01)


def test_a_gait_change_waits_for_a_switch_point_and_keeps_the_base_and_clock():
    env = _joystick_env()
    env.set_commands(torch.full((2,), 0.3), torch.zeros(2))
    env.reset()
    for _ in range(7):
        env.step(torch.zeros(2, 12))
    ids = torch.arange(2)
    env.change_commands(ids, torch.full((2,), 0.3), torch.zeros(2), gait=torch.full((2,), gait_index("pace")))
    assert env.cmd.gait.tolist() == [gait_index("trot")] * 2
    assert env.pending_gait.tolist() == [gait_index("pace")] * 2
    for _ in range(20):
        tau = (env.step_count - env.anchor_step).float() * env.cfg.policy_dt
        before = env.reference(env.params, env.cmd.take(ids), tau + env.cfg.policy_dt)  # the old gait, next step
        gait_before = env.cmd.gait.clone()
        clock_before = (env.cmd.gait_time0 + tau + env.cfg.policy_dt) / GAITS["trot"].period  # in cycles
        env.step(torch.zeros(2, 12))
        switched = env.cmd.gait != gait_before
        if switched.any():
            clock_after = env.cmd.gait_time0 / GAITS["pace"].period  # the anchor is now: tau = 0
            gap = (clock_after - clock_before)[switched]
            step = env.cfg.policy_dt / GAITS["trot"].period
            assert ((gap - gap.round()).abs() <= step + 1e-5).all()  # the clock runs on, within one step
            after = env.reference(env.params, env.cmd, torch.zeros(2))
            assert torch.allclose(after.base_pos[switched], before.base_pos[switched], atol=1e-5)
            assert torch.allclose(after.feet_pos[switched][..., 2],
                                  env.params.foot_radius[switched][:, None].expand(-1, 4), atol=2e-3)
            assert (env.pending_gait[switched] == -1).all()
    assert env.cmd.gait.tolist() == [gait_index("pace")] * 2  # a trot switch point comes every 0.25 s
    env.close()


def test_drawn_commands_follow_the_shares_and_the_old_draws_are_unchanged():
    gen = torch.Generator().manual_seed(0)

    def uniform(n, lo, hi):
        return lo + (hi - lo) * torch.rand(n, generator=gen)

    cfg = preset("laptop_joystick").env
    vx, vy, wz, gait = draw_commands(cfg, 20000, uniform)
    standing = gait == STAND
    assert 0.10 < standing.float().mean() < 0.16  # stand_share 0.1, and draws zeroed on every axis
    assert (vx[standing] == 0).all() and (vy[standing] == 0).all() and (wz[standing] == 0).all()
    assert 0.45 < (vy == 0).float().mean() < 0.6 and vy.abs().max() <= 0.6
    moving = gait[~standing]
    others = (moving != gait_index("trot")).float().mean()
    assert 0.45 < others < 0.55 and set(moving.unique().tolist()) == {gait_index(g) for g in MOVING}
    other = gait != gait_index("trot")  # the other gaits at 0.4 of the trot's ranges, the trot at its own
    assert vx[other].min() >= -0.4 and vx[other].max() <= 0.6 and wz[other].abs().max() <= 0.48
    assert vy[other].abs().max() <= 0.24 and vx[other].max() > 0.55 and wz[other].abs().max() > 0.45
    trot = gait == gait_index("trot")
    assert vx[trot].max() > 1.4 and vx[trot].min() < -0.9 and wz[trot].abs().max() > 1.1
    # inside episodes a stop_share replaces the stand share, with the same random numbers otherwise
    stops = replace(cfg, joystick=replace(cfg.joystick, stop_share=0.4))
    gen.manual_seed(2)
    at_start = draw_commands(stops, 20000, uniform)
    gen.manual_seed(2)
    changed = draw_commands(stops, 20000, uniform, change=True)
    gen.manual_seed(2)
    assert all(torch.equal(a, b) for a, b in zip(at_start, draw_commands(cfg, 20000, uniform, change=True)))
    assert 0.10 < (at_start[3] == STAND).float().mean() < 0.16 and 0.40 < (changed[3] == STAND).float().mean() < 0.46
    moved = changed[3] != STAND
    assert torch.equal(changed[0][moved], at_start[0][moved])  # a move drawn at a change is the one drawn at a start
    with pytest.raises(ValueError, match="stop_share must be a share"):
        replace(cfg.joystick, stop_share=1.5)
    old, fresh = EnvConfig(), torch.Generator().manual_seed(1)
    gen.manual_seed(1)
    vx, vy, wz, gait = draw_commands(old, 100, uniform)
    assert torch.equal(vx, -0.5 + 1.5 * torch.rand(100, generator=fresh))
    assert torch.equal(wz, -0.3 + 0.6 * torch.rand(100, generator=fresh))
    assert (vy == 0).all() and (gait == gait_index("trot")).all()


def test_rows_without_lateral_commands_draw_everything_else_alike_and_stand_where_only_vy_moved():
    gen = torch.Generator()

    def uniform(n, lo, hi):
        return lo + (hi - lo) * torch.rand(n, generator=gen)

    cfg = preset("laptop_joystick").env
    lateral = torch.arange(2000) % 2 == 0
    gen.manual_seed(4)
    free = draw_commands(cfg, 2000, uniform)
    gen.manual_seed(4)
    vx, vy, wz, gait = draw_commands(cfg, 2000, uniform, lateral=lateral)
    assert (vy[~lateral] == 0).all() and torch.equal(vy[lateral], free[1][lateral])
    # a row left below the standing threshold without its lateral speed stands (its command zeroed); every other row
    # keeps its command and gait
    below = cfg.joystick.stand_below
    stands = ~lateral & (free[0].abs() < below) & (free[2].abs() < below) & (free[3] != STAND)
    assert stands.sum() > 20 and (gait[stands] == STAND).all() and (vx[stands] == 0).all() and (wz[stands] == 0).all()
    assert all(torch.equal(a[~stands], b[~stands]) for a, b in zip((vx, wz, gait), (free[0], free[2], free[3])))
    # the environment draws by the layout of the robot a command is for
    joystick = replace(cfg.joystick, vy_range=(0.25, 0.25), zero_share=(0.0, 0.0, 0.0), stand_share=0.0,
                       gait_share=0.0, change_share=1.0)
    env = LocomotionEnv([GO1, load_template("anymal_c")], EnvConfig(
        num_envs=4, threads=1, observation="joystick", joystick=joystick, v_cmd_range=(0.25, 0.25), episode_length=6),
        robot_assignment=[0, 1, 0, 1])
    env.restrict_lateral(torch.tensor([name == "back" for name in LAYOUT_NAMES]))
    env.reset()
    for _ in range(7):  # a command change inside the episode, then restarts
        assert env.cmd.vy.tolist() == [0.25, 0.0, 0.25, 0.0]
        env.step(torch.zeros(4, 12))
    env.restrict_lateral(None)
    env.reset()
    assert env.cmd.vy.tolist() == [0.25] * 4
    env.close()


def test_training_commands_change_inside_episodes():
    env = _joystick_env(num_envs=16, change_share=1.0)
    env.reset()
    changes = env.change_step.clone()
    assert ((changes >= 1) & (changes < env.cfg.episode_length)).all()
    first = env.cmd.vx.clone()
    for _ in range(int(changes.min())):
        env.step(torch.zeros(16, 12))
    changed = env.anchor_step > 0
    assert changed.any() and not torch.equal(env.cmd.vx[changed], first[changed])
    env.close()
    stops = _joystick_env(num_envs=8, change_share=1.0, stop_share=1.0)
    stops.reset()
    for _ in range(int(stops.change_step.max()) + 1):
        stops.step(torch.zeros(8, 12))
    changed = stops.step_count > stops.change_step  # not restarted by a fall since the change
    stopping = (stops.cmd.gait == STAND) | (stops.pending_gait == STAND)  # a trot stops at its next switch point
    assert changed.sum() >= 4 and stopping[changed].all() and (stops.cmd.vx[changed] == 0).all()
    stops.close()


def test_training_statistics_split_reward_steps_and_falls_by_the_commanded_gait():
    env = _joystick_env(8, gait_share=1.0, change_share=0.0)
    env.reset()
    rewards, falls, gait_steps = 0.0, 0, torch.zeros(len(GAIT_NAMES))
    for _ in range(30):
        gait = env.cmd.gait.clone()
        _, reward, _, info = env.step(torch.randn(8, 12))
        rewards += float(reward.sum())
        falls += int(info["fell"].sum())
        gait_steps += torch.bincount(gait, minlength=len(GAIT_NAMES)).float()
    stats = env.pop_stats()
    steps = {g: stats.group_sums[f"gait/steps/{g}"] for g in GAIT_NAMES}
    assert list(steps.values()) == gait_steps.tolist() and sum(steps.values()) == stats.steps == 240
    assert sum(stats.group_sums[f"gait/reward/{g}"] for g in GAIT_NAMES) == pytest.approx(rewards, rel=1e-5)
    assert sum(stats.group_sums[f"gait/falls/{g}"] for g in GAIT_NAMES) == falls
    assert len([g for g in GAIT_NAMES if steps[g] > 0]) > 1
    assert stats.group_sums["layout/steps/back"] == 240  # Go1 and Aliengo: every knee back
    assert stats.group_sums["layout/reward/back"] == pytest.approx(rewards, rel=1e-5)
    single = LocomotionEnv([GO1], EnvConfig(num_envs=2, threads=1))  # one gait trained: not split by gait
    single.reset()
    single.step(torch.zeros(2, 12))
    assert not any(k.startswith("gait/") for k in single.pop_stats().group_sums)


def test_joystick_config_refuses_what_it_cannot_do():
    with pytest.raises(ValueError, match="moving gaits"):
        JoystickConfig(gaits=("stand",))
    with pytest.raises(ValueError, match="share"):
        JoystickConfig(stand_share=1.5)
    with pytest.raises(ValueError, match="gait_command_scale"):
        JoystickConfig(gait_command_scale=0.0)
    with pytest.raises(ValueError, match="vy_cmd"):
        EnvConfig(joystick=JoystickConfig(vy_range=(-0.5, 0.5)))  # the 56-value observation has no lateral input
    with pytest.raises(ValueError, match="unknown observation layout"):
        EnvConfig(observation="wide")


# ---- the policy's observation ----------------------------------------------------------------------------------
def _policy(obs_dim: int, privileged_dim: int = 0, seed: int = 0) -> ActorCritic:
    """A smoke-preset policy with non-trivial observation statistics (so growing them is checked too)."""
    torch.manual_seed(seed)
    policy = ActorCritic(preset("smoke").policy, obs_dim, 12, privileged_dim)
    with torch.no_grad():
        policy.normalizer.mean.uniform_(-0.5, 0.5)
        policy.normalizer.var.uniform_(0.5, 2.0)
    return policy


def test_a_grown_policy_acts_exactly_as_the_old_one_until_trained():
    old, new = _policy(56), _policy(57, seed=1)
    layouts = EnvConfig().layout, EnvConfig(observation="joystick").layout
    new.load_state_dict(grow_observation(old.state_dict(), new, *layouts))
    obs = torch.randn(5, 57)
    state = torch.randn(5, new.state_size)
    forward = torch.cat((obs[:, :35], obs[:, 36:]), 1)  # vy_cmd is the 36th value
    with torch.no_grad():
        for got, want in zip(new.step(obs, state), old.step(forward, state)):
            assert torch.allclose(got, want, atol=1e-6)
    with pytest.raises(MetalocoError, match="lacks"):
        grow_observation(new.state_dict(), old, layouts[1], layouts[0])
    assert obs_dim("joystick") == 57


def test_a_critic_grown_to_the_height_scan_values_exactly_as_before():
    old, new = _policy(56), _policy(56, privileged_dim=77, seed=1)
    before, after = EnvConfig(), EnvConfig(privileged=("height_scan",))
    new.load_state_dict(grow_observation(old.state_dict(), new, before.layout, after.layout, before.critic_layout,
                                         after.critic_layout))
    obs = torch.randn(3, 56 + 77)
    state = torch.randn(3, new.state_size)
    with torch.no_grad():
        for got, want in zip(new.step(obs, state), old.step(obs[:, :56], state)):
            assert torch.allclose(got, want, atol=1e-6)


@pytest.mark.parametrize("arch, privileged", [("gru", False), ("mlp", False), ("gru", True)])
def test_a_widened_policy_acts_and_values_exactly_as_the_old_one(arch, privileged):
    """Wider layers and GRU, and the observation grown by vy_cmd at once (and the critic by the height scan): the old
    units' outputs are unchanged."""
    torch.manual_seed(0)
    narrow = PolicyConfig(arch=arch, hidden_sizes=(32, 16), gru_size=4)
    wide = PolicyConfig(arch=arch, hidden_sizes=(48, 40), gru_size=7)
    before, after = EnvConfig(), EnvConfig(observation="joystick", privileged=("height_scan",) if privileged else ())
    scan = after.critic_obs_dim - after.obs_dim
    old, new = ActorCritic(narrow, 56, 12), ActorCritic(wide, 57, 12, scan)
    with torch.no_grad():
        for p in old.parameters():  # no zero weights left by initialization (the output layer's are small)
            p.add_(0.1 * torch.randn_like(p))
    layouts = before.layout, after.layout, before.critic_layout, after.critic_layout
    new.load_state_dict(grow_observation(grow_width(old.state_dict(), narrow, new), new, *layouts))
    obs = torch.randn(6, 4, 57 + scan)
    forward = torch.cat((obs[..., :35], obs[..., 36:57]), -1)  # vy_cmd is the 36th value
    h_old, h_new = narrow.gru_size if arch == "gru" else 0, wide.gru_size if arch == "gru" else 0
    s_old = torch.randn(4, old.state_size)
    s_new = torch.randn(4, new.state_size)  # the new units start anywhere
    s_new[:, :h_old], s_new[:, h_new:h_new + h_old] = s_old[:, :h_old], s_old[:, h_old:]
    with torch.no_grad():
        for t in range(6):
            mean_o, value_o, s_old = old.step(forward[t], s_old)
            mean_n, value_n, s_new = new.step(obs[t], s_new)
            assert torch.allclose(mean_n, mean_o, atol=1e-5) and torch.allclose(value_n, value_o, atol=1e-5)
            assert torch.allclose(s_new[:, :h_old], s_old[:, :h_old], atol=1e-6)
    assert not torch.equal(new.actor.mlp[0].weight[32:], torch.zeros_like(new.actor.mlp[0].weight[32:]))
    with pytest.raises(MetalocoError, match="widens only"):
        grow_width(new.state_dict(), wide, ActorCritic(narrow, 57, 12))


# ---- the runtime controller ------------------------------------------------------------------------------------
def _joystick_checkpoint(path):
    # without the swing offset, whose targets test_deploy compares: with it this untrained policy falls in the bound
    cfg = preset("smoke")
    cfg.env = replace(preset("laptop_joystick").env, num_envs=1, threads=1, swing_offset=(0.0, 0.0, 0.0))
    torch.manual_seed(0)
    policy = ActorCritic(cfg.policy, cfg.env.obs_dim, 12)
    save_checkpoint(path, policy, None, cfg, [GO1], {"iteration": 0, "samples": 0, "wall_time": 0.0})
    return cfg


def test_the_controller_follows_the_environment_through_gaits_lateral_commands_and_standing(tmp_path):
    cfg = _joystick_checkpoint(tmp_path / "c.pt")
    meta = export_onnx(tmp_path / "c.pt", tmp_path / "policy.onnx")
    assert meta["obs_dim"] == 57 and set(meta["commands"]["gaits"]) == set(GAIT_NAMES)
    ctrl = Controller(tmp_path / "policy.onnx")
    assert {name: g.switch_points for name, g in ctrl.gaits.items()} == {n: GAITS[n].switch_points for n in GAIT_NAMES}
    env = LocomotionEnv([GO1], replace(cfg.env, seed=2, episode_length=200,
                                       randomization=replace(cfg.env.randomization, enabled=False),
                                       joystick=replace(cfg.env.joystick, change_share=0.0)), robot_assignment=[0])
    env.set_commands(torch.tensor([0.3]), torch.tensor([0.0]))
    obs = env.reset()
    ctrl.reset(gait_time=float(env.cmd.gait_time0[0]))
    ctrl.set_command(0.3)
    script = {20: (0.2, 0.25, 0.0, None), 45: (0.3, 0.0, 0.0, "bound"), 80: (0.0, 0.0, 0.0, None),
              110: (0.2, 0.0, 0.3, "walk")}
    seen = set()
    for step in range(150):
        if step in script:
            vx, vy, wz, gait = script[step]
            g = torch.tensor([-1 if gait is None else gait_index(gait)])
            env.change_commands(torch.arange(1), torch.tensor([vx]), torch.tensor([wz]), torch.tensor([vy]), g)
            obs = env.observe()
            ctrl.set_command(vx, vy, wz, gait)
        state = state_from_qpos_qvel(env.qpos[0].numpy(), env.qvel[0].numpy())
        np.testing.assert_allclose(ctrl.observation(state), obs[0].numpy(), atol=5e-5, err_msg=f"step {step}")
        seen.add(ctrl.gait.name)
        ctrl(state)
        obs, _, done, _ = env.step(torch.from_numpy(ctrl.prev_action)[None].float())
        assert not done.any(), f"step {step}"
    assert seen == {"trot", "bound", "stand", "walk"}
    env.close()


def test_the_controller_refuses_commands_its_policy_was_not_trained_on(tmp_path):
    cfg = preset("smoke")  # the 56-value observation, trot only
    save_checkpoint(tmp_path / "old.pt", ActorCritic(cfg.policy, 56, 12), None, cfg, [GO1],
                    {"iteration": 0, "samples": 0, "wall_time": 0.0})
    export_onnx(tmp_path / "old.pt", tmp_path / "old.onnx")
    old = Controller(tmp_path / "old.onnx")
    with pytest.raises(MetalocoError, match="no lateral command"):
        old.set_command(0.3, 0.2)
    with pytest.raises(MetalocoError, match="not trained on the gait 'walk'"):
        old.set_command(0.3, gait="walk")
    old.set_command(0.0)  # no stand threshold: it keeps trotting in place
    assert old.gait.name == "trot" and old.pending is None


# ---- play --interactive ----------------------------------------------------------------------------------------
def test_keys_drive_the_command():
    from metaloco.deploy.interactive import KEY_1, KEY_A, KEY_D, KEY_DOWN, KEY_LEFT, KEY_SPACE, KEY_UP, Joystick, press

    stick = Joystick()
    for key in (KEY_UP, KEY_UP, KEY_UP, KEY_LEFT, KEY_A, KEY_D, KEY_D):
        stick = press(stick, key)
    assert (stick.vx, stick.vy, stick.wz, stick.gait) == (0.3, -0.1, 0.1, None)
    stick = press(stick, KEY_1 + GAIT_NAMES.index("bound"))
    assert stick.gait == "bound" and stick.vx == 0.3
    assert press(stick, KEY_SPACE) == Joystick(gait="stand") == press(stick, KEY_1 + GAIT_NAMES.index("stand"))
    assert press(press(stick, KEY_SPACE), KEY_UP) == Joystick(vx=0.1)  # from standing, a speed walks again
    for _ in range(30):
        stick = press(stick, KEY_DOWN)
    assert stick.vx == -1.5 and press(stick, 999) == stick


def test_interactive_play_without_a_display_says_so_in_one_line(monkeypatch):
    from typer.testing import CliRunner

    from metaloco.cli import app

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    result = CliRunner().invoke(app, ["play", "--robot", "go1", "--interactive"])
    assert isinstance(result.exception, MetalocoError) and "no display" in str(result.exception)
    assert "\n" not in str(result.exception)


def test_interactive_play_drives_the_robot_from_key_presses(monkeypatch, capsys):
    """The viewer loop with a stand-in viewer: keys pressed at set frames reach the controller, the robot walks."""
    import mujoco.viewer

    from metaloco.deploy import interactive
    from metaloco.learning.checkpoint import default_policy_path

    class FakeViewer:
        def __init__(self, model, data, key_callback):
            self.data, self.keys, self.frames = data, key_callback, 0

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def sync(self):
            self.frames += 1
            if self.frames in (300, 310, 320):  # after the soft start and settle: three presses of "up"
                self.keys(interactive.KEY_UP)

        def is_running(self):
            return self.frames < 1500

    monkeypatch.setattr(interactive, "has_display", lambda: True)
    monkeypatch.setattr(mujoco.viewer, "launch_passive", FakeViewer)
    monkeypatch.setattr(interactive.time, "sleep", lambda s: None)
    interactive.drive("go1", default_policy_path())
    lines = capsys.readouterr().out.strip().splitlines()
    assert "command vx +0.3" in lines[-1] and "gait now trot" in lines[-1]
    measured = float(lines[-1].split("measured vx ")[1].split(",")[0])
    assert 0.15 < measured < 0.45


def test_the_estimators_stance_follows_the_commanded_gait(tmp_path):
    _joystick_checkpoint(tmp_path / "c.pt")
    export_onnx(tmp_path / "c.pt", tmp_path / "policy.onnx")
    ctrl = Controller(tmp_path / "policy.onnx")
    state = state_from_qpos_qvel(np.r_[0, 0, 0.3, 1, 0, 0, 0, GO1.stance_pose], np.zeros(18))
    ctrl.set_command(0.3)
    ctrl(state)  # trotting
    ctrl.set_command(0.0)  # a zero command stands once the trot reaches a switch point (every 0.25 s)
    ticks = 0
    while ctrl.gait.name != "stand" and ticks < 20:
        ctrl(state)
        ticks += 1
    assert 1 <= ticks <= 14 and ctrl.phase_at(0.3) is None  # standing: every foot in stance for the estimator
    fresh = Controller(tmp_path / "policy.onnx")
    fresh.set_command(0.0)  # before the first action a command's gait acts at once, as an episode starts in it
    assert fresh.gait.name == "stand" and fresh.pending is None
    ctrl.set_command(0.0, gait="walk")  # from standing a gait starts at once, from its switch point
    ctrl(state)
    phase = ctrl.phase_at(ctrl.gait_time)
    assert ctrl.gait.name == "walk" and (phase >= 0).sum() >= 3  # the walk keeps three feet down or four


def test_fixed_commands_stay_fixed_whatever_the_training_changes():
    """Evaluation fixes the commands: a policy trained with commands that change inside episodes is still
    evaluated on the command it was given, for the whole episode."""
    env = _joystick_env(num_envs=8, change_share=1.0)
    env.set_commands(torch.full((8,), 0.3), torch.zeros(8))
    env.reset()
    assert (env.change_step == -1).all()
    for _ in range(60):
        env.step(torch.zeros(8, 12))
    assert env.cmd.vx.tolist() == pytest.approx([0.3] * 8) and (env.cmd.gait == gait_index("trot")).all()
    env.close()


def test_the_contact_schedule_kernel_is_in_the_environments_reward_only_where_configured():
    cfg = EnvConfig(num_envs=2, threads=1, seed=4, sigmas=preset("laptop_joystick").env.sigmas)
    env = LocomotionEnv([GO1], cfg)
    env.set_commands(torch.full((2,), 0.3), torch.zeros(2))
    env.reset()
    for _ in range(20):  # the legs held at the stance while the reference trots: swing feet stay down
        env.step(torch.zeros(2, 12))
    kernel = env.pop_stats().term_sums["swing_contact"] / (20 * 2)
    assert 0.0 < kernel < 0.9
    plain = LocomotionEnv([GO1], replace(cfg, sigmas=EnvConfig().sigmas))
    plain.reset()
    plain.step(torch.zeros(2, 12))
    assert "swing_contact" not in plain.pop_stats().term_sums


@pytest.mark.parametrize("layout", ["back", "facing"])
def test_a_zero_action_with_the_swing_offset_steps_the_feet_by_the_schedule(layout):
    # Without the offset a zero action holds the stance, so the feet stay down through their swing; with it, each
    # foot is up through the middle of its swing and down through its stance, on knees-back and knees-forward legs.
    from metaloco.motion.gait import swing_lift

    robot = replace(GO1, layout=layout)
    up_in_swing, up_in_stance = {}, {}
    for offset in ((0.0, 0.0, 0.0), (0.0, 0.24, -0.52)):
        env = LocomotionEnv([robot], EnvConfig(num_envs=1, threads=1, seed=2, swing_offset=offset))
        env.set_commands(torch.zeros(1), torch.zeros(1), gait=torch.tensor([gait_index("pace")]))
        env.reset()
        swing = stance = swing_up = stance_up = 0
        for _ in range(25):  # half a second, two pace cycles
            lift = swing_lift(env.phase[0])  # the phase this action is sent at
            _, _, done, _ = env.step(torch.zeros(1, 12))
            assert not done.any()
            up = env.feet_pos[0, :, 2] > robot.foot_radius + 0.01
            swing += int((lift > 0.5).sum())
            swing_up += int((up & (lift > 0.5)).sum())
            stance += int((lift == 0).sum())
            stance_up += int((up & (lift == 0)).sum())
        env.close()
        up_in_swing[offset[1]], up_in_stance[offset[1]] = swing_up / swing, stance_up / stance
    assert up_in_swing[0.0] < 0.1 and up_in_swing[0.24] > 0.7, up_in_swing
    assert up_in_stance[0.24] < 0.2, up_in_stance
