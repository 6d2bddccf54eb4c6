"""Typed configuration of the environment and of domain randomization (SPEC 7)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from metaloco.motion.gait import GAITS
from metaloco.terrain.scenes import HEIGHT_LEVELS, KINDS, SLOPE_LEVELS, TRAIN_GRID, train_grid

_FORWARD_LAYOUT: tuple[tuple[str, int], ...] = (
    ("joint_pos", 12),
    ("joint_vel", 12),
    ("base_height", 1),
    ("base_lin_vel", 3),
    ("base_ang_vel", 3),
    ("gravity", 3),
    ("v_cmd", 1),
    ("w_cmd", 1),
    ("cos_phase", 4),
    ("sin_phase", 4),
    ("prev_action", 12),
)

OBS_LAYOUTS: dict[str, tuple[tuple[str, int], ...]] = {
    # SPEC 7's 56 values: the policies trained on forward speed and turning only.
    "forward": _FORWARD_LAYOUT,
    # 57 values: the lateral speed command after the forward one. The gait needs no input of its own: the
    # planner's phases already say which feet the reference puts down and for how long (the stand gait holds
    # every phase at mid-stance), and the period shows as the phases' rate.
    "joystick": _FORWARD_LAYOUT[:7] + (("vy_cmd", 1),) + _FORWARD_LAYOUT[7:],
}
"""Observation layouts by name, in order; vectors in the base frame, legs FR, FL, RR, RL. ``EnvConfig.observation``
names the one a policy uses; a checkpoint's config says which, so policies of either layout load and run."""


SCAN_X = tuple(round(-0.4 + 0.1 * i, 6) for i in range(11))  # m, forward in the heading frame
SCAN_Y = tuple(round(-0.3 + 0.1 * i, 6) for i in range(7))  # m, to the left
PRIVILEGED: dict[str, int] = {"height_scan": len(SCAN_X) * len(SCAN_Y)}
"""What the critic alone may observe (``EnvConfig.privileged``), appended after the policy's observation:
``height_scan``, the ground on a grid of ``SCAN_X`` x ``SCAN_Y`` around the base (heading frame, x rows), each
point's height above the ground under the feet (clipped to +-1 m; all zero on flat ground). The deployed policy
never sees it: the actor reads the observation before it, and export takes the actor."""


def obs_layout(name: str) -> tuple[tuple[str, int], ...]:
    if name not in OBS_LAYOUTS:
        raise ValueError(f"unknown observation layout '{name}'; known: {', '.join(OBS_LAYOUTS)}")
    return OBS_LAYOUTS[name]


def obs_dim(name: str) -> int:
    return sum(n for _, n in obs_layout(name))


ACTION_DIM = 12


@dataclass
class RewardSigmas:
    """Kernel widths of the product-of-exponentials imitation reward (SPEC 7 table)."""

    base_height: float = 0.05
    base_vel: tuple[float, float, float] = (0.3, 0.1, 0.3)  # forward, vertical, sideways
    yaw_rate: float = 0.5
    feet_pos: tuple[float, float, float] = (0.3, 0.05, 0.3)  # forward, vertical, sideways
    action_rate: float = 1.5
    feet_slip: float = 0.1
    roll_pitch: float = 0.5
    roll: float | None = None  # rad: the roll's own width in roll_pitch's kernel (pitch keeps roll_pitch's); None: one
    swing_contact: float | None = None  # the contact-schedule kernel (envs/rewards.py); None: SPEC 7's reward
    stand_hold: float | None = None  # m: a standing base held where it settled (envs/rewards.py); None: off
    stand_height: float | None = None  # m: base_height's width for a settled standing base (needs stand_hold)
    stand_centre: float | None = None  # m: a settled standing base off the centre of its feet (needs stand_hold)
    flight_vertical_vel: float | None = None  # m/s: base_vel's vertical width for a gait that flies; None: base_vel's
    uneven_vertical: float | None = None  # on uneven ground: vertical widths times this, slip of touching feet only
    swing_clearance: float | None = None  # m: on uneven ground, a swing foot short of its bump's clearance (rewards.py)
    swing_clearance_flat: bool = False  # the clearance kernel on flat ground too (needs swing_clearance)
    base_vel_average: float | None = None  # gait periods: base_vel compares averaged velocities (rewards.py)

    def __post_init__(self) -> None:
        for name in ("stand_height", "stand_centre"):
            if getattr(self, name) is not None and self.stand_hold is None:
                raise ValueError(f"RewardSigmas.{name} applies to a held stand: set stand_hold too")
        if self.swing_clearance_flat and self.swing_clearance is None:
            raise ValueError("RewardSigmas.swing_clearance_flat widens the clearance kernel: set swing_clearance too")
        for f in dataclasses.fields(self):
            if f.type in (bool, "bool"):
                continue
            value = getattr(self, f.name)
            widths = value if isinstance(value, (tuple, list)) else (value,)
            if any(w is not None and not w > 0 for w in widths):
                raise ValueError(f"RewardSigmas.{f.name} must be positive, got {value}")


