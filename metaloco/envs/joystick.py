"""The training joystick: the commands episodes start with and change to inside them (``JoystickConfig``).

A command is ``(vx, vy, wz, gait)``. Forward speed and turning rate are drawn uniformly from ``EnvConfig``'s
ranges, the lateral speed from ``JoystickConfig.vy_range``; each axis is zeroed in its ``zero_share`` of the draws
(as MuJoCo Playground does: commands along one axis at a time are what a joystick mostly sends), and
``stand_share`` of them are zero altogether. The gait is ``EnvConfig.gait`` or, in ``gait_share`` of the draws, one
of ``JoystickConfig.gaits``, its speeds and turning rate scaled by ``gait_command_scale`` (the other gaits are
asked for at the walking speeds they are used at, not at the trot's sprint), picked uniformly or, in
``hard_gait_share`` of those draws, by the robot's recent falls at each gait (``gait_weights``). A command drawn
anew inside an episode (``change_share``) is zero in ``stop_share`` of the draws instead: stopping from a walk is
where a standing robot drifts (the joystick line's v14 at 25 M samples, 40 unseen robots: 0.9 cm over the field's
10 s stand when it stood from the start, 3.4-3.7 cm after 2 s at 0.2-0.4 m/s, a creep along the walk's direction),
and with ``stand_share`` 0.1 about one episode in sixteen stops once.

Standing is a gait: below ``stand_below`` (speed and turning rate both) the command's gait is ``stand`` (every
foot in stance, the base still), so a zero command asks for a robot that stands rather than one that marches in
place. Peers reach for a reward instead (Playground's ``stand_still`` joint-motion penalty at a zero command) or
a share of zero commands (Isaac Lab 2%, mjlab 10%); here the reference itself stands, so the imitation reward
already asks for it, and ``stand_share`` makes sure the policy sees it.

Each feature draws random numbers only when it is on, so a configuration without them draws exactly the
commands it drew before they existed.
"""

from __future__ import annotations

from collections.abc import Callable

import torch

from metaloco.envs.config import EnvConfig
from metaloco.motion.gait import GAIT_NAMES, GAITS, start_clock, switch_due
from metaloco.motion.reference import gait_index

Uniform = Callable[[int, float, float], torch.Tensor]
STAND = gait_index("stand")


def draw_commands(cfg: EnvConfig, k: int, uniform: Uniform, change: bool = False,
                  lateral: torch.Tensor | None = None,
                  gait_weights: Callable[[torch.Tensor], torch.Tensor] | None = None) -> tuple[torch.Tensor, ...]:
    """``k`` commands ``(vx, vy, wz, gait)`` (gait: long indices into ``GAIT_NAMES``), before the reach rule;
    ``change``: drawn inside episodes (``JoystickConfig.stop_share``); ``lateral`` (k,) bool: the rows that may have a
    lateral speed (None: all), the others have none (the standing rule then reads the command they get);
    ``gait_weights`` maps ``JoystickConfig.gaits``' indices (n,) to each row's weights of them (k, n), for the
    ``hard_gait_share`` of the gait draws (needed when that share is set)."""
    j = cfg.joystick
    stand_share = j.stop_share if change and j.stop_share is not None else j.stand_share
    vx, wz = uniform(k, *cfg.v_cmd_range), uniform(k, *cfg.w_cmd_range)
    vy = uniform(k, *j.vy_range) if j.vy_range != (0.0, 0.0) else torch.zeros_like(vx)
    if lateral is not None:
        vy = torch.where(lateral, vy, 0.0)
    if any(j.zero_share):
        vx, vy, wz = (torch.where(uniform(k, 0.0, 1.0) < share, 0.0, axis) if share > 0 else axis
                      for axis, share in zip((vx, vy, wz), j.zero_share))
    if stand_share > 0:
        still = uniform(k, 0.0, 1.0) < stand_share
        vx, vy, wz = (torch.where(still, 0.0, axis) for axis in (vx, vy, wz))
    gait = torch.full((k,), gait_index(cfg.gait), dtype=torch.long, device=vx.device)
    if j.gait_share > 0:
        others = torch.tensor([gait_index(g) for g in j.gaits], device=vx.device)
        pick = (uniform(k, 0.0, 1.0) * len(others)).long().clamp(max=len(others) - 1)
        if j.hard_gait_share > 0:
            if gait_weights is None:
                raise ValueError("hard_gait_share needs each row's gait weights")
            cdf = gait_weights(others).cumsum(-1)
            weighted = (uniform(k, 0.0, 1.0)[:, None] * cdf[:, -1:] >= cdf).sum(-1).clamp(max=len(others) - 1)
            pick = torch.where(uniform(k, 0.0, 1.0) < j.hard_gait_share, weighted, pick)
        gait = torch.where(uniform(k, 0.0, 1.0) < j.gait_share, others[pick], gait)
        if j.gait_command_scale != 1.0:
            other = gait != gait_index(cfg.gait)
            vx, vy, wz = (torch.where(other, axis * j.gait_command_scale, axis) for axis in (vx, vy, wz))
    gait = standing_gait(cfg, vx, vy, wz, gait)
    return (*zero_if_standing(gait, vx, vy, wz), gait)


