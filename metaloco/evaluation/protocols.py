"""The paper's evaluation protocols (SPEC 10): walk test, mass curriculum and roll quality, as plain-dict results.

Every episode runs in a batched LocomotionEnv with its slot pinned to one test robot and a fixed command,
starting like training (reference state at a random phase), with the training reward and without domain
randomization (the paper's simulation studies had none). The policy acts deterministically (its mean) and its
recurrent state is zero at the episode start, as in deployment. The env's episode length equals the protocol
length, so each slot runs exactly one episode; whatever the env does after a slot's episode ends is ignored.

Metrics per episode: the return (sum of per-step rewards up to and including a fall; MER is its mean), whether
it fell, and over the states at the start of each control step while the robot is alive: ``|vx - v_cmd|``
(heading-frame forward velocity) and the base roll for its RMS.

Beyond the paper: ``speed`` runs the whole training command range (-0.5 to 1.0 m/s) and counts apart the
episodes whose command the robot's legs cannot reach at the gait (``reachable_speed``: the env limits such a
command, and the row reports them separately from the falls); ``robust`` runs walk episodes under domain
randomization at the ``sim2real`` ranges, all families together and each alone, and a push-recovery set (two
pushes of a fixed speed, at 1.5 s and 3 s). Falls follow ``metaloco.envs.falls`` and each one's cause is
counted per row.

Mass curriculum, as read from the paper ("the trunk mass is abruptly scaled by a factor of s_m every 2 s"):
the factor compounds, so at 2, 4 and 6 s the trunk's mass and inertia are ``s_m``, ``s_m^2`` and ``s_m^3`` times
their nominal values (an 8 s episode sees three changes). Set absolutely from the nominal values each time.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial

import mujoco
import numpy as np
import torch

from metaloco import MetalocoError
from metaloco.envs.config import RANDOMIZATION_FAMILIES, EnvConfig, RandomizationConfig, TerrainConfig
from metaloco.envs.falls import CAUSES
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.envs.math import roll_pitch_yaw, to_heading
from metaloco.envs.randomization import randomize_model
from metaloco.learning.policies import ActorCritic
from metaloco.motion.gait import get_gait
from metaloco.motion.reference import reachable_speed
from metaloco.robots.batch import RobotTensors
from metaloco.robots.mjcf import build_model
from metaloco.robots.spec import RobotSpec
from metaloco.sim.backend import make_backend, model_structure

FALL_NAMES = (*CAUSES, "diverged")
"""Fall causes by code - 1: the fall rule's, then a physics divergence."""
WALK_SPEEDS = (0.1, 0.2, 0.3, 0.4)
SPEED_COMMANDS = (-0.5, -0.3, -0.1, 0.1, 0.3, 0.5, 0.6, 0.8, 1.0)
PUSH_SPEEDS = (0.25, 0.5, 0.75, 1.0)
PUSH_INTERVAL_S = 1.5  # push-recovery rows: pushes at 1.5 s and 3 s of a 4 s walk episode
WALK_STEPS = 200  # 4 s at 50 Hz
MASS_SCALES = (0.8, 0.9, 1.1, 1.2)
MASS_SPEED = 0.3
MASS_STEPS = 400  # 8 s
MASS_INTERVAL_STEPS = 100  # 2 s
ROLL_SPEEDS = tuple(round(-0.5 + 0.1 * i, 1) for i in range(11))
ROLL_STEPS = 200
DEFAULT_EPISODES = 2000
BATCH_SIZE = 256

Advance = Callable[[int], None]


@dataclass(frozen=True)
class Job:
    """One episode: a robot (index into the robot list), a forward speed command, a trunk mass factor and the
    name of its randomization setting (the protocol's ``settings``)."""

    robot: int
    v: float
    mass_scale: float = 1.0
    setting: str = "nominal"


@dataclass
class EpisodeResults:
    """Per-episode arrays, in job order. ``fall_code``: 0 none, else 1 + index into ``FALL_NAMES``."""

    returns: np.ndarray
    fell: np.ndarray
    alive_steps: np.ndarray
    vx_error_sum: np.ndarray
    roll_sq_sum: np.ndarray
    fall_code: np.ndarray

    @classmethod
    def empty(cls, n: int) -> EpisodeResults:
        return cls(np.zeros(n), np.zeros(n, dtype=bool), np.zeros(n), np.zeros(n), np.zeros(n),
                   np.zeros(n, dtype=np.int64))

    def subset(self, mask: np.ndarray) -> EpisodeResults:
        return EpisodeResults(*(getattr(self, f)[mask] for f in self.__dataclass_fields__))


