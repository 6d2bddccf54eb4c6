"""The robot curriculum: running fall rates on constructed episodes (per robot and per robot and gait), the robot
and gait draws they weight, and the environment recording its episodes and drawing by them."""

from __future__ import annotations

from dataclasses import replace

import pytest
import torch
from typer.testing import CliRunner

from metaloco.cli import app
from metaloco.config import preset
from metaloco.envs.config import EnvConfig, JoystickConfig
from metaloco.envs.joystick import STAND, draw_commands
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.envs.robot_curriculum import FLOOR, RATE, RobotCurriculum
from metaloco.motion.reference import gait_index
from metaloco.robots.spec import load_template


def test_fall_rates_are_running_means_over_each_robots_episodes():
    curriculum = RobotCurriculum(3, 1, 0.5)
    curriculum.record(torch.tensor([0, 0, 1]), torch.zeros(3, dtype=torch.long), torch.tensor([True, False, True]))
    two = (1 - (1 - RATE) ** 2) / 2  # two episodes in a row, half of them falls
    assert curriculum.fall_rate.tolist() == pytest.approx([two, RATE, 0.0])
    curriculum.record(torch.tensor([0]), torch.tensor([0]), torch.tensor([True]))
    assert curriculum.fall_rate[0] == pytest.approx(two * (1 - RATE) + RATE)
    nothing = torch.tensor([], dtype=torch.long)
    curriculum.record(nothing, nothing, torch.tensor([], dtype=torch.bool))  # nothing ended
    assert curriculum.fall_rate[0] == pytest.approx(two * (1 - RATE) + RATE)


def test_many_episodes_ending_together_weigh_as_many_in_a_row():
    """40 falls of one robot in one step move its rate as 40 falls one after the other, not past 1."""
    together, one_by_one = RobotCurriculum(2, 1, 0.5), RobotCurriculum(2, 1, 0.5)
    together.fall_rate[1] = 1.0
    one_by_one.fall_rate[1] = 1.0
    together.record(torch.tensor([0] * 40 + [1] * 40), torch.zeros(80, dtype=torch.long),
                    torch.tensor([True] * 40 + [False] * 40))
    for _ in range(40):
        one_by_one.record(torch.tensor([0, 1]), torch.zeros(2, dtype=torch.long), torch.tensor([True, False]))
    assert together.fall_rate.tolist() == pytest.approx(one_by_one.fall_rate.tolist())
    assert together.fall_rate.tolist() == pytest.approx([1 - (1 - RATE) ** 40, (1 - RATE) ** 40])


def test_draws_are_uniform_without_a_hard_share_and_weighted_by_falls_with_one():
    uniform = RobotCurriculum(4, 1, 0.0)
    uniform.fall_rate[1] = 1.0
    assert torch.equal(uniform.draw(500, torch.Generator().manual_seed(7)),
                       torch.randint(0, 4, (500,), generator=torch.Generator().manual_seed(7)))
    for share in (1.0, 0.5):
        curriculum = RobotCurriculum(4, 1, share)
        curriculum.fall_rate[1] = 1.0
        drawn = curriculum.draw(4000, torch.Generator().manual_seed(3))
        expected = share * (1 + FLOOR) / (1 + 4 * FLOOR) + (1 - share) / 4
        assert (drawn == 1).float().mean() == pytest.approx(expected, abs=0.03)


def test_the_environment_records_its_episodes_and_draws_the_robot_that_falls():
    robots = [load_template("go1"), load_template("aliengo")]
    env = LocomotionEnv(robots, EnvConfig(num_envs=8, threads=1, episode_length=4, meta_episode_length=1,
                                          hard_robot_share=1.0))
    env.reset()
    for _ in range(4):  # every episode times out: no robot's fall rate moves
        env.step(torch.zeros(8, 12))
    assert env.robot_curriculum.fall_rate.tolist() == [0.0, 0.0]
    env.robot_curriculum.fall_rate[1] = 1.0  # the aliengo falls, as far as the draws know
    for _ in range(4):
        env.step(torch.zeros(8, 12))
    assert (env.env_robot == 1).all()  # every slot's next meta-episode is on it
    assert 0.0 < env.robot_curriculum.fall_rate[1] < 1.0  # its time-outs pull its rate down
    rate = float(env.robot_curriculum.fall_rate[1])
    assert env.curriculum_stats() == {"robots/fall_rate_mean": pytest.approx(rate / 2),
                                      "robots/fall_rate_max": pytest.approx(rate), "robots/falling": 1}
    env.close()
    with pytest.raises(ValueError, match="hard_robot_share must be a share"):
        EnvConfig(hard_robot_share=1.5)


