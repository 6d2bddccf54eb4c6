"""Rollout storage for recurrent PPO: transitions, the recurrent state at every step, GAE, sequences."""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass
class SequenceBatch:
    """Rollouts cut into sequences: tensors (L, N, ...) and the state each sequence starts from (N, S)."""

    obs: torch.Tensor
    actions: torch.Tensor
    log_probs: torch.Tensor
    values: torch.Tensor
    returns: torch.Tensor
    advantages: torch.Tensor
    starts: torch.Tensor
    state0: torch.Tensor
    labels: torch.Tensor | None = None  # (L, N, A) the reference's actions, where the storage keeps them
    label_weights: torch.Tensor | None = None  # (L, N) the weight of a row's label, 0 where it learns none
    groups: torch.Tensor | None = None  # (L, N) each step's gait index, where the storage keeps them

    def select(self, idx: torch.Tensor) -> SequenceBatch:
        labelled = (None, None) if self.labels is None else (self.labels[:, idx], self.label_weights[:, idx])
        return SequenceBatch(*(t[:, idx] for t in (self.obs, self.actions, self.log_probs, self.values,
                                                   self.returns, self.advantages, self.starts)),
                             self.state0[idx], *labelled, None if self.groups is None else self.groups[:, idx])


class RolloutStorage:
    def __init__(self, steps: int, num_envs: int, obs_dim: int, action_dim: int, state_size: int,
                 device: torch.device | str = "cpu", labelled: bool = False, grouped: bool = False):
        """``labelled``: also keep each step's reference action and whether its row learns it (PPO's reference
        term, ``PPOConfig.reference_coef``); ``grouped``: each step's gait (``PPOConfig.advantage_by_gait``)."""
        T, B = steps, num_envs
        self.steps, self.num_envs = T, B
        self.obs = torch.zeros(T, B, obs_dim, device=device)
        self.actions = torch.zeros(T, B, action_dim, device=device)
        self.log_probs = torch.zeros(T, B, device=device)
        self.values = torch.zeros(T, B, device=device)
        self.rewards = torch.zeros(T, B, device=device)
        self.dones = torch.zeros(T, B, device=device)
        self.starts = torch.zeros(T, B, dtype=torch.bool, device=device)  # recurrent state was cleared before this step
        self.states = torch.zeros(T, B, state_size, device=device)  # recurrent state going into this step
        self.returns = torch.zeros(T, B, device=device)
        self.advantages = torch.zeros(T, B, device=device)
        self.labels = torch.zeros(T, B, action_dim, device=device) if labelled else None
        self.label_weights = torch.zeros(T, B, device=device) if labelled else None
        self.groups = torch.zeros(T, B, dtype=torch.long, device=device) if grouped else None
        self.t = 0

    def add(self, obs, state, starts, actions, log_probs, values, rewards, dones) -> None:
        t = self.t
        self.obs[t], self.states[t], self.starts[t] = obs, state, starts
        self.actions[t], self.log_probs[t], self.values[t] = actions, log_probs, values
        self.rewards[t], self.dones[t] = rewards, dones.float()
        self.t += 1

    def add_labels(self, labels: torch.Tensor, weights: torch.Tensor) -> None:
        """The reference's actions for the step ``add`` stores next, and how much each row learns them (0: not)."""
        self.labels[self.t], self.label_weights[self.t] = labels, weights.float()

    def add_groups(self, groups: torch.Tensor) -> None:
        """Each row's gait index for the step ``add`` stores next."""
        self.groups[self.t] = groups

    def compute_returns(self, last_value: torch.Tensor, gamma: float, lam: float) -> None:
        """GAE(lambda). Episode ends cut the return; time-outs were bootstrapped into their reward."""
        advantage = torch.zeros(self.num_envs, device=self.values.device)
        for t in reversed(range(self.steps)):
            next_value = last_value if t == self.steps - 1 else self.values[t + 1]
            live = 1.0 - self.dones[t]
            delta = self.rewards[t] + gamma * next_value * live - self.values[t]
            advantage = delta + gamma * lam * live * advantage
            self.advantages[t] = advantage
        self.returns = self.advantages + self.values
        self.t = 0

    def sequences(self, length: int) -> SequenceBatch:
        """Cut every environment's rollout into ``steps / length`` sequences; column n = chunk * B + env."""
        T, B = self.steps, self.num_envs
        if T % length:
            raise ValueError(f"rollout length {T} is not a multiple of the sequence length {length}")
        chunks = T // length

        def cut(x: torch.Tensor) -> torch.Tensor:
            rest = x.shape[2:]
            return x.reshape(chunks, length, B, *rest).transpose(0, 1).reshape(length, chunks * B, *rest)

        state0 = self.states.reshape(chunks, length, B, -1)[:, 0].reshape(chunks * B, -1)
        labelled = (None, None) if self.labels is None else (cut(self.labels), cut(self.label_weights))
        return SequenceBatch(cut(self.obs), cut(self.actions), cut(self.log_probs), cut(self.values),
                             cut(self.returns), cut(self.advantages), cut(self.starts), state0, *labelled,
                             None if self.groups is None else cut(self.groups))
