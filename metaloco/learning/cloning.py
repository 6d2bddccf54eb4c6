"""Reference cloning: before PPO, the actor learns to play the reference back, so that every gait starts walking.

The imitation reward is a product of kernels, near zero for a policy that does not yet move as the reference
does, and a policy warm-started from a trot does not find the other gaits by exploring: after 67 M samples of
the joystick preset the walk, pace, bound and pronk kept 0.08-0.33 of the unseen robots up at 0.2 m/s, where
their references alone, sent as PD targets with no policy at all, keep 0.62-0.90 up
(``benchmarks/reference_playback.py``). The reference is a privileged teacher the deployed policy never has
(SPEC 11: no reference generator at run time), so it is learned as a starting point, not kept as an input.

A cloning iteration collects a rollout in which each environment executes its teacher's action, or (a share of
them, ``CloningConfig.student_share``) the policy's own, plus the policy's exploration noise, and then fits the
actor's mean to the teacher's clean action, sequence by sequence from the recurrent state it collected with, as
the PPO update replays them; the critic fits the rollout's returns, so PPO starts with values of the gaits. The
teacher of a row is the reference's own joint angles (``LocomotionEnv.reference_action``) where its gait is
cloned, and the warm-start policy where it is not (the trot a default already walks better than its reference
plays back: 0.70 of the robots up with no policy, 1.00 with it), its actions converted to the run's action
convention. A teacher whose observation has no lateral command leaves the rows that have one to the reference.
PPO then starts with a fresh optimizer.

A second teacher (``CloningConfig.layout_teacher``, a checkpoint) takes the rows of the gaits not cloned whose robot's
leg layout the warm start never trained on: a teacher labels only the layouts and gaits its own training had
(``teacher_knowledge``), the warm start before it (specialists, below, before both), the rows no teacher knows learn the
reference. The joystick line knows the planner's gaits on knees-back robots alone, and 5 M samples of PPO on the shipped
default's 70 robots of every layout (v24: from v14 at 25 M samples) left the other layouts near zero reward (0.002-0.017
a step over their last 40 iterations, the knees-back robots' 0.077), where the shipped default walks them all: it
teaches them the trot. With the cloned gaits' rule the knees-back robots' gaits learn the reference for the cloning's
samples too, and after 1 M samples of it and 4 M of PPO (v27) the knees-back walk at 0.5 m/s survived 0.333 of the
field's episodes (v22, the same warm start without the layouts: 0.821). ``CloningConfig.teachers_first`` lets a teacher
keep the cloned gaits it knows; off by default: with it (v28) the knees-back walk at 0.5 m/s came back to 0.564 and the
bound rose, but the pace and pronk fell and the other layouts' trot survived 0.400 / 0.400 (v27: 0.575 / 0.500). In PPO
after the cloning v27 lost part of the trot it had cloned; ``CloningConfig.teacher_weight`` keeps the teachers beside
PPO as the reference term keeps the reference (``ReferenceTerm``): the rows they label in cloning go on learning their
actions, at that weight. At 1 (v30, from v23) the other layouts' trot tracked closer but survived no more (0.450 of the
field's episodes at 0.2 and 0.5 m/s), though the shipped default's labels, executed, keep every robot of the layouts
test set up: the student does not learn them closely enough. Off by default. The update reports each rollout's label
error by leg layout (``label_error/<layout>``): with the warm start's statistics refitted
(``TrainConfig.refit_normalizer``) and a student share of 0.8 (v38, 3 M samples from v23), the knees-back rows' stayed
at 0.0015-0.0024 and the other layouts' fell to 0.024-0.036, on the training robots: the student does not fit them there
either; twice the samples (v41, 6 M) brought them to 0.016-0.021 and the other layouts' trot on the field's test robots
from 0.700 / 0.675 to 0.875 / 0.850 of the episodes at 0.2 / 0.5 m/s. Twice that again (v42, 12 M) brought the error to
0.010-0.013 and the field rows nowhere (each within 0.1 of v41's). Split by labeller, the largest error of v42's
rollouts is on the other layouts' trot rows with a lateral command, which the layout teacher (no lateral input) leaves
to the reference: 0.034-0.130, against 0.011-0.015 on the rows it labels. ``CloningConfig.reference_lateral`` False
commands those layouts no lateral speed while cloning lasts (``teachable_lateral``, ``LocomotionEnv.restrict_lateral``),
so their trot has one teacher: in v44 (v41's recipe with it) their label error on the teacher's rows fell to 0.007-0.010
and their trot survived 1.000 / 0.925 of the field's episodes, their other gaits 0.05-0.15 below v41's.

Specialists (``CloningConfig.specialists``) are checkpoints trained on one gait or a few (their joystick's gaits at a
gait share of 1) on the robots a universal policy falls on at them: a universal run gives its robots tall for their
track (40 of 128) about 0.2 M samples of pace together in 5 M, and a specialist given 5 M samples of the pace on 128
such robots kept every knees-back test robot up at it (v74, the universal policy it started from: 0.575 / 0.675 of the
field's pace episodes). They label the rows of the gaits they know before every other teacher and the reference, cloned
gait or not, in cloning and in PPO's reference term (at ``CloningConfig.specialist_weight``): the universal policy
learns their actions by regression where PPO alone would need the samples the specialist had. At weight 5 the pace
specialist lifted the joystick line's knees-back gait rows (v84, v86, seeds 0 and 1: mean survival 0.885 and 0.890, the
pace at 0.5 m/s 0.825 and 0.850; the same recipe without it 0.827 and 0.842, the pace at 0.5 m/s 0.675 and 0.700;
docs/results.md, "### v81-v89").
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import torch
from torch import nn

from metaloco import MetalocoError
from metaloco.envs.config import ACTION_DIM, EnvConfig
from metaloco.envs.locomotion import LAYOUT_NAMES
from metaloco.learning.distributed import World
from metaloco.learning.policies import ActorCritic
from metaloco.learning.ppo import PPOConfig
from metaloco.learning.storage import RolloutStorage
from metaloco.motion.gait import GAIT_NAMES


@dataclass
class CloningConfig:
    samples: int = 0  # environment samples of cloning at the start of a run (0: none), counted in its budget
    # Gaits whose rows learn the reference's joint angles; the others learn the warm-start policy's actions
    # (without a warm start every gait is cloned).
    gaits: tuple[str, ...] = ("walk", "pace", "bound", "pronk", "stand")
    # Share of the environments that execute the student's own action in a rollout (drawn anew each rollout),
    # labelled by the teacher all the same, as DAgger does: the states a student visits on its own are where
    # it must know the teacher's action. 0: every environment executes its teacher's (behaviour cloning). With 0,
    # 1.5 M samples from the joystick line's v7 fitted the labels to a mean squared error of 0.0015, yet the student
    # stood through only 0.38 of the field test's 10 s stands and walked through 0.05-0.18 of its walks (the references
    # alone, played back for 5 s: 1.00 and 0.85-0.90). With 0.5 the same 1.5 M samples kept 0.20-0.83 of the four
    # other gaits' walks up (0.60-0.73 at 0.2 m/s) and 0.90 of the stands.
    student_share: float = 0.5
    # A checkpoint whose policy teaches the gaits not cloned on the leg layouts the warm start never trained on
    # (module docstring; the shipped default's, metaloco/policies/gru/checkpoint.pt, walks every layout). None: none.
    layout_teacher: str | None = None
    # A teacher that knows a cloned gait on a row's layout labels it too, so that the reference teaches only the rows
    # no teacher knows (module docstring). False: cloned gaits learn the reference on every row.
    teachers_first: bool = False
    # Weight of the teachers' labels in PPO's reference term, relative to ``PPOConfig.reference_coef``, on the rows
    # they label in cloning (module docstring): the teachers kept beside PPO, as the reference is. 0: they teach in
    # cloning only.
    teacher_weight: float = 0.0
    # True: rows with a lateral command that the teacher knowing their layout cannot take (its observation has none)
    # learn the reference, as rows no teacher knows do. False: while cloning lasts, robots of such layouts are
    # commanded no lateral speed (``teachable_lateral``), so the gaits their teacher knows learn from it alone;
    # their other gaits lose lateral commands too and learn the reference as before (module docstring).
    reference_lateral: bool = True
    # Gaits whose reference labels (in cloning and in PPO's reference term) carry the PD target offsets that make
    # its stance legs bear the robot's weight (``reference.gravity_offsets``); the others' labels are its joint
    # angles alone, which a PD joint holds only under a load's deflection (played back, the stand sinks 1.5-1.8 cm).
    # A config written when this was one switch (true: every reference label) still reads: true as every gait, false
    # as none, on the command line too (``--set cloning.weight_borne=true``).
    weight_borne: tuple[str, ...] = ()
    # Checkpoints of gait specialists (module docstring): each labels the gaits and layouts it knows
    # (``teacher_knowledge``) before the other teachers and the reference. (): none.
    specialists: tuple[str, ...] = ()
    # Weight of the specialists' labels in PPO's reference term, relative to ``PPOConfig.reference_coef``. 5: on the
    # joystick line the pace and bound specialists at 1 gained nothing (v81), the pace's at 5 did at two seeds, at 10
    # the walk gave it back.
    specialist_weight: float = 5.0

    def __post_init__(self) -> None:
        borne = (self.weight_borne,) if isinstance(self.weight_borne, str) else self.weight_borne
        if borne in (True, ("true",)):
            borne = GAIT_NAMES
        elif borne in (False, ("false",)):
            borne = ()
        self.weight_borne = tuple(borne)
        unknown = sorted(set(self.weight_borne) - set(GAIT_NAMES))
        if unknown:
            raise ValueError(f"cloning.weight_borne takes gaits ({', '.join(GAIT_NAMES)}), not {', '.join(unknown)}")


def weight_borne_gaits(cfg: CloningConfig, device: torch.device | str = "cpu") -> torch.Tensor:
    """(number of gaits,) bool: which gait indices' reference labels carry the robot's weight."""
    return torch.tensor([name in cfg.weight_borne for name in GAIT_NAMES], device=device)


def cloned_gaits(cfg: CloningConfig, warm_started: bool) -> torch.Tensor:
    """(number of gaits,) bool: which gait indices learn the reference."""
    unknown = sorted(set(cfg.gaits) - set(GAIT_NAMES))
    if unknown:
        raise MetalocoError(f"unknown gait {', '.join(unknown)} to clone; known: {', '.join(GAIT_NAMES)}")
    return torch.tensor([not warm_started or name in cfg.gaits for name in GAIT_NAMES])


def reference_weights(cloning: CloningConfig, ppo: PPOConfig, warm_started: bool) -> torch.Tensor:
    """(number of gaits,) float: the weight of PPO's reference term on each gait's rows, relative to
    ``PPOConfig.reference_coef`` (``PPOConfig.reference_gait_scale`` on the cloned gaits, 0 on the others)."""
    scale = torch.tensor(ppo.reference_gait_scale or (1.0,) * len(GAIT_NAMES))
    return cloned_gaits(cloning, warm_started).float() * scale


def teacher_knowledge(env: EnvConfig, layouts: set[str]) -> torch.Tensor:
    """(layouts, gaits) bool, ``LAYOUT_NAMES`` by ``GAIT_NAMES``: what a policy trained in ``env`` on robots of
    ``layouts`` knows: its gait where its joystick kept it in some draws, the gaits its joystick drew and the stand
    where it stood."""
    joystick = env.joystick
    gaits = {*(joystick.gaits if joystick.gait_share > 0 else ()), *((env.gait,) if joystick.gait_share < 1 else ())}
    if joystick.stand_share > 0 and joystick.stand_below > 0:
        gaits.add("stand")
    return torch.tensor([[layout in layouts and gait in gaits for gait in GAIT_NAMES] for layout in LAYOUT_NAMES])


def teachable_lateral(teachers: tuple[Teacher, ...]) -> torch.Tensor:
    """(len(LAYOUT_NAMES),) bool: the leg layouts whose rows may be commanded a lateral speed while cloning without
    leaving their labels to the reference: those a teacher with a lateral input knows, and those no teacher knows
    (they learn the reference anyway)."""
    def knows(t: Teacher) -> torch.Tensor:
        return torch.ones(len(LAYOUT_NAMES), dtype=torch.bool) if t.knows is None else t.knows.cpu().any(-1)

    known = torch.zeros(len(LAYOUT_NAMES), dtype=torch.bool)
    lateral = torch.zeros(len(LAYOUT_NAMES), dtype=torch.bool)
    for t in teachers:
        known |= knows(t)
        if t.knows_lateral:
            lateral |= knows(t)
    return lateral | ~known


@dataclass
class Teacher:
    """A teacher's policy (the warm start's, the layout teacher's or a specialist's; module docstring), with the
    environment config it was trained in: its action convention (its actions converted to the run's,
    ``LocomotionEnv.convert_action``, and its previous-action input shown in its own,
    ``LocomotionEnv.observed_action``) and observation (a teacher that never saw lateral commands, its input at zero
    weight, would teach the trot to ignore them, so rows with one learn the reference)."""

    policy: ActorCritic
    env: EnvConfig
    knows: torch.Tensor | None = None  # (layouts, gaits) bool on the env's device (``teacher_knowledge``); None: all
    first: bool = False  # a specialist's: it labels the rows it knows of the cloned gaits too

    @property
    def knows_lateral(self) -> bool:
        return any(name == "vy_cmd" for name, _ in self.env.layout)

    def labels(self, env) -> torch.Tensor:
        """(B,) bool: the rows of ``env`` whose robot's layout and gait, and lateral command, this teacher knows."""
        rows = torch.ones_like(env.cmd.gait, dtype=torch.bool)
        if self.knows is not None:
            rows = self.knows[env.slot_layout, env.cmd.gait]
        return rows if self.knows_lateral else rows & (env.cmd.vy == 0)

    @property
    def digest(self) -> str:
        """A short hash of the teacher's weights: a resumed run checks it still learns from the same policy."""
        state = self.policy.state_dict()
        return hashlib.sha256(b"".join(state[k].cpu().numpy().tobytes() for k in sorted(state))).hexdigest()[:16]


