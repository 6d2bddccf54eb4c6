"""Reference cloning: the reference played back as an action, actions of another convention, the teachers'
labels, the actor fitting them, and a run that clones first and then trains with PPO (resumed in the middle)."""

from __future__ import annotations

import copy
import json
from dataclasses import replace

import pytest
import torch
from typer.testing import CliRunner

from metaloco import MetalocoError
from metaloco.cli import app
from metaloco.config import TrainConfig, preset, with_setting
from metaloco.envs.config import EnvConfig, JoystickConfig, RandomizationConfig
from metaloco.envs.locomotion import LAYOUT_NAMES, LocomotionEnv
from metaloco.learning.checkpoint import load_checkpoint, save_checkpoint
from metaloco.learning.cloning import (
    CloningConfig,
    ReferenceCloning,
    ReferenceTerm,
    Teacher,
    TeacherLabels,
    cloned_gaits,
    reference_weights,
    teachable_lateral,
    teacher_knowledge,
    weight_borne_gaits,
)
from metaloco.learning.policies import ActorCritic
from metaloco.learning.ppo import PPO, PPOConfig
from metaloco.learning.runner import Trainer, collect_rollout
from metaloco.learning.storage import RolloutStorage
from metaloco.motion.gait import GAIT_NAMES, swing_lift
from metaloco.motion.reference import gait_index, reference_joint_angles
from metaloco.robots.spec import load_template

GO1, ANYMAL_C = load_template("go1"), load_template("anymal_c")  # knees back; knees facing (hind legs forward)
JOYSTICK = JoystickConfig(stand_below=0.05, gaits=("walk", "pace", "bound", "pronk"))


def _env(num_envs: int, **cfg) -> LocomotionEnv:
    cfg = EnvConfig(num_envs=num_envs, threads=1, seed=3, observation="joystick", **{"joystick": JOYSTICK, **cfg})
    return LocomotionEnv([GO1, ANYMAL_C], cfg, robot_assignment=[i % 2 for i in range(num_envs)])


def test_the_reference_action_sets_the_joint_angles_of_the_reference_the_step_is_rewarded_against():
    """Through command changes inside episodes (re-anchored at the end of a step), restarts and new robots."""
    joystick = replace(JOYSTICK, gait_share=0.5, change_share=1.0, vy_range=(-0.3, 0.3))
    env = _env(6, joystick=joystick, swing_offset=(0.0, 0.24, -0.52), episode_length=12, meta_episode_length=1)
    env.reset()
    changes = restarts = 0
    for _ in range(40):
        params, cmd, anchor = env.params, copy.deepcopy(env.cmd), env.anchor_step.clone()
        acting_at = (env.step_count + 1 - anchor).float() * env.cfg.policy_dt  # the step's reward is at this time
        expected = reference_joint_angles(params, env.reference(params, cmd, acting_at))
        _, _, done, _ = env.step(env.reference_action())
        # a restarted slot holds its new episode's first targets; its next steps are checked on its new robot
        assert torch.allclose(env.prev_targets[~done], expected[~done], atol=1e-5)
        restarts += int(done.sum())
        changes += int(((env.anchor_step == env.step_count) & ~done).sum())
    assert changes > 0 and restarts > 0
    env.close()


def test_a_played_back_stand_reference_keeps_the_robots_standing_where_they_are():
    env = _env(2)
    env.set_commands(torch.zeros(2), torch.zeros(2))  # a zero command: the stand gait
    env.reset()
    for step in range(100):  # 2 s; the PD stance sags by a few cm in the first half second, then holds
        _, _, done, _ = env.step(env.reference_action())
        assert not done.any()
        if step == 49:
            settled = env.qpos[:, :3].clone()
    assert torch.linalg.vector_norm(env.qpos[:, :2] - settled[:, :2], dim=-1).max() < 0.01
    assert ((env.qpos[:, 2] - settled[:, 2]).abs() < 0.01).all()
    assert (env.qpos[:, 2] > 0.9 * env.params.nominal_height).all()
    env.close()


def test_the_weight_borne_reference_stands_at_its_height_where_the_plain_one_sinks():
    """Played back, the stand's joint angles sink under the robot's weight; with the offsets that make the legs carry
    it (``CloningConfig.weight_borne``) the base holds its nominal height, knees back and knees facing alike."""
    heights = {}
    for weight_borne in (False, True):
        env = _env(2, randomization=RandomizationConfig(enabled=False))
        env.set_commands(torch.zeros(2), torch.zeros(2), gait=torch.tensor([gait_index("stand")] * 2))
        env.reset()
        for _ in range(100):  # 2 s
            env.step(env.reference_action(weight_borne))
        heights[weight_borne] = env.qpos[:, 2] - env.params.nominal_height
        env.close()
    assert (heights[False] < -0.02).all()  # Go1 and ANYmal-C 2.8 cm below their height
    assert (heights[True].abs() < 0.2 * heights[False].abs()).all()  # 0.07 and 0.47 cm above it
    # the labels carry the weight on the gaits named, here the stand's row and not the trot's
    borne = weight_borne_gaits(CloningConfig(weight_borne=("stand",)))
    labels = TeacherLabels((), torch.ones(len(GAIT_NAMES), dtype=torch.bool), weight_borne=borne)
    env = _env(2, randomization=RandomizationConfig(enabled=False))
    env.set_commands(torch.tensor([0.0, 0.3]), torch.zeros(2), gait=torch.tensor([gait_index("stand"), 0]))
    obs = env.reset()
    label, labeller = labels(env, obs, torch.ones(2, dtype=torch.bool))
    assert torch.equal(label[0], env.reference_action(True)[0]) and labeller.tolist() == [-1, -1]
    assert torch.equal(label[1], env.reference_action(False)[1])
    assert not torch.equal(env.reference_action(True)[1], env.reference_action(False)[1])
    # a config of the one switch reads as every gait or none, on the command line too; unknown gaits are refused
    assert CloningConfig(weight_borne=True).weight_borne == GAIT_NAMES
    old = TrainConfig.from_dict({**TrainConfig().to_dict(), "cloning": {"weight_borne": False}})
    assert old.cloning.weight_borne == ()
    for text, gaits in (("true", GAIT_NAMES), ("false", ()), ("stand,walk", ("stand", "walk"))):
        assert with_setting(TrainConfig(), "cloning.weight_borne", text).cloning.weight_borne == gaits
    with pytest.raises(ValueError, match="not gallop"):
        CloningConfig(weight_borne=("stand", "gallop"))
    env.close()


