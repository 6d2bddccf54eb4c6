"""How much of PPO's policy gradient is signal: the cosine between the gradients of independent rollouts.

A run's config (its robots, commands and environments) and a checkpoint's weights and action std; the policy
collects ``--rollouts`` consecutive rollouts, each as one PPO iteration would (``--envs`` environments, 0: the run's),
and for each the gradient of PPO's surrogate at the collecting weights (``-mean(A * log pi)``, the advantages
standardized as the run's PPO does) over the actor's parameters. Two rollouts' gradients share the signal and not
the noise, so their cosine is about ``s^2 / (s^2 + n^2)`` (``s`` the expected gradient's norm, ``n`` one rollout's
noise): near 0, an update is mostly noise, and sums of rollouts (the second figure, the first half of them against
the second) show how that shrinks with the batch. Consecutive rollouts continue the same episodes (as PPO's do), so
their noise is not quite independent and the cosine, if anything, overstates the signal. Reference cloning's term
is left out: this measures PPO's own gradient::

    .venv/bin/python benchmarks/gradient_noise.py --run RUN --policy CKPT [--rollouts 8] [--envs 1024]
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import tempfile
from pathlib import Path

import torch

from metaloco.config import TrainConfig
from metaloco.learning.ppo import standardized_advantages
from metaloco.learning.runner import Trainer, collect_rollout

WARMUP_ROLLOUTS = 4  # past the first resets, which start every environment at once


def rollout_gradients(run: Path, policy: Path, rollouts: int,
                      envs: int = 0) -> tuple[list[torch.Tensor], int, torch.Tensor]:
    """The actor's surrogate gradient of each of ``rollouts`` consecutive rollouts, the samples of one, and the
    action std (per joint) they were collected with."""
    data = json.loads((run / "config.json").read_text())
    data.pop("code_version", None)
    cfg = TrainConfig.from_dict(data)
    cfg.init_from, cfg.init_std, cfg.refit_normalizer, cfg.weight_average = str(policy), None, False, 0.0
    cfg.cloning = dataclasses.replace(cfg.cloning, samples=0, teacher_weight=0.0)
    cfg.ppo.reference_coef = 0.0
    if envs:
        cfg.env.num_envs = envs
    with tempfile.TemporaryDirectory() as scratch:
        trainer = Trainer(cfg, Path(scratch) / "run", log_tensorboard=False)
        net, env, storage = trainer.policy, trainer.env, trainer.storage
        actor = [p for name, p in net.named_parameters() if not name.startswith("critic")]
        obs, state = env.reset(), net.initial_state(cfg.env.num_envs)
        starts = torch.ones(cfg.env.num_envs, dtype=torch.bool)
        grads = []
        for i in range(WARMUP_ROLLOUTS + rollouts):
            obs, state, starts = collect_rollout(net, env, storage, obs, state, starts, cfg.ppo.gamma, cfg.ppo.lam)
            if i < WARMUP_ROLLOUTS:
                continue
            batch = storage.sequences(cfg.ppo.sequence_length)
            advantages = standardized_advantages(batch, cfg.ppo, trainer.world)
            mean, _ = net.sequence(batch.obs, batch.state0, batch.starts)
            log_prob = net.distribution(mean).log_prob(batch.actions).sum(-1)
            grad = torch.autograd.grad(-(advantages * log_prob).mean(), actor)
            grads.append(torch.cat([g.reshape(-1) for g in grad]))
        std = torch.exp(net.log_std.detach())
        trainer.close()
    return grads, cfg.samples_per_iteration, std


def cosine(a: torch.Tensor, b: torch.Tensor) -> float:
    return float(a @ b / (a.norm() * b.norm()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, required=True, help="a run folder (its config.json)")
    parser.add_argument("--policy", type=Path, required=True, help="the checkpoint whose weights collect")
    parser.add_argument("--rollouts", type=int, default=8)
    parser.add_argument("--envs", type=int, default=0, help="environments per rollout (0: the run's)")
    args = parser.parse_args()
    if args.rollouts < 2:
        parser.error("--rollouts must be at least 2")
    torch.set_num_threads(2)
    grads, samples, std = rollout_gradients(args.run, args.policy, args.rollouts, args.envs)
    print(f"action std {float(std.mean()):.4f} (mean over the joints)")
    pairs = [cosine(a, b) for a, b in itertools.combinations(grads, 2)]
    half = len(grads) // 2
    print(f"one rollout ({samples} samples): cosine between two rollouts' gradients {sum(pairs) / len(pairs):.4f} "
          f"(min {min(pairs):.4f}, max {max(pairs):.4f}, {len(pairs)} pairs); "
          f"gradient norm {float(grads[0].norm()):.3f}")
    print(f"{half} rollouts summed ({half * samples} samples): cosine between two such sums "
          f"{cosine(sum(grads[:half]), sum(grads[half:2 * half])):.4f}")


if __name__ == "__main__":
    main()
