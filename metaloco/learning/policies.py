"""Actor-critic policies: GRU (the MetaLoco policy), MLP, and MLP over a history of observations.

All share one interface with an explicit state in and out (zero-sized for the MLP), so training, export
and deployment treat them alike. Actor and critic each own a memory of the same kind (the critic's GRU
is separate, so value learning does not shape the actor's memory); the state tensor is
``[actor_state, critic_state]``. The action distribution is a Gaussian with a state-independent log-std
that starts at -1. Observations are normalized inside the policy.

An asymmetric critic (``privileged_dim`` > 0) reads the observation followed by privileged inputs the actor
never sees (``envs.config.PRIVILEGED``); training passes that longer vector, the actor takes its leading
``obs_dim`` values, and ``actor_step`` (export, deployment, evaluation) takes either.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from metaloco import MetalocoError
from metaloco.learning.distributed import World
from metaloco.learning.memory import GRUMemory, HistoryMemory, NoMemory
from metaloco.learning.normalizer import ObsNormalizer

ARCHS = ("gru", "mlp", "mlp_hist")


@dataclass
class PolicyConfig:
    arch: str = "gru"
    hidden_sizes: tuple[int, ...] = (256, 128, 64)
    gru_size: int = 16
    history_length: int = 16
    init_log_std: float = -1.0


def _make_memory(cfg: PolicyConfig, obs_dim: int) -> nn.Module:
    if cfg.arch == "gru":
        return GRUMemory(obs_dim, cfg.gru_size)
    if cfg.arch == "mlp_hist":
        return HistoryMemory(obs_dim, cfg.history_length)
    if cfg.arch == "mlp":
        return NoMemory()
    raise MetalocoError(f"unknown architecture '{cfg.arch}'; known: {', '.join(ARCHS)}")


def _mlp(inp: int, hidden: tuple[int, ...], out: int, out_gain: float) -> nn.Sequential:
    layers: list[nn.Module] = []
    for h in hidden:
        layers += [nn.Linear(inp, h), nn.ELU()]
        inp = h
    last = nn.Linear(inp, out)
    nn.init.orthogonal_(last.weight, out_gain)
    nn.init.zeros_(last.bias)
    return nn.Sequential(*layers, last)


class Head(nn.Module):
    """A memory followed by an MLP on ``[memory output, observation]``."""

    def __init__(self, cfg: PolicyConfig, obs_dim: int, out: int, out_gain: float):
        super().__init__()
        self.memory = _make_memory(cfg, obs_dim)
        width = self.memory.output_size + (obs_dim if self.memory.concat_obs else 0)
        self.mlp = _mlp(width, cfg.hidden_sizes, out, out_gain)

    @torch.no_grad()
    def absorb_normalization(self, old_mean: torch.Tensor, old_scale: torch.Tensor, mean: torch.Tensor,
                             scale: torch.Tensor) -> None:
        """Rescale the layers that read the normalized observation (the GRU's input weights, the MLP's first layer)
        so that the head computes from inputs normalized by ``mean`` and ``scale`` what it computed from inputs
        normalized by ``old_mean`` and ``old_scale``: x_old = (scale x + mean - old_mean) / old_scale."""
        gain, shift = scale / old_scale, (mean - old_mean) / old_scale
        layers = [(self.mlp[0].weight, self.mlp[0].bias, self.memory.output_size)]
        if isinstance(self.memory, GRUMemory):
            layers.append((self.memory.gru.weight_ih_l0, self.memory.gru.bias_ih_l0, 0))
        for weight, bias, first in layers:
            columns = weight[:, first:]
            bias += columns @ shift
            columns *= gain

    @torch.no_grad()
    def scale_output(self, factor: float) -> None:
        """Multiply what the head computes by ``factor`` (its last layer's weights and bias)."""
        last = self.mlp[-1]
        last.weight *= factor
        last.bias *= factor

    def _features(self, mem: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
        return torch.cat((mem, x), dim=-1) if self.memory.concat_obs else mem

    def step(self, x: torch.Tensor, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        mem, state = self.memory.step(x, state)
        return self.mlp(self._features(mem, x)), state

    def sequence(self, x: torch.Tensor, state0: torch.Tensor, starts: torch.Tensor) -> torch.Tensor:
        return self.mlp(self._features(self.memory.sequence(x, state0, starts), x))


class ActorCritic(nn.Module):
    def __init__(self, cfg: PolicyConfig, obs_dim: int, action_dim: int, privileged_dim: int = 0):
        super().__init__()
        self.cfg = cfg
        self.obs_dim, self.action_dim = obs_dim, action_dim
        self.normalizer = ObsNormalizer(obs_dim + privileged_dim)
        self.actor = Head(cfg, obs_dim, action_dim, out_gain=0.01)
        self.critic = Head(cfg, obs_dim + privileged_dim, 1, out_gain=1.0)
        self.log_std = nn.Parameter(torch.full((action_dim,), cfg.init_log_std))
        self.actor_state_size = self.actor.memory.state_size
        self.state_size = self.actor_state_size + self.critic.memory.state_size

    def initial_state(self, batch: int) -> torch.Tensor:
        return torch.zeros(batch, self.state_size, device=self.log_std.device)

    def _split(self, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return state[..., : self.actor_state_size], state[..., self.actor_state_size:]

    def step(self, obs: torch.Tensor, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Action mean (B, A), value (B,) and the next state, for one time step."""
        x = self.normalizer(obs)
        sa, sc = self._split(state)
        mean, sa = self.actor.step(x[..., :self.obs_dim], sa)
        value, sc = self.critic.step(x, sc)
        return mean, value[:, 0], torch.cat((sa, sc), dim=-1)

    def value_step(self, obs: torch.Tensor, critic_state: torch.Tensor) -> torch.Tensor:
        """Value of ``obs`` given the critic state before it (time-out bootstrapping)."""
        value, _ = self.critic.step(self.normalizer(obs), critic_state)
        return value[:, 0]

    def actor_step(self, obs: torch.Tensor, actor_state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Deterministic action and next actor state: what export and deployment run."""
        return self.actor.step(self.normalizer(obs[..., :self.obs_dim]), actor_state)

    def sequence(self, obs: torch.Tensor, state0: torch.Tensor, starts: torch.Tensor):
        """Replay sequences: obs (T, N, D), state0 (N, S), starts (T, N) -> mean (T, N, A), value (T, N)."""
        x = self.normalizer(obs)
        sa, sc = self._split(state0)
        return self.actor.sequence(x[..., :self.obs_dim], sa, starts), self.critic.sequence(x, sc, starts)[..., 0]

    @torch.no_grad()
    def refit_normalizer(self, obs: torch.Tensor, world: World = World()) -> None:
        """Refit the observation statistics to a batch ``obs`` (N, critic's observation) of a new distribution
        (``ObsNormalizer.refit``) and compensate the layers that read them, so the policy and the critic compute
        what they did on every input that neither statistics clip. A warm start's statistics carry the count of its
        whole run and barely move in a new one: on robots the warm start never saw they clip the inputs its
        robots never reached (a knees-forward robot's knee angle, +1.5 rad, read 10 standard deviations from
        a knees-back mean of -1.57 rad), so the policy cannot see them."""
        if self.cfg.arch not in ("gru", "mlp"):
            raise MetalocoError(f"refitting the observation statistics of a '{self.cfg.arch}' policy is not supported")
        old_mean, old_scale = self.normalizer.refit(obs, world)
        mean, scale = self.normalizer.mean, self.normalizer.scale()
        d = self.obs_dim
        self.actor.absorb_normalization(old_mean[:d], old_scale[:d], mean[:d], scale[:d])
        self.critic.absorb_normalization(old_mean, old_scale, mean, scale)

    def distribution(self, mean: torch.Tensor) -> torch.distributions.Normal:
        return torch.distributions.Normal(mean, torch.exp(self.log_std).expand_as(mean))


Layout = tuple[tuple[str, int], ...]


def grow_observation(weights: dict[str, torch.Tensor], policy: ActorCritic, old: Layout, new: Layout,
                     old_critic: Layout | None = None, new_critic: Layout | None = None) -> dict:
    """``weights`` of a policy over observation layout ``old`` made to fit ``policy`` over ``new``, a layout with
    every entry of ``old`` and more (and the critic's layouts, ``old_critic`` and ``new_critic``, when it reads
    privileged inputs too; default: the same as the actor's): the inputs they share keep their weights and
    statistics, the new ones get zero weight (and a mean of 0, a variance of 1), so the grown policy acts and
    values exactly as the old one did until training moves them. GRU and MLP policies (the history policy's stacked
    input is not grown)."""
    if policy.cfg.arch not in ("gru", "mlp"):
        raise MetalocoError(f"growing the observation of a '{policy.cfg.arch}' policy is not supported")
    actor, critic = _input_map(old, new), _input_map(old_critic or old, new_critic or new)
    grown = dict(weights)
    target = policy.state_dict()
    for key, value in weights.items():
        index = critic if not key.startswith("actor.") else actor
        kept = index >= 0
        if key in ("normalizer.mean", "normalizer.var"):
            fill = 1.0 if key.endswith("var") else 0.0
            out = torch.full((len(index),), fill, dtype=value.dtype)
            out[kept] = value[index[kept]]
        elif key.endswith("memory.gru.weight_ih_l0") or key.endswith("mlp.0.weight"):
            obs_from = target[key].shape[1] - len(index)  # columns before the observation's (the memory's output)
            out = value.new_zeros(target[key].shape)
            out[:, :obs_from] = value[:, :obs_from]
            out[:, obs_from + torch.nonzero(kept).squeeze(-1)] = value[:, obs_from + index[kept]]
        else:
            continue
        grown[key] = out
    return grown


def widths(cfg: PolicyConfig) -> tuple[tuple[int, ...], int]:
    """The sizes that shape a policy's weights: its hidden layers', and its GRU's (0 for the other memories)."""
    return tuple(cfg.hidden_sizes), cfg.gru_size if cfg.arch == "gru" else 0


def grow_width(weights: dict[str, torch.Tensor], source: PolicyConfig, policy: ActorCritic) -> dict:
    """``weights`` of a policy of config ``source`` made to fit ``policy``, a GRU or MLP policy of as many hidden layers
    each at least as wide and a GRU at least as large (the observation as ``source``'s: ``grow_observation`` grows
    that): every old unit keeps its weights and reads no new unit (a new GRU unit reaches no old unit's gates), the new
    units take a fresh policy's initial weights (the output layer reads them at zero weight), so the wider policy acts
    and values exactly as the old one did until training moves them. The fresh weights are drawn with a fixed seed:
    a checkpoint grows the same way every time (a resumed run checks its teachers' digests)."""
    target = policy.cfg
    if target.arch not in ("gru", "mlp") or source.arch != target.arch:
        raise MetalocoError(f"widening a '{source.arch}' policy into a '{target.arch}' one is not supported")
    (hidden, memory), (hidden_new, memory_new) = widths(source), widths(target)
    if len(hidden) != len(hidden_new) or any(a > b for a, b in zip(hidden, hidden_new)) or memory > memory_new:
        gru = target.arch == "gru"
        raise MetalocoError(f"a policy of hidden layers {list(hidden)}{f' and a GRU of {memory}' if gru else ''} "
                            f"widens only into as many layers, each as wide or wider"
                            f"{' (and a GRU as large or larger)' if gru else ''}; got {list(hidden_new)}"
                            f"{f' and a GRU of {memory_new}' if gru else ''}")
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(0)
        init = ActorCritic(target, policy.obs_dim, policy.action_dim,
                           policy.normalizer.mean.numel() - policy.obs_dim).state_dict()
    grown = dict(weights)
    for key, value in weights.items():
        head, _, name = key.partition(".")
        fresh = init[key]
        if head not in ("actor", "critic") or value.shape == fresh.shape:
            continue
        # the layers that read the observation keep its old width (``grow_observation`` grows it after)
        if name == "mlp.0.weight":  # columns: [memory output, observation]
            fresh = fresh[:, :memory_new + value.shape[1] - memory]
        elif name == "memory.gru.weight_ih_l0":
            fresh = fresh[:, :value.shape[1]]
        out = fresh.clone()
        if name.startswith("memory.gru."):  # gates stacked [reset, update, new], each gru_size rows
            for gate in range(3):
                rows = slice(gate * memory_new, gate * memory_new + memory)
                src = value[gate * memory:(gate + 1) * memory]
                if name.startswith("memory.gru.weight_hh"):  # an old unit reads no new unit
                    out[rows] = 0.0
                    out[rows, :memory] = src
                else:  # input weights and biases: the observation is the same
                    out[rows] = src
        elif name.endswith("weight"):
            rows, cols = value.shape
            if name == "mlp.0.weight":
                out[:rows] = 0.0
                out[:rows, :memory] = value[:, :memory]
                out[:rows, memory_new:] = value[:, memory:]
            else:
                out[:rows, cols:] = 0.0  # an old unit reads no new unit of the layer before
                out[:rows, :cols] = value
        else:  # a bias
            out[:len(value)] = value
        grown[key] = out
    return grown


def _input_map(old: Layout, new: Layout) -> torch.Tensor:
    """For each input of layout ``new``, its index in layout ``old`` (-1: new)."""
    starts, at = {}, 0
    for name, size in old:
        starts[name] = (at, size)
        at += size
    missing = [name for name in starts if name not in dict(new)]
    if missing:
        raise MetalocoError(f"the new observation lacks {', '.join(missing)}: it must hold every old input")
    source = []
    for name, size in new:
        first, old_size = starts.get(name, (-1, size))
        if old_size != size:
            raise MetalocoError(f"observation input '{name}' changed size ({old_size} -> {size})")
        source += [first + i if first >= 0 else -1 for i in range(size)]
    return torch.tensor(source)