def test_an_action_of_another_convention_sets_the_same_joint_targets_on_every_layout():
    env = _env(2, swing_offset=(0.0, 0.24, -0.52))
    env.reset()
    for _ in range(5):  # a phase with the swing offset partly on
        env.step(torch.zeros(2, 12))
    source = EnvConfig(action_offset=(0.0, 0.9, -1.8), action_scale=0.25)  # no swing offset
    action = torch.randn(2, 12)
    mirror = env.params.joint_mirror  # -1 on the thigh and calf of knees-forward legs
    wanted = mirror * torch.tensor((0.0, 0.9, -1.8) * 4) + 0.25 * action
    converted = env.convert_action(action, source)
    assert torch.allclose(env._targets_at_zero() + env.cfg.action_scale * converted, wanted, atol=1e-6)
    lift = swing_lift(env.phase).repeat_interleave(3, dim=-1)
    assert (lift > 0.1).any() and (mirror < 0).any()  # both corrections are exercised
    assert env.convert_action(action, env.cfg) is action  # one convention: the action itself
    env.close()


def _walking(rows: tuple[str, ...], **cfg) -> tuple[LocomotionEnv, torch.Tensor]:
    """``_env`` of one slot per gait of ``rows``, each at 0.3 m/s, reset; and its first observation."""
    env = _env(len(rows), **cfg)
    env.set_commands(torch.full((len(rows),), 0.3), torch.zeros(len(rows)),
                     gait=torch.tensor([gait_index(g) for g in rows]))
    return env, env.reset()


def _record_references(env: LocomotionEnv) -> list[torch.Tensor]:
    """The list that every ``env.reference_action()`` from now on is appended to."""
    played = []
    reference_action = env.reference_action
    env.reference_action = lambda *args: played.append(reference_action(*args)) or played[-1]
    return played


def _unlike(policy: ActorCritic) -> ActorCritic:
    """A copy of ``policy`` whose actor is perturbed: it acts unlike the student, and depends on its memory."""
    teacher = copy.deepcopy(policy)
    with torch.no_grad():
        for p in teacher.actor.parameters():
            p.add_(0.3 * torch.randn_like(p))
    return teacher


def test_a_teacher_of_another_convention_sees_its_own_previous_action_through_restarts():
    """A policy of another action convention driving the environment (its actions converted) reads back in its
    previous-action input the actions it took, not the converted ones; after a restart, the stance's in its terms."""
    env = _env(2, swing_offset=(0.0, 0.24, -0.52), episode_length=4, meta_episode_length=1)
    obs = env.reset()
    source = EnvConfig(action_offset=(0.0, 0.9, -1.8), action_scale=0.25)  # no swing offset
    zero_there = env.params.joint_mirror * torch.tensor((0.0, 0.9, -1.8) * 4)
    teacher = Teacher(ActorCritic(preset("smoke").policy, env.cfg.obs_dim, 12), source)
    cloning = ReferenceCloning(ActorCritic(preset("smoke").policy, env.cfg.obs_dim, 12), CloningConfig(), (teacher,))
    torch.manual_seed(1)
    restarted = lifted = 0
    for _ in range(7):
        taught = 0.3 * torch.randn(2, 12)
        obs, _, done, _ = env.step(env.convert_action(taught, source))
        seen = env.observed_action(source)
        assert torch.allclose(seen, (env.prev_targets - zero_there) / 0.25, atol=1e-5)  # the targets, its way
        if not done.all():
            assert torch.allclose(seen[~done], taught[~done], atol=1e-5)  # its own action back ...
            assert not torch.allclose(env.prev_action[~done], taught[~done], atol=1e-2)  # ... not the run's input
        restarted += int(done.sum())
        lifted += int((swing_lift(env.action_phase) > 0.1).sum())
        teacher_obs = cloning.labels.teacher_observation(env, obs, teacher)
        changed = (teacher_obs != obs).any(0).nonzero().squeeze(-1)
        at = cloning.labels.prev_action_at
        assert torch.equal(teacher_obs[:, at], seen)
        assert changed.min() >= at.start and changed.max() < at.stop
    assert restarted == 2 and lifted > 0  # restarts and the swing offset are both exercised
    assert env.observed_action(env.cfg) is env.prev_action  # one convention: the input itself
    env.close()


