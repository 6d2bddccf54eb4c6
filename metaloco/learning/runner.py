"""The training runner: collection, PPO updates, logging, checkpoints, resume and clean interruption.

A run directory holds ``config.json``, ``robots.json``, ``checkpoint.pt`` (latest, atomic), ``metrics.jsonl``
(one line per iteration) and TensorBoard event files under ``tb/``.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import os
import signal
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import torch

from metaloco import MetalocoError, __version__
from metaloco.config import TrainConfig
from metaloco.envs.config import ACTION_DIM
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.learning.averaging import WeightAverage
from metaloco.learning.checkpoint import deployed_weights, load_checkpoint, save_checkpoint
from metaloco.learning.cloning import (
    ReferenceCloning,
    ReferenceTerm,
    Teacher,
    TeacherLabels,
    cloned_gaits,
    reference_weights,
    teacher_knowledge,
    teachers_digest,
    weight_borne_gaits,
)
from metaloco.learning.distributed import PeerLostError, World, close_world, init_world
from metaloco.learning.policies import ActorCritic, grow_observation, grow_width, widths
from metaloco.learning.ppo import PPO
from metaloco.learning.storage import RolloutStorage
from metaloco.robots.generator import generate_robots
from metaloco.robots.spec import RobotSpec, load_template


def training_robots(cfg: TrainConfig) -> list[RobotSpec]:
    if cfg.nominal:
        return [load_template(t) for t in cfg.templates]
    return generate_robots(list(cfg.templates), cfg.num_robots, cfg.robot_seed, cfg.layouts, cfg.knee_spread)


def rank_robots(robots: list[RobotSpec], world: World) -> list[RobotSpec]:
    """This rank's share of the training robots: a contiguous block, so each rank holds every template (the
    generator uses them in turn) as the whole set does."""
    if len(robots) < world.size:
        raise MetalocoError(f"{len(robots)} training robots cannot be shared by {world.size} ranks; "
                            "use --robots of at least the number of processes")
    bounds = [len(robots) * r // world.size for r in range(world.size + 1)]
    return robots[bounds[world.rank]:bounds[world.rank + 1]]


@torch.no_grad()
def collect_rollout(policy: ActorCritic, env, storage: RolloutStorage, obs: torch.Tensor, state: torch.Tensor,
                    starts: torch.Tensor, gamma: float, lam: float, reference_term: ReferenceTerm | None = None):
    """Fill ``storage`` with one rollout and its GAE returns; returns where the environments now stand.

    ``env`` is any batched environment with the LocomotionEnv step interface. The recurrent state is
    cleared where ``starts`` marks a new meta-episode, and stored as it goes into each step, so the update
    replays every sequence from exactly the state the actions were taken with. A time-out adds the
    discounted value of its terminal observation to its last reward (bootstrapping); a fall does not.
    With ``reference_term`` each step also stores its labels and their weights, for PPO's reference term; a grouped
    storage also keeps each row's gait.
    """
    split = policy.actor_state_size
    std = torch.exp(policy.log_std)
    for _ in range(storage.steps):
        state = state * (~starts).float()[:, None]
        mean, value, next_state = policy.step(obs, state)
        action = mean + std * torch.randn_like(mean)
        log_prob = policy.distribution(mean).log_prob(action).sum(-1)
        if reference_term is not None:
            storage.add_labels(*reference_term(env, obs, starts))
        if storage.groups is not None:
            storage.add_groups(env.cmd.gait)
        next_obs, reward, done, info = env.step(action)
        timeout = info["timeout"]
        if timeout.any():
            ids = timeout.nonzero().squeeze(-1)
            reward = reward.clone()
            reward[ids] += gamma * policy.value_step(info["terminal_obs"][ids], next_state[ids, split:])
        storage.add(obs, state, starts, action, log_prob, value, reward, done)
        obs, state, starts = next_obs, next_state, info["meta_reset"]
    last_value = policy.step(obs, state * (~starts).float()[:, None])[1]
    storage.compute_returns(last_value, gamma, lam)
    return obs, state, starts


@dataclass
class IterationTimes:
    collect: float
    update: float


class Trainer:
    def __init__(self, cfg: TrainConfig, run_dir: Path | str, resume: bool = False, log_tensorboard: bool = True,
                 backend: str = "cpu", device: str = "cpu", total_samples: int | None = None,
                 clone_samples: int | None = None, checkpoint_minutes: float | None = None,
                 snapshot_minutes: tuple[float, ...] | None = None):
        """``backend`` (``cpu`` or ``warp``) steps the physics; ``device`` holds the environment's math, the policy and
        PPO. Neither is part of the run's config: a run may resume on another machine. A resumed run keeps its own
        config but for ``total_samples``, which extends (or sets) its budget when given, and ``clone_samples``, which
        sets its reference cloning's budget anew while PPO has not started, no lower than what it cloned (a cloning
        longer than a session goes on in the next; both budgets count samples), and ``checkpoint_minutes`` and
        ``snapshot_minutes``, its bookkeeping, which replace its own when given (a run continued in another session
        takes snapshots at new times). The run's config.json is rewritten with what changed.

        Under torchrun (``learning.distributed``) each of the W ranks runs ``cfg.env.num_envs`` environments on its
        share of the robots, with its own environment seed; an iteration then holds W times the samples, and
        only rank 0 writes the run folder. A run may resume with another number of ranks: its budget is samples."""
        self.run_dir = Path(run_dir)
        self.checkpoint_path = self.run_dir / "checkpoint.pt"
        self.metrics_path = self.run_dir / "metrics.jsonl"
        self.iteration, self.samples, self.wall_time = 0, 0, 0.0
        if resume:
            if not self.checkpoint_path.exists():
                raise MetalocoError(f"nothing to resume: {self.checkpoint_path} does not exist")
            data = load_checkpoint(self.checkpoint_path)
            cfg = TrainConfig.from_dict(data["config"])
            if total_samples is not None:
                cfg.total_samples = total_samples
            if checkpoint_minutes is not None:
                if not checkpoint_minutes > 0:
                    raise MetalocoError(f"checkpoint_minutes must be positive, got {checkpoint_minutes}")
                cfg.checkpoint_minutes = checkpoint_minutes
            if snapshot_minutes is not None:
                trained = data["progress"]["wall_time"] / 60
                passed = [m for m in snapshot_minutes if m <= trained]
                if passed:
                    raise MetalocoError(f"snapshot minutes {', '.join(f'{m:g}' for m in passed)} have passed: the run "
                                        f"has trained {trained:.1f} min (the times count the whole run)")
                cfg.snapshot_minutes = snapshot_minutes
            if clone_samples is not None:
                done = data["progress"]["samples"]
                if not data["progress"].get("cloning", False):
                    raise MetalocoError(f"{self.run_dir} has started PPO (or never cloned): its cloning cannot go on")
                if clone_samples < done:
                    raise MetalocoError(f"{self.run_dir} has cloned {done} samples already; a cloning to go on "
                                        f"needs at least that, got {clone_samples}")
                cfg.cloning.samples = clone_samples
        elif clone_samples is not None:
            raise MetalocoError("clone_samples sets a resumed run's cloning budget; a new run sets cfg.cloning.samples")
        elif checkpoint_minutes is not None or snapshot_minutes is not None:
            raise MetalocoError("checkpoint_minutes and snapshot_minutes set a resumed run's; a new run's are in cfg")
        elif self.checkpoint_path.exists():
            raise MetalocoError(f"{self.run_dir} already holds a run; pass --resume to continue it or choose --out")
        self.cfg = cfg
        self.world, self.device = init_world(torch.device(device))
        torch.manual_seed(cfg.seed)
        self.robots = training_robots(cfg)
        env_cfg = cfg.env
        if self.world.distributed:
            env_cfg = dataclasses.replace(cfg.env, seed=cfg.env.seed + self.world.rank)
        self.env = LocomotionEnv(rank_robots(self.robots, self.world), env_cfg, backend=backend, device=self.device)
        self.policy = ActorCritic(cfg.policy, cfg.env.obs_dim, ACTION_DIM,
                                  cfg.env.critic_obs_dim - cfg.env.obs_dim).to(self.device)
        self.ppo = PPO(self.policy, cfg.ppo, self.world)
        self.storage = RolloutStorage(cfg.ppo.rollout_steps, cfg.env.num_envs, cfg.env.critic_obs_dim, ACTION_DIM,
                                      self.policy.state_size, self.device, labelled=cfg.ppo.reference_coef > 0,
                                      grouped=cfg.ppo.advantage_by_gait)
        if cfg.init_from is not None and not resume:
            self._warm_start(Path(cfg.init_from))
        if resume:
            self.policy.load_state_dict(data["policy"])
            self.ppo.optimizer.load_state_dict(data["optimizer"])
            progress = data["progress"]
            self.iteration, self.samples = progress["iteration"], progress["samples"]
            self.wall_time = progress["wall_time"]
            if data.get("curricula") is not None and not self.world.distributed:
                self.env.load_curricula_state(data["curricula"])
        if self.world.distributed:
            # Sampling differs by rank; the initial weights (seeded alike) are made identical beyond doubt.
            torch.manual_seed(cfg.seed + 1000 * self.world.rank)
            self.world.broadcast_module(self.policy)
        # the weights that act (``learning.averaging``): from the run's first weights, or a resume's saved average
        self.average = WeightAverage(self.policy, cfg.weight_average) if cfg.weight_average != 0 else None
        if self.average is not None and resume and data.get("average") is not None:
            self.average.load(data["average"])
        self.samples_per_iteration = cfg.samples_per_iteration * self.world.size
        if cfg.refit_normalizer and cfg.init_from is None:
            raise MetalocoError("refit_normalizer refits a warm start's observation statistics: give --init-from")
        # Reference cloning, until its samples are spent and PPO's first iteration has reset the optimizer (a
        # checkpoint says whether that happened: samples alone do not, a resume may change the samples per iteration)
        cloning = 0 < cfg.cloning.samples and (not resume or data["progress"].get("cloning", False))
        for name in ("teacher_weight", "specialist_weight"):
            if getattr(cfg.cloning, name) < 0:
                raise MetalocoError(f"cloning's {name} must be >= 0, got {getattr(cfg.cloning, name)}")
        if cfg.cloning.teacher_weight > 0 and cfg.ppo.reference_coef <= 0:
            raise MetalocoError("cloning's teacher_weight weighs the teachers in PPO's reference term: give "
                                "--reference-coef > 0 too")
        specialist_term = bool(cfg.cloning.specialists) and cfg.cloning.specialist_weight > 0 \
            and cfg.ppo.reference_coef > 0
        # the configured cloning, not this start's: a resumed run's cloning may be over
        if cfg.cloning.specialists and not (specialist_term or cfg.cloning.samples > 0):
            raise MetalocoError("cloning's specialists teach in cloning (--clone-samples) or in PPO's reference term "
                                "(--reference-coef > 0 with cloning.specialist_weight > 0): give one")
        teacher_term = cfg.cloning.teacher_weight > 0 or specialist_term
        teachers = self._teachers() if cloning or teacher_term else ()
        if teacher_term and not teachers:
            raise MetalocoError("cloning's teacher_weight needs a teacher: give --init-from")
        self.teachers_digest = teachers_digest(teachers)
        saved = data["progress"].get("teacher") if resume else None
        if saved is not None and self.teachers_digest is not None and saved != self.teachers_digest:
            sources = " or ".join(filter(None, (*cfg.cloning.specialists, cfg.init_from, cfg.cloning.layout_teacher)))
            raise MetalocoError(f"{sources} is not the policy this run began learning from (it changed since); "
                                "restore it to resume, or start a new run")
        self.cloning = ReferenceCloning(self.policy, cfg.cloning, teachers, self.world) if cloning else None
        if self.cloning is not None:
            self.env.restrict_lateral(self.cloning.lateral_layouts)
            if not resume:  # cloning fits at the configured rate; the adaptive one is PPO's
                for group in self.ppo.optimizer.param_groups:
                    group["lr"] = cfg.ppo.learning_rate
        self.reference_term = None
        if cfg.ppo.reference_coef > 0:
            warm_started = cfg.init_from is not None
            borne = weight_borne_gaits(cfg.cloning, self.device)
            # the teachers that weigh in the term: one at weight 0 stays out, its rows learn the reference
            weighed = [(t, cfg.cloning.specialist_weight if t.first else cfg.cloning.teacher_weight) for t in teachers]
            weighed = [(t, w) for t, w in weighed if w > 0] if teacher_term else []
            labels = (TeacherLabels(tuple(t for t, _ in weighed),
                                    cloned_gaits(cfg.cloning, warm_started).to(self.device),
                                    cfg.cloning.teachers_first, borne) if weighed else None)
            teacher_weights = torch.tensor([w for _, w in weighed], device=self.device)
            self.reference_term = ReferenceTerm(reference_weights(cfg.cloning, cfg.ppo, warm_started).to(self.device),
                                                labels, teacher_weights, borne)
        if self.world.main:  # written once every check has passed: a refused run leaves the folder as it was
            if not resume:
                self.run_dir.mkdir(parents=True, exist_ok=True)
                _write_json(self.run_dir / "config.json", {"code_version": __version__, **cfg.to_dict()})
                _write_json(self.run_dir / "robots.json", [r.to_dict() for r in self.robots])
            else:
                self._truncate_metrics(self.iteration)
                if any(v is not None for v in (total_samples, clone_samples, checkpoint_minutes, snapshot_minutes)):
                    _write_json(self.run_dir / "config.json", {"code_version": __version__, **cfg.to_dict()})
        self.writer = None
        if log_tensorboard and self.world.main:
            from torch.utils.tensorboard import SummaryWriter

            self.writer = SummaryWriter(str(self.run_dir / "tb"), purge_step=self.iteration or None)

    # ---- loop ---------------------------------------------------------------------------------------
    def train(self, progress: bool = True) -> dict:
        cfg = self.cfg
        obs = self.env.reset()
        if self.iteration > 0:  # a fresh run's first falls spread its episodes; a resumed policy may never fall
            self.env.stagger_time_limits()
        elif not cfg.refit_normalizer:  # a refit takes the first rollout's statistics instead
            self.policy.normalizer.update(obs, self.world)
        state = self.policy.initial_state(cfg.env.num_envs)
        starts = torch.ones(cfg.env.num_envs, dtype=torch.bool, device=self.device)
        last_save = time.monotonic()
        remaining = -(-max(cfg.total_samples - self.samples, 0) // self.samples_per_iteration)
        bar = _ProgressBar(self.iteration + remaining, self.iteration, enabled=progress and self.world.main)
        previous_sigterm = signal.signal(signal.SIGTERM, _raise_interrupt)
        previous_threads = torch.get_num_threads()
        record: dict = {}
        try:
            while self.samples < cfg.total_samples:
                t0 = time.monotonic()
                # One torch thread while collecting: idle torch workers spinning beside the physics threads
                # slow the batched physics down; the update then uses all of them.
                torch.set_num_threads(1)
                cloning = self.cloning is not None and self.samples < cfg.cloning.samples
                if self.cloning is not None and not cloning:  # PPO's first iteration, without cloning's momenta
                    self.ppo.reset_optimizer()
                    self.env.restrict_lateral(None)
                    self.cloning = None
                collect = self.cloning.collect if cloning else partial(collect_rollout, self.policy,
                                                                          reference_term=self.reference_term)
                obs, state, starts = collect(self.env, self.storage, obs, state, starts, cfg.ppo.gamma, cfg.ppo.lam)
                torch.set_num_threads(cfg.torch_threads)
                t1 = time.monotonic()
                losses = (self.cloning.update(self.storage, self.ppo.optimizer, cfg.ppo) if cloning
                          else self.ppo.update(self.storage))
                rollout_obs = self.storage.obs.reshape(-1, cfg.env.critic_obs_dim)
                refit = self.iteration == 0 and cfg.refit_normalizer
                if refit:
                    self.policy.refit_normalizer(rollout_obs, self.world)
                else:
                    self.policy.normalizer.update(rollout_obs, self.world)
                if self.average is not None:
                    if refit:  # a refit reparametrizes the weights: average from them on
                        self.average.reset(self.policy)
                    else:
                        self.average.update(self.policy)
                t2 = time.monotonic()
                self.iteration += 1
                self.samples += self.samples_per_iteration
                wall_before = self.wall_time
                self.wall_time += t2 - t0
                record = self._log(losses, IterationTimes(t1 - t0, t2 - t1))
                bar.update(record)
                if time.monotonic() - last_save > cfg.checkpoint_minutes * 60:
                    self.save()
                    last_save = time.monotonic()
                for minutes in cfg.snapshot_minutes:
                    if wall_before < minutes * 60 <= self.wall_time:
                        self.save(self.run_dir / "snapshots" / f"{minutes:g}min.pt")
        except (KeyboardInterrupt, PeerLostError) as stop:
            # Ctrl-C, the launcher's SIGTERM after a rank failed, or this rank seeing the failure first: which of
            # the last two comes first is a race, and either way the run stops with its state saved.
            signal.signal(signal.SIGTERM, signal.SIG_IGN)  # a SIGTERM now would tear the checkpoint being written
            self.save()
            bar.close()
            # the physics thread pool and the TensorBoard writer would keep the process alive; a launcher's SIGTERM
            # arrives as KeyboardInterrupt too, so no rank waits here for peers that may be gone
            self.close(peers_alive=False)
            if isinstance(stop, KeyboardInterrupt):
                raise
            saved = "checkpoint saved in" if self.world.main else "the last checkpoint is in"
            raise MetalocoError(f"rank {self.world.rank}: another rank of this distributed run stopped ({stop}); "
                                f"{saved} {self.checkpoint_path}; continue with --resume") from stop
        finally:
            signal.signal(signal.SIGTERM, previous_sigterm)
            torch.set_num_threads(previous_threads)
        self.save()
        bar.close()
        self.close()
        return record

    def _warm_start(self, path: Path) -> None:
        """Start from the policy of checkpoint ``path`` (``_load_policy``), with the action std of ``init_std``.

        At another discount the critic's values are rescaled by the horizons' ratio, (1 - gamma_source) /
        (1 - gamma), exact for a constant reward that never ends: PPO's clipped value loss moves a value by about
        ``clip`` an update at most, so a critic of 0.95 learning the returns of 0.99 (five times as large) would
        take about as many updates as a 5 M-sample run has, its advantages off all the while."""
        source_cfg, _ = self._load_policy(self.policy, path)
        if source_cfg.ppo.gamma != self.cfg.ppo.gamma:
            self.policy.critic.scale_output((1 - source_cfg.ppo.gamma) / (1 - self.cfg.ppo.gamma))
        if self.cfg.init_std is not None:
            with torch.no_grad():
                self.policy.log_std.fill_(math.log(self.cfg.init_std))

    def _teachers(self) -> tuple[Teacher, ...]:
        """Reference cloning's teachers: ``CloningConfig.specialists`` first (they label their gaits, cloned or not),
        then for the gaits it does not clone the warm start's policy as it was (read again from ``init_from`` on a
        resume; their digests are checked), then ``CloningConfig.layout_teacher``'s; each knows the layouts of its
        checkpoint's robots and the gaits of its config (``teacher_knowledge``)."""
        layout_teacher, specialists = self.cfg.cloning.layout_teacher, self.cfg.cloning.specialists
        if self.cfg.init_from is None:
            if layout_teacher is not None:
                raise MetalocoError("cloning's layout_teacher teaches beside a warm start: give --init-from too")
            if specialists:
                raise MetalocoError("cloning's specialists teach beside a warm start: give --init-from too")
            return ()
        teachers = []
        sources = [("cloning.specialists", path, True) for path in specialists]
        sources.append(("--init-from", self.cfg.init_from, False))
        if layout_teacher is not None:
            sources.append(("cloning.layout_teacher", layout_teacher, False))
        for option, path, first in sources:
            teacher = copy.deepcopy(self.policy)
            source, layouts = self._load_policy(teacher, Path(path), option)
            knows = teacher_knowledge(source.env, layouts).to(self.device)
            teachers.append(Teacher(teacher.requires_grad_(False), source.env, knows, first))
        return tuple(teachers)

    def _load_policy(self, policy: ActorCritic, path: Path,
                     option: str = "--init-from") -> tuple[TrainConfig, set[str]]:
        """Load the policy of checkpoint ``path`` (the weights it acts with, ``deployed_weights``) into ``policy``
        (same architecture; an observation that grew, the actor's or the critic's, gets the new inputs at zero weight,
        ``grow_observation``, and wider layers their new units at zero weight out, ``grow_width``); returns its config
        and its robots' leg layouts. ``option``: what the user gave the path as, for the errors."""
        source = load_checkpoint(path)
        source_cfg = TrainConfig.from_dict(source["config"])
        arch = source_cfg.policy.arch
        if arch != self.cfg.policy.arch:
            raise MetalocoError(f"{option} {path}: a {arch} policy cannot start a {self.cfg.policy.arch} run")
        weights = deployed_weights(source)
        old, new = source_cfg.env, self.cfg.env
        try:
            if widths(source_cfg.policy) != widths(self.cfg.policy):
                weights = grow_width(weights, source_cfg.policy, policy)
            if old.critic_layout != new.critic_layout:
                weights = grow_observation(weights, policy, old.layout, new.layout, old.critic_layout,
                                           new.critic_layout)
            policy.load_state_dict(weights)
        except MetalocoError as err:
            raise MetalocoError(f"{option} {path}: {err}") from None
        except RuntimeError as err:
            raise MetalocoError(f"{option} {path}: its policy does not fit this run's ({err})") from None
        return source_cfg, {RobotSpec.from_dict(r).layout for r in source["robots"]}

    def save(self, path: Path | None = None) -> None:
        if not self.world.main:
            return
        progress = {"iteration": self.iteration, "samples": self.samples, "wall_time": self.wall_time}
        if self.cloning is not None:  # PPO has not started
            progress["cloning"] = True
        if self.teachers_digest is not None:
            progress["teacher"] = self.teachers_digest
        # one process's slots and robots: under torchrun the ranks' curricula differ, and a resume starts them again
        curricula = None if self.world.distributed else self.env.curricula_state()
        save_checkpoint(path or self.checkpoint_path, self.policy, self.ppo.optimizer, self.cfg, self.robots, progress,
                        self.average.state if self.average is not None else None, curricula)

    def close(self, peers_alive: bool = True) -> None:
        self.env.close()
        if self.writer is not None:
            self.writer.close()
        close_world(self.world, peers_alive)

    def _log(self, losses: dict, times: IterationTimes) -> dict:
        totals = self._pooled_totals(self.env.pop_stats(), losses)
        episodes, steps = int(totals["episodes"]), max(int(totals["steps"]), 1)
        record = {
            "iteration": self.iteration,
            "samples": self.samples,
            "wall_time": round(self.wall_time, 2),
            "samples_per_s": round(self.samples_per_iteration / (times.collect + times.update), 1),
            "collect_s": round(times.collect, 3),
            "update_s": round(times.update, 3),
            "step_reward": totals["returns"] / totals["lengths"] if episodes else None,
            "episode_return": totals["returns"] / episodes if episodes else None,
            "episode_length": totals["lengths"] / episodes if episodes else None,
            "fall_rate": totals["falls"] / episodes if episodes else None,
            "episodes": episodes,
            "divergences": int(totals["divergences"]),
            "vx_error": totals["vx_error"] / steps,
            "action_std": float(torch.exp(self.policy.log_std.detach()).mean()),
            **{k: v / steps for k, v in totals.items() if k.startswith("term/")},
            **{k: v for k, v in totals.items() if k.startswith("loss/")},
            **self.env.curriculum_stats(),  # this rank's slots
            **_per_group(totals),
        }
        if not self.world.main:
            return record
        with open(self.metrics_path, "a") as f:
            f.write(json.dumps(record) + "\n")
        if self.writer is not None:
            for key, value in record.items():
                if isinstance(value, (int, float)) and key != "iteration":
                    self.writer.add_scalar(key, value, self.iteration)
        return record

    def _pooled_totals(self, stats, losses: dict) -> dict[str, float]:
        """The iteration's episode and step sums, summed over ranks, and its losses, averaged over ranks."""
        totals = {"returns": sum(stats.returns), "lengths": sum(stats.lengths), "episodes": len(stats.lengths),
                  "falls": stats.falls, "divergences": stats.divergences, "steps": stats.steps,
                  "vx_error": stats.vx_error_sum, **{f"term/{k}": v for k, v in sorted(stats.term_sums.items())},
                  **{f"group_sum/{k}": v for k, v in sorted(stats.group_sums.items())},
                  **{f"loss/{k}": v / self.world.size for k, v in losses.items()}}
        if self.world.distributed:
            pooled = self.world.all_sum(torch.tensor(list(totals.values()), dtype=torch.float64))
            totals = dict(zip(totals, pooled.tolist()))
        return totals

    def _truncate_metrics(self, iteration: int) -> None:
        """Drop metric lines past the checkpoint: the resumed run writes them again."""
        if not self.metrics_path.exists():
            return
        kept = [line for line in self.metrics_path.read_text().splitlines()
                if line.strip() and json.loads(line)["iteration"] <= iteration]
        tmp = self.metrics_path.with_suffix(".tmp")
        tmp.write_text("".join(line + "\n" for line in kept))
        os.replace(tmp, self.metrics_path)


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def _write_json(path: Path, data) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2))
    os.replace(tmp, path)


