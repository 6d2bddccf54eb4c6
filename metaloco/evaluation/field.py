"""The field test (``eval --protocol field``): what an operator does with a robot, beyond the paper's straight walk.

Every episode runs in a batched LocomotionEnv as the paper's protocols do (a slot pinned to one robot, reference
state at a random phase, the deterministic policy with a zero recurrent state at the start, no randomization),
under a command timeline, on a scene of ``metaloco.terrain.scenes``; each row runs ``EPISODES_PER_ROW`` episodes
(fewer when ``eval --episodes`` says so, but one per robot at least) with the robots in turn (40 unseen robots: one
each; one ``--robot``: 40 with their own phases and layouts).
Each step's state is recorded and the rows are scored from those traces by the pure functions below. Rows:

- ``terrain/<kind>/<level>``: walk at ``FIELD_SPEED`` toward the scene (its feature begins 0.5 m ahead); success:
  the base got ``TERRAIN_DISTANCE`` m ahead without a fall within ``TERRAIN_SECONDS``; score: the speed made good
  (distance over the time to reach it, or over the time walked) over the command;
- ``yaw/<w>`` and ``yaw/<w>/vx0.4``: turn at ``w`` rad/s standing and walking; score: mean ``|yaw rate - w|``
  after ``YAW_SETTLE_S``; success: survived with that within ``YAW_TOLERANCE``;
- ``lateral/<v>``: sideways at ``v`` m/s; score: mean ``|v_lateral - command|`` after ``TRACK_SETTLE_S``; success:
  survived with that within ``LATERAL_TOLERANCE``; "not supported" for a policy without a lateral command;
- ``forward/<v>``: straight at ``v`` m/s (the robot's reach where lower); score: mean ``|vx - command|`` after
  ``TRACK_SETTLE_S``; success: survived with that within ``FORWARD_TOLERANCE``;
- ``gait/<name>/<v>``: each moving gait at ``v`` m/s; score: the contact schedule matched (the share of foot samples
  after ``TRACK_SETTLE_S`` where a foot is on the ground exactly when its phase says stance); success: survived,
  matched at least ``GAIT_MATCH`` and tracked within ``FORWARD_TOLERANCE``. Robots whose reach at that gait is
  below ``v`` are not commanded it (the reach rule): their episodes leave the row, counted in ``beyond_reach``;
  ``feet_down_mid_swing``: the share of each whole swing's middle half with the foot down (``feet_down_mid_swing``);
- ``gait_switch``: walking at ``SWITCH_SPEED`` through every ordered pair of moving gaits (``switch_timeline``);
  success: survived;
- ``stand``: ``STAND_WALK_S`` of walking, then a zero command; over ``STAND_S`` after ``STAND_SETTLE_S``: the base's
  drift (m, start to end), foot lift-offs (a foot rising more than ``LIFT_OFF`` m above the ground under it) and
  the base height error against the nominal height; success: survived with no lift-off, drift within
  ``STAND_DRIFT`` and height error within ``STAND_HEIGHT``;
- ``sequence``: stand, walk, turn, walk back, stand (``SEQUENCE``); per segment the tracking and the time to
  settle after the change; success: survived and every change settled within ``SETTLE_LIMIT_S``.

The success thresholds of the yaw, stand and sequence rows are the joystick issue's targets.

Reproducibility: the same policy, robots and row selection (``--field-rows``) give the same numbers to the last digit.
The episodes' seeds (phases, layouts, rough scenes) follow their place in the selection and their batch's, so a row
run with others can differ from the same row alone by a few episodes (the joystick line's stand at 15 M samples:
survival 1.000 among the gait rows, 0.975 alone).

Settling: speeds are smoothed by a centred mean over one gait period (the trot's own oscillation cancels and no
lag is added); a change has settled at the first moment after which, to the end of its segment, the smoothed
forward speed stays within ``SETTLE_TOLERANCE[0]`` of the command and the yaw rate within ``SETTLE_TOLERANCE[1]``.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass, fields, replace

import mujoco
import numpy as np
import torch

from metaloco import MetalocoError
from metaloco.envs.config import EnvConfig, RandomizationConfig, TerrainConfig
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.envs.math import roll_pitch_yaw, to_heading
from metaloco.learning.policies import ActorCritic
from metaloco.motion.commands import Entry, Timeline, constant
from metaloco.motion.gait import get_gait
from metaloco.motion.reference import gait_index
from metaloco.robots.mjcf import robot_xml
from metaloco.robots.spec import RobotSpec, within_real_proportions
from metaloco.sim.backend import make_backend, model_structure
from metaloco.terrain.floor import set_heights, with_field
from metaloco.terrain.ground import heights_above
from metaloco.terrain.scenes import FIELD_GRID, Terrain, field_terrains

FIELD_SPEED = 0.4  # m/s: the terrain rows' command
TERRAIN_DISTANCE = 4.0  # m ahead of the start
TERRAIN_SECONDS = 20.0
YAW_RATES = (-1.0, -0.6, -0.3, 0.3, 0.6, 1.0)  # rad/s
YAW_FORWARD = 0.4  # m/s: the walking yaw rows' forward command
YAW_SECONDS = 5.0
YAW_SETTLE_S = 1.0
YAW_TOLERANCE = 0.1  # rad/s
LATERAL_SPEEDS = (-0.4, -0.2, 0.2, 0.4)  # m/s
FORWARD_SPEEDS = (-1.0, -0.7, 0.7, 1.0, 1.5)  # m/s; the walk test has 0.1-0.4
MOVING_GAITS = ("trot", "walk", "pace", "bound", "pronk")
GAIT_SPEEDS = (0.2, 0.5)  # m/s
TRACK_SECONDS, TRACK_SETTLE_S = 6.0, 1.0
LATERAL_TOLERANCE, FORWARD_TOLERANCE = 0.08, 0.1  # m/s
GAIT_MATCH = 0.85
SWITCH_SPEED, SWITCH_SEGMENT_S = 0.3, 1.5
STAND_WALK_S, STAND_SETTLE_S, STAND_S = 2.0, 1.0, 10.0
LIFT_OFF = 0.01  # m above the ground
STAND_DRIFT, STAND_HEIGHT = 0.02, 0.01  # m
SEQUENCE = ((0.0, 0.0, 0.0), (2.0, 0.5, 0.0), (5.0, 0.5, 0.6), (8.0, -0.3, 0.0), (11.0, 0.0, 0.0))
"""(from t s, vx m/s, wz rad/s): stand, walk, turn while walking, walk back, stand."""
SEQUENCE_SECONDS = 14.0
SETTLE_TOLERANCE = (0.1, 0.15)  # m/s, rad/s
SETTLE_LIMIT_S = 1.0
EPISODES_PER_ROW = 40
BATCH_SIZE = 256


@dataclass(frozen=True)
class Task:
    """One row: a command timeline (``motion.commands.Entry``, ...) of ``seconds`` on a terrain."""

    name: str
    group: str  # terrain | yaw | lateral | forward | gait | gait_switch | stand | sequence
    timeline: Timeline
    seconds: float
    terrain: Terrain = Terrain("flat")


def field_tasks() -> list[Task]:
    """Every row of the field protocol, in report order."""
    tasks = [Task(f"terrain/{t.name}", "terrain", constant(FIELD_SPEED, 0.0), TERRAIN_SECONDS, t)
             for t in field_terrains()]
    for vx in (0.0, YAW_FORWARD):
        tasks += [Task(f"yaw/{w:+g}" + (f"/vx{vx:g}" if vx else ""), "yaw", constant(vx, w), YAW_SECONDS)
                  for w in YAW_RATES]
    tasks += [Task(f"lateral/{v:+g}", "lateral", constant(0.0, 0.0, vy=v), TRACK_SECONDS) for v in LATERAL_SPEEDS]
    tasks += [Task(f"forward/{v:+g}", "forward", constant(v, 0.0), TRACK_SECONDS) for v in FORWARD_SPEEDS]
    tasks += [Task(f"gait/{g}/{v:g}", "gait", constant(v, 0.0, gait=g), TRACK_SECONDS)
              for g in MOVING_GAITS for v in GAIT_SPEEDS]
    switches = switch_timeline()
    tasks.append(Task("gait_switch", "gait_switch", switches, switches[-1].t + SWITCH_SEGMENT_S))
    tasks.append(Task("stand", "stand", (Entry(0.0, FIELD_SPEED, 0.0), Entry(STAND_WALK_S, 0.0, 0.0)),
                      STAND_WALK_S + STAND_SETTLE_S + STAND_S))
    tasks.append(Task("sequence", "sequence", tuple(Entry(*e) for e in SEQUENCE), SEQUENCE_SECONDS))
    return tasks


def select_tasks(selectors: tuple[str, ...] | None) -> list[Task]:
    """The rows ``selectors`` name (``eval --field-rows``), in report order: a group (``gait``, ``stand``), a row
    (``yaw/+0.3``) or the rows under a prefix (``terrain/stairs_up``, ``gait/walk``); None: every row."""
    tasks = field_tasks()
    if selectors is None:
        return tasks
    chosen = [t for t in tasks if any(_selects(s, t) for s in selectors)]
    unknown = [s for s in selectors if not any(_selects(s, t) for t in tasks)]
    if unknown or not selectors:
        groups = ", ".join(dict.fromkeys(t.group for t in tasks))
        raise MetalocoError(f"no field row matches '{','.join(unknown)}': name a group ({groups}), a row (yaw/+0.3) "
                            f"or a prefix (terrain/stairs_up, gait/walk)")
    return chosen


def _selects(selector: str, task: Task) -> bool:
    return selector in (task.group, task.name) or task.name.startswith(selector.rstrip("/") + "/")


def switch_timeline(gaits: tuple[str, ...] = MOVING_GAITS) -> Timeline:
    """Walking at ``SWITCH_SPEED``, a gait every ``SWITCH_SEGMENT_S``, in an order that takes every ordered pair of
    ``gaits`` once (an Euler circuit of the complete directed graph, from and back to the first)."""
    unused = {g: [h for h in gaits if h != g] for g in gaits}
    stack, circuit = [gaits[0]], []
    while stack:  # Hierholzer
        if unused[stack[-1]]:
            stack.append(unused[stack[-1]].pop(0))
        else:
            circuit.append(stack.pop())
    circuit.reverse()
    return tuple(Entry(k * SWITCH_SEGMENT_S, SWITCH_SPEED, 0.0, 0.0, g) for k, g in enumerate(circuit))


def supported(task: Task, env_cfg: EnvConfig) -> str | None:
    """Why a policy of this configuration cannot run ``task`` (None: it can): a lateral command without a lateral
    input, or a gait it was not trained on."""
    if task.group == "lateral" and not any(name == "vy_cmd" for name, _ in env_cfg.layout):
        return "not supported: the policy has no lateral command"
    missing = sorted({e.gait for e in task.timeline if e.gait is not None} - set(env_cfg.trained_gaits))
    if missing:
        return f"not supported: the policy was not trained on {', '.join(missing)}"
    return None


# ---- traces ---------------------------------------------------------------------------------------------------
@dataclass
class Traces:
    """Per episode (E) and control step (T) after the step, while alive: ``alive`` (E, T) marks the samples
    that hold (the robot had not fallen by the end of that step). Velocities in the heading frame, yaw rate in the
    world frame, the base's height above the ground under its feet and each foot's clearance (its sphere's bottom
above the ground under it).
    ``v_cmd``/``w_cmd``/``vy_cmd`` (E, T) are the commands in force (limited to the robot's reach).
    ``fall_code`` (E,): 0 none, else 1 + index into ``protocols.FALL_NAMES``."""

    dt: float
    xy: np.ndarray  # (E, T, 2)
    vx: np.ndarray
    wz: np.ndarray
    height: np.ndarray
    feet_clearance: np.ndarray  # (E, T, 4)
    v_cmd: np.ndarray
    w_cmd: np.ndarray
    vy: np.ndarray  # (E, T) lateral speed, heading frame
    vy_cmd: np.ndarray
    contact: np.ndarray  # (E, T, 4) 1 where a foot is on the ground (clearance within LIFT_OFF)
    ref_contact: np.ndarray  # (E, T, 4) 1 where its phase says stance
    alive: np.ndarray
    fall_code: np.ndarray

    @property
    def times(self) -> np.ndarray:
        """The time at the end of each step (s), (T,)."""
        return self.dt * np.arange(1, self.alive.shape[1] + 1)

    @property
    def fell(self) -> np.ndarray:
        return self.fall_code > 0

    @classmethod
    def concat(cls, parts: list[Traces]) -> Traces:
        """The episodes of ``parts`` (same dt and length), one after another."""
        return cls(parts[0].dt, *(np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(cls)[1:]))

    def episode(self, e: int) -> Traces:
        """Episode ``e`` alone."""
        return Traces(self.dt, *(getattr(self, f.name)[e:e + 1] for f in fields(self)[1:]))


def _fall_counts(codes: np.ndarray) -> dict[str, int]:
    from metaloco.evaluation.protocols import FALL_NAMES

    return {name: int((codes == i + 1).sum()) for i, name in enumerate(FALL_NAMES) if (codes == i + 1).any()}


def _mean(x) -> float | None:
    x = np.asarray(x, dtype=np.float64)
    return float(x.mean()) if x.size else None


# ---- scores (pure functions of traces) -------------------------------------------------------------------------
def terrain_scores(tr: Traces, distance: float = TERRAIN_DISTANCE) -> tuple[np.ndarray, np.ndarray]:
    """Per episode: success (reached ``distance`` m along +x without a fall) and speed made good over command."""
    x = np.where(tr.alive, tr.xy[..., 0], -np.inf)
    reached = (x >= distance).any(1)
    first = np.argmax(x >= distance, axis=1)
    last = np.maximum(tr.alive.sum(1) - 1, 0)
    end = np.where(reached, first, last)
    rows = np.arange(len(end))
    made = np.where(tr.alive[rows, end], tr.xy[rows, end, 0], 0.0) / tr.times[end]
    return reached & ~tr.fell, made / np.maximum(np.abs(tr.v_cmd[:, 0]), 1e-9)


def yaw_errors(tr: Traces, after: float = YAW_SETTLE_S) -> np.ndarray:
    """Per episode: mean |yaw rate - command| over the samples alive after ``after`` s (NaN if none)."""
    mask = tr.alive & (tr.times >= after - 1e-9)
    err = np.abs(tr.wz - tr.w_cmd)
    with np.errstate(invalid="ignore"):
        return np.where(mask, err, 0.0).sum(1) / mask.sum(1)


def tracking_errors(tr: Traces, axis: str, after: float = TRACK_SETTLE_S) -> np.ndarray:
    """Per episode: mean |speed - command| along ``axis`` ("vx" or "vy") over the samples alive after ``after`` s
    (NaN if none)."""
    mask = tr.alive & (tr.times >= after - 1e-9)
    err = np.abs(getattr(tr, axis) - (tr.v_cmd if axis == "vx" else tr.vy_cmd))
    with np.errstate(invalid="ignore"):
        return np.where(mask, err, 0.0).sum(1) / mask.sum(1)


def contact_match(tr: Traces, after: float = TRACK_SETTLE_S) -> np.ndarray:
    """Per episode: the share of foot samples alive after ``after`` s where the foot is on the ground exactly when
    its phase says stance (NaN if none)."""
    mask = tr.alive & (tr.times >= after - 1e-9)
    agree = ((tr.contact > 0.5) == (tr.ref_contact > 0.5)).mean(-1)
    with np.errstate(invalid="ignore"):
        return np.where(mask, agree, 0.0).sum(1) / mask.sum(1)


def feet_down_mid_swing(tr: Traces, after: float = TRACK_SETTLE_S) -> np.ndarray:
    """Per episode: the share of the samples in the middle half of each swing (a run of the reference's swing phase,
    whole and alive after ``after`` s) in which the foot is on the ground: a gait that shuffles keeps its feet down
    where its reference lifts them, which the contact schedule's share, over every sample, hides (the trot: 0 on the
    joystick line's policies; docs/results.md, "### v75-v79"). NaN without a whole swing."""
    counted = tr.alive & (tr.times >= after - 1e-9)
    down, total = np.zeros(len(tr.alive)), np.zeros(len(tr.alive))
    for e, foot in np.ndindex(tr.ref_contact.shape[0], tr.ref_contact.shape[2]):
        edges = np.flatnonzero(np.diff(np.r_[0, (tr.ref_contact[e, :, foot] < 0.5).astype(int), 0]))
        for start, end in zip(edges[::2], edges[1::2]):
            if start == 0 or end == counted.shape[1] or not counted[e, start:end].all():
                continue  # cut by the trace's ends, the settling time or a fall
            quarter = (end - start) / 4
            middle = slice(int(round(start + quarter)), int(round(end - quarter)))
            down[e] += (tr.contact[e, middle, foot] > 0.5).sum()
            total[e] += middle.stop - middle.start
    with np.errstate(invalid="ignore"):
        return down / total


def stand_scores(tr: Traces, nominal_height: np.ndarray, start: float = STAND_WALK_S + STAND_SETTLE_S) -> dict:
    """Per episode over the samples from ``start`` s: drift (m, first to last alive sample), lift-offs (a foot's
    clearance crossing above ``LIFT_OFF``, counted per foot), the share of foot samples lifted, and the mean
    |base height - nominal|."""
    window = tr.times >= start - 1e-9
    drift, lifts, lifted, height = [], [], [], []
    for e in range(len(tr.fall_code)):
        keep = window & tr.alive[e]
        if keep.sum() < 2:
            drift.append(np.nan), lifts.append(0), lifted.append(np.nan), height.append(np.nan)
            continue
        xy = tr.xy[e, keep]
        up = tr.feet_clearance[e, keep] > LIFT_OFF
        drift.append(float(np.linalg.norm(xy[-1] - xy[0])))
        lifts.append(int((up[1:] & ~up[:-1]).sum() + up[0].sum()))
        lifted.append(float(up.mean()))
        height.append(float(np.abs(tr.height[e, keep] - nominal_height[e]).mean()))
    return {"drift": np.array(drift), "lift_offs": np.array(lifts), "lifted_share": np.array(lifted),
            "height_error": np.array(height)}


def centred_mean(x: np.ndarray, width: int) -> np.ndarray:
    """Mean of ``x`` (T,) over a centred window of ``width`` samples (shorter at the ends)."""
    kernel = np.ones(width)
    pad = (width - 1) // 2
    total = np.convolve(x, kernel, mode="full")[pad:pad + x.size]
    return total / np.convolve(np.ones(x.size), kernel, mode="full")[pad:pad + x.size]


def settle_times(tr: Traces, timeline: Timeline, period: float, tolerance: tuple[float, float] = SETTLE_TOLERANCE
                 ) -> np.ndarray:
    """(E, changes): seconds from each change of ``timeline`` (its entries after the first) until the speeds
    settle within ``tolerance`` for the rest of the segment (module docstring; each segment smoothed on its own);
    NaN where they never do or the robot fell in the segment."""
    width = max(1, round(period / tr.dt))
    t = tr.times
    begins = [entry[0] for entry in timeline[1:]]
    ends = begins[1:] + [t[-1] + tr.dt]
    out = np.full((len(tr.fall_code), len(begins)), np.nan)
    for k, (begin, end) in enumerate(zip(begins, ends)):
        seg = np.flatnonzero((t > begin + 1e-9) & (t <= end + 1e-9))
        for e in range(len(tr.fall_code)):
            if not tr.alive[e, seg].all():
                continue  # fell before the segment ended
            vx, wz = centred_mean(tr.vx[e, seg], width), centred_mean(tr.wz[e, seg], width)
            bad = (np.abs(vx - tr.v_cmd[e, seg]) > tolerance[0]) | (np.abs(wz - tr.w_cmd[e, seg]) > tolerance[1])
            if bad[-1]:
                continue  # unsettled at the segment's end
            settled_from = np.flatnonzero(bad)[-1] + 1 if bad.any() else 0
            out[e, k] = t[seg[settled_from]] - tr.dt - begin
    return out


def segment_errors(tr: Traces, timeline: Timeline, skip: float = SETTLE_LIMIT_S) -> list[dict]:
    """Per segment of ``timeline``: mean |vx - command| and |yaw rate - command| over the samples alive from
    ``skip`` s after the segment began to its end."""
    t = tr.times
    ends = [entry[0] for entry in timeline[1:]] + [t[-1] + tr.dt]
    rows = []
    for (begin, vx, wz, *_), end in zip(timeline, ends):
        mask = tr.alive & (t > begin + skip - 1e-9) & (t <= end + 1e-9)
        rows.append({"t": begin, "vx": vx, "wz": wz, "vx_error": _mean(np.abs(tr.vx - tr.v_cmd)[mask]),
                     "wz_error": _mean(np.abs(tr.wz - tr.w_cmd)[mask])})
    return rows


# ---- rows ------------------------------------------------------------------------------------------------------
def _row(task: Task, tr: Traces, success: np.ndarray, score: np.ndarray, score_name: str, **extra) -> dict:
    return {"name": task.name, "group": task.group, "supported": True, "episodes": int(len(tr.fall_code)),
            "survival": float(1.0 - tr.fell.mean()), "success": float(success.mean()),
            "score": _mean(score[np.isfinite(score)]), "score_name": score_name, "falls": _fall_counts(tr.fall_code),
            **extra}


def terrain_row(task: Task, tr: Traces, h0: np.ndarray, period: float) -> dict:
    success, ratio = terrain_scores(tr)
    return _row(task, tr, success, ratio, "speed made good / command", kind=task.terrain.kind,
                level=task.terrain.level, feature_height_m=_mean([task.terrain.feature_height(h) for h in h0]))


def yaw_row(task: Task, tr: Traces, h0: np.ndarray, period: float) -> dict:
    err = yaw_errors(tr)
    vx, wz = task.timeline[0].vx, task.timeline[0].wz
    return _row(task, tr, ~tr.fell & (err <= YAW_TOLERANCE), err, "mean |yaw rate - command| [rad/s]", vx=vx, wz=wz)


def lateral_row(task: Task, tr: Traces, h0: np.ndarray, period: float) -> dict:
    err = tracking_errors(tr, "vy")
    return _row(task, tr, ~tr.fell & (err <= LATERAL_TOLERANCE), err, "mean |v_lateral - command| [m/s]",
                vy=task.timeline[0].vy)


def forward_row(task: Task, tr: Traces, h0: np.ndarray, period: float) -> dict:
    err = tracking_errors(tr, "vx")
    return _row(task, tr, ~tr.fell & (err <= FORWARD_TOLERANCE), err, "mean |vx - command| [m/s]",
                vx=task.timeline[0].vx, commanded=_mean(np.abs(tr.v_cmd[:, 0])))


def within_reach(task: Task, tr: Traces) -> np.ndarray:
    """Per episode: whether its robot was commanded the row's speed (a gait row's other episodes were limited to
    their robot's reach and do not count); every episode of the other rows."""
    if task.group != "gait":
        return np.ones(len(tr.fall_code), dtype=bool)
    return np.abs(tr.v_cmd[:, 0]) >= abs(task.timeline[0].vx) - 1e-6


def gait_row(task: Task, tr: Traces, h0: np.ndarray, period: float) -> dict:
    entry = task.timeline[0]
    reach = within_reach(task, tr)
    beyond = int((~reach).sum())
    if not reach.any():
        return {**unsupported_row(task, f"every robot's reach at {entry.gait} is below {entry.vx:g} m/s"),
                "beyond_reach": beyond}
    tr = Traces.concat([tr.episode(e) for e in np.flatnonzero(reach)])
    match, err = contact_match(tr), tracking_errors(tr, "vx")
    ok = ~tr.fell & (match >= GAIT_MATCH) & (err <= FORWARD_TOLERANCE)
    down = feet_down_mid_swing(tr)
    return _row(task, tr, ok, match, "contact schedule matched", gait=entry.gait, vx=entry.vx,
                tracking_error=_mean(err[np.isfinite(err)]), beyond_reach=beyond,
                feet_down_mid_swing=_mean(down[np.isfinite(down)]))


def gait_switch_row(task: Task, tr: Traces, h0: np.ndarray, period: float) -> dict:
    err = tracking_errors(tr, "vx")
    return _row(task, tr, ~tr.fell, err, "mean |vx - command| [m/s]", switches=len(task.timeline) - 1,
                gaits=[e.gait for e in task.timeline])


def stand_row(task: Task, tr: Traces, h0: np.ndarray, period: float) -> dict:
    s = stand_scores(tr, h0)
    ok = ~tr.fell & (s["lift_offs"] == 0) & (s["drift"] <= STAND_DRIFT) & (s["height_error"] <= STAND_HEIGHT)
    return _row(task, tr, ok, s["drift"], "drift [m]", lift_offs=_mean(s["lift_offs"]),
                lifted_share=_mean(s["lifted_share"][np.isfinite(s["lifted_share"])]),
                height_error=_mean(s["height_error"][np.isfinite(s["height_error"])]))


def sequence_row(task: Task, tr: Traces, h0: np.ndarray, period: float) -> dict:
    settle = settle_times(tr, task.timeline, period)
    settled = np.isfinite(settle)
    ok = ~tr.fell & settled.all(1) & (np.where(settled, settle, np.inf) <= SETTLE_LIMIT_S).all(1)
    segments = segment_errors(tr, task.timeline)
    for k, seg in enumerate(segments[1:]):
        seg["settled"] = float(settled[:, k].mean())
        seg["settle_s"] = _mean(settle[settled[:, k], k])
    worst = np.where(settled.all(1), np.where(settled, settle, 0.0).max(1), np.nan)
    return _row(task, tr, ok, worst, "worst settle time [s] (episodes whose every change settled)",
                segments=segments)


ROWS = {"terrain": terrain_row, "yaw": yaw_row, "lateral": lateral_row, "forward": forward_row, "gait": gait_row,
        "gait_switch": gait_switch_row, "stand": stand_row, "sequence": sequence_row}
"""A task group's row from its episodes' traces, its robots' nominal heights ``h0`` and the gait period."""

# The rows also given over the test robots proportioned like real ones (``real_proportions``): a gait leaves a
# line of two feet under the robot (the pace one side's, the bound a front or hind pair), so how tall a robot
# stands over that line decides where it falls (docs/results.md, "Where the gaits fall")
PROPORTION_GROUPS = ("gait", "gait_switch", "stand")
PROPORTION_FIGURES = ("supported", "episodes", "survival", "success", "score", "tracking_error", "beyond_reach",
                      "feet_down_mid_swing")


def unsupported_row(task: Task, note: str) -> dict:
    return {"name": task.name, "group": task.group, "supported": False, "episodes": 0, "survival": None,
            "success": None, "score": None, "score_name": None, "falls": {}, "note": note}


# ---- running ---------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Job:
    task: int
    robot: int
    seed: int


def episodes_per_row(episodes: int) -> int:
    """The field rows' episodes for ``eval --episodes``: at most ``EPISODES_PER_ROW`` (``field_jobs`` gives every
    robot one at least)."""
    return max(1, min(episodes, EPISODES_PER_ROW))


def field_jobs(tasks: list[Task], num_robots: int, env_cfg: EnvConfig, per_row: int = EPISODES_PER_ROW) -> list[Job]:
    """``per_row`` episodes per row the policy supports, robots in turn; each episode its own seed (phase, layout)."""
    jobs = []
    for i, task in enumerate(tasks):
        if supported(task, env_cfg) is None:
            jobs += [Job(i, e % num_robots, len(jobs) + e) for e in range(max(per_row, num_robots))]
    return jobs


def total_steps(num_robots: int, env_cfg: EnvConfig, per_row: int = EPISODES_PER_ROW,
                tasks: list[Task] | None = None) -> int:
    """Environment steps of the rows (default: every one) at most (terrain episodes end early when every robot is
    done)."""
    tasks = tasks or field_tasks()
    jobs = field_jobs(tasks, num_robots, env_cfg, per_row)
    return sum(round(tasks[j.task].seconds / env_cfg.policy_dt) for j in jobs)


def scene_models(robots: list[RobotSpec], specs: list[mujoco.MjSpec] | None = None) -> list[mujoco.MjModel]:
    """Each robot's model with a flat field floor (``metaloco.terrain.floor``), from its MjSpec (default: the MJCF
    builder's, for generated robots)."""
    if specs is None:
        if any(r.template == "imported" for r in robots):
            raise MetalocoError("the field test of an imported robot needs its model file (eval --robot FILE)")
        specs = [mujoco.MjSpec.from_string(robot_xml(r)) for r in robots]
    return [with_field(s, FIELD_GRID) for s in specs]


@torch.no_grad()
def run_field(policy: ActorCritic, env_cfg: EnvConfig, robots: list[RobotSpec], models: list[mujoco.MjModel],
              field_models: list[mujoco.MjModel], seed: int = 0, batch_size: int = BATCH_SIZE,
              advance: Callable[[int], None] | None = None, describe: Callable[[str], None] | None = None,
              per_row: int = EPISODES_PER_ROW, tasks: list[Task] | None = None,
              on_step: Callable[[list[Job], int, LocomotionEnv, torch.Tensor, torch.Tensor, torch.Tensor], None]
              | None = None) -> dict:
    """The field rows (default: every one, ``field_tasks``) on ``robots`` (``models``: plane floors,
    ``field_models``: field floors, per robot). ``on_step(jobs, t, env, obs, state, alive)`` sees each batch's
    step ``t`` before the physics: the observation the policy acted on and the recurrent state it made of it."""
    tasks = tasks or field_tasks()
    jobs = field_jobs(tasks, len(robots), env_cfg, per_row)
    slot_models = [_slot_model(tasks[j.task], j, robots, models, field_models) for j in jobs]
    # one batch: one timeline of change times, one length, one model structure
    groups: dict[tuple, list[int]] = {}
    for k, job in enumerate(jobs):
        task = tasks[job.task]
        key = (task.seconds, tuple(e.t for e in task.timeline), model_structure(slot_models[k]))
        groups.setdefault(key, []).append(k)
    traces: list[Traces | None] = [None] * len(jobs)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # as run_episodes: idle torch workers slow the physics threads
    try:
        for b, members in enumerate(m[s:s + batch_size] for m in groups.values() for s in range(0, len(m), batch_size)):
            if describe is not None:
                describe(f"field: {tasks[jobs[members[0]].task].group} ({len(members)} episodes)")
            batch = [jobs[k] for k in members]
            for k, tr in zip(members, _run_batch(policy, env_cfg, robots, models, [tasks[j.task] for j in batch],
                                                  batch, [slot_models[k] for k in members], seed + b, advance,
                                                  on_step)):
                traces[k] = tr
    finally:
        torch.set_num_threads(threads)
    period = get_gait(env_cfg.gait).period
    rows = []
    for i, task in enumerate(tasks):
        index = [k for k, j in enumerate(jobs) if j.task == i]
        if not index:
            rows.append(unsupported_row(task, supported(task, env_cfg) or "no episodes"))
            continue
        tr = Traces.concat([traces[k] for k in index])
        h0 = np.array([robots[jobs[k].robot].nominal_height for k in index])
        row = ROWS[task.group](task, tr, h0, period)
        real = real_proportions_row(task, [traces[k] for k in index], [robots[jobs[k].robot] for k in index], period)
        rows.append(row if real is None else {**row, "real_proportions": real})
    return {"speed": FIELD_SPEED, "distance": TERRAIN_DISTANCE, "terrain_seconds": TERRAIN_SECONDS,
            "episodes_per_row": max(per_row, len(robots)), "sequence": [list(e) for e in SEQUENCE], "rows": rows,
            "fallen_robots": fallen_robots(tasks, jobs, traces, robots),
            "proportions": {r.name: [round(x, 4) for x in r.support_ratios] for r in robots}}


def real_proportions_row(task: Task, traces: list[Traces], robots: list[RobotSpec], period: float) -> dict | None:
    """A row's figures over its episodes (``traces``, one per episode, on ``robots``) whose robot is proportioned
    like real ones (``within_real_proportions``), with the number of such robots; None for a group not split
    (``PROPORTION_GROUPS``) or where every robot lies on one side."""
    if task.group not in PROPORTION_GROUPS:
        return None
    real = [i for i, robot in enumerate(robots) if within_real_proportions(robot)]
    if not 0 < len(real) < len(robots):
        return None
    h0 = np.array([robots[i].nominal_height for i in real])
    row = ROWS[task.group](task, Traces.concat([traces[i] for i in real]), h0, period)
    figures = {key: row[key] for key in PROPORTION_FIGURES if key in row}
    return {"robots": len({robots[i].name for i in real}), **figures}


def fallen_robots(tasks: list[Task], jobs: list[Job], traces: list[Traces], robots: list[RobotSpec]) -> list[dict]:
    """The robots that fell in any counted episode, most falls first, with the rows they fell in and their support
    ratios (``RobotSpec.support_ratios``): which shapes a gait or a ground fails on."""
    out = []
    for i, robot in enumerate(robots):
        mine = [(tasks[j.task], tr) for j, tr in zip(jobs, traces) if j.robot == i]
        counted = [(task, tr) for task, tr in mine if within_reach(task, tr)[0]]
        fallen: dict[str, int] = {}
        for task, tr in counted:
            if tr.fell[0]:
                fallen[task.name] = fallen.get(task.name, 0) + 1
        if fallen:
            wheelbase, track = robot.support_ratios
            out.append({"robot": robot.name, "template": robot.template, "layout": robot.layout,
                        "height_over_half_wheelbase": round(wheelbase, 4), "height_over_half_track": round(track, 4),
                        "episodes": len(counted), "falls": sum(fallen.values()), "rows": fallen})
    return sorted(out, key=lambda r: -r["falls"])


def _slot_model(task: Task, job: Job, robots, models, field_models) -> mujoco.MjModel:
    if task.terrain.kind == "flat":
        return models[job.robot]
    model = copy.copy(field_models[job.robot])
    set_heights(model, task.terrain.heights(robots[job.robot].nominal_height, FIELD_GRID,
                                            np.random.default_rng(job.seed)))
    return model


def _run_batch(policy: ActorCritic, env_cfg: EnvConfig, robots, models, tasks: list[Task], jobs: list[Job],
               slot_models: list[mujoco.MjModel], seed: int, advance, on_step=None) -> list[Traces]:
    from metaloco.evaluation.protocols import FALL_NAMES

    n = len(jobs)
    steps = round(tasks[0].seconds / env_cfg.policy_dt)
    # one step longer than the run: no slot times out (a time-out would restart it before its last state is read)
    cfg = replace(env_cfg, num_envs=n, episode_length=steps + 1, seed=seed, randomization=RandomizationConfig(),
                  terrain=TerrainConfig())
    env = LocomotionEnv(robots, cfg, models=models, backend=make_backend("cpu", slot_models, cfg.threads),
                        robot_assignment=[j.robot for j in jobs])
    policy = policy.to(env.device)
    change_steps = {round(e.t / cfg.policy_dt): k for k, e in enumerate(tasks[0].timeline)}
    # (n, segments, 4): vx, wz, vy and the gait's index (-1: the policy's own choice)
    commands = torch.tensor([[(e.vx, e.wz, e.vy, -1 if e.gait is None else gait_index(e.gait)) for e in t.timeline]
                             for t in tasks], dtype=torch.float32)
    terrain = tasks[0].group == "terrain"
    rec = {name: torch.zeros(n, steps, *shape) for name, shape in
           (("xy", (2,)), ("vx", ()), ("wz", ()), ("height", ()), ("feet_clearance", (4,)), ("v_cmd", ()),
            ("w_cmd", ()), ("vy", ()), ("vy_cmd", ()), ("contact", (4,)), ("ref_contact", (4,)))}
    alive_rec = torch.zeros(n, steps, dtype=torch.bool)
    try:
        env.set_commands(*_command(commands[:, 0]))
        obs = env.reset()
        state = torch.zeros(n, policy.actor_state_size)
        alive = torch.ones(n, dtype=torch.bool)
        code = torch.zeros(n, dtype=torch.long)
        everyone = torch.arange(n)
        for t in range(steps):
            if t in change_steps and t > 0:
                k = change_steps[t]
                env.change_commands(everyone, *_command(commands[:, k]))
                obs = env.observe()  # the policy sees the new command at once, as a deployed one does
            action, state = policy.actor_step(obs, state)
            if on_step is not None:
                on_step(jobs, t, env, obs, state, alive)
            obs, _, done, info = env.step(action)
            new_fall = alive & info["fell"]
            code = torch.where(new_fall, torch.where(info["diverged"], len(FALL_NAMES), info["fall_cause"]), code)
            alive &= ~done
            _record(env, rec, alive_rec, t, alive)
            if advance is not None:
                advance(n)
            if terrain:  # a robot that got there has succeeded: what happens after does not count
                alive &= env.qpos[:, 0] < TERRAIN_DISTANCE
                if not alive.any():
                    if advance is not None:
                        advance(n * (steps - t - 1))
                    break
    finally:
        env.close()
    arrays = {k: v.numpy().astype(np.float64) for k, v in rec.items()}
    batch = Traces(cfg.policy_dt, **arrays, alive=alive_rec.numpy(), fall_code=code.numpy())
    return [batch.episode(i) for i in range(n)]


def _command(rows: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """``(vx, wz, vy, gait)`` for LocomotionEnv.set_commands / change_commands from rows of ``commands``."""
    return rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3].long()


def _record(env: LocomotionEnv, rec: dict, alive_rec: torch.Tensor, t: int, alive: torch.Tensor) -> None:
    qpos, qvel = env.qpos, env.qvel
    _, _, yaw = roll_pitch_yaw(qpos[:, 3:7])
    rec["xy"][:, t] = qpos[:, :2]
    heading = to_heading(qvel[:, :3], yaw)
    rec["vx"][:, t] = heading[:, 0]
    rec["vy"][:, t] = heading[:, 2]
    rec["vy_cmd"][:, t] = env.cmd.vy
    rec["ref_contact"][:, t] = (env.phase >= 0).float()
    rec["wz"][:, t] = env.world_yaw_rate(qpos[:, 3:7], qvel)
    rec["height"][:, t] = env.base_height(qpos, env.feet_pos)
    rec["feet_clearance"][:, t] = heights_above(env.ground, env.feet_pos) - env.params.foot_radius[:, None]
    rec["contact"][:, t] = (rec["feet_clearance"][:, t] <= LIFT_OFF).float()
    rec["v_cmd"][:, t] = env.cmd.vx
    rec["w_cmd"][:, t] = env.cmd.wz
    alive_rec[:, t] = alive