def test_rows_learn_the_reference_where_cloned_and_the_teacher_elsewhere_across_meta_episodes():
    rows = ("trot", "walk", "trot", "pace", "trot")
    env = _env(5, episode_length=3, meta_episode_length=1)  # a new meta-episode every 3 steps
    vy = torch.tensor([0.0, 0.0, 0.0, 0.0, 0.2])  # the last trot row steps sideways
    env.set_commands(torch.full((5,), 0.3), torch.zeros(5), vy=vy, gait=torch.tensor([gait_index(g) for g in rows]))
    obs = env.reset()
    torch.manual_seed(0)
    policy = ActorCritic(preset("smoke").policy, env.cfg.obs_dim, 12)
    teacher = _unlike(policy)
    played = _record_references(env)
    for teacher_env, lateral_cloned in ((env.cfg, False), (EnvConfig(), True)):  # EnvConfig(): no vy_cmd input
        played.clear()
        cloning = ReferenceCloning(policy, CloningConfig(), (Teacher(teacher, teacher_env),))
        storage = RolloutStorage(9, 5, env.cfg.critic_obs_dim, 12, policy.state_size)
        state, starts = policy.initial_state(5), torch.ones(5, dtype=torch.bool)
        obs, *_ = cloning.collect(env, storage, obs, state, starts, 0.95, 0.95)
        assert storage.starts[1:].any()  # meta-episodes began inside the rollout
        with torch.no_grad():  # the teacher replayed with its memory cleared where a meta-episode began
            taught, _ = teacher.sequence(storage.obs, teacher.initial_state(5), storage.starts)
        reference = torch.stack(played)
        by_teacher = torch.tensor([g == "trot" for g in rows])
        by_teacher[4] = not lateral_cloned
        # step-by-step and whole-sequence float32 agree to a few ulps of the largest action (here up to ~250)
        scale = float(taught.abs().max())
        assert torch.allclose(storage.actions[:, by_teacher], taught[:, by_teacher], atol=1e-6 * scale, rtol=0)
        assert torch.equal(storage.actions[:, ~by_teacher], reference[:, ~by_teacher])
    env.close()
    # with no warm start every gait is cloned; a gait name must be the planner's
    assert cloned_gaits(CloningConfig(), warm_started=False).all()
    assert cloned_gaits(CloningConfig(), warm_started=True).tolist() == [g != "trot" for g in GAIT_NAMES]
    with pytest.raises(MetalocoError, match="unknown gait gallop to clone"):
        cloned_gaits(CloningConfig(gaits=("gallop",)), warm_started=True)


def test_a_layout_teacher_labels_the_layouts_the_warm_start_never_trained_on():
    rows = ("trot", "trot", "pace", "pace")  # robots Go1, ANYmal-C, Go1, ANYmal-C
    env, obs = _walking(rows)
    torch.manual_seed(0)
    policy = ActorCritic(preset("smoke").policy, env.cfg.obs_dim, 12)
    warm, other = _unlike(policy), _unlike(policy)
    gaits_env = replace(env.cfg, joystick=replace(JOYSTICK, gait_share=0.5, stand_share=0.1))
    knees_back = teacher_knowledge(gaits_env, {"back"})  # a joystick policy of knees-back robots
    every_layout = teacher_knowledge(EnvConfig(), {"back", "facing"})  # a trot on both layouts
    assert knees_back.sum() == len(GAIT_NAMES) and knees_back[LAYOUT_NAMES.index("back")].all()
    assert every_layout.sum() == 2 and every_layout[:, gait_index("trot")].sum() == 2
    played = _record_references(env)
    teachers = (Teacher(warm, gaits_env, knees_back), Teacher(other, EnvConfig(), every_layout))
    # nothing cloned: Go1's rows learn the warm start, ANYmal-C's trot the layout teacher, its pace the reference;
    # the planner's gaits cloned (the default): the pace rows learn the reference on both robots, unless the teachers
    # come first: then Go1's pace learns the warm start, which knows it
    for cloning_cfg, expected in ((CloningConfig(gaits=()), ("warm", "other", "warm", "reference")),
                                  (CloningConfig(), ("warm", "other", "reference", "reference")),
                                  (CloningConfig(teachers_first=True), ("warm", "other", "warm", "reference"))):
        played.clear()
        cloning = ReferenceCloning(policy, cloning_cfg, teachers)
        storage = RolloutStorage(6, 4, env.cfg.critic_obs_dim, 12, policy.state_size)
        state, starts = policy.initial_state(4), torch.ones(4, dtype=torch.bool)
        obs, *_ = cloning.collect(env, storage, obs, state, starts, 0.95, 0.95)
        with torch.no_grad():
            taught = {name: t.sequence(storage.obs, t.initial_state(4), storage.starts)[0]
                      for name, t in (("warm", warm), ("other", other))}
        taught["reference"] = torch.stack(played)
        for row, name in enumerate(expected):
            scale = float(taught[name][:, row].abs().max())
            assert torch.allclose(storage.actions[:, row], taught[name][:, row], atol=1e-6 * scale, rtol=0), (row, name)
        # the label error by labeller: Go1's rows 0 and 2 and ANYmal-C's row 1 are a teacher's, row 3 the reference's
        with torch.no_grad():
            error = ((policy.sequence(storage.obs, policy.initial_state(4), storage.starts)[0] - storage.actions) ** 2
                     ).mean(-1)
        losses = cloning.update(storage, torch.optim.SGD(policy.parameters(), lr=0.0), PPOConfig(sequence_length=6))
        by_teacher = {"back": [row for row, name in enumerate(expected) if name != "reference" and row % 2 == 0],
                      "facing": [row for row, name in enumerate(expected) if name != "reference" and row % 2 == 1]}
        for layout, rows in by_teacher.items():
            assert losses[f"label_error/{layout}/teacher"] == pytest.approx(float(error[:, rows].mean()), rel=1e-4)
        assert losses["label_error/facing/reference"] == pytest.approx(float(error[:, 3].mean()), rel=1e-4)
        assert ("label_error/back/reference" in losses) == (expected[2] == "reference")
    env.close()


