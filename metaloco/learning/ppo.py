"""Recurrent PPO for working-memory meta-RL (RL^2 with PPO), readable top to bottom.

Each update replays the stored sequences through the policy from the recurrent state saved at
collection time, with the state cleared at meta-episode boundaries inside a sequence, and optimizes the
clipped surrogate, a clipped value loss and an entropy bonus. The MLP baselines take the same path with
a zero-sized state.

With ``desired_kl`` set, the learning rate adapts after each minibatch as rsl_rl's "adaptive" schedule does:
divided by 1.5 when the minibatch's KL from the collecting policy exceeds twice the target, multiplied by 1.5
when it is below half of it. A fixed rate lets the update outrun a small action std (the KL grows as the std
shrinks, and most samples end up clipped); the adapted one keeps each step's size in distribution space. It starts
at its lower bound and climbs (from 1e-6 to 3e-4 in 14 minibatches, the first update of a laptop run): a fresh
Adam's first steps move every weight by the rate at once, and from the configured 3e-4 the first update of every
warm-started joystick run reached a mean KL of 0.28-1.3 (v23, v29, v32, v37), 30-130 times the target, on the
policy it was meant to refine.

With ``reference_coef`` set, reference cloning's loss (``learning.cloning``) stays beside PPO's after cloning ends:
the mean squared distance of the actor's mean from the reference's action, over the rows of the cloned gaits,
as DeepMimic-style work keeps a demonstration as a regularizer. Cloning alone gave the joystick line's walk,
pace, bound and pronk 0.60-0.73 survival at 0.2 m/s; 6.2 M samples of PPO after it took them back to 0.18-0.60,
its reward finding the trot-like motions the warm start knew. The term also holds them to references that step in
place (played back, the references do not propel): commanded 0.5 m/s, the joystick line's walk, pace, bound and
pronk went 0.26, 0.06, 0.00 and 0.15 m/s at a weight of 5 (v13), 0.33, 0.18, 0.03 and 0.28 at 1 (v14) and 0.34-0.36,
0.24, 0.13-0.16 and 0.36-0.37 without it, where they fell up to eight times as often in training.
``reference_gait_scale`` weighs the term per gait. Every gait needs it to stay up: from v14 at 15 M samples, a
quarter of it on the pronk (and half on the bound, twice on the pace) for 5 M samples left the pronk surviving 0.625
and 0.550 of the field's episodes at 0.2 and 0.5 m/s, where v14 continued as long reached 0.900 and 0.800.

With ``advantage_by_gait`` set, advantages are standardized within each gait's rows rather than over the whole
batch, as multi-task RL normalizes per task. The imitation reward is a product of kernels, and gaits far from
what a robot does easily earn little of it: on the joystick line (v9) a step of the trot earned 0.18-0.20, of the
walk, pace, bound or pronk 0.007-0.04. Their TD errors, and so their advantages, are an order of magnitude smaller
than the trot's, and standardized together the trot's rows carry nearly all of the policy gradient.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from metaloco.learning.distributed import World, mean_and_var
from metaloco.learning.policies import ActorCritic
from metaloco.learning.storage import RolloutStorage, SequenceBatch
from metaloco.motion.gait import GAIT_NAMES


@dataclass
class PPOConfig:
    learning_rate: float = 3e-4  # with desired_kl the rate starts at learning_rate_bounds[0] instead and adapts
    epochs: int = 5
    minibatches: int = 4  # per epoch; a minibatch holds (sequences / minibatches) whole sequences
    clip: float = 0.2
    value_coef: float = 0.5
    entropy_coef: float = 0.01
    gamma: float = 0.95
    lam: float = 0.95
    max_grad_norm: float = 1.0
    sequence_length: int = 16
    rollout_steps: int = 32  # per environment and iteration; a multiple of sequence_length
    desired_kl: float | None = None  # adapt the learning rate toward this KL per minibatch (None: fixed rate)
    learning_rate_bounds: tuple[float, float] = (1e-6, 1e-3)  # where the adapted rate stays
    # Weight of reference cloning's loss kept beside PPO's (module docstring): the actor's mean pulled toward the
    # reference's action on the rows of the cloned gaits (``CloningConfig.gaits``). 0: PPO's loss alone.
    reference_coef: float = 0.0
    # The term's weight per gait, as a factor of ``reference_coef``, one per gait in ``GAIT_NAMES`` order (trot,
    # stand, walk, pace, bound, pronk); empty: 1 for every cloned gait.
    reference_gait_scale: tuple[float, ...] = ()
    advantage_by_gait: bool = False  # standardize advantages within each gait's rows (module docstring)

    def __post_init__(self):
        scale = self.reference_gait_scale
        if scale and (len(scale) != len(GAIT_NAMES) or min(scale) < 0):
            raise ValueError(f"reference_gait_scale takes {len(GAIT_NAMES)} factors >= 0, one per gait in the "
                             f"order {', '.join(GAIT_NAMES)}; got {', '.join(map(str, scale))}")


class PPO:
    def __init__(self, policy: ActorCritic, cfg: PPOConfig, world: World = World()):
        """On several ranks (``world``), each holds its own rollout: advantages are normalized with the pooled
        statistics and each minibatch's gradients averaged before the step, as one update of all the data."""
        self.policy = policy
        self.cfg = cfg
        self.world = world
        self.reset_optimizer()

    def reset_optimizer(self) -> None:
        """A fresh Adam (also the start of PPO after reference cloning) at the configured learning rate, or, with
        an adaptive one, at its lower bound (module docstring)."""
        lr = self.cfg.learning_rate if self.cfg.desired_kl is None else self.cfg.learning_rate_bounds[0]
        self.optimizer = torch.optim.Adam(self.policy.parameters(), lr=lr)

    def update(self, storage: RolloutStorage) -> dict[str, float]:
        cfg = self.cfg
        batch = storage.sequences(cfg.sequence_length)
        batch.advantages = standardized_advantages(batch, cfg, self.world)
        n_seq = batch.state0.shape[0]
        per_mb = max(1, n_seq // cfg.minibatches)
        totals = {"policy_loss": 0.0, "value_loss": 0.0, "entropy": 0.0, "approx_kl": 0.0, "clip_fraction": 0.0}
        referenced = cfg.reference_coef > 0
        if referenced:
            if batch.labels is None:
                raise ValueError("PPOConfig.reference_coef > 0 needs a storage that keeps the reference's actions")
            totals["reference_loss"] = 0.0
        n_updates = 0
        for _ in range(cfg.epochs):
            order = torch.randperm(n_seq, device=batch.obs.device)
            for start in range(0, n_seq - per_mb + 1, per_mb):
                mb = batch.select(order[start:start + per_mb])
                mean, value = self.policy.sequence(mb.obs, mb.state0, mb.starts)
                dist = self.policy.distribution(mean)
                log_prob = dist.log_prob(mb.actions).sum(-1)
                entropy = dist.entropy().sum(-1).mean()
                log_ratio = log_prob - mb.log_probs
                ratio = torch.exp(log_ratio)
                surrogate = torch.min(ratio * mb.advantages,
                                      torch.clamp(ratio, 1 - cfg.clip, 1 + cfg.clip) * mb.advantages)
                policy_loss = -surrogate.mean()
                value_clipped = mb.values + torch.clamp(value - mb.values, -cfg.clip, cfg.clip)
                value_loss = torch.max((value - mb.returns) ** 2, (value_clipped - mb.returns) ** 2).mean()
                loss = policy_loss + cfg.value_coef * value_loss - cfg.entropy_coef * entropy
                if referenced:
                    weights = mb.label_weights
                    labelled = (weights > 0).sum().clamp(min=1)
                    reference_loss = ((mean - mb.labels) ** 2).mean(-1).mul(weights).sum() / labelled
                    loss = loss + cfg.reference_coef * reference_loss
                self.optimizer.zero_grad(set_to_none=True)
                loss.backward()
                self.world.average_gradients(self.policy.parameters())
                nn.utils.clip_grad_norm_(self.policy.parameters(), cfg.max_grad_norm)
                self.optimizer.step()
                with torch.no_grad():
                    totals["policy_loss"] += float(policy_loss)
                    totals["value_loss"] += float(value_loss)
                    totals["entropy"] += float(entropy)
                    kl = ((ratio - 1) - log_ratio).mean()
                    totals["approx_kl"] += float(kl)
                    totals["clip_fraction"] += float(((ratio - 1).abs() > cfg.clip).float().mean())
                    if referenced:
                        totals["reference_loss"] += float(reference_loss)
                    if cfg.desired_kl is not None:
                        self._adapt_learning_rate(kl)
                n_updates += 1
        out = {k: v / max(n_updates, 1) for k, v in totals.items()}
        out["learning_rate"] = self.optimizer.param_groups[0]["lr"]
        return out

    def _adapt_learning_rate(self, kl: torch.Tensor) -> None:
        """One step of the adaptive schedule (module docstring); every rank sees the pooled KL, so all keep one
        rate."""
        kl = float(mean_and_var(kl.reshape(1), self.world)[0])
        low, high = self.cfg.learning_rate_bounds
        lr = self.optimizer.param_groups[0]["lr"]
        if kl > 2.0 * self.cfg.desired_kl:
            lr = max(low, lr / 1.5)
        elif kl < 0.5 * self.cfg.desired_kl:
            lr = min(high, lr * 1.5)
        for group in self.optimizer.param_groups:
            group["lr"] = lr


def standardized_advantages(batch: SequenceBatch, cfg: PPOConfig, world: World) -> torch.Tensor:
    """A batch's advantages standardized as PPO's update takes them: within each gait's rows with
    ``advantage_by_gait``, else over the whole batch."""
    if not cfg.advantage_by_gait:
        return standardized(batch.advantages, world)
    if batch.groups is None:
        raise ValueError("PPOConfig.advantage_by_gait needs a storage that keeps each step's gait")
    return standardized_by_group(batch.advantages, batch.groups, len(GAIT_NAMES), world)


def standardized(x: torch.Tensor, world: World) -> torch.Tensor:
    """``x`` less its mean over every rank, over its (unbiased) standard deviation."""
    mean, var, n = mean_and_var(x.reshape(-1), world)
    std = torch.sqrt(var * n / max(n - 1, 1))  # unbiased, as torch.std
    return (x - mean) / (std + 1e-8)


def standardized_by_group(x: torch.Tensor, groups: torch.Tensor, num_groups: int, world: World) -> torch.Tensor:
    """``x`` standardized within each group (``groups`` of x's shape, indices below ``num_groups``); every rank
    takes part for every group, its own rows of a group possibly none. A group of one sample keeps it centred."""
    if groups.numel() and not 0 <= int(groups.min()) <= int(groups.max()) < num_groups:
        raise ValueError(f"group indices must lie in [0, {num_groups}), got {int(groups.min())}..{int(groups.max())}")
    out = torch.zeros_like(x)
    for g in range(num_groups):
        mask = groups == g
        if world.distributed or mask.any():  # a rank without rows of the gait still joins its statistics
            out[mask] = standardized(x[mask], world)
    return out