# ---- the mass curriculum ----------------------------------------------------------------------------------
def trunk_factor(scale: float, step: int, interval: int = MASS_INTERVAL_STEPS) -> float:
    """Factor on the trunk's nominal mass and inertia during control step ``step`` (module docstring)."""
    return scale ** (step // interval)


def trunk_body(model: mujoco.MjModel) -> int:
    """The body of the free joint: the trunk, whatever the model names it."""
    free = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
    return int(model.jnt_bodyid[free[0]])


def scale_trunk(model: mujoco.MjModel, nominal: mujoco.MjModel, factor: float) -> None:
    """Set ``model``'s trunk mass and inertia to ``factor`` times ``nominal``'s, then refresh derived constants
    (subtree masses, inverse weights) as MuJoCo requires after a mass change."""
    body = trunk_body(model)
    model.body_mass[body] = nominal.body_mass[body] * factor
    model.body_inertia[body] = nominal.body_inertia[body] * factor
    mujoco.mj_setConst(model, mujoco.MjData(model))


# ---- running episodes ---------------------------------------------------------------------------------------
@torch.no_grad()
def run_episodes(policy: ActorCritic, env_cfg: EnvConfig, robots: list[RobotSpec], models: list[mujoco.MjModel],
                 jobs: list[Job], steps: int, seed: int = 0, batch_size: int = BATCH_SIZE,
                 advance: Advance | None = None, randomization: RandomizationConfig | None = None,
                 backend: str = "cpu", device: str = "cpu") -> EpisodeResults:
    """Run every job for ``steps`` control steps, ``batch_size`` environments at a time (batch b seeded seed+b),
    under ``randomization`` (default: none), on the physics ``backend`` with the env and policy on ``device``."""
    n_jobs = len(jobs)
    out = EpisodeResults.empty(n_jobs)
    randomization = randomization or RandomizationConfig()
    if randomization.terrain > 0:
        if any(r.template == "imported" for r in robots):
            raise MetalocoError("terrain randomization needs generated robots (an imported model keeps its own floor)")
        models = [build_model(r, randomization.terrain) for r in robots]
    # Robots of different model structures (imported ones) run in batches of their own (MujocoCpuBackend).
    groups: dict[tuple, list[int]] = {}
    for j, job in enumerate(jobs):
        groups.setdefault(model_structure(models[job.robot]), []).append(j)
    batches = [members[start:start + batch_size] for members in groups.values()
               for start in range(0, len(members), batch_size)]
    threads = torch.get_num_threads()
    # One torch thread: idle torch workers spinning beside the physics threads slow the physics down.
    torch.set_num_threads(1)
    try:
        for b, batch in enumerate(batches):
            result = _run_batch(policy, env_cfg, robots, models, [jobs[j] for j in batch], steps, seed + b, advance,
                                randomization, backend, device)
            for name in out.__dataclass_fields__:
                getattr(out, name)[batch] = getattr(result, name)
    finally:
        torch.set_num_threads(threads)
    return out


def _run_batch(policy: ActorCritic, env_cfg: EnvConfig, robots: list[RobotSpec], models: list[mujoco.MjModel],
               jobs: list[Job], steps: int, seed: int, advance: Advance | None,
               randomization: RandomizationConfig, backend: str, device: str) -> EpisodeResults:
    n = len(jobs)
    assignment = [j.robot for j in jobs]
    scales = [j.mass_scale for j in jobs]
    curriculum = any(s != 1.0 for s in scales)
    # Slots whose model changes (trunk mass, randomization) need models of their own; others share their robot's.
    if randomization.enabled:
        rng = np.random.default_rng(seed)
        slot_models = [randomize_model(models[r], randomization, rng) for r in assignment]
    else:
        slot_models = [copy.copy(models[r]) if curriculum else models[r] for r in assignment]
    nominal = slot_models if randomization.enabled else [models[r] for r in assignment]
    nominal = [copy.copy(m) for m in nominal] if curriculum else nominal
    cfg = replace(env_cfg, num_envs=n, episode_length=steps, seed=seed, randomization=randomization,
                  terrain=TerrainConfig())
    env = LocomotionEnv(robots, cfg, models=models, backend=make_backend(backend, slot_models, cfg.threads, device),
                        robot_assignment=assignment, device=device)
    policy = policy.to(env.device)
    try:
        env.set_commands(torch.tensor([j.v for j in jobs], dtype=torch.float32), torch.zeros(n))
        obs = env.reset()
        v_cmd = env.cmd.vx.clone()  # the commands as the env limits them to the robots' reach
        state = torch.zeros(n, policy.actor_state_size, device=env.device)
        alive = torch.ones(n, dtype=torch.bool, device=env.device)
        fell = torch.zeros(n, dtype=torch.bool, device=env.device)
        code = torch.zeros(n, dtype=torch.long, device=env.device)
        returns, alive_steps, vx_err, roll_sq = (torch.zeros(n, dtype=torch.float64, device=env.device)
                                                 for _ in range(4))
        for t in range(steps):
            if curriculum and t > 0 and t % MASS_INTERVAL_STEPS == 0:
                for i, s in enumerate(scales):
                    scale_trunk(env.backend.model(i), nominal[i], trunk_factor(s, t))
                # hand the scaled models to the backend again: a GPU backend holds its own copies of the fields
                env.backend.set_models(torch.arange(n), [env.backend.model(i) for i in range(n)])
            roll, _, yaw = roll_pitch_yaw(env.qpos[:, 3:7])
            vx = to_heading(env.qvel[:, :3], yaw)[:, 0]
            live = alive.double()
            alive_steps += live
            vx_err += live * (vx - v_cmd).abs().double()
            roll_sq += live * roll.double() ** 2
            action, state = policy.actor_step(obs, state)
            obs, reward, done, info = env.step(action)
            returns += live * reward.double()
            new_fall = alive & info["fell"]
            code = torch.where(new_fall, torch.where(info["diverged"], len(FALL_NAMES), info["fall_cause"]), code)
            fell |= new_fall
            alive &= ~done
            if advance is not None:
                advance(n)
    finally:
        env.close()
    return EpisodeResults(*(x.cpu().numpy() for x in (returns, fell, alive_steps, vx_err, roll_sq, code)))


# ---- metrics ----------------------------------------------------------------------------------------------
def summarize(res: EpisodeResults) -> dict:
    """MER (and its std over episodes), survival, mean tracking error and fall causes of a group of episodes."""
    if len(res.returns) == 0:
        return {"episodes": 0, "mer": None, "mer_std": None, "survival": None, "tracking_error": None, "falls": {}}
    return {
        "episodes": int(len(res.returns)),
        "mer": float(res.returns.mean()),
        "mer_std": float(res.returns.std()),
        "survival": float(1.0 - res.fell.mean()),
        "tracking_error": float(res.vx_error_sum.sum() / max(res.alive_steps.sum(), 1.0)),
        "falls": {name: int((res.fall_code == i + 1).sum()) for i, name in enumerate(FALL_NAMES)
                  if (res.fall_code == i + 1).any()},
    }


def roll_rms_deg(res: EpisodeResults) -> np.ndarray:
    """Per-episode RMS of the base roll over the steps alive, in degrees."""
    return np.degrees(np.sqrt(res.roll_sq_sum / np.maximum(res.alive_steps, 1.0)))


# ---- protocols ----------------------------------------------------------------------------------------------
def _nominal() -> dict[str, RandomizationConfig]:
    return {"nominal": RandomizationConfig()}


@dataclass(frozen=True)
class Protocol:
    steps: int
    jobs: Callable[[int, int], list[Job]]  # (number of robots, episodes) -> the episodes to run
    tables: Callable[[list[Job], EpisodeResults, list[RobotSpec]], dict]  # (jobs, results, robots) -> tables
    settings: Callable[[], dict[str, RandomizationConfig]] = field(default=_nominal)  # Job.setting -> randomization


def _paired(num_robots: int, per_row: int, speed: float, mass_scale: float = 1.0,
            setting: str = "nominal") -> list[Job]:
    """``per_row`` episodes spread over the robots in turn, each robot getting +speed and -speed in pairs."""
    return [Job((j // 2) % num_robots, speed if j % 2 == 0 else -speed, mass_scale, setting) for j in range(per_row)]


def _by_command(jobs: list[Job], res: EpisodeResults) -> list[dict]:
    """Per signed command: the summary, for ``eval --robot``'s per-command account."""
    v = np.array([j.v for j in jobs])
    return [{"v": float(x), **summarize(res.subset(np.isclose(v, x)))} for x in sorted(set(v.tolist()))]


def _split(jobs: list[Job], res: EpisodeResults, robots: list[RobotSpec], key: str, values: np.ndarray,
           rows: tuple[float, ...]) -> dict:
    """The protocol's rows (``key`` = each of ``rows``, matched against the per-episode ``values``) per leg layout
    (``layouts``) and per template (``templates``) of the test robots, each where the robots have more than one."""
    out = {}
    for group, attr in (("layouts", "layout"), ("templates", "template")):
        kind = np.array([getattr(robots[j.robot], attr) for j in jobs])
        if len(set(kind.tolist())) < 2:
            continue
        out[group] = {name: [{key: x, "robots": len({j.robot for j in jobs if getattr(robots[j.robot], attr) == name}),
                              **summarize(res.subset((kind == name) & np.isclose(values, x)))} for x in rows]
                      for name in dict.fromkeys(kind.tolist())}
    return out


def fallen_robots(jobs: list[Job], res: EpisodeResults, robots: list[RobotSpec]) -> list[dict]:
    """The robots that fell in any of their episodes, most falls first: which of a test set's shapes fail, and how."""
    out = []
    for i, robot in enumerate(robots):
        mine = np.array([j.robot == i for j in jobs])
        if not res.fell[mine].any():
            continue
        commands = sorted({j.v for j, m, f in zip(jobs, mine, res.fell) if m and f})
        out.append({"robot": robot.name, "template": robot.template, "layout": robot.layout,
                    "episodes": int(mine.sum()), "falls": int(res.fell[mine].sum()),
                    "causes": summarize(res.subset(mine))["falls"], "commands": commands})
    return sorted(out, key=lambda r: -r["falls"])


def walk_jobs(num_robots: int, episodes: int, speeds: tuple[float, ...] = WALK_SPEEDS) -> list[Job]:
    per_row = max(2, episodes // len(speeds))
    return [job for x in speeds for job in _paired(num_robots, per_row, x)]


def walk_tables(jobs: list[Job], res: EpisodeResults, robots: list[RobotSpec],
                speeds: tuple[float, ...] = WALK_SPEEDS) -> dict:
    speed = np.array([abs(j.v) for j in jobs])
    rows = [{"speed": x, **summarize(res.subset(np.isclose(speed, x)))} for x in speeds]
    return {"steps": WALK_STEPS, "rows": rows, "commands": _by_command(jobs, res),
            "fallen_robots": fallen_robots(jobs, res, robots), **_split(jobs, res, robots, "speed", speed, speeds)}


def speed_jobs(num_robots: int, episodes: int) -> list[Job]:
    per_row = max(1, episodes // 8)
    return [Job(j % num_robots, v) for v in SPEED_COMMANDS for j in range(per_row)]


def speed_tables(jobs: list[Job], res: EpisodeResults, robots: list[RobotSpec]) -> dict:
    """One row per command; episodes whose command lies beyond the robot's reach are counted and summarized
    apart (``beyond_reach``), the row's own figures are those of the reachable ones."""
    reach = reachable_speed(RobotTensors.from_specs(robots), get_gait("trot")).numpy()
    v = np.array([j.v for j in jobs])
    beyond = np.abs(v) > np.array([reach[j.robot] for j in jobs]) + 1e-6
    rows = []
    for x in SPEED_COMMANDS:
        row = np.isclose(v, x)
        rows.append({"speed": x, **summarize(res.subset(row & ~beyond)),
                     "beyond_reach": summarize(res.subset(row & beyond))})
    return {"steps": WALK_STEPS, "rows": rows, "reachable_speed": {r.name: float(s) for r, s in zip(robots, reach)}}


def robust_settings() -> dict[str, RandomizationConfig]:
    """Every randomization family at the ``sim2real`` ranges together, each alone, and push recovery."""
    settings = {"all": RandomizationConfig(enabled=True)}
    settings.update({f: RandomizationConfig(enabled=True, families=(f,)) for f in RANDOMIZATION_FAMILIES})
    settings.update({f"push {v:g} m/s": RandomizationConfig(enabled=True, families=("pushes",), push_velocity=(v, v),
                                                            push_interval_s=(PUSH_INTERVAL_S, PUSH_INTERVAL_S))
                     for v in PUSH_SPEEDS})
    return settings


def robust_jobs(num_robots: int, episodes: int) -> list[Job]:
    per_row = max(2, episodes // 4)
    per_speed = max(2, per_row // len(WALK_SPEEDS))
    return [job for name in robust_settings() for x in WALK_SPEEDS for job in _paired(num_robots, per_speed, x,
                                                                                       setting=name)]


def robust_tables(jobs: list[Job], res: EpisodeResults, robots: list[RobotSpec]) -> dict:
    setting = np.array([j.setting for j in jobs])
    rows = [{"name": name, **summarize(res.subset(setting == name))} for name in robust_settings()]
    return {"steps": WALK_STEPS, "speeds": list(WALK_SPEEDS), "push_interval_s": PUSH_INTERVAL_S, "rows": rows}


def mass_jobs(num_robots: int, episodes: int) -> list[Job]:
    per_row = max(2, episodes // len(MASS_SCALES))
    return [job for s in MASS_SCALES for job in _paired(num_robots, per_row, MASS_SPEED, s)]


def mass_tables(jobs: list[Job], res: EpisodeResults, robots: list[RobotSpec]) -> dict:
    scale = np.array([j.mass_scale for j in jobs])
    rows = [{"s_m": s, **summarize(res.subset(np.isclose(scale, s)))} for s in MASS_SCALES]
    return {"steps": MASS_STEPS, "speed": MASS_SPEED, "interval_steps": MASS_INTERVAL_STEPS,
            "factors": "s_m, s_m^2, s_m^3 at 2, 4, 6 s", "rows": rows, "commands": _by_command(jobs, res),
            "fallen_robots": fallen_robots(jobs, res, robots), **_split(jobs, res, robots, "s_m", scale, MASS_SCALES)}


def roll_jobs(num_robots: int, episodes: int) -> list[Job]:
    """One episode per robot and speed (the paper's per-robot RMSE); ``episodes`` does not apply."""
    return [Job(r, v) for v in ROLL_SPEEDS for r in range(num_robots)]


def roll_tables(jobs: list[Job], res: EpisodeResults, robots: list[RobotSpec]) -> dict:
    rms = roll_rms_deg(res)
    speed = np.array([j.v for j in jobs])
    robot = np.array([j.robot for j in jobs])
    rows = []
    for v in ROLL_SPEEDS:
        mask = np.isclose(speed, v)
        rows.append({"speed": v, "roll_rmse_deg": float(rms[mask].mean()), **summarize(res.subset(mask))})
    per_robot = [{"robot": r.name, "roll_rmse_deg": float(rms[robot == i].mean())} for i, r in enumerate(robots)]
    return {"steps": ROLL_STEPS, "rows": rows, "per_robot": per_robot,
            "mean_roll_rmse_deg": float(np.mean([r["roll_rmse_deg"] for r in rows]))}


def protocol_table(walk_speeds: tuple[float, ...] = WALK_SPEEDS) -> dict[str, Protocol]:
    """The protocols by name; ``walk_speeds`` sets the walk test's rows (default the paper's)."""
    if not walk_speeds or any(not 0 < x <= 1.5 for x in walk_speeds):
        raise MetalocoError(f"walk speeds must be in (0, 1.5] m/s, got {', '.join(map(str, walk_speeds))}")
    return {
        "walk": Protocol(WALK_STEPS, partial(walk_jobs, speeds=walk_speeds), partial(walk_tables, speeds=walk_speeds)),
        "mass": Protocol(MASS_STEPS, mass_jobs, mass_tables),
        "roll": Protocol(ROLL_STEPS, roll_jobs, roll_tables),
        "speed": Protocol(WALK_STEPS, speed_jobs, speed_tables),
        "robust": Protocol(WALK_STEPS, robust_jobs, robust_tables, robust_settings),
    }


PROTOCOLS = protocol_table()
FIELD = "field"
PROTOCOL_NAMES = (*PROTOCOLS, FIELD)
"""Every protocol: the paper's and ours above, and the field test (``metaloco.evaluation.field``)."""
DEFAULT_PROTOCOLS = ("walk", "mass", "roll")
"""What ``eval`` runs by default: the paper's tests. The others are asked for by name or ``all``."""


def run_protocols(policy: ActorCritic, env_cfg: EnvConfig, robots: list[RobotSpec], models: list[mujoco.MjModel],
                  names: list[str], episodes: int = DEFAULT_EPISODES, seed: int = 0, batch_size: int = BATCH_SIZE,
                  progress: bool = False, walk_speeds: tuple[float, ...] = WALK_SPEEDS, backend: str = "cpu",
                  device: str = "cpu", field_models: list[mujoco.MjModel] | None = None,
                  field_rows: tuple[str, ...] | None = None) -> dict:
    """Run the named protocols on ``robots`` (physics on ``backend``, env and policy on ``device``); returns
    ``{protocol: tables}``. ``field_models``: the robots' models with a field floor for the field test (default:
    built from generated robots' specs; ``field.scene_models``); ``field_rows``: the field rows to run
    (``field.select_tasks``; default every one)."""
    from metaloco.evaluation import field

    if FIELD in names and (backend != "cpu" or device != "cpu"):
        raise MetalocoError("the field test runs on the CPU backend (its scenes are per-slot height fields)")
    table = protocol_table(walk_speeds)
    plans = {name: table[name].jobs(len(robots), episodes) for name in names if name != FIELD}
    total = sum(len(jobs) * table[name].steps for name, jobs in plans.items())
    if FIELD in names:
        tasks = field.select_tasks(field_rows)
        field_models = field_models or field.scene_models(robots)
        total += field.total_steps(len(robots), env_cfg, field.episodes_per_row(episodes), tasks)
    results = {}
    with ProgressBar(total, progress) as bar:
        for i, (name, jobs) in enumerate(plans.items()):
            protocol = table[name]
            res = EpisodeResults.empty(len(jobs))
            for k, (setting, randomization) in enumerate(protocol.settings().items()):
                index = np.array([j for j, job in enumerate(jobs) if job.setting == setting], dtype=np.int64)
                if len(index) == 0:
                    continue
                bar.describe(f"{name} ({len(jobs)} episodes)" + (f": {setting}" if setting != "nominal" else ""))
                part = run_episodes(policy, env_cfg, robots, models, [jobs[j] for j in index], protocol.steps,
                                    seed + 1000 * i + 100 * k, batch_size, bar.advance, randomization, backend,
                                    device)
                for f in res.__dataclass_fields__:
                    getattr(res, f)[index] = getattr(part, f)
            results[name] = protocol.tables(jobs, res, robots)
        if FIELD in names:
            results[FIELD] = field.run_field(policy, env_cfg, robots, models, field_models, seed + 1000 * len(plans),
                                             batch_size, bar.advance, bar.describe, field.episodes_per_row(episodes),
                                             tasks)
    return {name: results[name] for name in names}


class ProgressBar:
    """A rich progress bar over environment steps, on stderr (stdout stays clean for --json)."""

    def __init__(self, total: int, enabled: bool):
        self.progress = None
        if enabled:
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

            self.progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                                     TextColumn("{task.percentage:>3.0f}%"), TimeElapsedColumn(), TextColumn("ETA"),
                                     TimeRemainingColumn(), console=Console(stderr=True))
            self.task = self.progress.add_task("eval", total=total)

    def __enter__(self) -> ProgressBar:
        if self.progress is not None:
            self.progress.start()
        return self

    def __exit__(self, *exc) -> None:
        if self.progress is not None:
            self.progress.stop()

    def describe(self, text: str) -> None:
        if self.progress is not None:
            self.progress.update(self.task, description=text)

    def advance(self, steps: int) -> None:
        if self.progress is not None:
            self.progress.advance(self.task, steps)