def test_a_specialist_labels_the_gaits_it_knows_before_the_other_teachers_and_the_reference():
    """Go1's and ANYmal-C's pace rows (a cloned gait) learn the pace specialist's action, in cloning and in PPO's
    reference term at the specialist's weight; Go1's trot the warm start's, ANYmal-C's trot the reference's."""
    rows = ("trot", "trot", "pace", "pace")  # robots Go1, ANYmal-C, Go1, ANYmal-C
    env, obs = _walking(rows, episode_length=3, meta_episode_length=1)
    torch.manual_seed(5)
    policy = ActorCritic(preset("smoke").policy, env.cfg.obs_dim, 12)
    warm, pace = _unlike(policy), _unlike(policy)
    pace_env = replace(env.cfg, joystick=replace(JOYSTICK, gaits=("pace",), gait_share=1.0, stand_share=0.0))
    pace_knows = teacher_knowledge(pace_env, {"back", "facing"})  # its joystick drew the pace alone: no trot
    assert sorted(pace_knows.nonzero().tolist()) == sorted([LAYOUT_NAMES.index(k), gait_index("pace")]
                                                           for k in ("back", "facing"))
    teachers = (Teacher(pace, pace_env, pace_knows, first=True),
                Teacher(warm, env.cfg, teacher_knowledge(EnvConfig(), {"back"})))
    played = _record_references(env)
    labels = TeacherLabels(teachers, cloned_gaits(CloningConfig(), warm_started=True))
    storage = RolloutStorage(8, 4, env.cfg.critic_obs_dim, 12, policy.state_size, labelled=True)
    obs, *_ = collect_rollout(policy, env, storage, obs, policy.initial_state(4), torch.ones(4, dtype=torch.bool),
                              0.95, 0.95, reference_term=ReferenceTerm(torch.ones(len(GAIT_NAMES)), labels,
                                                                       torch.tensor([2.0, 0.5])))
    assert storage.starts[1:].any()
    with torch.no_grad():
        taught = {name: t.sequence(storage.obs, t.initial_state(4), storage.starts)[0]
                  for name, t in (("warm", warm), ("pace", pace))}
    taught["reference"] = torch.stack(played)
    for row, name in enumerate(("warm", "reference", "pace", "pace")):
        scale = float(taught[name][:, row].abs().max())
        assert torch.allclose(storage.labels[:, row], taught[name][:, row], atol=1e-6 * scale, rtol=0), (row, name)
    assert storage.label_weights.tolist() == [[0.5, 1.0, 2.0, 2.0]] * 8  # the trot's reference row at its gait's
    with pytest.raises(ValueError, match="one per teacher"):
        ReferenceTerm(torch.ones(len(GAIT_NAMES)), labels, torch.tensor([2.0]))
    # in cloning too, the specialist first on the pace's rows, which the warm start would leave to the reference
    cloning = ReferenceCloning(policy, CloningConfig(), teachers)
    storage = RolloutStorage(6, 4, env.cfg.critic_obs_dim, 12, policy.state_size)
    obs, *_ = cloning.collect(env, storage, obs, policy.initial_state(4), torch.ones(4, dtype=torch.bool), 0.95, 0.95)
    with torch.no_grad():
        specialist = pace.sequence(storage.obs, pace.initial_state(4), storage.starts)[0]
    scale = float(specialist[:, 2:].abs().max())
    assert torch.allclose(storage.actions[:, 2:], specialist[:, 2:], atol=1e-6 * scale, rtol=0)
    env.close()


def test_a_run_puts_its_specialists_first_weighs_them_in_the_reference_term_and_refuses_them_alone(tmp_path):
    cfg = _cloning_cfg(1, 0)
    policy = ActorCritic(cfg.policy, cfg.env.obs_dim, 12)
    save_checkpoint(tmp_path / "warm.pt", policy, None, cfg, [GO1], {"iteration": 0, "samples": 0, "wall_time": 0.0})
    pace_cfg = _cloning_cfg(1, 0)
    pace_cfg.env.joystick = replace(pace_cfg.env.joystick, gaits=("pace",), gait_share=1.0, stand_share=0.0)
    save_checkpoint(tmp_path / "pace.pt", _unlike(policy), None, pace_cfg, [GO1, ANYMAL_C],
                    {"iteration": 0, "samples": 0, "wall_time": 0.0})
    run_cfg = _cloning_cfg(1, 0, tmp_path / "warm.pt")
    run_cfg.ppo.reference_coef = 1.0
    run_cfg.cloning.specialists, run_cfg.cloning.specialist_weight = (str(tmp_path / "pace.pt"),), 2.0
    trainer = Trainer(run_cfg, tmp_path / "run", log_tensorboard=False)
    # the warm start's weight (teacher_weight 0) leaves it out of the term: the specialist alone, at its weight
    (specialist,) = trainer.reference_term.teachers.teachers
    assert specialist.first and sorted(specialist.knows.nonzero().tolist()) == sorted(
        [LAYOUT_NAMES.index(k), gait_index("pace")] for k in ("back", "facing"))
    assert trainer.reference_term.teacher_weights.tolist() == [2.0]
    assert trainer.teachers_digest.count("+") == 1  # the specialist's and the warm start's, checked on a resume
    trainer.close()
    for owner, name, value, message in ((None, "init_from", None, "specialists teach beside a warm start"),
                                        ("cloning", "specialist_weight", -1.0, "specialist_weight must be >= 0"),
                                        ("ppo", "reference_coef", 0.0, "specialists teach in cloning"),
                                        ("cloning", "specialist_weight", 0.0, "specialists teach in cloning")):
        bad = copy.deepcopy(run_cfg)
        setattr(getattr(bad, owner) if owner else bad, name, value)
        with pytest.raises(MetalocoError, match=message):
            Trainer(bad, tmp_path / "bad", log_tensorboard=False)
    # specialists that teach in cloning alone: the run resumes once its cloning is over
    clone_only = _cloning_cfg(2, 1, tmp_path / "warm.pt")
    clone_only.cloning.specialists = run_cfg.cloning.specialists
    Trainer(clone_only, tmp_path / "clone_only", log_tensorboard=False).train(progress=False)
    resumed = Trainer(clone_only, tmp_path / "clone_only", resume=True, log_tensorboard=False)
    assert resumed.cloning is None and resumed.reference_term is None
    resumed.close()