def standing_gait(cfg: EnvConfig, vx: torch.Tensor, vy: torch.Tensor, wz: torch.Tensor,
                  gait: torch.Tensor) -> torch.Tensor:
    """``gait``, with ``stand`` where the command is below ``stand_below`` (a command to stand zeroes the speeds:
    ``zero_if_standing``)."""
    below = cfg.joystick.stand_below
    if below <= 0:
        return gait
    still = (torch.hypot(vx, vy) < below) & (wz.abs() < below)
    return torch.where(still, STAND, gait)


def zero_if_standing(gait: torch.Tensor, *axes: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """The command axes, zero where the gait is ``stand`` (standing means not moving)."""
    return tuple(torch.where(gait == STAND, 0.0, axis) for axis in axes)


def switch_ready(clock: torch.Tensor, gait: torch.Tensor, dt: float, period: torch.Tensor) -> torch.Tensor:
    """Rows whose gait clock (``clock`` s, at ``gait``) passed one of their gait's switch points during the last
    ``dt`` s (``Gait.switch_points``; the stand gait: always). ``period``: each gait's (``GaitTable.period``)."""
    now = clock / period[gait]
    before = now - dt / period[gait]
    ready = torch.zeros_like(now, dtype=torch.bool)
    for g, name in enumerate(GAIT_NAMES):
        ready |= (gait == g) & (switch_due(GAITS[name], before, now) > 0)
    return ready


def gait_clock(clock: torch.Tensor, old: torch.Tensor, new: torch.Tensor, period: torch.Tensor) -> torch.Tensor:
    """The gait clock (s) rows start ``new`` from when switching from ``old`` at ``clock``: the new gait's switch
    point nearest the running clock's cycle (``start_clock``); rows that keep their gait keep their clock."""
    cycles = clock / period[old]
    for g, name in enumerate(GAIT_NAMES):
        clock = torch.where((new != old) & (new == g), start_clock(GAITS[name], cycles) * period[g], clock)
    return clock


def draw_change_steps(cfg: EnvConfig, k: int, uniform: Uniform, device: torch.device) -> torch.Tensor:
    """The step (k,) at which each starting episode's command is drawn anew (-1: never), ``change_share`` of them
    at a uniform step inside the episode."""
    share = cfg.joystick.change_share
    if share <= 0:
        return torch.full((k,), -1, dtype=torch.long, device=device)
    step = (uniform(k, 1.0, cfg.episode_length - 1.0)).long()
    return torch.where(uniform(k, 0.0, 1.0) < share, step, -1)
