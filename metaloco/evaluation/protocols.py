"""The paper's evaluation protocols (SPEC 10): walk test, mass curriculum and roll quality, as plain-dict results.

Every episode runs in a batched LocomotionEnv with its slot pinned to one test robot and a fixed command,
starting like training (reference state at a random phase), with the training reward and without domain
randomization (the paper's simulation studies had none). The policy acts deterministically (its mean) and its
recurrent state is zero at the episode start, as in deployment. The env's episode length equals the protocol
length, so each slot runs exactly one episode; whatever the env does after a slot's episode ends is ignored.

Metrics per episode: the return (sum of per-step rewards up to and including a fall; MER is its mean), whether
it fell, and over the states at the start of each control step while the robot is alive: ``|vx - v_cmd|``
(heading-frame forward velocity) and the base roll for its RMS.

Mass curriculum, as read from the paper ("the trunk mass is abruptly scaled by a factor of s_m every 2 s"):
the factor compounds, so at 2, 4 and 6 s the trunk's mass and inertia are ``s_m``, ``s_m^2`` and ``s_m^3`` times
their nominal values (an 8 s episode sees three changes). Set absolutely from the nominal values each time.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco
import numpy as np
import torch

from metaloco.envs.config import EnvConfig, RandomizationConfig
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.envs.math import roll_pitch_yaw, to_heading
from metaloco.learning.policies import ActorCritic
from metaloco.robots.spec import RobotSpec
from metaloco.sim.backend import MujocoCpuBackend

WALK_SPEEDS = (0.1, 0.2, 0.3, 0.4)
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
    """One episode: a robot (index into the robot list), a forward speed command and a trunk mass factor."""

    robot: int
    v: float
    mass_scale: float = 1.0


@dataclass
class EpisodeResults:
    """Per-episode arrays, in job order."""

    returns: np.ndarray
    fell: np.ndarray
    alive_steps: np.ndarray
    vx_error_sum: np.ndarray
    roll_sq_sum: np.ndarray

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
                 advance: Advance | None = None) -> EpisodeResults:
    """Run every job for ``steps`` control steps, ``batch_size`` environments at a time (batch b seeded seed+b)."""
    n_jobs = len(jobs)
    out = EpisodeResults(np.zeros(n_jobs), np.zeros(n_jobs, dtype=bool), np.zeros(n_jobs), np.zeros(n_jobs),
                         np.zeros(n_jobs))
    threads = torch.get_num_threads()
    # One torch thread: idle torch workers spinning beside the physics threads slow the physics down.
    torch.set_num_threads(1)
    try:
        for b, start in enumerate(range(0, n_jobs, batch_size)):
            chunk = jobs[start:start + batch_size]
            result = _run_batch(policy, env_cfg, robots, models, chunk, steps, seed + b, advance)
            for name in out.__dataclass_fields__:
                getattr(out, name)[start:start + len(chunk)] = getattr(result, name)
    finally:
        torch.set_num_threads(threads)
    return out


def _run_batch(policy: ActorCritic, env_cfg: EnvConfig, robots: list[RobotSpec], models: list[mujoco.MjModel],
               jobs: list[Job], steps: int, seed: int, advance: Advance | None) -> EpisodeResults:
    n = len(jobs)
    assignment = [j.robot for j in jobs]
    scales = [j.mass_scale for j in jobs]
    curriculum = any(s != 1.0 for s in scales)
    # Slots whose trunk changes need models of their own; the others share their robot's model.
    slot_models = [copy.copy(models[r]) if curriculum else models[r] for r in assignment]
    cfg = replace(env_cfg, num_envs=n, episode_length=steps, seed=seed, randomization=RandomizationConfig())
    env = LocomotionEnv(robots, cfg, models=models, backend=MujocoCpuBackend(slot_models, cfg.threads),
                        robot_assignment=assignment)
    v_cmd = torch.tensor([j.v for j in jobs], dtype=torch.float32)
    try:
        env.set_commands(v_cmd, torch.zeros(n))
        obs = env.reset()
        state = torch.zeros(n, policy.actor_state_size)
        alive = torch.ones(n, dtype=torch.bool)
        fell = torch.zeros(n, dtype=torch.bool)
        returns, alive_steps, vx_err, roll_sq = (torch.zeros(n, dtype=torch.float64) for _ in range(4))
        for t in range(steps):
            if curriculum and t > 0 and t % MASS_INTERVAL_STEPS == 0:
                for i, (r, s) in enumerate(zip(assignment, scales)):
                    scale_trunk(env.backend.model(i), models[r], trunk_factor(s, t))
            roll, _, yaw = roll_pitch_yaw(env.qpos[:, 3:7])
            vx = to_heading(env.qvel[:, :3], yaw)[:, 0]
            live = alive.double()
            alive_steps += live
            vx_err += live * (vx - v_cmd).abs().double()
            roll_sq += live * roll.double() ** 2
            action, state = policy.actor_step(obs, state)
            obs, reward, done, info = env.step(action)
            returns += live * reward.double()
            fell |= alive & info["fell"]
            alive &= ~done
            if advance is not None:
                advance(n)
    finally:
        env.close()
    return EpisodeResults(returns.numpy(), fell.numpy(), alive_steps.numpy(), vx_err.numpy(), roll_sq.numpy())


# ---- metrics ----------------------------------------------------------------------------------------------
def summarize(res: EpisodeResults) -> dict:
    """MER (and its std over episodes), survival and mean tracking error of a group of episodes."""
    return {
        "episodes": int(len(res.returns)),
        "mer": float(res.returns.mean()),
        "mer_std": float(res.returns.std()),
        "survival": float(1.0 - res.fell.mean()),
        "tracking_error": float(res.vx_error_sum.sum() / max(res.alive_steps.sum(), 1.0)),
    }


def roll_rms_deg(res: EpisodeResults) -> np.ndarray:
    """Per-episode RMS of the base roll over the steps alive, in degrees."""
    return np.degrees(np.sqrt(res.roll_sq_sum / np.maximum(res.alive_steps, 1.0)))


# ---- protocols ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Protocol:
    steps: int
    jobs: Callable[[int, int], list[Job]]  # (number of robots, episodes) -> the episodes to run
    tables: Callable[[list[Job], EpisodeResults, list[str]], dict]  # (jobs, results, robot names) -> tables


def _paired(num_robots: int, per_row: int, speed: float, mass_scale: float = 1.0) -> list[Job]:
    """``per_row`` episodes spread over the robots in turn, each robot getting +speed and -speed in pairs."""
    return [Job((j // 2) % num_robots, speed if j % 2 == 0 else -speed, mass_scale) for j in range(per_row)]


def walk_jobs(num_robots: int, episodes: int) -> list[Job]:
    per_row = max(2, episodes // len(WALK_SPEEDS))
    return [job for x in WALK_SPEEDS for job in _paired(num_robots, per_row, x)]


def walk_tables(jobs: list[Job], res: EpisodeResults, names: list[str]) -> dict:
    speed = np.array([abs(j.v) for j in jobs])
    rows = [{"speed": x, **summarize(res.subset(np.isclose(speed, x)))} for x in WALK_SPEEDS]
    return {"steps": WALK_STEPS, "rows": rows}


def mass_jobs(num_robots: int, episodes: int) -> list[Job]:
    per_row = max(2, episodes // len(MASS_SCALES))
    return [job for s in MASS_SCALES for job in _paired(num_robots, per_row, MASS_SPEED, s)]


def mass_tables(jobs: list[Job], res: EpisodeResults, names: list[str]) -> dict:
    scale = np.array([j.mass_scale for j in jobs])
    rows = [{"s_m": s, **summarize(res.subset(np.isclose(scale, s)))} for s in MASS_SCALES]
    return {"steps": MASS_STEPS, "speed": MASS_SPEED, "interval_steps": MASS_INTERVAL_STEPS,
            "factors": "s_m, s_m^2, s_m^3 at 2, 4, 6 s", "rows": rows}


def roll_jobs(num_robots: int, episodes: int) -> list[Job]:
    """One episode per robot and speed (the paper's per-robot RMSE); ``episodes`` does not apply."""
    return [Job(r, v) for v in ROLL_SPEEDS for r in range(num_robots)]


def roll_tables(jobs: list[Job], res: EpisodeResults, names: list[str]) -> dict:
    rms = roll_rms_deg(res)
    speed = np.array([j.v for j in jobs])
    robot = np.array([j.robot for j in jobs])
    rows = []
    for v in ROLL_SPEEDS:
        mask = np.isclose(speed, v)
        rows.append({"speed": v, "roll_rmse_deg": float(rms[mask].mean()), **summarize(res.subset(mask))})
    per_robot = [{"robot": name, "roll_rmse_deg": float(rms[robot == i].mean())} for i, name in enumerate(names)]
    return {"steps": ROLL_STEPS, "rows": rows, "per_robot": per_robot,
            "mean_roll_rmse_deg": float(np.mean([r["roll_rmse_deg"] for r in rows]))}


PROTOCOLS = {
    "walk": Protocol(WALK_STEPS, walk_jobs, walk_tables),
    "mass": Protocol(MASS_STEPS, mass_jobs, mass_tables),
    "roll": Protocol(ROLL_STEPS, roll_jobs, roll_tables),
}


def run_protocols(policy: ActorCritic, env_cfg: EnvConfig, robots: list[RobotSpec], models: list[mujoco.MjModel],
                  names: list[str], episodes: int = DEFAULT_EPISODES, seed: int = 0, batch_size: int = BATCH_SIZE,
                  progress: bool = False) -> dict:
    """Run the named protocols on ``robots``; returns ``{protocol: tables}``."""
    plans = {name: PROTOCOLS[name].jobs(len(robots), episodes) for name in names}
    total = sum(len(jobs) * PROTOCOLS[name].steps for name, jobs in plans.items())
    results = {}
    with _Bar(total, progress) as bar:
        for i, (name, jobs) in enumerate(plans.items()):
            protocol = PROTOCOLS[name]
            bar.describe(f"{name} ({len(jobs)} episodes)")
            res = run_episodes(policy, env_cfg, robots, models, jobs, protocol.steps, seed + 1000 * i, batch_size,
                               bar.advance)
            results[name] = protocol.tables(jobs, res, [r.name for r in robots])
    return results


class _Bar:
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

    def __enter__(self) -> _Bar:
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