def teachers_digest(teachers: tuple[Teacher, ...]) -> str | None:
    """The teachers' digests (``Teacher.digest``): a resumed run checks it learns from the same ones."""
    return "+".join(t.digest for t in teachers) or None


class TeacherLabels:
    """Each step's labels: the first teacher that knows a free row's layout and gait (``Teacher.labels``) labels it
    with its clean action, the reference the others; free rows are those of the gaits not cloned (``cloned``, by gait
    index), every row with ``teachers_first`` or for a teacher that comes ``first`` (a specialist). The order of
    ``teachers`` decides which labels a row both know (``Trainer._teachers`` puts the specialists first). Each teacher
    keeps its recurrent state from step to step, cleared where a meta-episode starts, as the policy's is."""

    def __init__(self, teachers: tuple[Teacher, ...], cloned: torch.Tensor, teachers_first: bool = False,
                 weight_borne: torch.Tensor | None = None):
        self.teachers, self.cloned, self.teachers_first = teachers, cloned, teachers_first
        self.weight_borne = weight_borne  # by gait index (weight_borne_gaits); None: no gait's
        self.states: list[torch.Tensor] | None = None
        self.prev_action_at: slice | None = None  # where the observation holds the previous action

    @torch.no_grad()
    def __call__(self, env, obs: torch.Tensor, starts: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, A) the step's labels and (B,) long, the index of the teacher that labelled each row (-1: the
        reference)."""
        if self.states is None:
            self.states = [torch.zeros(env.num_envs, t.policy.actor_state_size, device=obs.device)
                           for t in self.teachers]
        keep = (~starts).float()[:, None]
        label = env.reference_action(_borne(self.weight_borne, env))
        free = torch.ones_like(starts) if self.teachers_first else ~self.cloned[env.cmd.gait]
        labeller = torch.full_like(env.cmd.gait, -1)
        for k, teacher in enumerate(self.teachers):
            action, self.states[k] = teacher.policy.actor_step(self.teacher_observation(env, obs, teacher),
                                                               self.states[k] * keep)
            mine = (free | teacher.first) & (labeller < 0) & teacher.labels(env)
            label = torch.where(mine[:, None], env.convert_action(action, teacher.env), label)
            labeller = torch.where(mine, k, labeller)
        return label, labeller

    def teacher_observation(self, env, obs: torch.Tensor, teacher: Teacher) -> torch.Tensor:
        """``obs`` as ``teacher``'s action convention has it: the previous action converted (the rest is the same)."""
        if self.prev_action_at is None:
            names = [name for name, _ in env.layout]
            start = sum(size for _, size in env.layout[:names.index("prev_action")])
            self.prev_action_at = slice(start, start + ACTION_DIM)
        obs = obs.clone()
        obs[:, self.prev_action_at] = env.observed_action(teacher.env)
        return obs