def test_train_refuses_a_hard_share_outside_zero_to_one(tmp_path):
    result = CliRunner().invoke(app, ["train", "--preset", "smoke", "--hard-robots", "2", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "--hard-robots must be a share in [0, 1], got 2.0" in result.output


def test_falls_are_kept_per_robot_and_gait():
    curriculum = RobotCurriculum(2, 3, 0.0)
    curriculum.record(torch.tensor([0, 0, 1, 1]), torch.tensor([2, 1, 2, 2]), torch.tensor([True, False, True, False]))
    two = (1 - (1 - RATE) ** 2) / 2
    assert curriculum.gait_fall_rate.flatten().tolist() == pytest.approx([0.0, 0.0, RATE, 0.0, 0.0, two])
    assert curriculum.fall_rate.tolist() == pytest.approx([two, two])  # over every gait, as before
    weights = curriculum.gait_weights(torch.tensor([1, 0, 1]), torch.tensor([2, 0]))
    assert weights.flatten().tolist() == pytest.approx([two + FLOOR, FLOOR, RATE + FLOOR, FLOOR, two + FLOOR, FLOOR])


def _uniform_from(gen):
    return lambda n, lo, hi: lo + (hi - lo) * torch.rand(n, generator=gen)


def test_the_gait_draw_by_falls_picks_the_gait_a_robot_falls_at_and_leaves_the_old_draws_alone():
    cfg = preset("laptop_joystick").env
    others = cfg.joystick.gaits
    pace = others.index("pace")
    gen = torch.Generator()
    gen.manual_seed(5)
    plain = draw_commands(cfg, 4000, _uniform_from(gen))
    gen.manual_seed(5)
    def unread(gaits):
        raise AssertionError("the weights are read without a hard_gait_share")

    unused = draw_commands(cfg, 4000, _uniform_from(gen), gait_weights=unread)
    assert all(torch.equal(a, b) for a, b in zip(plain, unused))  # no share: the same draws

    def at_pace(gaits):  # every row's robot falls only at the pace
        weights = torch.full((4000, len(gaits)), FLOOR)
        weights[:, pace] = 1.0
        return weights

    for share in (1.0, 0.5):
        hard = replace(cfg, joystick=replace(cfg.joystick, hard_gait_share=share))
        gait = draw_commands(hard, 4000, _uniform_from(gen.manual_seed(6)), gait_weights=at_pace)[3]
        drawn = gait[(gait != gait_index("trot")) & (gait != STAND)]
        expected = share * 1.0 / (1.0 + (len(others) - 1) * FLOOR) + (1 - share) / len(others)
        assert (drawn == gait_index("pace")).float().mean() == pytest.approx(expected, abs=0.03)
    with pytest.raises(ValueError, match="hard_gait_share needs each row's gait weights"):
        draw_commands(hard, 10, _uniform_from(gen))
    with pytest.raises(ValueError, match="hard_gait_share must be a share"):
        replace(cfg.joystick, hard_gait_share=-0.1)
    with pytest.raises(ValueError, match="set gait_share too"):
        JoystickConfig(gaits=("pace",), hard_gait_share=0.5)


def test_the_environment_keeps_falls_per_gait_and_draws_the_gait_its_robot_falls_at():
    joystick = JoystickConfig(gaits=("walk", "pace"), gait_share=1.0, hard_gait_share=1.0)
    cfg = EnvConfig(num_envs=6, threads=1, episode_length=4, meta_episode_length=1, v_cmd_range=(0.1, 0.2),
                    joystick=joystick)
    env = LocomotionEnv([load_template("go1")], cfg)
    env.reset()
    walk, pace = gait_index("walk"), gait_index("pace")
    first = env.cmd.gait.clone()  # drawn uniformly: no falls yet
    assert {walk, pace} == set(first.tolist())
    env.robot_curriculum.gait_fall_rate[0, pace] = 1.0  # the robot falls at the pace, as far as the draws know
    for _ in range(4):  # every episode times out and the next ones start
        env.step(torch.zeros(6, 12))
    assert (env.cmd.gait == pace).all()
    rate = env.robot_curriculum.gait_fall_rate
    # the first episodes' time-outs, each counted at the gait it ran (not the one drawn next)
    assert rate[0, pace] == pytest.approx((1 - RATE) ** int((first == pace).sum())) and rate[0, walk] == 0.0
    assert env.curriculum_stats() == {"robots/gait_fall_rate/walk": 0.0,
                                      "robots/gait_fall_rate/pace": pytest.approx(float(rate[0, pace]))}
    state = env.curricula_state()
    fresh = LocomotionEnv([load_template("go1")], cfg)
    fresh.load_curricula_state(state)
    assert torch.equal(fresh.robot_curriculum.gait_fall_rate, rate)
    env.close()
    fresh.close()
