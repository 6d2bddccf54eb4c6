"""Gait planner (SPEC 5): per-leg contact phase as a pure function of time. No robot parameters.

Phase ``phi`` in ``[-pi, pi)``: swing is ``[-pi, 0)``, stance ``[0, pi)``. It advances piecewise linearly so
stance lasts ``duty * period`` and swing ``(1 - duty) * period``. Works on numpy arrays and torch tensors
alike (plain arithmetic only), so the deployed controller runs it without torch.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from metaloco import MetalocoError


@dataclass(frozen=True)
class Gait:
    name: str
    period: float
    duty: float
    offsets: tuple[float, float, float, float]
    """Per-leg phase offsets as fractions of the period, legs FR, FL, RR, RL."""
    sway: float = 0.0
    """Peak lateral sway of the reference base, as a fraction of the stance's half width (``sway_weights``)."""

    def cycle(self, t):
        """Fraction of the gait cycle for each leg: ``t`` (...) -> (..., 4) in [0, 1). Swing comes first."""
        return ((t[..., None] / self.period) + _as_like(self.offsets, t)) % 1.0

    def phase(self, t):
        """Contact phase per leg in ``[-pi, pi)``: (...) -> (..., 4)."""
        return self.phase_of_cycle(self.cycle(t))

    def phase_of_cycle(self, c):
        """Contact phase in ``[-pi, pi)`` of cycle fractions ``c`` (from ``cycle``)."""
        if self.duty >= 1.0:
            return c * 0.0 + math.pi / 2  # stand: always mid-stance
        swing_frac = 1.0 - self.duty
        in_swing = (c < swing_frac) * 1.0
        swing_phase = -math.pi + math.pi * c / swing_frac
        stance_phase = math.pi * (c - swing_frac) / self.duty
        return in_swing * swing_phase + (1.0 - in_swing) * stance_phase

    def contact(self, t):
        """1.0 where the leg is in stance: (...) -> (..., 4)."""
        return (self.phase(t) >= 0) * 1.0

    def to_dict(self) -> dict:
        return {"name": self.name, "period": self.period, "duty": self.duty, "offsets": list(self.offsets),
                "sway": self.sway}

    @property
    def flight(self) -> bool:
        """Every leg swings at once (one shared cycle, duty below 1: the pronk): the body flies through the swing."""
        return self.duty < 1.0 and len(set(self.offsets)) == 1

    @property
    def sway_weights(self) -> tuple[float, float, float, float]:
        """Per-leg weights ``w`` of the base's lateral sway: ``sway(c) = sum_i w_i cos 2 pi (c_i - (1 - duty) / 2)``
        in stance half widths, ``c_i`` each leg's cycle fraction (``cycle``), so that the base moves away from the
        side whose feet are in the air: the first harmonic of each leg's swing, counted + for a right leg and - for
        a left one, scaled to a peak of ``sway``. A gait whose sides swing alike (the trot, bound and pronk) has no
        first harmonic and so no sway. In the walk the two right legs swing one after the other, then the two left
        ones, and a sway of 0.3 keeps the base over the three feet down (statically stable). In the pace a side's
        two legs swing together for a quarter of a second: no sway keeps the base over a line of two feet, and
        0.2 is the periodic orbit of a linear inverted pendulum of a Go1's height on alternating supports, whose
        centre of mass comes to within 0.79 of a half width of its stance feet at mid-stance (``reference.py``)."""
        side = (1.0, -1.0, 1.0, -1.0)  # FR, FL, RR, RL: right legs +
        re = sum(s * math.cos(2 * math.pi * o) for s, o in zip(side, self.offsets))
        im = sum(s * math.sin(2 * math.pi * o) for s, o in zip(side, self.offsets))
        norm = math.hypot(re, im)
        if self.sway == 0.0 or self.duty >= 1.0 or norm < 1e-9:
            return (0.0, 0.0, 0.0, 0.0)
        return tuple(self.sway * s / norm for s in side)

    def lateral_sway(self, clock):
        """The base's lateral sway (to the left, in stance half widths) at gait clock fractions ``clock``
        (``t / period``, any shape); numpy or torch alike."""
        total = clock * 0.0
        for w, o in zip(self.sway_weights, self.offsets):
            if w:
                total = total + w * _apply("cos", 2 * math.pi * (clock + o - (1.0 - self.duty) / 2))
        return total

    @property
    def switch_points(self) -> tuple[float, ...]:
        """Clock fractions (of ``t / period``, in [0, 1)) at which every foot is on the ground: each leg is in
        stance or just starting its swing. A gait change takes effect at one of these (``switch_due``), so no
        reference foot jumps out of the air or into it, nor the base sideways: a swaying gait changes where its sway
        is zero. The stand gait has every instant (an empty tuple)."""
        if self.duty >= 1.0:
            return ()
        swing = 1.0 - self.duty
        points = sorted({round(-o % 1.0, 9) for o in self.offsets})
        return tuple(p for p in points if all(_on_ground((p + o) % 1.0, swing) for o in self.offsets)
                     and abs(self.lateral_sway(p)) < 1e-9)