def test_a_run_takes_its_layout_teachers_knowledge_from_its_checkpoint(tmp_path):
    cfg = _cloning_cfg(1, 0)
    policy = ActorCritic(cfg.policy, cfg.env.obs_dim, 12)
    for name, robots in (("warm.pt", [GO1]), ("layouts.pt", [GO1, ANYMAL_C])):
        save_checkpoint(tmp_path / name, policy, None, cfg, robots,
                        {"iteration": 0, "samples": 0, "wall_time": 0.0})
    run_cfg = _cloning_cfg(1, 1, tmp_path / "warm.pt")
    run_cfg.cloning.layout_teacher = str(tmp_path / "layouts.pt")
    trainer = Trainer(run_cfg, tmp_path / "run", log_tensorboard=False)
    warm, layouts = trainer.cloning.teachers
    trot = gait_index("trot")
    assert warm.knows.nonzero().tolist() == [[LAYOUT_NAMES.index("back"), trot]]
    assert sorted(layouts.knows.nonzero().tolist()) == [[LAYOUT_NAMES.index(k), trot] for k in ("back", "facing")]
    trainer.close()
    run_cfg.init_from = None
    with pytest.raises(MetalocoError, match="layout_teacher teaches beside a warm start"):
        Trainer(run_cfg, tmp_path / "run2", log_tensorboard=False)


def test_without_reference_lateral_the_layouts_of_a_teacher_without_a_lateral_input_are_commanded_none(tmp_path):
    """``CloningConfig.reference_lateral`` False: while cloning lasts, robots whose layout a teacher knows but none that
    takes lateral commands get no lateral speed (their rows would learn the reference); PPO's commands have it."""
    lateral_env = EnvConfig(observation="joystick", joystick=replace(JOYSTICK, vy_range=(-0.3, 0.3)))
    policy = ActorCritic(preset("smoke").policy, lateral_env.obs_dim, 12)
    knees_back, trot_env = teacher_knowledge(lateral_env, {"back"}), EnvConfig()
    teachers = (Teacher(policy, lateral_env, knees_back), Teacher(policy, trot_env, teacher_knowledge(
        trot_env, {"back", "facing"})))
    allowed = {"back": True, "facing": False, "forward": True, "apart": True}  # the last two: no teacher knows them
    assert teachable_lateral(teachers).tolist() == [allowed[name] for name in LAYOUT_NAMES]
    assert teachable_lateral((Teacher(policy, trot_env),)).tolist() == [False] * len(LAYOUT_NAMES)
    assert ReferenceCloning(policy, CloningConfig(), teachers).lateral_layouts is None  # the default: the reference
    cfg = _cloning_cfg(1, 0)
    save_checkpoint(tmp_path / "warm.pt", ActorCritic(cfg.policy, cfg.env.obs_dim, 12), None, cfg, [GO1],
                    {"iteration": 0, "samples": 0, "wall_time": 0.0})
    run_cfg = _cloning_cfg(2, 1, tmp_path / "warm.pt")
    run_cfg.cloning.reference_lateral = False
    run_cfg.total_samples = run_cfg.samples_per_iteration  # stops while cloning
    trainer = Trainer(run_cfg, tmp_path / "run", log_tensorboard=False)
    assert trainer.env.lateral_layouts.tolist() == [name != "back" for name in LAYOUT_NAMES]  # a trot without vy
    trainer.train(progress=False)
    resumed = Trainer(run_cfg, tmp_path / "run", resume=True, log_tensorboard=False,
                      total_samples=2 * run_cfg.samples_per_iteration)
    assert resumed.env.lateral_layouts.tolist() == [name != "back" for name in LAYOUT_NAMES]  # PPO not begun
    resumed.train(progress=False)
    assert resumed.env.lateral_layouts is None  # PPO's iteration lifted it


def _cloning_cfg(iterations: int, cloning_iterations: int, init_from=None) -> TrainConfig:
    cfg = preset("smoke", "gru")
    cfg.total_samples = cfg.samples_per_iteration * iterations
    cfg.cloning.samples = cfg.samples_per_iteration * cloning_iterations
    cfg.init_from = None if init_from is None else str(init_from)
    return cfg


def _metrics(run) -> list[dict]:
    return [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]


def test_cloning_fits_the_reference_then_ppo_trains_and_a_resumed_run_goes_on_cloning(tmp_path):
    run = tmp_path / "run"
    Trainer(_cloning_cfg(12, 14), run, log_tensorboard=False).train(progress=False)
    resumed = Trainer(_cloning_cfg(12, 14), run, resume=True, log_tensorboard=False,
                      total_samples=_cloning_cfg(16, 14).total_samples)
    resumed.train(progress=False)
    lines = _metrics(run)
    assert [("loss/cloning_loss" in x, "loss/policy_loss" in x) for x in lines] == [(True, False)] * 14 + [
        (False, True)] * 2
    losses = [x["loss/cloning_loss"] for x in lines[:14]]
    assert sum(losses[-3:]) / 3 < 0.5 * sum(losses[:3]) / 3  # the actor learned the reference's actions
    # PPO began with a fresh optimizer: its Adam has taken the two PPO iterations' steps only
    ppo = resumed.cfg.ppo
    steps = {int(s["step"]) for s in resumed.ppo.optimizer.state.values()}
    assert steps == {2 * ppo.epochs * ppo.minibatches}


def test_ppo_starts_with_a_fresh_optimizer_after_a_resume_with_more_samples_per_iteration(tmp_path):
    """A run stopped at the end of its cloning and resumed with more samples per iteration (more ranks) stands past
    the cloning budget by its samples, yet PPO has not started: its first iteration still resets the optimizer."""
    run = tmp_path / "run"
    cfg = _cloning_cfg(3, 3)
    Trainer(cfg, run, log_tensorboard=False).train(progress=False)
    data = load_checkpoint(run / "checkpoint.pt")
    assert data["progress"]["cloning"]
    data["progress"]["samples"] += 3 * cfg.samples_per_iteration  # as far as 4 ranks would have come
    torch.save(data, run / "checkpoint.pt")
    resumed = Trainer(cfg, run, resume=True, log_tensorboard=False, total_samples=cfg.samples_per_iteration * 7)
    resumed.train(progress=False)
    ppo = resumed.cfg.ppo
    assert {int(s["step"]) for s in resumed.ppo.optimizer.state.values()} == {ppo.epochs * ppo.minibatches}
    assert "cloning" not in load_checkpoint(run / "checkpoint.pt")["progress"]  # PPO has started


