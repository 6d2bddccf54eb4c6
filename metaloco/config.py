"""Typed training configuration and its presets (SPEC 9): smoke, laptop (default), paper, sim2real."""

from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import dataclass, field

from metaloco import MetalocoError
from metaloco.envs.config import (
    RANDOMIZATION_FAMILIES,
    EnvConfig,
    JoystickConfig,
    RandomizationConfig,
    RewardSigmas,
    TerrainConfig,
)
from metaloco.learning.cloning import CloningConfig
from metaloco.learning.policies import ARCHS, PolicyConfig
from metaloco.learning.ppo import PPOConfig

TRAIN_ROBOT_SEED = 1
"""Seed of the default training robot set; evaluation sets use other seeds (checked, not assumed)."""


@dataclass
class TrainConfig:
    preset: str = "laptop"
    templates: tuple[str, ...] = ("go1", "aliengo")
    num_robots: int = 32
    nominal: bool = False  # train on the template robots themselves (the single-robot baseline), not generated ones
    # Leg layouts (robots.spec.KNEE_LAYOUTS) drawn for the generated robots of knees-back templates; None: each
    # robot has its template's layout.
    layouts: tuple[str, ...] | None = None
    knee_spread: float = 0.0  # rad: generated robots' nominal knee angle within this of their template's
    robot_seed: int = TRAIN_ROBOT_SEED
    seed: int = 0  # policy initialization, sampling and environment randomness
    total_samples: int = 16_000_000
    checkpoint_minutes: float = 3.0
    # Training minutes (collection + update time summed over iterations, resumes included) at which a copy
    # of the checkpoint is kept in ``snapshots/``, to evaluate what a fixed wall-clock budget buys.
    snapshot_minutes: tuple[float, ...] = (30.0,)
    env: EnvConfig = field(default_factory=EnvConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    torch_threads: int = 2
    # A checkpoint whose policy (weights, log-std, observation statistics) the run starts from instead of a fresh
    # initialization (a warm start; the optimizer starts fresh). Recorded, so the run says where it began.
    init_from: str | None = None
    # The warm start's action std (every joint alike); None keeps the source policy's. A trained policy's std is
    # small (the shipped default's about 0.06), and a new task (terrain) may need it to explore again.
    init_std: float | None = None
    # Refit the warm start's observation statistics to the run's first rollout, the layers that read them
    # compensated (``ActorCritic.refit_normalizer``): for a run on robots unlike the warm start's. False: the
    # statistics go on from the warm start's, at the count of its whole run.
    refit_normalizer: bool = False
    # Reference cloning before PPO (``learning.cloning``): its samples count in total_samples.
    cloning: CloningConfig = field(default_factory=CloningConfig)
    # Decay per iteration of an exponential moving average of the policy's weights, the policy its checkpoints act
    # with (``learning.averaging``; it starts from the run's first weights: for warm starts and long runs); 0: none,
    # the last weights act.
    weight_average: float = 0.0

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> TrainConfig:
        return _from_dict(cls, data)

    @property
    def samples_per_iteration(self) -> int:
        return self.env.num_envs * self.ppo.rollout_steps

    @property
    def iterations(self) -> int:
        return max(1, -(-self.total_samples // self.samples_per_iteration))


def _from_dict(cls, data):
    if not isinstance(data, dict):
        raise MetalocoError(f"config section for {cls.__name__} is not a mapping")
    hints = typing.get_type_hints(cls)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = set(data) - known
    if unknown:
        raise MetalocoError(f"unknown config keys for {cls.__name__}: {', '.join(sorted(unknown))}")
    kwargs = {}
    for name, value in data.items():
        hint = hints[name]
        if dataclasses.is_dataclass(hint):
            kwargs[name] = _from_dict(hint, value)
        elif _is_tuple(hint) and isinstance(value, list):
            kwargs[name] = tuple(value)
        else:
            kwargs[name] = value
    return cls(**kwargs)


def _is_tuple(hint) -> bool:
    if typing.get_origin(hint) is tuple:
        return True
    if isinstance(hint, types.UnionType):
        return any(typing.get_origin(a) is tuple for a in typing.get_args(hint))
    return False


def with_setting(cfg, path: str, text: str):
    """``cfg`` (a config dataclass) with the setting at dotted ``path`` (``env.episode_length``,
    ``env.sigmas.swing_clearance``) parsed from ``text`` by the field's type: a number, ``true``/``false``, a word,
    comma-separated values for a tuple, ``none`` for an optional setting. Each config on the path is rebuilt, so it
    checks its values as at construction. Raises ``MetalocoError`` naming the problem."""
    head, _, rest = path.partition(".")
    if not dataclasses.is_dataclass(cfg) or head not in {f.name for f in dataclasses.fields(cfg)}:
        known = ", ".join(f.name for f in dataclasses.fields(cfg)) if dataclasses.is_dataclass(cfg) else "none"
        raise MetalocoError(f"no setting '{head}' in {type(cfg).__name__} (its settings: {known})")
    hint = typing.get_type_hints(type(cfg))[head]
    if rest:
        value = with_setting(getattr(cfg, head), rest, text)
    elif dataclasses.is_dataclass(hint):
        raise MetalocoError(f"'{head}' is a group of settings; set one of them ({head}.NAME=VALUE)")
    else:
        value = _parse_setting(hint, text, head)
    try:
        return dataclasses.replace(cfg, **{head: value})
    except (TypeError, ValueError) as e:
        raise MetalocoError(str(e)) from None


def _parse_setting(hint, text: str, name: str):
    """``text`` as a value of type ``hint`` (module types: scalars, tuples, optional ones)."""
    options = typing.get_args(hint) if isinstance(hint, types.UnionType) else (hint,)
    if text.strip().lower() == "none":
        if type(None) in options:
            return None
        raise MetalocoError(f"'{name}' cannot be none")
    hint = next(a for a in options if a is not type(None))
    try:
        if typing.get_origin(hint) is tuple:
            args = typing.get_args(hint)
            items = [t.strip() for t in text.split(",") if t.strip()]
            kinds = [args[0]] * len(items) if args[-1] is Ellipsis else list(args)
            if len(kinds) != len(items):
                raise MetalocoError(f"'{name}' takes {len(kinds)} comma-separated values, got {len(items)}")
            return tuple(_parse_scalar(k, t) for k, t in zip(kinds, items))
        return _parse_scalar(hint, text.strip())
    except ValueError:
        raise MetalocoError(f"'{name}': {text!r} is not of type {getattr(hint, '__name__', hint)}") from None


def _parse_scalar(kind, text: str):
    if kind is bool:
        if text.lower() not in ("true", "false"):
            raise ValueError(text)
        return text.lower() == "true"
    return kind(text)


def preset(name: str, arch: str = "gru") -> TrainConfig:
    """The named preset for architecture ``arch``."""
    if arch not in ARCHS:
        raise MetalocoError(f"unknown architecture '{arch}'; known: {', '.join(ARCHS)}")
    if name == "smoke":
        # A complete run in about a minute on 2 cores: few robots, few environments.
        return TrainConfig(
            preset=name, num_robots=4, total_samples=64 * 32 * 30, checkpoint_minutes=0.5,
            env=EnvConfig(num_envs=64), policy=PolicyConfig(arch=arch), ppo=PPOConfig(),
        )
    if name in ("laptop", "laptop_sim2real"):
        # 256 environments x 32 steps per iteration, lr 3e-4, 5 epochs x 4 minibatches of 128 sequences
        # (2048 transitions): the settings SPEC 14 measured a universal policy with in 30 minutes.
        # laptop_sim2real: the same with every domain randomization family on, at the sim2real ranges.
        env = EnvConfig(randomization=RandomizationConfig(enabled=name == "laptop_sim2real"))
        return TrainConfig(preset=name, total_samples=10_000_000 if name == "laptop_sim2real" else 16_000_000,
                           env=env, policy=PolicyConfig(arch=arch))
    if name == "laptop_terrain":
        # laptop_layouts (the shipped default's robots, every leg layout, its command space and randomization) on
        # the terrain curriculum, whose scenes replace the randomized bumps, warm-started from the shipped default by
        # the CLI: the default already walks every layout, the curriculum teaches it the ground; on knees-back
        # robots alone it would forget the other layouts. The action std is reset to 0.15 as the layouts preset's:
        # warm-started at the knees-back default's 0.064, the first terrain run's std rose only to 0.084 in 7.4 M
        # samples, and the second, reset to 0.15, climbed 15-25 degree slopes 0.12-0.25 more often.
        # The critic also reads a height scan around the robot (an asymmetric critic, the standard choice of blind
        # terrain policies): the value of a state depends on the step ahead, which the blind actor's observation
        # does not show; the actor stays blind.
        cfg = preset("laptop_layouts", arch)
        cfg.preset = name
        families = tuple(f for f in RANDOMIZATION_FAMILIES if f != "terrain")
        cfg.env.randomization = RandomizationConfig(enabled=True, families=families)
        # The curriculum climbs the field's ladder of heights. A ladder of 10 (scenes.FINE_HEIGHT_LEVELS, legged_gym's
        # count; TerrainConfig.height_levels) was tried because v5's stairs-up slots sat at 0.1 h0 from 1 M samples on,
        # the next level twice as high: at v5's 8.05 M samples and seed (v6) its stairs-up slots stayed at 0.10-0.13
        # h0 and the field's rows came out lower nearly everywhere (flat 0.925 against 0.975, slopes up 20 degrees
        # 0.425 against 0.625, stairs down 0.2 h0 0.800 against 0.925; stairs up 0.2 h0 and boxes 0.2 h0 0 in both).
        cfg.env.terrain = TerrainConfig(enabled=True)
        cfg.env.privileged = ("height_scan",)
        # On uneven ground the reference's heights are a guess (envs/rewards.py): its vertical widths are three
        # times SPEC 7's there, and slip counts the feet that touch.
        cfg.env.sigmas = dataclasses.replace(cfg.env.sigmas, uneven_vertical=3.0)
        cfg.total_samples = 24_000_000
        return cfg
    if name == "laptop_joystick":
        # laptop_sim2real with the full command space (forward, lateral, turning over peers' ranges, standing, the
        # planner's gaits, commands that change inside episodes), warm-started from the shipped default by the
        # CLI: its inputs keep their weights, the lateral command starts at zero weight. The action std is reset
        # to 0.12 (the default's is about 0.06) so that the new commands are explored.
        # Two departures from SPEC 8's 128-step episodes and fixed learning rate, both measured on this preset's
        # first 15.6 M samples: a robot that stands for 2.56 s can creep and tip over after it (stand survival
        # 0.55 over the field's 11 s, most falls after step 128), so episodes last 10 s as peers' do (legged_gym
        # and Playground: 20 s); and at the fixed rate the KL per update stayed at 0.04-0.05 with 40% of the
        # samples clipped while the reward stopped rising after 6 M samples, so the rate adapts to a KL of 0.01
        # (rsl_rl's schedule; PPOConfig.desired_kl). The walk, pace, bound and pronk had each 10% of the moving
        # commands at the trot's speeds (up to 1.5 m/s and 1.2 rad/s) and still fell every 60-200 steps at
        # 0.2 m/s: they now take half of the moving commands, at 0.4 of those speeds (vx -0.4..0.6 m/s, vy
        # +-0.24, wz +-0.48), the range they are driven at.
        joystick = JoystickConfig(vy_range=(-0.6, 0.6), zero_share=(0.2, 0.5, 0.4), stand_share=0.1,
                                  stand_below=0.05, gaits=("walk", "pace", "bound", "pronk"), gait_share=0.5,
                                  gait_command_scale=0.4, change_share=0.5)
        # And the reward follows the contact schedule (RewardSigmas.swing_contact): the gaits' policies stood
        # while their references stepped (86-93% of the mid-swing samples with the foot down; the trot's 0.5%).
        # Neither that kernel nor an action std reset to 0.2 made them lift their feet within 5-6 M samples each, so a
        # zero action now steps each foot by its gait's schedule (EnvConfig.swing_offset): the reference's apex minus
        # mid-stance joint angles, by its IK on the 32 training robots at a zero command, thigh +0.24 (sd 0.13),
        # calf -0.52 (sd 0.04). The 15.6 M-sample policy of the line (v4) with it added and no training: trot
        # survival 0.975 / 0.925 at 0.2 / 0.5 m/s (0.975 / 0.975 without), contact matched 0.895 (0.852); bound
        # and pronk survival at 0.2 m/s 0.375 and 0.45 (0.125), walk contact matched 0.754 (0.673).
        # A standing robot is held where it stood (RewardSigmas.stand_hold, 5 cm): standing, the line's policy crept
        # 10.6 cm in 10 s, a speed no velocity kernel of SPEC 7 sees. After 55 M samples (v6), per step at 0.2 m/s on
        # the 40 unseen robots: trot 0.69, walk 0.18, pace 0.08, bound 0.08, pronk 0.008, the pronk's base-velocity
        # kernel 0.047: its 1 m/s take-off against a 0.1 m/s width, so the pronk's vertical width is 0.5 m/s
        # (RewardSigmas.flight_vertical_vel); and the walk's reference now sways over its support (Gait.sway).
        # A settled stand's base height has a width of 1.5 cm (RewardSigmas.stand_height): every one of the 40 unseen
        # robots stood low (by 1.19 cm on average, v11), where SPEC 7's 5 cm charged it 6%; v11's recipe with it
        # (v12) stood within 0.86 cm and 1.9 cm of drift, stand success 0.125 -> 0.550, the gaits as they were.
        # The base velocity has widths of 0.15 m/s forward and sideways (SPEC 7: 0.3): commanded 0.5 m/s, v12 walked,
        # paced, bounded and pronked at 0.25, 0.05, -0.01 and 0.10 m/s, stepping in place, where a 0.3 m/s width
        # still paid 0.64 of the kernel for standing still at 0.2 m/s (the feet kernel's 0.3 m horizontal width
        # hardly sees a stride of 5-12 cm, so the base velocity is what asks for progress). v12 at 10 M samples with
        # it for 5 M more (v13), field survival at 0.2 m/s: walk 0.750 -> 0.875, pace 0.550 -> 0.625, pronk 0.775 ->
        # 0.825, bound 0.675 -> 0.700; trot success 0.750 -> 0.975, stand 0.400 -> 0.600 (v12 from 5 to 10 M samples
        # without it had moved these by -0.15 to +0.13).
        env = EnvConfig(v_cmd_range=(-1.0, 1.5), w_cmd_range=(-1.2, 1.2), observation="joystick",
                        joystick=joystick, randomization=RandomizationConfig(enabled=True), episode_length=500,
                        sigmas=RewardSigmas(base_vel=(0.15, 0.1, 0.15), swing_contact=1.0, stand_hold=0.05,
                                            stand_height=0.015, flight_vertical_vel=0.5),
                        swing_offset=(0.0, 0.24, -0.52))
        return TrainConfig(preset=name, total_samples=40_000_000, env=env, policy=PolicyConfig(arch=arch),
                           ppo=PPOConfig(desired_kl=0.01), init_std=0.12)
    if name == "laptop_layouts":
        # The shipped default's settings (laptop_sim2real: its command space and randomization) on every leg layout:
        # Go1 and Aliengo robots with their knees drawn back, forward, facing or apart, and ANYmal-C robots
        # (facing), warm-started from the default by the CLI. The default's command space rather than the
        # joystick's, so the layouts are learned, and judged, on the walk the default already does; the joystick
        # preset then extends whichever default is shipped. The action std is reset to 0.15 (the default's is
        # about 0.06): a knees-forward leg flexes its knee where a knees-back one extends it, a motion the
        # default's narrow distribution would not find (the terrain run's std reset to 0.15 is what moved it).
        # Templates are used in turn and layouts drawn uniformly, so a repeated name weighs more: 70 robots, 10 of
        # them ANYmal-C, 20 Spot, and half of the Go1, Aliengo and Spot robots knees back. With each template and
        # layout once (48 robots: 16 ANYmal-C, 7 knees back), 32 M samples brought the ANYmal-C robots of the layouts
        # test set to a survival of 1.00 and the new layouts to 0.96-0.98, but the 40 knees-back test robots down to
        # 0.92-0.95 (three short-calf Go1 robots tipping over) with a tracking error of 0.06 m/s, where the default
        # has 1.00 and 0.03-0.04.
        # Spot robots (robots/templates/spot.json, 50 kg) joined at the line's seventh leg: the 33-80 kg knees-back
        # corpus models were tracked within 0.051-0.071 m/s after the sixth (the knees-back default: 0.017-0.043), and
        # the mixing study's knees-back arm, trained from the default on Go1 and Aliengo robots alone, within
        # 0.037-0.057: what was missing was heavy knees-back robots, not fewer new layouts. With 10 Spot robots (60 in
        # all) the line's seventh leg still missed three of them by 1-5 mm/s; with 20 (70 robots: 20 Spot, 20 Go1,
        # 20 Aliengo, 10 ANYmal-C, the shipped default's training robots) its eighth tracks them within 0.029-0.038.
        cfg = preset("laptop_sim2real", arch)
        cfg.preset = name
        cfg.templates = ("go1", "aliengo", "anymal_c", "go1", "aliengo", "spot", "spot")
        cfg.layouts = ("back", "back", "back", "forward", "facing", "apart")
        # Stances stay the templates' (knee_spread 0): drawing each robot's knee angle within 0.4 rad of its
        # template's (`train --knee-spread 0.4`), which would put an imported robot's -1.5 rad among the ANYmal-C
        # stances (-1.12), halved the 32 M-sample policy's reward per step on these robots (0.32 -> 0.17, 64 slots
        # x 150 steps) and it stayed there for the 2.3 M samples run with it: a change for a longer run.
        # The learning rate adapts to a KL of 0.01 per minibatch, as the joystick preset's does: at the fixed 3e-4
        # the line's 38.85 M-sample leg (v5) ran at a KL of 0.047 with 43% of its samples clipped throughout.
        # Backward commands reach -0.8 m/s (the default's -0.5): the 38.85 M-sample policy tracked the ANYmal-style
        # corpus models within 0.024-0.043 m/s walking forward at 0.1-0.4 m/s and 0.043-0.098 backward, its worst
        # at -0.4, the edge of the range it was trained on.
        cfg.num_robots, cfg.total_samples, cfg.init_std = 70, 16_000_000, 0.15
        cfg.env.v_cmd_range = (-0.8, 1.0)
        cfg.ppo.desired_kl = 0.01
        return cfg
    if name in ("paper", "sim2real"):
        # The paper's budget and hyperparameters; minibatches are 512 sequences of 16 steps (SPEC 8 leaves
        # sequences or transitions open; 512 sequences keeps whole sequences together). Meant for a GPU.
        env = EnvConfig(num_envs=4096, randomization=RandomizationConfig(enabled=name == "sim2real"))
        ppo = PPOConfig(learning_rate=5e-5, epochs=10, minibatches=4096 * 32 // 16 // 512, rollout_steps=32)
        return TrainConfig(preset=name, total_samples=163_840_000, env=env, policy=PolicyConfig(arch=arch),
                           ppo=ppo, checkpoint_minutes=10.0)
    raise MetalocoError(f"unknown preset '{name}'; known: {', '.join(PRESETS)}")


PRESETS = ("smoke", "laptop", "laptop_sim2real", "laptop_terrain", "laptop_joystick", "laptop_layouts", "paper",
           "sim2real")

WARM_STARTED = ("laptop_terrain", "laptop_joystick", "laptop_layouts")
"""Presets that extend the shipped default: `metaloco train` starts them from it unless told otherwise."""
