"""Command timelines: what the robot is told to do, and from when. A timeline is a tuple of ``(t, vx, wz)``, each
command holding from its time ``t`` (s, the first at 0) until the next: forward speed (m/s, base heading) and
turning rate (rad/s). Written as text: ``"0:0,0;2:0.5,0;5:0.5,0.6;8:0,0"`` (``t:vx,wz`` entries separated by ``;``
or new lines; ``#`` starts a comment), on the command line or in a file."""

from __future__ import annotations

from pathlib import Path

from metaloco import MetalocoError

Timeline = tuple[tuple[float, float, float], ...]
VX_LIMIT = 1.5  # m/s
WZ_LIMIT = 2.0  # rad/s


def constant(vx: float, wz: float) -> Timeline:
    """One command for the whole run."""
    return ((0.0, float(vx), float(wz)),)


def check_command(vx: float, wz: float) -> None:
    if not -VX_LIMIT <= vx <= VX_LIMIT:
        raise MetalocoError(f"forward speed {vx:g} is out of range (-{VX_LIMIT:g}..{VX_LIMIT:g} m/s)")
    if not -WZ_LIMIT <= wz <= WZ_LIMIT:
        raise MetalocoError(f"turning rate {wz:g} is out of range (-{WZ_LIMIT:g}..{WZ_LIMIT:g} rad/s)")


def parse_timeline(text: str) -> Timeline:
    """A timeline from its text, or from the file ``text`` names (module docstring)."""
    source = text
    if Path(text).is_file():
        source = Path(text).read_text()
    entries = []
    for raw in source.replace("\n", ";").split(";"):
        item = raw.split("#", 1)[0].strip()
        if not item:
            continue
        t, _, rest = item.partition(":")
        try:
            vx, wz = (float(x) for x in rest.split(","))
            entry = (float(t), vx, wz)
        except ValueError:
            raise MetalocoError(f"command '{item}' is not t:vx,wz (e.g. 2:0.5,0)") from None
        check_command(entry[1], entry[2])
        entries.append(entry)
    if not entries:
        raise MetalocoError(f"no commands in '{text}' (expected t:vx,wz entries, e.g. 0:0,0;2:0.5,0)")
    if entries[0][0] != 0:
        raise MetalocoError(f"the first command must start at 0 s, not {entries[0][0]:g}")
    times = [e[0] for e in entries]
    if any(b <= a for a, b in zip(times, times[1:])):
        raise MetalocoError(f"command times must increase: {', '.join(f'{t:g}' for t in times)}")
    return tuple(entries)


def command_at(timeline: Timeline, t: float) -> tuple[float, float]:
    """The ``(vx, wz)`` in force at time ``t``."""
    current = timeline[0]
    for entry in timeline:
        if entry[0] <= t + 1e-9:
            current = entry
    return current[1], current[2]