def test_a_run_resumed_mid_cloning_refuses_a_warm_start_that_changed(tmp_path):
    source = tmp_path / "source.pt"
    cfg = _cloning_cfg(1, 0)
    policy = ActorCritic(cfg.policy, cfg.env.obs_dim, 12)
    save_checkpoint(source, policy, None, cfg, [], {"iteration": 0, "samples": 0, "wall_time": 0.0})
    run = tmp_path / "run"
    trainer = Trainer(_cloning_cfg(1, 3, source), run, log_tensorboard=False)
    trainer.train(progress=False)
    digest = load_checkpoint(run / "checkpoint.pt")["progress"]["teacher"]
    assert digest == trainer.teachers_digest == trainer.cloning.teachers[0].digest
    again = Trainer(_cloning_cfg(1, 3, source), run, resume=True, log_tensorboard=False)  # the same: resumes
    assert again.teachers_digest == digest
    again.close()
    with torch.no_grad():
        policy.actor.mlp[0].weight.add_(1.0)
    save_checkpoint(source, policy, None, cfg, [], {"iteration": 0, "samples": 0, "wall_time": 0.0})
    config = (run / "config.json").read_text()
    with (run / "metrics.jsonl").open("a") as f:  # a line logged after the last checkpoint, as a killed run leaves
        f.write('{"iteration": 99}\n')
    metrics = (run / "metrics.jsonl").read_text()
    with pytest.raises(MetalocoError, match="is not the policy this run began learning from"):
        Trainer(_cloning_cfg(1, 3, source), run, resume=True, log_tensorboard=False, clone_samples=10 ** 6)
    # a refused resume leaves the run as it was: its budgets, and its metrics (an accepted one cuts them back)
    assert (run / "config.json").read_text() == config and (run / "metrics.jsonl").read_text() == metrics


def test_a_resumed_run_clones_longer_while_ppo_has_not_started(tmp_path):
    """A cloning longer than a session goes on in the next: ``--resume --clone-samples N`` lengthens it, and the
    run's config.json says so; once PPO has started, or shorter than what was cloned, it is refused."""
    run = tmp_path / "run"
    per = _cloning_cfg(1, 1).samples_per_iteration
    Trainer(_cloning_cfg(2, 2), run, log_tensorboard=False).train(progress=False)  # cloning spent, PPO not begun
    resumed = Trainer(_cloning_cfg(2, 2), run, resume=True, log_tensorboard=False, total_samples=5 * per,
                      clone_samples=4 * per)
    resumed.train(progress=False)
    assert [("loss/cloning_loss" in x, "loss/policy_loss" in x) for x in _metrics(run)] == [(True, False)] * 4 + [
        (False, True)]
    saved = json.loads((run / "config.json").read_text())
    assert (saved["cloning"]["samples"], saved["total_samples"]) == (4 * per, 5 * per)
    with pytest.raises(MetalocoError, match="has started PPO"):
        Trainer(_cloning_cfg(2, 2), run, resume=True, log_tensorboard=False, clone_samples=8 * per)
    other = tmp_path / "other"
    Trainer(_cloning_cfg(2, 3), other, log_tensorboard=False).train(progress=False)
    with pytest.raises(MetalocoError, match=f"has cloned {2 * per} samples already"):
        Trainer(_cloning_cfg(2, 3), other, resume=True, log_tensorboard=False, clone_samples=per)


def test_train_refuses_a_negative_cloning_budget_and_a_longer_cloning_after_ppo(tmp_path):
    run = tmp_path / "run"
    result = CliRunner().invoke(app, ["train", "--preset", "smoke", "--out", str(run), "--clone-samples", "-1"])
    assert result.exit_code == 2 and "--clone-samples must be >= 0, got -1" in result.output
    Trainer(_cloning_cfg(1, 0), run, log_tensorboard=False).train(progress=False)
    result = CliRunner().invoke(app, ["train", "--out", str(run), "--resume", "--clone-samples", "99999"])
    # the CLI's entry point prints a MetalocoError as one line and exits 2
    assert isinstance(result.exception, MetalocoError) and "has started PPO (or never cloned)" in str(result.exception)


@pytest.mark.parametrize("share", [0.0, 1.0])
def test_the_student_share_executes_the_students_action_and_labels_it_by_the_teacher(share):
    env = _env(3)
    env.set_commands(torch.full((3,), 0.3), torch.zeros(3), gait=torch.tensor([gait_index("walk")] * 3))
    obs = env.reset()
    torch.manual_seed(1)
    policy = ActorCritic(preset("smoke").policy, env.cfg.obs_dim, 12)
    with torch.no_grad():
        policy.log_std.fill_(-30.0)  # no exploration noise: the executed action is the chosen one
    cloning = ReferenceCloning(policy, CloningConfig(student_share=share))
    storage = RolloutStorage(6, 3, env.cfg.critic_obs_dim, 12, policy.state_size)
    cloning.collect(env, storage, obs, policy.initial_state(3), torch.ones(3, dtype=torch.bool), 0.95, 0.95)
    with torch.no_grad():
        student, _ = policy.sequence(storage.obs, policy.initial_state(3), storage.starts)
    executed = storage.obs[1:, :, -12:]  # each next observation ends with the action just executed
    assert torch.allclose(executed, (student if share else storage.actions)[:-1], atol=1e-5)
    assert (student - storage.actions).abs().amax() > 0.1  # the labels stay the reference's
    # the update reports the rollout's label error by layout, before it fits: rows 0 and 2 step the Go1 (knees
    # back), row 1 ANYmal-C (knees facing)
    losses = cloning.update(storage, torch.optim.Adam(policy.parameters()), PPOConfig(sequence_length=6))
    assert [k for k in losses if k.startswith("label_error/")] == [
        "label_error/back", "label_error/back/reference", "label_error/facing", "label_error/facing/reference"]
    error = ((student - storage.actions) ** 2).mean(-1)
    assert losses["label_error/back"] == pytest.approx(float(error[:, [0, 2]].mean()), rel=1e-4)
    assert losses["label_error/facing"] == pytest.approx(float(error[:, 1].mean()), rel=1e-4)
    assert losses["label_error/facing/reference"] == losses["label_error/facing"]  # no teacher: the reference labels
    env.close()
    with pytest.raises(MetalocoError, match="student_share must be a share"):
        ReferenceCloning(policy, CloningConfig(student_share=2.0))


