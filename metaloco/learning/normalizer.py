"""Running mean and variance of observations; a module of the policy so export carries it."""

from __future__ import annotations

import torch
from torch import nn

from metaloco.learning.distributed import World, mean_and_var


class ObsNormalizer(nn.Module):
    def __init__(self, dim: int, clip: float = 10.0, eps: float = 1e-2):
        super().__init__()
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("var", torch.ones(dim))
        self.register_buffer("count", torch.tensor(0.0))
        self.clip = clip
        self.eps = eps

    @torch.no_grad()
    def update(self, x: torch.Tensor, world: World = World()) -> None:
        """Chan's parallel update with a batch ``x`` (N, dim), pooled over the ranks of ``world``."""
        batch_mean, batch_var, n = mean_and_var(x, world)
        total = self.count + n
        delta = batch_mean - self.mean
        self.mean += delta * n / total
        self.var = (self.var * self.count + batch_var * n + delta**2 * self.count * n / total) / total
        self.count.fill_(total)

    @torch.no_grad()
    def refit(self, x: torch.Tensor, world: World = World()) -> tuple[torch.Tensor, torch.Tensor]:
        """Statistics pooled, at equal weight, from the current ones and a batch ``x`` (N, dim) of a new
        distribution; the count is kept, so later updates move them as slowly as before. Returns the old mean and
        scale, for a caller that compensates its inputs' weights (``ActorCritic.refit_normalizer``)."""
        old_mean, old_scale = self.mean.clone(), self.scale()
        batch_mean, batch_var, _ = mean_and_var(x, world)
        self.var.copy_((self.var + batch_var) / 2 + (self.mean - batch_mean) ** 2 / 4)
        self.mean.copy_((self.mean + batch_mean) / 2)
        return old_mean, old_scale

    def scale(self) -> torch.Tensor:
        return torch.sqrt(self.var + self.eps)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``x`` normalized; an input shorter than the statistics (the actor's observation, when the critic reads
        more) uses their leading entries."""
        d = x.shape[-1]
        return torch.clamp((x - self.mean[:d]) / self.scale()[:d], -self.clip, self.clip)