RANDOMIZATION_FAMILIES = ("friction", "gravity", "joint_dynamics", "masses", "delay", "noise", "terrain", "pushes")
"""What domain randomization can vary, in groups that can be switched on alone (the robustness protocol's rows)."""


@dataclass
class RandomizationConfig:
    """Domain randomization (off by default; the ``sim2real`` presets turn it on). Ranges are uniform.

    By family (``RANDOMIZATION_FAMILIES``; ``families`` names those that act):

    - per robot slot, drawn when the slot takes a new robot: ``friction`` (floor and robot geoms),
      ``gravity`` (direction and magnitude), ``joint_dynamics`` (joint damping, armature and friction loss,
      motor strength: kp, kv and torque limit scaled alike), ``masses`` (every link's mass and inertia, the
      trunk's centre of mass), ``terrain`` (a height field of ``terrain_height`` m peak to peak with bumps
      every 0.4 m, flat within 0.5 m of the start; ``metaloco.terrain.randomized``);
    - per episode: ``delay``, the physics steps for which the previous targets still act;
    - per step: ``noise`` on the observation; ``pushes``: each slot's base gets a horizontal velocity change
      of ``push_velocity`` m/s in a random direction every ``push_interval_s`` s, the interval drawn anew after
      each push and the clock running across episode boundaries, so 2.56 s episodes see pushes.
    """

    enabled: bool = False
    families: tuple[str, ...] = RANDOMIZATION_FAMILIES
    friction: tuple[float, float] = (0.4, 1.25)
    gravity_tilt: float = 0.05  # rad, direction off vertical
    gravity_scale: tuple[float, float] = (0.95, 1.05)
    joint_damping_add: tuple[float, float] = (0.0, 1.0)  # N m s / rad added, times the robot's gains rule
    joint_armature_add: tuple[float, float] = (0.0, 0.01)
    joint_frictionloss: tuple[float, float] = (0.0, 0.2)
    motor_strength: tuple[float, float] = (0.85, 1.15)
    link_mass_scale: tuple[float, float] = (0.85, 1.15)
    base_com_shift: float = 0.02  # m, each axis
    terrain_height: float = 0.04  # m peak to peak
    actuator_delay_steps: tuple[int, int] = (0, 2)  # physics steps (5 ms each)
    obs_noise: dict[str, float] = field(default_factory=lambda: {
        "joint_pos": 0.01, "joint_vel": 0.5, "base_height": 0.01, "base_lin_vel": 0.05,
        "base_ang_vel": 0.1, "gravity": 0.03,
    })
    push_interval_s: tuple[float, float] = (1.0, 2.5)
    push_velocity: tuple[float, float] = (0.0, 0.6)  # m/s, horizontal velocity change of the base

    def __post_init__(self) -> None:
        unknown = set(self.families) - set(RANDOMIZATION_FAMILIES)
        if unknown:
            raise ValueError(f"unknown randomization families: {', '.join(sorted(unknown))}; "
                             f"known: {', '.join(RANDOMIZATION_FAMILIES)}")

    def acts(self, family: str) -> bool:
        """Whether ``family`` is randomized."""
        return self.enabled and family in self.families

    @property
    def terrain(self) -> float:
        """Elevation of the height-field floor the models need (m); 0 for the flat plane."""
        return self.terrain_height if self.acts("terrain") else 0.0


