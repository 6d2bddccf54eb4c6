"""The policy's weights averaged along training: an exponential moving average (``TrainConfig.weight_average``).

A trained policy's field rows move from one checkpoint of a run to the next while the run's reward and falls stay
level: the joystick line's v46 walked 0.385 of its knees-back walks at 0.5 m/s at 8 minutes of training and 0.692 at
18, bounded 0.700 and 0.750 at 0.2 m/s, and the mean of the two checkpoints' weights 0.615 and 0.850 (terrain v5c:
a 15-degree slope 0.950 -> 0.625 in 3 M samples). The iterate wanders about what the run has learned; the average
of its weights along the way sits nearer the middle (weight averaging along the trajectory: Nikishin et al. 2018
found a uniform one to steady A2C and DDPG; this one is exponential, so it follows a run that goes on learning). The
average acts, the iterate trains: a checkpoint keeps both (``checkpoint.deployed_weights`` gives the average to
evaluation, export, play and warm starts; a resume trains the iterate on).

Every tensor of the policy's state is averaged, the observation statistics over the same iterations as the weights
that read them (not the last statistics under averaged weights). The average starts from the weights it is built
with: a warm start's (or a resume's, where the checkpoint has none), or iteration 0's after a refit of the
statistics. A fresh run starts it from random weights, which weigh ``decay ** n`` after ``n`` iterations: meant for
warm starts and runs much longer than its window. (``torch.optim.swa_utils.AveragedModel`` replaces its average
with the current weights at its first update and keeps a count that would have to travel with every checkpoint;
the few lines here average from the weights they are given and store a plain state dict.)
"""

from __future__ import annotations

import torch

from metaloco import MetalocoError
from metaloco.learning.policies import ActorCritic


class WeightAverage:
    """``average <- decay * average + (1 - decay) * policy`` after each training iteration, from the weights it is
    built with (module docstring). A window of about ``1 / (1 - decay)`` iterations."""

    def __init__(self, policy: ActorCritic, decay: float):
        if not 0.0 < decay < 1.0:
            raise MetalocoError(f"weight_average is a decay per iteration in (0, 1), got {decay}")
        self.decay = decay
        self.reset(policy)

    def reset(self, policy: ActorCritic) -> None:
        """Average from ``policy``'s weights on."""
        self.state = {k: v.detach().clone() for k, v in policy.state_dict().items()}

    @torch.no_grad()
    def update(self, policy: ActorCritic) -> None:
        for key, value in policy.state_dict().items():
            average = self.state[key]
            if average.is_floating_point():
                average.lerp_(value, 1.0 - self.decay)
            else:
                average.copy_(value)

    def load(self, state: dict[str, torch.Tensor]) -> None:
        """Continue from a checkpoint's average (a resume)."""
        if state.keys() != self.state.keys() or any(v.shape != self.state[k].shape for k, v in state.items()):
            raise MetalocoError("the checkpoint's weight average does not fit this run's policy")
        for key, value in state.items():
            self.state[key].copy_(value)