def _per_group(totals: dict[str, float]) -> dict[str, float]:
    """Reward per step and falls per 1000 steps of each leg layout trained on (``layout/<name>/...``) and each
    commanded gait (``gait/<name>/...``, runs that train several), from their own steps."""
    out = {}
    for key, steps in totals.items():
        group, kind, name = key.removeprefix("group_sum/").split("/") if key.startswith("group_sum/") else ("",) * 3
        if kind == "steps" and steps > 0:
            out[f"{group}/{name}/step_reward"] = totals[f"group_sum/{group}/reward/{name}"] / steps
            out[f"{group}/{name}/falls_per_1k_steps"] = 1000.0 * totals[f"group_sum/{group}/falls/{name}"] / steps
    return out


class _ProgressBar:
    """Iteration, reference cloning while it lasts, samples/s, reward, episode length, falls and ETA, on stderr."""

    def __init__(self, total: int, done: int, enabled: bool):
        self.enabled = enabled
        if not enabled:
            return
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        self.progress = Progress(
            TextColumn("[bold]it {task.completed}/{task.total}"), BarColumn(),
            TextColumn("{task.fields[info]}"), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
            transient=False,
        )
        self.task = self.progress.add_task("train", total=total, completed=done, info="")
        self.progress.start()

    def update(self, r: dict) -> None:
        if not self.enabled:
            return
        fmt = lambda v, spec: "-" if v is None else format(v, spec)  # noqa: E731
        phase = "cloning  " if "loss/cloning_loss" in r else ""
        info = (f"{phase}{r['samples_per_s']:.0f} samples/s  reward {fmt(r['step_reward'], '.3f')}  "
                f"len {fmt(r['episode_length'], '.0f')}  falls {fmt(r['fall_rate'], '.2f')}")
        self.progress.update(self.task, completed=r["iteration"], info=info)

    def close(self) -> None:
        if self.enabled:
            self.progress.stop()
            self.enabled = False