@dataclass
class TerrainConfig:
    """The terrain curriculum of training (``metaloco.terrain.curriculum``; off by default, on in the
    ``laptop_terrain`` preset). Scenes are the field test's kinds and levels, mirrored both ways from a flat
    landing of ``2 * start`` m around the start, on a scene of ``half_size`` m each way (``scenes.train_grid``; the
    default, ``scenes.TRAIN_GRID``, holds 2.56 s episodes at up to 1 m/s; longer episodes need a larger one)."""

    enabled: bool = False
    kinds: tuple[str, ...] = KINDS  # slots take them in turn
    start_level: int = 0  # level index every slot starts at
    up_fraction: float = 0.8  # of the reference's distance, without a fall: one level up
    down_fraction: float = 0.5  # below it, or a fall: one level down
    start: float = 0.3  # m from the start to the feature, each way
    min_speed: float = 0.3  # m/s: terrain slots' |forward command| at least this, so they reach the feature
    height_levels: tuple[float, ...] = HEIGHT_LEVELS  # the ladder of stairs, rough ground and boxes (h0 fractions)
    slope_levels: tuple[float, ...] = SLOPE_LEVELS  # the ladder of slopes (degrees)
    half_size: tuple[float, float] = (TRAIN_GRID.x1, TRAIN_GRID.y1)  # m of scene each way from the start, x and y

    @property
    def grid(self):
        """The training scene's grid (``scenes.Grid``)."""
        return train_grid(*self.half_size)

    def __post_init__(self) -> None:
        unknown = set(self.kinds) - set(KINDS)
        if unknown or not self.kinds:
            raise ValueError(f"unknown terrain kinds: {', '.join(sorted(unknown)) or 'none given'}; "
                             f"known: {', '.join(KINDS)}")
        if not (self.half_size[0] > self.start and self.half_size[1] > 0):
            raise ValueError(f"terrain half_size must reach past the start ({self.start:g} m) along x and be positive "
                             f"along y, got {self.half_size}")
        # up to the field's hardest rows, which the training scenes are sized for
        for name, ladder, top in (("height_levels", self.height_levels, HEIGHT_LEVELS[-1]),
                                  ("slope_levels", self.slope_levels, SLOPE_LEVELS[-1])):
            if not ladder or any(b <= a for a, b in zip(ladder, ladder[1:])) or not 0 < ladder[0] <= ladder[-1] <= top:
                raise ValueError(f"terrain {name} must rise strictly within (0, {top:g}], got {ladder}")


@dataclass
class JoystickConfig:
    """Training commands beyond a forward speed and turning rate (``EnvConfig.v_cmd_range``, ``w_cmd_range``):
    lateral speed, standing, gaits, commands that change inside an episode (``metaloco.envs.joystick``). The
    defaults add none of it: the policies trained before it."""

    vy_range: tuple[float, float] = (0.0, 0.0)  # m/s, to the left
    zero_share: tuple[float, float, float] = (0.0, 0.0, 0.0)  # vx, vy, wz: each drawn as exactly 0 this often
    stand_share: float = 0.0  # commands drawn as zero (the robot stands)
    stand_below: float = 0.0  # |(vx, vy)| (m/s) and |wz| (rad/s) both below this: the stand gait; 0: never
    gaits: tuple[str, ...] = ()  # moving gaits drawn, besides EnvConfig.gait, for gait_share of the commands
    gait_share: float = 0.0
    # Of those draws, this share picks the gait by the slot's robot's recent falls at each (envs.robot_curriculum),
    # the rest uniformly; 0: uniformly
    hard_gait_share: float = 0.0
    gait_command_scale: float = 1.0  # the other gaits' drawn vx, vy and wz, times this
    change_share: float = 0.0  # episodes whose command is drawn anew once, at a uniform step inside them
    stop_share: float | None = None  # those changes drawn as zero this often (None: stand_share, as at a start)

    def __post_init__(self) -> None:
        unknown = [g for g in self.gaits if g not in GAITS or g == "stand"]
        if unknown:
            moving = ", ".join(g for g in GAITS if g != "stand")
            raise ValueError(f"gaits to draw must be moving gaits of the planner ({moving}), not {', '.join(unknown)}")
        for name in ("stand_share", "gait_share", "hard_gait_share", "change_share", "stop_share"):
            value = getattr(self, name)
            if value is not None and not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} must be a share in [0, 1], got {value}")
        if not 0.0 < self.gait_command_scale <= 1.0:
            raise ValueError(f"gait_command_scale must be in (0, 1], got {self.gait_command_scale}")
        if self.gait_share > 0 and not self.gaits:
            raise ValueError("gait_share > 0 needs gaits to draw")
        if self.hard_gait_share > 0 and self.gait_share == 0:
            raise ValueError("hard_gait_share weights the draws of gait_share: set gait_share too")