def test_a_rollout_for_the_reference_term_keeps_each_steps_reference_action_on_the_cloned_gaits_rows():
    rows = ("trot", "walk", "pronk", "trot")
    env, obs = _walking(rows, episode_length=5, meta_episode_length=1)
    torch.manual_seed(2)
    policy = ActorCritic(preset("smoke").policy, env.cfg.obs_dim, 12)
    played = _record_references(env)
    storage = RolloutStorage(8, 4, env.cfg.critic_obs_dim, 12, policy.state_size, labelled=True)
    referenced = cloned_gaits(CloningConfig(), warm_started=True).float()
    collect_rollout(policy, env, storage, obs, policy.initial_state(4), torch.ones(4, dtype=torch.bool), 0.95, 0.95,
                    reference_term=ReferenceTerm(referenced))
    assert len(played) == 8 and storage.starts[1:].any()  # through restarts, which keep each row's gait
    assert torch.equal(storage.labels, torch.stack(played))
    assert storage.label_weights.tolist() == [[0.0, 1.0, 1.0, 0.0]] * 8
    assert (storage.labels - storage.actions).abs().amax() > 0.1  # the executed actions are the policy's
    env.close()


def test_the_teachers_kept_beside_ppo_label_the_rows_they_know_at_their_weight():
    """The reference term with the teachers (``CloningConfig.teacher_weight``): Go1's and ANYmal-C's trot rows learn
    the layout teacher's action (replayed over the sequence, its memory cleared at meta-episode starts) at the
    teachers' weight, the pace rows the reference at their gait's."""
    rows = ("trot", "trot", "pace", "pace")  # robots Go1, ANYmal-C, Go1, ANYmal-C
    env, obs = _walking(rows, episode_length=3, meta_episode_length=1)
    torch.manual_seed(4)
    policy = ActorCritic(preset("smoke").policy, env.cfg.obs_dim, 12)
    teacher = _unlike(policy)
    played = _record_references(env)
    gait_weights = torch.tensor([2.0 if g == "pace" else float(g != "trot") for g in GAIT_NAMES])  # the pace's twice
    teachers = (Teacher(teacher, env.cfg, teacher_knowledge(EnvConfig(), {"back", "facing"})),)
    labels = TeacherLabels(teachers, cloned_gaits(CloningConfig(), warm_started=True))
    storage = RolloutStorage(8, 4, env.cfg.critic_obs_dim, 12, policy.state_size, labelled=True)
    collect_rollout(policy, env, storage, obs, policy.initial_state(4), torch.ones(4, dtype=torch.bool), 0.95, 0.95,
                    reference_term=ReferenceTerm(gait_weights, labels, torch.tensor([0.5])))
    assert storage.starts[1:].any()
    with torch.no_grad():
        taught, _ = teacher.sequence(storage.obs, teacher.initial_state(4), storage.starts)
    scale = float(taught.abs().max())
    assert torch.allclose(storage.labels[:, :2], taught[:, :2], atol=1e-6 * scale, rtol=0)
    assert torch.equal(storage.labels[:, 2:], torch.stack(played)[:, 2:])
    assert storage.label_weights.tolist() == [[0.5, 0.5, 2.0, 2.0]] * 8
    env.close()


def test_a_run_keeps_its_teachers_beside_ppo_checks_them_on_resume_and_refuses_them_without_a_term(tmp_path):
    source = tmp_path / "source.pt"
    cfg = _cloning_cfg(1, 0)
    policy = ActorCritic(cfg.policy, cfg.env.obs_dim, 12)
    save_checkpoint(source, policy, None, cfg, [GO1], {"iteration": 0, "samples": 0, "wall_time": 0.0})
    run_cfg = _cloning_cfg(2, 0, source)
    run_cfg.ppo.reference_coef, run_cfg.cloning.teacher_weight = 1.0, 0.5
    trainer = Trainer(run_cfg, tmp_path / "run", log_tensorboard=False)
    assert trainer.cloning is None and trainer.reference_term.teacher_weights.tolist() == [0.5]
    trainer.train(progress=False)
    assert (trainer.storage.label_weights == 0.5).all()  # every row a knees-back trot, which the warm start knows
    assert load_checkpoint(tmp_path / "run" / "checkpoint.pt")["progress"]["teacher"] == trainer.teachers_digest
    with torch.no_grad():
        policy.actor.mlp[0].weight.add_(1.0)
    save_checkpoint(source, policy, None, cfg, [GO1], {"iteration": 0, "samples": 0, "wall_time": 0.0})
    with pytest.raises(MetalocoError, match="is not the policy this run began learning from"):
        Trainer(run_cfg, tmp_path / "run", resume=True, log_tensorboard=False, total_samples=run_cfg.total_samples * 2)
    for reference_coef, init_from, message in ((0.0, str(source), "give --reference-coef > 0 too"),
                                               (1.0, None, "needs a teacher: give --init-from")):
        bad = _cloning_cfg(1, 0)
        bad.ppo.reference_coef, bad.cloning.teacher_weight, bad.init_from = reference_coef, 0.5, init_from
        with pytest.raises(MetalocoError, match=message):
            Trainer(bad, tmp_path / "bad", log_tensorboard=False)