def _apply(name: str, x):
    """numpy's or torch's elementwise function ``name`` (``sin``, ``cos``) of ``x``, whichever ``x`` is."""
    if hasattr(x, name):
        return getattr(x, name)()
    import numpy as np

    return getattr(np, name)(x)


def swing_lift(phase):
    """A swinging foot's height above its ground line as a fraction of the swing's apex, from its contact phase:
    the reference's bump ``(1 - cos 2 pi s) / 2`` at swing fraction ``s = (phase + pi) / pi``, which is
    ``sin(phase)^2``; 0 in stance. numpy or torch alike."""
    sine = _apply("sin", phase)
    return (phase < 0) * sine * sine


_SWITCH_EPS = 1e-5  # cycles


def _on_ground(cycle: float, swing: float) -> bool:
    return cycle < 1e-9 or cycle > 1.0 - 1e-9 or cycle >= swing - 1e-9


def switch_due(gait: Gait, clock_before, clock_now):
    """1.0 where the gait clock (``t / period``) passed one of ``gait``'s switch points in ``(clock_before,
    clock_now]`` (always for the stand gait), else 0.0. numpy or torch alike. Clocks that land on a point within
    ``_SWITCH_EPS`` count as there, so float32 and float64 clocks (environment and controller) agree."""
    due = clock_now * 0.0 + (0.0 if gait.switch_points else 1.0)
    for p in gait.switch_points:
        ahead = (p - clock_before) % 1.0  # how far the clock had to run from clock_before to read p
        due = due + (ahead > _SWITCH_EPS) * (ahead <= clock_now - clock_before + _SWITCH_EPS) * 1.0
    return (due > 0) * 1.0


def start_clock(gait: Gait, clock):
    """The clock (``t / period``) a gait starts from when switched to at ``clock``: its switch point nearest
    the running clock, so a standing robot starts on the pair whose turn the clock says it is (the stand gait
    keeps the clock as it is). numpy or torch alike."""
    if not gait.switch_points:
        return clock
    base = clock - clock % 1.0
    best = None
    for p in gait.switch_points + (gait.switch_points[0] + 1.0,):
        candidate = base + p
        if best is None:
            best = candidate
        else:
            closer = (abs(candidate - clock) < abs(best - clock)) * 1.0
            best = closer * candidate + (1.0 - closer) * best
    return best


@functools.lru_cache(maxsize=64)
def _torch_constant(values: tuple, dtype, device):
    import torch

    return torch.tensor(values, dtype=dtype, device=device)


def _as_like(values, like):
    """``values`` as an array of ``like``'s kind (numpy or torch) and dtype."""
    if hasattr(like, "new_tensor"):
        return _torch_constant(tuple(values), like.dtype, like.device)
    import numpy as np

    return np.asarray(values, dtype=getattr(like, "dtype", float))


GAITS = {
    "trot": Gait("trot", 0.5, 0.5, (0.0, 0.5, 0.5, 0.0)),
    "stand": Gait("stand", 0.5, 1.0, (0.0, 0.0, 0.0, 0.0)),
    "walk": Gait("walk", 0.8, 0.75, (0.0, 0.5, 0.75, 0.25), sway=0.3),
    "pace": Gait("pace", 0.5, 0.5, (0.0, 0.5, 0.0, 0.5), sway=0.2),
    "bound": Gait("bound", 0.4, 0.5, (0.0, 0.0, 0.5, 0.5)),
    "pronk": Gait("pronk", 0.4, 0.5, (0.0, 0.0, 0.0, 0.0)),
}


GAIT_NAMES = tuple(GAITS)
"""The gaits in their command order (a gait command is an index into this; keys 1-6 of ``play --interactive``)."""


def get_gait(name: str) -> Gait:
    if name not in GAITS:
        raise MetalocoError(f"unknown gait '{name}'; known: {', '.join(GAITS)}")
    return GAITS[name]
