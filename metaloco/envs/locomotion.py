"""The vectorized locomotion environment (SPEC 7): one robot per environment, many robots per batch.

Physics runs in the backend (compiled, batched); everything else — observations, the reference, the
reward, terminations, resets — is batched torch over all environments, with no per-environment loop.

Meta-episodes: a slot keeps its robot for ``K`` consecutive episodes (falls and time-outs both count),
then draws another robot of the set. ``info["meta_reset"]`` marks the slots whose recurrent state the
learner must clear before the next step.

The ground: heights (the fall rule's, the base-height reward's and the observation's base height) are measured
from the ground the robot stands on, the mean ground height under its four feet (``Ground.support``), and the
reference follows the ground (``ReferenceGenerator``: footholds on the surface, the base at its nominal height
above the reference feet's ground). On the plane floor all of it is z = 0 and flat-ground results are what they
were; a slot's floor may be any height field (randomized bumps, the field scenes, the terrain curriculum).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np
import torch

from metaloco.envs.config import ACTION_DIM, SCAN_X, SCAN_Y, EnvConfig
from metaloco.envs.falls import contacts_above_feet, fall_code
from metaloco.envs.joystick import (
    STAND,
    draw_change_steps,
    draw_commands,
    gait_clock,
    standing_gait,
    switch_ready,
    zero_if_standing,
)
from metaloco.envs.math import quat_rotate_inverse, roll_pitch_yaw, to_heading, yaw_quat
from metaloco.envs.randomization import randomize_model
from metaloco.envs.rewards import RewardInputs, reward_terms, total_reward
from metaloco.envs.robot_curriculum import RobotCurriculum
from metaloco.motion.gait import GAIT_NAMES, swing_lift
from metaloco.motion.reference import (
    Command,
    Reference,
    ReferenceGenerator,
    gait_index,
    gravity_offsets,
    limit_to_reach,
    reachable_speeds,
    reference_joint_angles,
)
from metaloco.robots.batch import RobotTensors
from metaloco.robots.mjcf import SENSOR_LAYOUT, build_model, robot_xml
from metaloco.robots.spec import KNEE_LAYOUTS, RobotSpec
from metaloco.sim.backend import PhysicsBackend, make_backend
from metaloco.terrain.curriculum import TerrainCurriculum, progress_along
from metaloco.terrain.floor import set_heights, with_field
from metaloco.terrain.ground import Ground

_FOOT_POS = slice(*SENSOR_LAYOUT["foot_pos"])
_FOOT_VEL = slice(*SENSOR_LAYOUT["foot_vel"])
_FOOT_CONTACT = slice(*SENSOR_LAYOUT["foot_contact"])
_RATE_STEP = 1e-3  # s: the reference's joint rates at an episode start, by finite difference over this
LAYOUT_NAMES = tuple(KNEE_LAYOUTS)
STAND_SETTLE_S = 1.0  # s: a stand's settling time, after which RewardSigmas.stand_hold holds the base
CLEARANCE_LOOK_AHEAD_S = (0.0, 0.05, 0.1)  # s of a foot's velocity where RewardSigmas.swing_clearance reads ground
GROUP_NAMES = {"layout": LAYOUT_NAMES, "gait": GAIT_NAMES}
"""What training statistics are split by (``EpisodeStats.group_sums``) and the names of each."""


@dataclass
class EpisodeStats:
    """What finished episodes and steps showed since the last ``pop_stats``."""

    returns: list[float] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)
    falls: int = 0
    timeouts: int = 0
    divergences: int = 0
    steps: int = 0
    term_sums: dict[str, float] = field(default_factory=dict)
    vx_error_sum: float = 0.0
    # "<group>/reward|steps|falls/<name>": per leg layout of the robot ("layout") and, where the env trains several,
    # per commanded gait ("gait")
    group_sums: dict[str, float] = field(default_factory=dict)
    _per_group: dict[str, torch.Tensor] = field(default_factory=dict)  # group -> (3, names), until pop_stats


def _convention(cfg: EnvConfig) -> tuple:
    """What an action means in ``cfg``: the offsets a zero action sets and the scale of the rest."""
    return cfg.stance_offset or cfg.action_offset, cfg.swing_offset, cfg.action_scale


class LocomotionEnv:
    action_dim = ACTION_DIM

    def __init__(self, robots: list[RobotSpec], cfg: EnvConfig | None = None,
                 models: list[mujoco.MjModel] | None = None, backend: PhysicsBackend | str | None = None,
                 robot_assignment: list[int] | None = None, device: str | torch.device = "cpu"):
        """``robot_assignment`` pins slot i to robot ``robot_assignment[i]`` for good (evaluation). ``backend`` is
        a physics backend or the name of one (``sim.backend.BACKENDS``; default ``cpu``); ``device`` is where the
        environment's tensors live, and a named warp backend's physics."""
        self.cfg = cfg = cfg or EnvConfig()
        self.device = dev = torch.device(device)
        if not robots:
            raise ValueError("the environment needs at least one robot")
        self.robots = robots
        self.num_envs = n = cfg.num_envs
        self.num_robots = len(robots)
        terrain = cfg.randomization.terrain
        self.curriculum = None
        if cfg.terrain.enabled:
            if terrain > 0:
                raise ValueError("the terrain curriculum and randomized bumps both draw the floor; switch one off")
            self.curriculum = TerrainCurriculum(cfg.terrain.kinds, n, cfg.terrain.start_level, dev,
                                                cfg.terrain.height_levels, cfg.terrain.slope_levels)
            models = models or [with_field(mujoco.MjSpec.from_string(robot_xml(r)), cfg.terrain.grid) for r in robots]
        self.base_models = models or [build_model(r, terrain) for r in robots]
        if terrain > 0 and not all(m.nhfield for m in self.base_models):
            raise ValueError("terrain randomization needs models built with a height-field floor "
                             "(build_model(robot, terrain_height))")
        self.robot_params = RobotTensors.from_specs(robots, dev)
        self.layout, self.obs_dim = cfg.layout, cfg.obs_dim  # the policy's; observe() appends the critic's own
        self.default_gait = gait_index(cfg.gait)
        self.reference = ReferenceGenerator(dev)
        self.reachable = reachable_speeds(self.robot_params)  # (robots, gaits), m/s
        self.torch_gen = torch.Generator(dev).manual_seed(cfg.seed)
        self.np_rng = np.random.default_rng(cfg.seed)
        self.pinned = robot_assignment is not None
        assignment = robot_assignment if self.pinned else [i % self.num_robots for i in range(n)]
        self.env_robot = torch.tensor(assignment, dtype=torch.long, device=dev)
        self.robot_curriculum = RobotCurriculum(self.num_robots, len(GAIT_NAMES), cfg.hard_robot_share, dev)
        self.robot_layout = torch.tensor([LAYOUT_NAMES.index(r.layout) for r in robots], dtype=torch.long, device=dev)
        if backend is None or isinstance(backend, str):
            backend = make_backend(backend or "cpu", [self._slot_model(int(r), i) for i, r in enumerate(assignment)],
                                   cfg.threads, dev)
        self.backend = backend
        self.ground = Ground([backend.model(i) for i in range(n)], dev)
        self.params = self.robot_params.take(self.env_robot)
        self.slot_layout = self.robot_layout[self.env_robot]  # the robot each slot steps (env_robot runs ahead of it)
        self._mirror_offsets()
        self.step_count = torch.zeros(n, dtype=torch.long, device=dev)
        self.anchor_step = torch.zeros(n, dtype=torch.long, device=dev)  # the step the reference is anchored at
        self.time_limit = torch.full((n,), cfg.episode_length, dtype=torch.long, device=dev)  # steps to time-out
        self.episode_in_meta = torch.zeros(n, dtype=torch.long, device=dev)
        self.prev_action = torch.zeros(n, ACTION_DIM, device=dev)
        self.prev_targets = self.action_offset.clone()
        self.cmd = Command.zeros(n, dev)
        self.lateral_layouts: torch.Tensor | None = None  # restrict_lateral
        self.pending_gait = torch.full((n,), -1, dtype=torch.long, device=dev)  # a gait waiting for a switch point
        self.change_step = torch.full((n,), -1, dtype=torch.long, device=dev)  # when each episode's command changes
        self.gravity_dir = torch.tensor([0.0, 0.0, -1.0], device=dev).expand(n, 3).clone()
        self.phase = torch.zeros(n, 4, device=dev)  # each leg's gait phase now (the reference's, for the observation)
        self.action_phase = torch.zeros(n, 4, device=dev)  # the phase the last action's zero targets were set at
        self.hold_xy = torch.zeros(n, 2, device=dev)  # where a standing base settled (RewardSigmas.stand_hold)
        self.vel_average = torch.zeros(n, 2, 3, device=dev)  # base's, reference's (RewardSigmas.base_vel_average)
        self.delay = torch.zeros(n, dtype=torch.long, device=dev)
        self.push_timer = torch.zeros(n, dtype=torch.long, device=dev)  # policy steps to each slot's next push
        self.episode_return = torch.zeros(n, device=dev)
        self.qpos = torch.zeros(n, self.backend.nq, device=dev)
        self.qvel = torch.zeros(n, self.backend.nv, device=dev)
        self.feet_pos = torch.zeros(n, 4, 3, device=dev)  # world, after the last step's physics
        self.stats = EpisodeStats()
        self._obs_noise = self._noise_vector()
        self._scan = torch.tensor([(x, y) for x in SCAN_X for y in SCAN_Y], device=dev)
        self.fixed_commands: tuple[torch.Tensor, ...] | None = None

    def set_commands(self, vx: torch.Tensor, wz: torch.Tensor, vy: torch.Tensor | None = None,
                     gait: torch.Tensor | None = None) -> None:
        """Fix each slot's command (B,) for the episodes that start from now on (evaluation); ``gait``: indices
        into ``GAIT_NAMES`` (None or -1: ``EnvConfig.gait``, or stand below ``stand_below``)."""
        vx = vx.to(self.device, torch.float32, copy=True)
        vy = torch.zeros_like(vx) if vy is None else vy.to(self.device, torch.float32, copy=True)
        wz = wz.to(self.device, torch.float32, copy=True)
        gait = self._resolve_gait(vx, vy, wz, gait)
        self.fixed_commands = (*zero_if_standing(gait, vx, vy, wz), gait)

    def _resolve_gait(self, vx, vy, wz, gait: torch.Tensor | None, current: torch.Tensor | None = None) -> torch.Tensor:
        """The gait a command asks for: the one given; where none is (None, or -1 in a row), the current moving gait
        (``EnvConfig.gait`` when there is none), and stand below ``stand_below``."""
        own = torch.full_like(vx, self.default_gait, dtype=torch.long)
        if current is not None:
            own = torch.where(current == STAND, own, current)
        own = standing_gait(self.cfg, vx, vy, wz, own)
        if gait is None:
            return own
        gait = gait.to(self.device, torch.long)
        return torch.where(gait < 0, own, gait)

    @torch.inference_mode()
    def change_commands(self, ids: torch.Tensor, vx: torch.Tensor, wz: torch.Tensor, vy: torch.Tensor | None = None,
                        gait: torch.Tensor | None = None) -> None:
        """Slots ``ids`` take command ``(vx, vy, wz, gait)`` inside their episodes (``gait`` as in ``set_commands``,
        default: keep the moving gait). The reference is re-anchored where its base is now (position and heading)
        and the gait clock runs on unbroken.

        A new speed acts now; a new gait waits for the running gait's next switch point, an instant when every
        foot is on the ground (``Gait.switch_points``: a foot in swing finishes its swing, none starts one midway),
        and starts from its own switch point nearest the clock, so a standing robot starts on the pair the clock
        says. From the stand gait, whose every instant is such a point, the whole change acts at once. Speeds are
        limited to the robot's reach at the gait they will walk with."""
        vx = vx.to(self.device, torch.float32)
        vy = torch.zeros_like(vx) if vy is None else vy.to(self.device, torch.float32)
        wz = wz.to(self.device, torch.float32)
        current = self.cmd.gait[ids]
        target = self._resolve_gait(vx, vy, wz, gait, current)
        vx, vy, wz = zero_if_standing(target, vx, vy, wz)
        now = (current == STAND) | (target == current)
        walking = torch.where(now, target, current)
        reach = self.reachable[self.env_robot[ids], torch.where(target == STAND, walking, target)]
        vx, vy = limit_to_reach(vx, vy, reach)
        self._reanchor(ids, vx, vy, wz, walking)
        self.pending_gait[ids] = torch.where(now, -1, target)

    def _reanchor(self, ids: torch.Tensor, vx, vy, wz, gait: torch.Tensor) -> None:
        """Slots ``ids`` take ``(vx, vy, wz, gait)`` from the reference's base pose now; the gait clock runs on (a
        changed gait starts from its switch point nearest it)."""
        tau = (self.step_count[ids] - self.anchor_step[ids]).float() * self.cfg.policy_dt
        cmd = self.cmd.take(ids)
        ref = self.reference(self.params.take(ids), cmd, tau, self._ground_query(ids))
        changed = gait != cmd.gait
        clock = gait_clock(cmd.gait_time0 + tau, cmd.gait, gait, self.reference.gaits.period)
        new = Command(vx, vy, wz, gait, ref.base_pos[:, :2], ref.base_yaw, clock)
        self.cmd.put(ids, new)
        self.anchor_step[ids] = self.step_count[ids]
        if changed.any():  # the observation's phases are the new gait's from now on
            self.phase[ids] = self.reference(self.params.take(ids), new, torch.zeros_like(tau),
                                             self._ground_query(ids)).phase

    def _joystick(self) -> torch.Tensor:
        """Commands that change now: drawn changes due at this step, and waiting gait changes whose switch point
        the clock passed during it. Returns the slots that changed."""
        cfg = self.cfg
        due = (self.step_count == self.change_step).nonzero().squeeze(-1)
        if len(due):
            vx, vy, wz, gait = draw_commands(cfg, len(due), self._uniform, change=True, lateral=self._lateral(due),
                                             gait_weights=self._gait_weight_fn(due))
            self.change_commands(due, vx, wz, vy, self._reachable_gait(due, vx, vy, gait))
        waiting = (self.pending_gait >= 0).nonzero().squeeze(-1)
        switched = waiting[:0]
        if len(waiting):
            cmd = self.cmd.take(waiting)
            tau = (self.step_count[waiting] - self.anchor_step[waiting]).float() * cfg.policy_dt
            switched = waiting[switch_ready(cmd.gait_time0 + tau, cmd.gait, cfg.policy_dt, self.reference.gaits.period)]
            if len(switched):
                target = self.pending_gait[switched]
                c = self.cmd.take(switched)
                vx, vy = limit_to_reach(c.vx, c.vy, self.reachable[self.env_robot[switched], target])
                self._reanchor(switched, *zero_if_standing(target, vx, vy, c.wz), target)
                self.pending_gait[switched] = -1
        return torch.cat((due, switched))

    def restrict_lateral(self, layouts: torch.Tensor | None) -> None:
        """From the next command drawn on, only robots of ``layouts`` ((len(LAYOUT_NAMES),) bool) get lateral speeds;
        None: every robot (reference cloning sets it while it lasts, ``CloningConfig.reference_lateral``)."""
        self.lateral_layouts = None if layouts is None else layouts.to(self.device)

    def _gait_weight_fn(self, ids: torch.Tensor) -> Callable[[torch.Tensor], torch.Tensor]:
        """The gait draw's weights for slots ``ids`` by their robots' falls (``JoystickConfig.hard_gait_share``)."""
        return lambda gaits: self.robot_curriculum.gait_weights(self.env_robot[ids], gaits)

    def _lateral(self, ids: torch.Tensor) -> torch.Tensor | None:
        """(len(ids),) bool: which of slots ``ids`` may be commanded a lateral speed (None: all), by the layout of the
        robot their next command is for."""
        return None if self.lateral_layouts is None else self.lateral_layouts[self.robot_layout[self.env_robot[ids]]]

    def _reachable_gait(self, ids: torch.Tensor, vx: torch.Tensor, vy: torch.Tensor,
                        gait: torch.Tensor) -> torch.Tensor:
        """Drawn gaits whose reference the robot cannot follow at the drawn speed (the reach rule) are not
        commanded: ``EnvConfig.gait`` instead."""
        reach = self.reachable[self.env_robot[ids], gait]
        return torch.where(torch.hypot(vx, vy) > reach, self.default_gait, gait)

    # ---- robots in slots ----------------------------------------------------------------------------
    def _slot_model(self, robot: int, slot: int) -> mujoco.MjModel:
        """The model slot ``slot`` runs ``robot`` with: randomized, and on the slot's terrain, as configured."""
        base = self.base_models[robot]
        model = randomize_model(base, self.cfg.randomization, self.np_rng) if self.cfg.randomization.enabled else base
        if self.curriculum is not None:
            model = copy.copy(base) if model is base else model
            set_heights(model, self._scene(slot, robot))
        return model

    def _scene(self, slot: int, robot: int):
        """The heights of slot ``slot``'s terrain at its level, for ``robot``'s height (curriculum)."""
        t = self.cfg.terrain
        return self.curriculum.terrain(slot).heights(self.robots[robot].nominal_height, t.grid, self.np_rng,
                                                     both_ways=True, start=t.start)

    def _advance_curriculum(self, ids: torch.Tensor, switch: torch.Tensor, fell: torch.Tensor, qpos: torch.Tensor,
                            ref: Reference) -> None:
        """Slots ``ids`` ended their episodes: move their levels by how far they got, and redraw the floors of
        those whose level changed (slots switching robots, ``switch``, get theirs with the new robot)."""
        start = self.cmd.start_xy[ids]
        progress = progress_along(qpos[ids, :2] - start, ref.base_pos[ids, :2] - start)
        t = self.cfg.terrain
        changed = self.curriculum.update(ids, fell[ids], progress, t.up_fraction, t.down_fraction)
        changed = changed[~torch.isin(changed, switch)]
        if len(changed):
            models = [self.backend.model(i) for i in changed.tolist()]
            for i, m in zip(changed.tolist(), models):
                set_heights(m, self._scene(i, int(self.env_robot[i])))
            self.backend.set_models(changed, models)
            self.ground.update(changed, models)

    def curricula_state(self) -> dict[str, torch.Tensor]:
        """What the terrain and robot curricula have learned of this environment's slots and robots (each slot's
        level, each robot's fall rate, over every gait and at each), for a checkpoint: a resumed run goes on from it
        (``load_curricula_state``)."""
        state = {"robot_fall_rate": self.robot_curriculum.fall_rate.cpu().clone(),
                 "robot_gait_fall_rate": self.robot_curriculum.gait_fall_rate.cpu().clone()}
        if self.curriculum is not None:
            state["terrain_level"] = self.curriculum.level.cpu().clone()
        return state

    def load_curricula_state(self, state: dict[str, torch.Tensor]) -> None:
        """Restore ``curricula_state``'s levels and fall rates, before ``reset`` draws the floors. Where they do not
        fit (another number of slots or robots) that curriculum starts again, as in a new run."""
        rate, level = state.get("robot_fall_rate"), state.get("terrain_level")
        if rate is not None and rate.shape == self.robot_curriculum.fall_rate.shape:
            self.robot_curriculum.fall_rate.copy_(rate)
        gait_rate = state.get("robot_gait_fall_rate")
        if gait_rate is not None and gait_rate.shape == self.robot_curriculum.gait_fall_rate.shape:
            self.robot_curriculum.gait_fall_rate.copy_(gait_rate)
        if self.curriculum is not None and level is not None and level.shape == self.curriculum.level.shape:
            self.curriculum.level.copy_(torch.minimum(level.to(self.curriculum.level), self.curriculum.top))

    def curriculum_stats(self) -> dict[str, float]:
        """The terrain curriculum's levels and the robot curriculum's fall rates, where they are on, for the logs."""
        stats = {} if self.curriculum is None else self.curriculum.stats()
        joystick = self.cfg.joystick
        if joystick.hard_gait_share > 0:
            stats |= self.robot_curriculum.gait_stats(joystick.gaits, tuple(gait_index(g) for g in joystick.gaits))
        return stats | self.robot_curriculum.stats()

    def _draw_robots(self, ids: torch.Tensor) -> None:
        """The robots slots ``ids`` move to (pinned slots keep theirs); ``_load_robots`` puts them in."""
        if not self.pinned:
            self.env_robot[ids] = self.robot_curriculum.draw(len(ids), self.torch_gen)

    def _mirror_offsets(self) -> None:
        """The action and swing offsets (B, 12) of each slot's robot: the knees-back ones, mirrored on
        knees-forward legs, so a zero action is each robot's own kind of stance (and of swing)."""
        self.action_offset, self.swing_offset = self._offsets(self.cfg)

    def _offsets(self, cfg: EnvConfig) -> tuple[torch.Tensor, torch.Tensor | None]:
        """The action and swing offsets (B, 12) of ``cfg``'s action convention on each slot's robot."""
        mirror = self.params.joint_mirror
        action = (self.params.stance_pose.clone() if cfg.stance_offset else
                  torch.tensor(cfg.action_offset * 4, dtype=torch.float32, device=self.device) * mirror)
        swing = (torch.tensor(cfg.swing_offset * 4, dtype=torch.float32, device=self.device) * mirror
                 if any(cfg.swing_offset) else None)
        return action, swing

    def _load_robots(self, ids: torch.Tensor) -> None:
        if not self.pinned:  # pinned slots keep the models the backend was built with
            models = [self._slot_model(r, i) for i, r in zip(ids.tolist(), self.env_robot[ids].tolist())]
            self.backend.set_models(ids, models)
            self.ground.update(ids, models)
        self.params = self.robot_params.take(self.env_robot)
        self.slot_layout = self.robot_layout[self.env_robot]
        self._mirror_offsets()
        if self.cfg.randomization.acts("gravity"):
            g = torch.tensor(np.stack([self.backend.model(i).opt.gravity for i in ids.tolist()]), dtype=torch.float32,
                             device=self.device)
            self.gravity_dir[ids] = g / g.norm(dim=-1, keepdim=True)

    # ---- reset --------------------------------------------------------------------------------------
    # reset and step run in inference mode: no autograd bookkeeping on a few hundred small ops per step
    # (about 1 ms of 7 per step of 256 envs). State tensors are written in place, so they stay ordinary
    # tensors that callers may edit.
    @torch.inference_mode()
    def reset(self) -> torch.Tensor:
        """Every slot starts a new meta-episode. Returns the first observation (B, 56)."""
        ids = torch.arange(self.num_envs, device=self.device)
        self.episode_in_meta.zero_()
        if self.cfg.randomization.acts("pushes"):  # drawn only then: runs without pushes keep their random streams
            self.push_timer[:] = self._push_intervals(self.num_envs)
        self._draw_robots(ids)
        self._load_robots(ids)
        self.restart_episodes(ids)
        return self.observe()

    @torch.inference_mode()
    def stagger_time_limits(self) -> None:
        """The running episodes time out after a number of steps drawn uniformly from 1..``episode_length``;
        the next ones take the full length again. Slots started together would otherwise time out together for
        as long as none falls, and every rollout would cover the same stretch of the episode: a resumed run
        whose policy no longer falls would stay in that lockstep. The training runner calls it on resuming."""
        self.time_limit.copy_(torch.randint(1, self.cfg.episode_length + 1, (self.num_envs,),
                                            generator=self.torch_gen, device=self.device))

    @torch.inference_mode()
    def restart_episodes(self, ids: torch.Tensor) -> None:
        """New episodes in slots ``ids``, on the robots they hold."""
        cmd = self._draw_commands(ids)
        params = self.params.take(ids.repeat(2))
        self._start_episodes(ids, cmd, params, self.reference(params, cmd.repeat(2), self._start_times(ids),
                                                              self._ground_query(ids.repeat(2))))

    def _uniform(self, n: int, low: float, high: float) -> torch.Tensor:
        return low + (high - low) * torch.rand(n, generator=self.torch_gen, device=self.device)

    def _draw_commands(self, ids: torch.Tensor) -> Command:
        """Commands and gait clocks for episodes about to start in slots ``ids``, from the base at the origin."""
        k = len(ids)
        if self.fixed_commands is None:
            vx, vy, wz, gait = draw_commands(self.cfg, k, self._uniform, lateral=self._lateral(ids),
                                             gait_weights=self._gait_weight_fn(ids))
            if self.curriculum is not None:  # terrain slots walk fast enough to reach their feature
                slow = ~self.curriculum.on_flat(ids) & (vx.abs() < self.cfg.terrain.min_speed)
                vx = torch.where(slow, self.cfg.terrain.min_speed * torch.where(vx < 0, -1.0, 1.0), vx)
            gait = self._reachable_gait(ids, vx, vy, gait)
        else:
            vx, vy, wz, gait = (c[ids] for c in self.fixed_commands)
        # a speed the robot's legs cannot reach at its gait is limited to the one they can (reachable_speed)
        vx, vy = limit_to_reach(vx, vy, self.reachable[self.env_robot[ids], gait])
        clock = self._uniform(k, 0.0, 1.0) * self.reference.gaits.period[gait]
        return Command(vx, vy, wz, gait, torch.zeros(k, 2, device=self.device), torch.zeros(k, device=self.device),
                       clock)

    @staticmethod
    def _start_times(ids: torch.Tensor) -> torch.Tensor:
        """Reference times of a starting episode: 0 and a small step after it (joint rates by finite
        difference), for each slot of ``ids``."""
        k = len(ids)
        return torch.cat((torch.zeros(k, device=ids.device), torch.full((k,), _RATE_STEP, device=ids.device)))

    def _start_episodes(self, ids: torch.Tensor, cmd: Command, params: RobotTensors, start: Reference) -> None:
        """Reference state initialization: slots ``ids`` take command ``cmd`` and are put on their reference
        at ``tau = 0`` (base pose and velocity, joints and their rates). ``start`` is the reference of those
        slots at the ``_start_times`` (at 0, then at ``_RATE_STEP``), ``params`` their robots, repeated alike.

        The previous action is the one whose targets are the reference joint angles, so the observation
        and the action-rate term see a robot that was following its reference.
        """
        self.cmd.put(ids, cmd)
        k = len(ids)
        q0, q1 = reference_joint_angles(params, start).split(k)
        ref0 = start.split((k, k))[0]
        zero = torch.zeros(k, device=self.device)
        qpos = torch.cat((ref0.base_pos, yaw_quat(ref0.base_yaw), q0), dim=-1)
        ang = torch.stack((zero, zero, cmd.wz), dim=-1)
        qvel = torch.cat((ref0.base_vel, ang, (q1 - q0) / _RATE_STEP), dim=-1)
        self.backend.set_state(ids, qpos, qvel)
        self.qpos[ids] = qpos
        self.qvel[ids] = qvel
        self.phase[ids] = ref0.phase
        self.action_phase[ids] = ref0.phase
        self.feet_pos[ids] = ref0.feet_pos
        self.prev_targets[ids] = q0
        self.prev_action[ids] = (q0 - self._targets_at_zero(ids)) / self.cfg.action_scale
        self.vel_average[ids] = ref0.heading_vel[:, None, (0, 2, 1)]  # the robot starts on its reference
        self.step_count[ids] = 0
        self.anchor_step[ids] = 0
        self.pending_gait[ids] = -1
        # fixed commands (evaluation) stay fixed; training's commands may change inside the episode
        self.change_step[ids] = (draw_change_steps(self.cfg, k, self._uniform, self.device)
                                 if self.fixed_commands is None else -1)
        self.time_limit[ids] = self.cfg.episode_length
        self.episode_return[ids] = 0.0
        if self.cfg.randomization.acts("delay"):
            lo, hi = self.cfg.randomization.actuator_delay_steps
            self.delay[ids] = torch.randint(lo, hi + 1, (k,), generator=self.torch_gen, device=self.device)

    def _targets_at_zero(self, ids: torch.Tensor | None = None,
                         offsets: tuple[torch.Tensor, torch.Tensor | None] | None = None,
                         phase: torch.Tensor | None = None) -> torch.Tensor:
        """The joint targets of a zero action in slots ``ids`` (all: None) now: the action offset, and the swing
        offset of each leg as far as its phase has it lifted (``EnvConfig.swing_offset``); ``offsets``: another
        convention's (``_offsets``), and ``phase``: another phase than now's, for every slot."""
        action_offset, swing_offset = offsets or (self.action_offset, self.swing_offset)
        offset = action_offset if ids is None else action_offset[ids]
        if swing_offset is None:
            return offset
        phase = phase if phase is not None else self.phase
        phase, swing = (phase, swing_offset) if ids is None else (phase[ids], swing_offset[ids])
        return offset + swing_lift(phase).repeat_interleave(3, dim=-1) * swing

    def convert_action(self, action: torch.Tensor, source: EnvConfig) -> torch.Tensor:
        """The action (B, 12) that sets the joint targets ``action`` sets under the action convention of ``source``
        (its offsets and scale): a policy trained under another convention, run here. The same action where the
        conventions are one."""
        own = self.cfg
        if _convention(source) == _convention(own):
            return action
        targets = self._targets_at_zero(offsets=self._offsets(source)) + source.action_scale * action
        return (targets - self._targets_at_zero()) / own.action_scale

    def observed_action(self, source: EnvConfig) -> torch.Tensor:
        """The observation's previous action (B, 12) under the action convention of ``source``: the input a policy
        trained there saw for the joint targets the last step set."""
        own = self.cfg
        if _convention(source) == _convention(own):
            return self.prev_action
        zero = self._targets_at_zero(offsets=self._offsets(source), phase=self.action_phase)
        return (self.prev_targets - zero) / source.action_scale  # the targets the last step set, in its terms

    @torch.inference_mode()
    def reference_action(self, weight_borne: bool | torch.Tensor = False) -> torch.Tensor:
        """The action (B, 12) whose joint targets are the reference's own joint angles (leg IK of its feet) at the
        time they act, one policy step from now: the reference played back with no policy (reference cloning,
        ``benchmarks/reference_playback.py``); ``weight_borne`` (every row, or (B,) bool per row): with the offsets
        that make its stance legs carry the robot's weight (``reference.gravity_offsets``)."""
        tau = (self.step_count - self.anchor_step).float() * self.cfg.policy_dt + self.cfg.policy_dt
        everyone = torch.arange(self.num_envs, device=self.device)
        ref = self.reference(self.params, self.cmd, tau, self._ground_query(everyone))
        targets = reference_joint_angles(self.params, ref)
        borne = torch.as_tensor(weight_borne, device=self.device).expand(self.num_envs)
        if borne.any():
            targets = targets + gravity_offsets(self.params, ref, targets) * borne[:, None]
        return (targets - self._targets_at_zero()) / self.cfg.action_scale

    # ---- step ---------------------------------------------------------------------------------------
    @torch.inference_mode()
    def step(self, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, dict]:
        cfg = self.cfg
        action = torch.nan_to_num(action.detach().float(), 0.0).clamp(-cfg.action_clip, cfg.action_clip)
        targets = self._targets_at_zero() + cfg.action_scale * action
        control = targets[:, None, :].expand(-1, cfg.physics_steps, -1)
        if cfg.randomization.acts("delay"):
            substep = torch.arange(cfg.physics_steps, device=self.device)[None, :, None]
            control = torch.where(substep < self.delay[:, None, None], self.prev_targets[:, None, :], control)
        if cfg.randomization.acts("pushes"):
            self._push()
        out = self.backend.step(control)
        self.prev_targets.copy_(targets)
        qpos = torch.as_tensor(out.qpos, device=self.device).float()
        qvel = torch.as_tensor(out.qvel, device=self.device).float()
        sensors = torch.as_tensor(out.sensordata, device=self.device).float()
        diverged = ~(torch.isfinite(qpos).all(-1) & torch.isfinite(qvel).all(-1)
                     & (qvel.abs().amax(-1) < cfg.divergence_velocity))
        if diverged.any():
            qpos = torch.where(diverged[:, None], self.qpos, qpos)
            qvel = torch.where(diverged[:, None], torch.zeros_like(qvel), qvel)
            sensors = torch.nan_to_num(sensors, 0.0, 0.0, 0.0)
        self.qpos.copy_(qpos)
        self.qvel.copy_(qvel)
        self.feet_pos.copy_(sensors[:, -1, _FOOT_POS].reshape(-1, 4, 3))
        self.step_count += 1

        base_touch, legs_touch = contacts_above_feet(sensors, self.ground.uneven[:, None])  # at any physics step
        cause = fall_code(base_touch.any(1), legs_touch.any(1), qpos[:, 3:7], self.base_height(qpos, self.feet_pos),
                          self.params.nominal_height)
        fell = (cause > 0) | diverged
        timeout = (self.step_count >= self.time_limit) & ~fell
        done = fell | timeout
        # Episodes that end here restart at once: their robots and commands are drawn now, so that one
        # reference evaluation serves this step's rewards and the restarts' initial states (the reference
        # is the largest part of the env math), unless the restarts' floors change first (the curriculum).
        restart = done.nonzero().squeeze(-1)
        self.robot_curriculum.record(self.env_robot[restart], self.cmd.gait[restart], fell[restart])
        self.episode_in_meta[restart] += 1
        switch = restart[self.episode_in_meta[restart] >= cfg.meta_episode_length]
        self.episode_in_meta[switch] = 0
        self._draw_robots(switch)
        meta_reset = torch.zeros_like(done)
        meta_reset[switch] = True
        new_cmd = self._draw_commands(restart)
        k = len(restart)
        start_params = self.robot_params.take(self.env_robot[restart].repeat(2))
        tau = (self.step_count - self.anchor_step).float() * cfg.policy_dt
        everyone = torch.arange(self.num_envs, device=self.device)
        if self.curriculum is None:
            cmd = self.cmd.cat(new_cmd.repeat(2))
            rows = torch.cat((everyone, restart, restart))
            taus = torch.cat((tau, self._start_times(restart)))
            ref, start = self.reference(self.params.cat(start_params), cmd, taus, self._ground_query(rows)).split(
                (self.num_envs, 2 * k))
        else:
            ref, start = self.reference(self.params, self.cmd, tau, self._ground_query(everyone)), None

        inputs = self._reward_inputs(qpos, qvel, sensors[:, -1], action, ref)
        terms = reward_terms(inputs, cfg.sigmas)
        reward = torch.where(diverged, 0.0, total_reward(terms) - cfg.fall_penalty * fell.float())
        self.prev_action.copy_(action)
        self.action_phase.copy_(self.phase)
        self.phase.copy_(ref.phase)
        self.episode_return += reward
        self._record(terms, reward, fell, timeout, diverged, inputs.base_vel_heading[:, 0])

        obs = self.observe()
        info = {"fell": fell, "fall_cause": cause, "timeout": timeout, "diverged": diverged, "terms": terms,
                "meta_reset": meta_reset, "terminal_obs": obs}
        if k:
            if self.curriculum is not None:
                self._advance_curriculum(restart, switch, fell, qpos, ref)
            if len(switch):
                self._load_robots(switch)
            if start is None:
                start = self.reference(start_params, new_cmd.repeat(2), self._start_times(restart),
                                       self._ground_query(restart.repeat(2)))
            self._start_episodes(restart, new_cmd, start_params, start)
            obs = torch.where(done[:, None], self.observe(), obs)  # a new tensor: info keeps the terminal one
        changed = self._joystick()
        if len(changed):
            obs = obs.clone()
            obs[changed] = self.observe()[changed]
        return obs, reward, done, info

    def _reward_inputs(self, qpos, qvel, sensors, action, ref: Reference) -> RewardInputs:
        roll, pitch, yaw = roll_pitch_yaw(qpos[:, 3:7])
        base = qpos[:, :3]
        feet = sensors[:, _FOOT_POS].reshape(-1, 4, 3)
        feet_vel = sensors[:, _FOOT_VEL].reshape(-1, 4, 3)
        # the base velocity and the feet (relative to the base) into the heading frame in one rotation
        vel_and_feet = to_heading(torch.cat((qvel[:, None, :3], feet - base[:, None, :]), 1), yaw)
        ref_vel = ref.heading_vel[:, (0, 2, 1)]  # forward, vertical, sideways like the base's
        return RewardInputs(
            base_height=self.base_height(qpos, feet), ref_height=ref.base_pos[:, 2] - ref.support,
            base_vel_heading=vel_and_feet[:, 0], ref_vel_heading=ref_vel,
            yaw_rate=self.world_yaw_rate(qpos[:, 3:7], qvel), ref_yaw_rate=ref.yaw_rate,
            feet_heading=vel_and_feet[:, 1:],
            ref_feet_heading=to_heading(ref.feet_pos - ref.base_pos[:, None, :], ref.base_yaw),
            action=action, prev_action=self.prev_action, feet_vel=feet_vel[..., :2], ref_contact=ref.contact,
            roll=roll, pitch=pitch, **self._feet_contact(sensors, ref), **self._clearance(feet, feet_vel),
            **self._stand_hold(qpos, feet), **self._averaged_velocities(vel_and_feet[:, 0], ref_vel),
            flight=None if self.cfg.sigmas.flight_vertical_vel is None else self.reference.gaits.flight[self.cmd.gait],
        )

    def _feet_contact(self, sensors: torch.Tensor, ref: Reference) -> dict[str, torch.Tensor]:
        """The reward's contact inputs, where it reads them: the contact-schedule kernel's
        (``RewardSigmas.swing_contact``) and the rows on uneven ground (``RewardSigmas.uneven_vertical``)."""
        sigmas, out = self.cfg.sigmas, {}
        if sigmas.swing_contact is not None or sigmas.uneven_vertical is not None:
            out["feet_contact"] = (sensors[:, _FOOT_CONTACT] > 0).float()
        if sigmas.swing_contact is not None:
            out["ref_lift"] = swing_lift(ref.phase)
        if sigmas.uneven_vertical is not None or sigmas.swing_clearance is not None:
            out["uneven"] = self.ground.uneven
        if sigmas.swing_clearance is not None:
            out["ref_bump"] = self.params.swing_height[:, None] * swing_lift(ref.phase)
        return out

    def _clearance(self, feet: torch.Tensor, feet_vel: torch.Tensor) -> dict[str, torch.Tensor]:
        """The clearance kernel's input, where the reward has one (``RewardSigmas.swing_clearance``): each foot's
        height above the highest ground under it and where its horizontal velocity takes it within
        ``CLEARANCE_LOOK_AHEAD_S``, the foot's radius off."""
        if self.cfg.sigmas.swing_clearance is None:
            return {}
        ahead = torch.tensor(CLEARANCE_LOOK_AHEAD_S, device=feet.device)[:, None]
        points = feet[:, :, None, :2] + feet_vel[:, :, None, :2] * ahead  # (B, 4, looks, 2)
        ground = self.ground.height(points).amax(-1)
        return {"feet_clearance": feet[..., 2] - self.params.foot_radius[:, None] - ground}

    def _stand_hold(self, qpos: torch.Tensor, feet: torch.Tensor) -> dict[str, torch.Tensor]:
        """The stand-hold kernel's inputs, where the reward has one (``RewardSigmas.stand_hold``): a standing base's
        distance from where it stood ``STAND_SETTLE_S`` after its stand began (the field test's settling time; the
        place is taken here, when that time comes), which bases are past that time and, with
        ``RewardSigmas.stand_centre``, each base's horizontal distance from the centre of its feet (``feet``, (B, 4,
        3), world; the stance feet of every robot are centred under its base)."""
        if self.cfg.sigmas.stand_hold is None:
            return {}
        standing = self.cmd.gait == STAND
        since = self.step_count - self.anchor_step  # a stand begins with a command change or an episode
        settle = round(STAND_SETTLE_S / self.cfg.policy_dt)
        arrived = standing & (since == settle)
        self.hold_xy[arrived] = qpos[arrived, :2]
        moved = torch.linalg.vector_norm(qpos[:, :2] - self.hold_xy, dim=-1)
        held = standing & (since >= settle)
        out = {"hold_error": torch.where(held, moved, 0.0), "held": held}
        if self.cfg.sigmas.stand_centre is not None:
            off = torch.linalg.vector_norm(feet[..., :2].mean(1) - qpos[:, :2], dim=-1)
            out["centre_error"] = torch.where(held, off, 0.0)
        return out

    def _averaged_velocities(self, base_vel: torch.Tensor, ref_vel: torch.Tensor) -> dict[str, torch.Tensor]:
        """The base-velocity kernel's inputs where it compares averages (``RewardSigmas.base_vel_average``): the
        base's and the reference's heading-frame velocities (B, 3) each through the same exponential average, its
        time constant that many periods of the gait in force, carried across command and gait changes. Each call
        moves the averages one policy step on: once a step."""
        window = self.cfg.sigmas.base_vel_average
        if window is None:
            return {}
        time_constant = window * self.reference.gaits.period[self.cmd.gait]
        rate = (self.cfg.policy_dt / (time_constant + self.cfg.policy_dt))[:, None, None]
        self.vel_average += rate * (torch.stack((base_vel, ref_vel), 1) - self.vel_average)
        return {"base_vel_average": self.vel_average[:, 0].clone(), "ref_vel_average": self.vel_average[:, 1].clone()}

    @staticmethod
    def world_yaw_rate(quat: torch.Tensor, qvel: torch.Tensor) -> torch.Tensor:
        """World-frame z component of the base angular velocity (MuJoCo gives it in the body frame)."""
        w, x, y, z = quat.unbind(-1)
        # Third row of R(q): the world z axis expressed against body axes.
        r20, r21, r22 = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
        return r20 * qvel[:, 3] + r21 * qvel[:, 4] + r22 * qvel[:, 5]

    def base_height(self, qpos: torch.Tensor, feet: torch.Tensor) -> torch.Tensor:
        """Height of the base (B,) above the ground it stands on (the mean under its ``feet``, (B, 4, 3))."""
        return qpos[:, 2] - self.ground.support(feet)

    def _ground_query(self, slots: torch.Tensor):
        """The reference's ground height query for rows in ``slots`` (None on flat ground: the flat reference)."""
        if self.ground.flat:
            return None
        return lambda xy: self.ground.height(xy, slots)

    def observe(self) -> torch.Tensor:
        """The observation (B, obs_dim) of the current state, in ``EnvConfig.observation``'s layout."""
        qpos, qvel = self.qpos, self.qvel
        # base velocity and gravity into the base frame in one rotation
        lin_vel, gravity = quat_rotate_inverse(qpos[:, 3:7], torch.stack((qvel[:, :3], self.gravity_dir), 1)).unbind(1)
        parts = {
            "joint_pos": qpos[:, 7:19], "joint_vel": qvel[:, 6:18],
            "base_height": self.base_height(qpos, self.feet_pos)[:, None], "base_lin_vel": lin_vel,
            "base_ang_vel": qvel[:, 3:6], "gravity": gravity, "v_cmd": self.cmd.vx[:, None],
            "vy_cmd": self.cmd.vy[:, None], "w_cmd": self.cmd.wz[:, None], "cos_phase": torch.cos(self.phase),
            "sin_phase": torch.sin(self.phase), "prev_action": self.prev_action,
        }
        obs = torch.cat([parts[name] for name, _ in self.layout], dim=-1)
        if self.cfg.randomization.acts("noise"):
            obs = obs + self._obs_noise * torch.randn(obs.shape, generator=self.torch_gen, device=self.device)
        if self.cfg.privileged:  # the critic's inputs, after the policy's (never noisy: a simulator's truth)
            obs = torch.cat((obs, self.height_scan()), dim=-1)
        return obs

    def height_scan(self) -> torch.Tensor:
        """(B, 77): the ground on the ``SCAN_X`` x ``SCAN_Y`` grid around each base (heading frame), above the
        ground under its feet, clipped to +-1 m (``envs.config.PRIVILEGED``)."""
        n = self.num_envs
        if self.ground.flat:
            return torch.zeros(n, self._scan.shape[0], device=self.device)
        _, _, yaw = roll_pitch_yaw(self.qpos[:, 3:7])
        c, s = torch.cos(yaw)[:, None], torch.sin(yaw)[:, None]
        x = self.qpos[:, None, 0] + c * self._scan[:, 0] - s * self._scan[:, 1]
        y = self.qpos[:, None, 1] + s * self._scan[:, 0] + c * self._scan[:, 1]
        heights = self.ground.height(torch.stack((x, y), dim=-1)) - self.ground.support(self.feet_pos)[:, None]
        return heights.clamp(-1.0, 1.0)

    def _noise_vector(self) -> torch.Tensor:
        scales = []
        for name, size in self.layout:
            scales += [self.cfg.randomization.obs_noise.get(name, 0.0)] * size
        return torch.tensor(scales, device=self.device)

    def _push_intervals(self, k: int) -> torch.Tensor:
        """Policy steps until the next push of ``k`` slots, drawn from ``push_interval_s``."""
        lo, hi = self.cfg.randomization.push_interval_s
        return (self._uniform(k, lo, hi) / self.cfg.policy_dt).round().long().clamp(min=1)

    def _push(self) -> None:
        """Slots whose push clock runs out get a horizontal base velocity change before this step's physics."""
        r = self.cfg.randomization
        self.push_timer -= 1
        pushed = (self.push_timer <= 0).nonzero().squeeze(-1)
        if len(pushed) == 0:
            return
        self.push_timer[pushed] = self._push_intervals(len(pushed))
        if self.cfg.sigmas.stand_hold is not None:  # a standing robot held where it stood is not pushed off it
            pushed = pushed[self.cmd.gait[pushed] != STAND]
        angle = self._uniform(len(pushed), 0.0, 2 * math.pi)
        speed = self._uniform(len(pushed), *r.push_velocity)
        qvel = self.qvel[pushed].clone()
        qvel[:, 0] += speed * torch.cos(angle)
        qvel[:, 1] += speed * torch.sin(angle)
        self.backend.set_state(pushed, self.qpos[pushed], qvel)

    def _record(self, terms, reward, fell, timeout, diverged, forward_vel) -> None:
        s = self.stats
        s.steps += self.num_envs
        sums = torch.stack(list(terms.values())).sum(-1)
        s.term_sums = {k: s.term_sums.get(k, 0.0) + v for k, v in zip(terms, sums)}
        s.vx_error_sum = s.vx_error_sum + (forward_vel - self.cmd.vx).abs().sum()
        counts = torch.stack((reward, torch.ones_like(reward), fell.float()))
        for group, index in self._groups().items():
            if group not in s._per_group:
                s._per_group[group] = torch.zeros(3, len(GROUP_NAMES[group]), device=self.device)
            s._per_group[group].index_add_(1, index, counts)
        done = fell | timeout
        if done.any():
            s.returns += self.episode_return[done].tolist()
            s.lengths += self.step_count[done].tolist()
            s.falls += int(fell.sum())
            s.timeouts += int(timeout.sum())
            s.divergences += int(diverged.sum())

    def pop_stats(self) -> EpisodeStats:
        stats, self.stats = self.stats, EpisodeStats()
        stats.term_sums = {k: float(v) for k, v in stats.term_sums.items()}
        stats.vx_error_sum = float(stats.vx_error_sum)
        stats.group_sums = {f"{group}/{kind}/{name}": float(value) for group, sums in stats._per_group.items()
                            for kind, row in zip(("reward", "steps", "falls"), sums.tolist())
                            for name, value in zip(GROUP_NAMES[group], row)}
        return stats

    def _groups(self) -> dict[str, torch.Tensor]:
        """The groups training statistics are split by (``GROUP_NAMES``), each slot's index into the group's names:
        the leg layout of the robot it steps, and the commanded gait where several are trained. (Layouts always:
        under torchrun a rank's share of the robots may hold one layout where another's holds several, and every
        rank must report the same sums.)"""
        groups = {"layout": self.slot_layout}
        if len(self.cfg.trained_gaits) > 1:
            groups["gait"] = self.cmd.gait
        return groups

    def close(self) -> None:
        close = getattr(self.backend, "close", None)
        if close:
            close()