def test_the_reference_terms_weight_per_gait_scales_the_cloned_gaits_rows_and_checks_its_factors():
    scale = (5.0, 1.0, 1.0, 2.0, 0.5, 0.25)
    weights = reference_weights(CloningConfig(), PPOConfig(reference_gait_scale=scale), warm_started=True)
    assert weights.tolist() == [0.0, 1.0, 1.0, 2.0, 0.5, 0.25]  # the trot, not cloned, learns no reference
    assert reference_weights(CloningConfig(), PPOConfig(), warm_started=True).tolist() == [0.0] + [1.0] * 5
    from metaloco.learning.policies import PolicyConfig
    from metaloco.learning.ppo import PPO

    def first_reference_loss(row_weight: float) -> float:
        storage = _labelled_storage(0, row_weight)
        torch.manual_seed(5)
        policy = ActorCritic(PolicyConfig(arch="mlp"), 5, 3)
        cfg = PPOConfig(reference_coef=1.0, learning_rate=0.0, epochs=1, minibatches=1, rollout_steps=16,
                        sequence_length=16)
        return PPO(policy, cfg).update(storage)["reference_loss"]

    # a row's weight multiplies its squared distance; the mean is over the rows that learn a label
    assert first_reference_loss(2.0) == pytest.approx(2 * first_reference_loss(1.0), rel=1e-6)
    with pytest.raises(ValueError, match="reference_gait_scale takes 6 factors >= 0, one per gait in the order trot"):
        PPOConfig(reference_gait_scale=(1.0, 2.0))
    with pytest.raises(ValueError, match="got 1.0, 1.0, 1.0, -1.0, 1.0, 1.0"):
        PPOConfig(reference_gait_scale=(1.0, 1.0, 1.0, -1.0, 1.0, 1.0))
    result = CliRunner().invoke(app, ["train", "--preset", "smoke", "--out", "unused", "--set",
                                      "ppo.reference_gait_scale=1,2"])
    assert result.exit_code != 0 and "reference_gait_scale takes 6 factors" in result.output


def _labelled_storage(seed: int, row_weight: float = 1.0) -> RolloutStorage:
    torch.manual_seed(seed)
    storage = RolloutStorage(16, 8, 5, 3, 0, labelled=True)
    for _ in range(16):
        storage.add_labels(torch.ones(8, 3), torch.tensor([row_weight, 0.0] * 4))
        storage.add(torch.randn(8, 5), torch.zeros(8, 0), torch.zeros(8, dtype=torch.bool), torch.randn(8, 3),
                    torch.randn(8), torch.randn(8), torch.randn(8), torch.zeros(8, dtype=torch.bool))
    storage.compute_returns(torch.zeros(8), 0.95, 0.95)
    return storage


def test_ppos_reference_term_pulls_the_mean_to_the_labels_of_the_weighted_rows_only():
    from metaloco.learning.policies import PolicyConfig
    from metaloco.learning.ppo import PPO, PPOConfig

    cfg = PPOConfig(reference_coef=10.0, entropy_coef=0.0, rollout_steps=16, sequence_length=16, minibatches=1)

    def policy() -> ActorCritic:
        torch.manual_seed(5)
        return ActorCritic(PolicyConfig(arch="mlp"), 5, 3)

    pulled, plain = policy(), policy()
    ppo = PPO(pulled, cfg)
    losses = [ppo.update(_labelled_storage(0))["reference_loss"] for _ in range(20)]
    assert losses[-1] < 0.2 * losses[0]  # the weighted rows' mean went to the labels
    # what the unweighted rows' labels say changes nothing
    same, other = _labelled_storage(0), _labelled_storage(0)
    other.labels[:, 1::2] = -5.0
    first, second = policy(), policy()
    torch.manual_seed(9)
    PPO(first, cfg).update(same)
    torch.manual_seed(9)
    PPO(second, cfg).update(other)
    assert all(torch.equal(a, b) for a, b in zip(first.parameters(), second.parameters(), strict=True))
    # without the term PPO's update takes another step; and the term needs the labels kept
    same = _labelled_storage(0)
    torch.manual_seed(9)
    PPO(plain, PPOConfig(entropy_coef=0.0, rollout_steps=16, sequence_length=16, minibatches=1)).update(same)
    assert not all(torch.equal(a, b) for a, b in zip(first.parameters(), plain.parameters(), strict=True))
    unlabelled = RolloutStorage(16, 8, 5, 3, 0)
    unlabelled.compute_returns(torch.zeros(8), 0.95, 0.95)
    with pytest.raises(ValueError, match="needs a storage that keeps the reference's actions"):
        PPO(policy(), cfg).update(unlabelled)


def test_a_run_keeps_the_reference_term_after_cloning(tmp_path):
    cfg = _cloning_cfg(4, 2)
    cfg.ppo.reference_coef = 1.0
    Trainer(cfg, tmp_path / "run", log_tensorboard=False).train(progress=False)
    lines = _metrics(tmp_path / "run")
    assert [("loss/cloning_loss" in x, "loss/reference_loss" in x) for x in lines] == [(True, False)] * 2 + [
        (False, True)] * 2
    result = CliRunner().invoke(app, ["train", "--preset", "smoke", "--out", str(tmp_path / "bad"),
                                      "--reference-coef", "-1"])
    assert result.exit_code == 2 and "--reference-coef must be >= 0, got -1" in result.output


def test_cloning_fits_at_the_configured_rate_where_an_adaptive_ppo_would_start_at_its_lower_bound(tmp_path):
    cfg = _cloning_cfg(3, 2)
    cfg.ppo.desired_kl = 0.01
    assert PPO(ActorCritic(cfg.policy, 4, 2), cfg.ppo).optimizer.param_groups[0]["lr"] == 1e-6
    trainer = Trainer(cfg, tmp_path / "run", log_tensorboard=False)
    assert trainer.ppo.optimizer.param_groups[0]["lr"] == cfg.ppo.learning_rate == 3e-4
