"""The robot curriculum: running fall rates on constructed episodes, the draws they weight, and the environment
recording its episodes and drawing by them."""

from __future__ import annotations

import pytest
import torch
from typer.testing import CliRunner

from metaloco.cli import app
from metaloco.envs.config import EnvConfig
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.envs.robot_curriculum import FLOOR, RATE, RobotCurriculum
from metaloco.robots.spec import load_template


def test_fall_rates_are_running_means_over_each_robots_episodes():
    curriculum = RobotCurriculum(3, 0.5)
    curriculum.record(torch.tensor([0, 0, 1]), torch.tensor([True, False, True]))
    two = (1 - (1 - RATE) ** 2) / 2  # two episodes in a row, half of them falls
    assert curriculum.fall_rate.tolist() == pytest.approx([two, RATE, 0.0])
    curriculum.record(torch.tensor([0]), torch.tensor([True]))
    assert curriculum.fall_rate[0] == pytest.approx(two * (1 - RATE) + RATE)
    curriculum.record(torch.tensor([], dtype=torch.long), torch.tensor([], dtype=torch.bool))  # nothing ended
    assert curriculum.fall_rate[0] == pytest.approx(two * (1 - RATE) + RATE)


def test_many_episodes_ending_together_weigh_as_many_in_a_row():
    """40 falls of one robot in one step move its rate as 40 falls one after the other, not past 1."""
    together, one_by_one = RobotCurriculum(2, 0.5), RobotCurriculum(2, 0.5)
    together.fall_rate[1] = 1.0
    one_by_one.fall_rate[1] = 1.0
    together.record(torch.tensor([0] * 40 + [1] * 40), torch.tensor([True] * 40 + [False] * 40))
    for _ in range(40):
        one_by_one.record(torch.tensor([0, 1]), torch.tensor([True, False]))
    assert together.fall_rate.tolist() == pytest.approx(one_by_one.fall_rate.tolist())
    assert together.fall_rate.tolist() == pytest.approx([1 - (1 - RATE) ** 40, (1 - RATE) ** 40])


def test_draws_are_uniform_without_a_hard_share_and_weighted_by_falls_with_one():
    uniform = RobotCurriculum(4, 0.0)
    uniform.fall_rate[1] = 1.0
    assert torch.equal(uniform.draw(500, torch.Generator().manual_seed(7)),
                       torch.randint(0, 4, (500,), generator=torch.Generator().manual_seed(7)))
    for share in (1.0, 0.5):
        curriculum = RobotCurriculum(4, share)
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
