"""Which robot a slot trains on next: uniformly, or weighted towards the robots that fall.

A universal policy's failures sit in the tail of the morphology distribution. On the 40 unseen test robots the
layouts runs' walk falls came from two Go1 robots of extreme proportions (one, 0.32 m of thigh on a 0.12 m calf,
tipped over in 47 of 48 episodes), while robots drawn uniformly give such shapes their share of the samples
only. With ``EnvConfig.hard_robot_share`` set, that share of the draws (at every meta-episode's start) picks a
robot with probability in proportion to its recent fall rate, the rest uniformly, so the robots that still fall
get more of the experience, as a terrain curriculum gives it to the levels a robot does not yet pass.

A robot's fall rate is a running mean over its episodes (falls 1, time-outs 0) with weight ``RATE`` per episode
(episodes that end in the same step count as that many in a row with their mean outcome);
checkpoints keep it (``LocomotionEnv.curricula_state``), so a resumed run draws as the run did (not under torchrun,
whose ranks hold different robots: a resume there learns the rates again within a few dozen episodes per robot).

A robot's falls are also kept per gait (the gait in force when the episode ended), for the gait draw of
``JoystickConfig.hard_gait_share``: across gaits the joystick line's falls sit with a robot's proportions, the pace
on the robots tall for their track (h0 over half its track above 3.15: 0.84 of their pace episodes fell, 0.06 below
it, v74 on the 40 unseen knees-back robots) and the bound on the robots tall for their wheelbase, while a robot
drawn by its falls over every gait still walks most of its episodes at the trot, which it does not fall at.
"""

from __future__ import annotations

import torch

RATE = 0.05  # weight of each new episode in a robot's running fall rate
FLOOR = 1e-3  # every robot keeps this much weight in the fall-weighted draw


class RobotCurriculum:
    def __init__(self, num_robots: int, num_gaits: int, hard_share: float, device: torch.device | str = "cpu"):
        self.num_robots, self.hard_share = num_robots, hard_share
        self.fall_rate = torch.zeros(num_robots, device=device)
        self.gait_fall_rate = torch.zeros(num_robots, num_gaits, device=device)  # (robot, gait)

    def record(self, robots: torch.Tensor, gaits: torch.Tensor, fell: torch.Tensor) -> None:
        """Episodes of ``robots`` (k,) ended at ``gaits`` (k,), the gait in force at the end, ``fell`` (k,) bool where
        by a fall."""
        _running_mean(self.fall_rate, robots, fell)
        _running_mean(self.gait_fall_rate.view(-1), robots * self.gait_fall_rate.shape[1] + gaits, fell)

    def gait_weights(self, robots: torch.Tensor, gaits: torch.Tensor) -> torch.Tensor:
        """(k, n): the weight of each of ``gaits`` (n,) for each of ``robots`` (k,) in a draw by falls."""
        return self.gait_fall_rate[robots][:, gaits] + FLOOR

    def draw(self, k: int, generator: torch.Generator) -> torch.Tensor:
        """``k`` robot indices; with no hard share exactly the uniform draw (the same random numbers)."""
        uniform = torch.randint(0, self.num_robots, (k,), generator=generator, device=self.fall_rate.device)
        if self.hard_share == 0.0 or k == 0:
            return uniform
        hard = torch.multinomial(self.fall_rate + FLOOR, k, replacement=True, generator=generator)
        pick = torch.rand(k, generator=generator, device=self.fall_rate.device) < self.hard_share
        return torch.where(pick, hard, uniform)

    def gait_stats(self, names: tuple[str, ...], gaits: tuple[int, ...]) -> dict[str, float]:
        """For the logs: each of ``gaits``' fall rate averaged over every robot (a robot not yet drawn at a gait
        counts 0 there)."""
        return {f"robots/gait_fall_rate/{n}": float(self.gait_fall_rate[:, g].mean()) for n, g in zip(names, gaits)}

    def stats(self) -> dict[str, float]:
        """For the logs, where the draws are weighted: the fall rates' mean and largest, and the robots above 0.1."""
        if self.hard_share == 0.0:
            return {}
        rate = self.fall_rate
        return {"robots/fall_rate_mean": float(rate.mean()), "robots/fall_rate_max": float(rate.max()),
                "robots/falling": int((rate > 0.1).sum())}


def _running_mean(rate: torch.Tensor, cells: torch.Tensor, fell: torch.Tensor) -> None:
    """``rate`` (n,) in place: each of ``cells``' (k,) episodes, ``fell`` (k,), taken into its cell's running mean."""
    episodes = torch.zeros_like(rate).index_add_(0, cells, torch.ones_like(fell, dtype=torch.float32))
    falls = torch.zeros_like(rate).index_add_(0, cells, fell.float())
    # n episodes ending together weigh as n in a row with their mean outcome: episodes that start together
    # end together, dozens per robot at a GPU's thousands of environments
    kept = (1.0 - RATE) ** episodes
    rate.mul_(kept).add_((1.0 - kept) * falls / episodes.clamp(min=1.0))