@dataclass
class EnvConfig:
    num_envs: int = 256
    episode_length: int = 128  # policy steps
    meta_episode_length: int = 5  # K: episodes a slot keeps its robot (and the policy its hidden state)
    gait: str = "trot"
    v_cmd_range: tuple[float, float] = (-0.5, 1.0)  # m/s
    w_cmd_range: tuple[float, float] = (-0.3, 0.3)  # rad/s
    policy_dt: float = 0.02  # 50 Hz
    physics_steps: int = 4  # 200 Hz PD, 0.005 s each
    action_offset: tuple[float, float, float] = (0.0, 0.75, -1.5)  # hip, thigh, calf; shared by every robot
    # True: a zero action holds each robot's own stance (``RobotSpec.stance_pose``, legged_gym's default joint
    # angles) instead of ``action_offset`` mirrored, which the runtime then takes from the robot's description.
    # The shared offset bends every knee to -1.5: ANYmal-C's stance is at -1.12, and the joystick line's policies
    # held those knees at -1.215 and stood 2-7 cm low (docs/results.md, v58). A warm start of the other convention
    # acts about another zero action: clone it into this one first (cloning.teachers_first, docs/results.md, v62).
    stance_offset: bool = False
    # Added to the offset of each leg in swing, times its planner lift (motion.gait.swing_lift: 0 in stance, 1 at
    # the swing's apex), so a zero action steps every foot by the gait's schedule; shared by every robot
    # (a knees-back leg's; mirrored on knees-forward ones) and known to the runtime. (0, 0, 0): SPEC 7's action.
    swing_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    action_scale: float = 0.5
    action_clip: float = 10.0
    sigmas: RewardSigmas = field(default_factory=RewardSigmas)
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    joystick: JoystickConfig = field(default_factory=JoystickConfig)
    observation: str = "forward"  # OBS_LAYOUTS key
    privileged: tuple[str, ...] = ()  # PRIVILEGED keys: the critic's extra inputs (an asymmetric critic)
    divergence_velocity: float = 100.0  # |qvel| above this counts as a physics divergence
    # Subtracted from the reward of the step a robot falls on (envs/rewards.py); 0: SPEC 7's reward.
    fall_penalty: float = 0.0
    # Share of the robot draws weighted by each robot's recent fall rate (envs.robot_curriculum); 0: uniform.
    hard_robot_share: float = 0.0
    seed: int = 0
    threads: int | None = None  # physics threads; default: all cores

    def __post_init__(self) -> None:
        obs_layout(self.observation)
        if not self.fall_penalty >= 0.0:
            raise ValueError(f"fall_penalty must be at least 0, got {self.fall_penalty}")
        if not 0.0 <= self.hard_robot_share <= 1.0:
            raise ValueError(f"hard_robot_share must be a share in [0, 1], got {self.hard_robot_share}")
        unknown = sorted(set(self.privileged) - set(PRIVILEGED))
        if unknown:
            raise ValueError(f"unknown privileged inputs {', '.join(unknown)}; known: {', '.join(PRIVILEGED)}")
        if self.joystick.vy_range != (0.0, 0.0) and not any(n == "vy_cmd" for n, _ in obs_layout(self.observation)):
            raise ValueError(f"lateral commands need an observation with vy_cmd (observation 'joystick'), "
                             f"not '{self.observation}'")

    @property
    def layout(self) -> tuple[tuple[str, int], ...]:
        return obs_layout(self.observation)

    @property
    def obs_dim(self) -> int:
        return obs_dim(self.observation)

    @property
    def critic_layout(self) -> tuple[tuple[str, int], ...]:
        """What the critic reads: the observation, then the privileged inputs."""
        return self.layout + tuple((name, PRIVILEGED[name]) for name in self.privileged)

    @property
    def critic_obs_dim(self) -> int:
        return sum(n for _, n in self.critic_layout)

    @property
    def trained_gaits(self) -> tuple[str, ...]:
        """The gaits this configuration commands: its moving gait, the drawn ones, and stand where it stands."""
        j = self.joystick
        moving = (self.gait, *[g for g in j.gaits if g != self.gait])
        return moving + (("stand",) if j.stand_below > 0 or j.stand_share > 0 else ())