def _borne(weight_borne: torch.Tensor | None, env) -> torch.Tensor | bool:
    """Per row of ``env``: whether its reference label carries the robot's weight (by its commanded gait)."""
    return False if weight_borne is None else weight_borne[env.cmd.gait]


class ReferenceTerm:
    """The labels of PPO's reference term (``ppo`` module docstring), step by step: the reference's action with its
    gait's weight (``reference_weights``), and, given ``teachers`` (a ``TeacherLabels``), the teachers' actions on
    the rows they label, at each teacher's weight (``teacher_weights``, one per teacher:
    ``CloningConfig.teacher_weight`` or ``specialist_weight``)."""

    def __init__(self, gait_weights: torch.Tensor, teachers: TeacherLabels | None = None,
                 teacher_weights: torch.Tensor | None = None, weight_borne: torch.Tensor | None = None):
        if teachers is not None and (teacher_weights is None or len(teacher_weights) != len(teachers.teachers)):
            raise ValueError("ReferenceTerm: give teacher_weights, one per teacher")
        self.gait_weights, self.teachers, self.teacher_weights = gait_weights, teachers, teacher_weights
        self.weight_borne = weight_borne  # as TeacherLabels' (given teachers, their TeacherLabels labels)

    def __call__(self, env, obs: torch.Tensor, starts: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, A) labels and (B,) their weights."""
        weights = self.gait_weights[env.cmd.gait]
        if self.teachers is None:
            return env.reference_action(_borne(self.weight_borne, env)), weights
        label, labeller = self.teachers(env, obs, starts)
        return label, torch.where(labeller >= 0, self.teacher_weights[labeller.clamp(min=0)], weights)


class ReferenceCloning:
    """Collection with teachers' actions and the cloning update, for ``policy`` on ``env``; ``teachers``: the
    specialists first, then the warm start's (none without one), then the layout teacher's."""

    def __init__(self, policy: ActorCritic, cfg: CloningConfig, teachers: tuple[Teacher, ...] = (),
                 world: World = World()):
        self.policy, self.teachers, self.world = policy, teachers, world
        if not 0.0 <= cfg.student_share <= 1.0:
            raise MetalocoError(f"cloning's student_share must be a share in [0, 1], got {cfg.student_share}")
        self.student_share = cfg.student_share
        cloned = cloned_gaits(cfg, bool(teachers)).to(policy.log_std.device)
        self.labels = TeacherLabels(teachers, cloned, cfg.teachers_first,
                                    weight_borne_gaits(cfg, policy.log_std.device))
        # the layouts the run's environment may command lateral speeds while cloning lasts (None: every layout)
        self.lateral_layouts = None if cfg.reference_lateral else teachable_lateral(teachers)
        # the last rollout's squared label errors and steps, by labeller (the reference, a teacher) and layout
        self.label_errors = torch.zeros(2, 2, len(LAYOUT_NAMES), device=policy.log_std.device)

    @torch.no_grad()
    def collect(self, env, storage: RolloutStorage, obs: torch.Tensor, state: torch.Tensor, starts: torch.Tensor,
                gamma: float, lam: float):
        """Fill ``storage`` with one rollout (its ``actions``: the teachers' clean actions) and its GAE returns;
        returns where the environments now stand, as ``runner.collect_rollout`` does."""
        std = torch.exp(self.policy.log_std)
        by_student = (torch.rand(env.num_envs, device=obs.device) < self.student_share)[:, None]
        errors = torch.zeros_like(self.label_errors)
        for _ in range(storage.steps):
            state = state * (~starts).float()[:, None]
            mean, value, next_state = self.policy.step(obs, state)
            label, labeller = self.labels(env, obs, starts)
            group = (labeller >= 0).long() * len(LAYOUT_NAMES) + env.slot_layout  # (labeller, layout) flattened
            errors[0].view(-1).index_add_(0, group, ((mean - label) ** 2).mean(-1))
            errors[1].view(-1).index_add_(0, group, torch.ones_like(value))
            executed = torch.where(by_student, mean, label)
            next_obs, reward, done, info = env.step(executed + std * torch.randn_like(label))
            timeout = info["timeout"]
            if timeout.any():
                ids = timeout.nonzero().squeeze(-1)
                reward = reward.clone()
                split = self.policy.actor_state_size
                reward[ids] += gamma * self.policy.value_step(info["terminal_obs"][ids], next_state[ids, split:])
            storage.add(obs, state, starts, label, torch.zeros_like(value), value, reward, done)
            obs, state, starts = next_obs, next_state, info["meta_reset"]
        last_value = self.policy.step(obs, state * (~starts).float()[:, None])[1]
        storage.compute_returns(last_value, gamma, lam)
        self.label_errors = errors
        return obs, state, starts

    def update(self, storage: RolloutStorage, optimizer: torch.optim.Optimizer, ppo: PPOConfig) -> dict[str, float]:
        """Fit the actor's mean to the stored labels and the critic to the returns (mean squared errors), with the
        PPO update's epochs, minibatches, sequences and gradient clipping; returns the losses and, by leg layout,
        the collected rollout's label error before the fit (``label_error/<layout>``: mean squared, per joint), and
        split by labeller (``label_error/<layout>/teacher`` and ``.../reference``)."""
        batch = storage.sequences(ppo.sequence_length)
        n_seq = batch.state0.shape[0]
        per_mb = max(1, n_seq // ppo.minibatches)
        totals, n_updates = {"cloning_loss": 0.0, "value_loss": 0.0}, 0
        for _ in range(ppo.epochs):
            order = torch.randperm(n_seq, device=batch.obs.device)
            for start in range(0, n_seq - per_mb + 1, per_mb):
                mb = batch.select(order[start:start + per_mb])
                mean, value = self.policy.sequence(mb.obs, mb.state0, mb.starts)
                cloning_loss = ((mean - mb.actions) ** 2).mean()
                value_loss = ((value - mb.returns) ** 2).mean()
                optimizer.zero_grad(set_to_none=True)
                (cloning_loss + ppo.value_coef * value_loss).backward()
                self.world.average_gradients(self.policy.parameters())
                nn.utils.clip_grad_norm_(self.policy.parameters(), ppo.max_grad_norm)
                optimizer.step()
                totals["cloning_loss"] += float(cloning_loss.detach())
                totals["value_loss"] += float(value_loss.detach())
                n_updates += 1
        losses = {k: v / max(n_updates, 1) for k, v in totals.items()}
        # the rollout's label error by layout (the student's mean against its label on the states it collected),
        # pooled over ranks so that every rank reports the same layouts
        errors, steps = self.world.all_sum(self.label_errors)
        for k, name in enumerate(LAYOUT_NAMES):
            if steps[:, k].sum() > 0:
                losses[f"label_error/{name}"] = float(errors[:, k].sum() / steps[:, k].sum())
            for labeller, by in (("reference", 0), ("teacher", 1)):
                if steps[by, k] > 0:
                    losses[f"label_error/{name}/{labeller}"] = float(errors[by, k] / steps[by, k])
        return losses
