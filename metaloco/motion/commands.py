"""Command timelines: what the robot is told to do, and from when. A timeline is a tuple of ``Entry(t, vx, wz, vy,
gait)``, each command holding from its time ``t`` (s, the first at 0) until the next: forward and lateral speed
(m/s, base heading frame, lateral to the left), turning rate (rad/s) and a gait (None: the policy's own choice,
its moving gait, or stand below its threshold).

Written as text: ``"0:0,0;2:0.5,0;5:0.5,0.6;8:0,0"`` (entries separated by ``;`` or new lines; ``#`` starts a
comment), on the command line or in a file. An entry is ``t:vx,wz`` or ``t:vx,vy,wz``, optionally followed by a
gait name (``2:0.3,0,walk``); ``t:stand`` stands."""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

from metaloco import MetalocoError
from metaloco.motion.gait import GAITS


class Entry(NamedTuple):
    t: float
    vx: float
    wz: float
    vy: float = 0.0
    gait: str | None = None


Timeline = tuple[Entry, ...]
VX_LIMIT = 1.5  # m/s
VY_LIMIT = 1.0  # m/s
WZ_LIMIT = 2.0  # rad/s


def constant(vx: float, wz: float, vy: float = 0.0, gait: str | None = None) -> Timeline:
    """One command for the whole run."""
    return (Entry(0.0, float(vx), float(wz), float(vy), gait),)


def check_command(vx: float, wz: float, vy: float = 0.0, gait: str | None = None) -> None:
    if not -VX_LIMIT <= vx <= VX_LIMIT:
        raise MetalocoError(f"forward speed {vx:g} is out of range (-{VX_LIMIT:g}..{VX_LIMIT:g} m/s)")
    if not -VY_LIMIT <= vy <= VY_LIMIT:
        raise MetalocoError(f"lateral speed {vy:g} is out of range (-{VY_LIMIT:g}..{VY_LIMIT:g} m/s)")
    if not -WZ_LIMIT <= wz <= WZ_LIMIT:
        raise MetalocoError(f"turning rate {wz:g} is out of range (-{WZ_LIMIT:g}..{WZ_LIMIT:g} rad/s)")
    if gait is not None and gait not in GAITS:
        raise MetalocoError(f"unknown gait '{gait}'; known: {', '.join(GAITS)}")
    if gait == "stand" and (vx or vy or wz):
        raise MetalocoError("the stand gait takes no speed (write t:stand)")


def parse_entry(item: str) -> Entry:
    """One ``t:vx,wz[,gait]``, ``t:vx,vy,wz[,gait]`` or ``t:stand``."""
    t, sep, rest = item.partition(":")
    tokens = [x.strip() for x in rest.split(",")] if sep else []
    gait = tokens.pop() if tokens and tokens[-1] in GAITS else None
    try:
        values = [float(x) for x in tokens]
        time = float(t)
    except ValueError:
        values, time = [], None
    if time is None or not (len(values) in (2, 3) or (not values and gait == "stand")):
        raise MetalocoError(f"command '{item}' is not t:vx,wz or t:vx,vy,wz (optionally then a gait: "
                            f"{', '.join(GAITS)}), e.g. 2:0.5,0 or 2:0.3,0.2,0,walk or 2:stand")
    vx, vy, wz = (0.0, 0.0, 0.0) if not values else (values[0], 0.0, values[1]) if len(values) == 2 else values
    check_command(vx, wz, vy, gait)
    return Entry(time, vx, wz, vy, gait)


def parse_timeline(text: str) -> Timeline:
    """A timeline from its text, or from the file ``text`` names (module docstring)."""
    source = text
    if Path(text).is_file():
        source = Path(text).read_text()
    entries = []
    for raw in source.replace("\n", ";").split(";"):
        item = raw.split("#", 1)[0].strip()
        if item:
            entries.append(parse_entry(item))
    if not entries:
        raise MetalocoError(f"no commands in '{text}' (expected t:vx,wz entries, e.g. 0:0,0;2:0.5,0)")
    if entries[0].t != 0:
        raise MetalocoError(f"the first command must start at 0 s, not {entries[0].t:g}")
    times = [e.t for e in entries]
    if any(b <= a for a, b in zip(times, times[1:])):
        raise MetalocoError(f"command times must increase: {', '.join(f'{t:g}' for t in times)}")
    return tuple(entries)


def command_at(timeline: Timeline, t: float) -> Entry:
    """The entry in force at time ``t``."""
    current = timeline[0]
    for entry in timeline:
        if entry.t <= t + 1e-9:
            current = entry
    return current
