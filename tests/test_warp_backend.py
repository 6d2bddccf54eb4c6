"""The MuJoCo Warp backend against the CPU one on Warp's CPU device: same robots, start states and controls."""

import copy
import sys

import numpy as np
import pytest
import torch

from metaloco import MetalocoError
from metaloco.envs import EnvConfig, LocomotionEnv
from metaloco.envs.config import RandomizationConfig
from metaloco.envs.randomization import randomize_model
from metaloco.robots.generator import generate_robots
from metaloco.robots.mjcf import SENSOR_LAYOUT, build_model
from metaloco.sim.backend import MujocoCpuBackend, make_backend

STANCE_TOLERANCE = 1e-4  # m or rad, qpos over 1 s of stance (issue #15)
TROT_TOLERANCE = 1e-3  # qpos of the same policy's trajectories over 1 s of trot
TERRAIN_TOLERANCE = 5e-3  # the engines' height-field contact sets differ (docs/benchmarks.md)
_CONTACTS = slice(SENSOR_LAYOUT["foot_contact"][0], SENSOR_LAYOUT["leg_contact"][1])


@pytest.fixture(scope="module")
def warp_backend():
    pytest.importorskip("mujoco_warp")
    from metaloco.sim import warp_backend

    return warp_backend


@pytest.fixture(scope="module")
def robots():
    return generate_robots(["go1", "aliengo"], 8, 1)


def _settled(models, x0: float = 0.0, drop: float = 0.0):
    """(qpos, qvel, control): every robot after 0.375 s holding its stance on the CPU backend, from its home
    keyframe moved ``x0`` forward and ``drop`` up; control (B, 4, nu) holds the stance."""
    n = len(models)
    qpos = np.stack([m.key_qpos[0] for m in models])
    qpos[:, 0] += x0
    qpos[:, 2] += drop
    control = np.repeat(np.stack([m.key_ctrl[0] for m in models])[:, None], 4, axis=1)
    cpu = MujocoCpuBackend(models, 1)
    cpu.set_state(np.arange(n), qpos, np.zeros((n, models[0].nv)))
    for _ in range(75):
        cpu.step(control)
    state = cpu.qpos.copy(), cpu.qvel.copy(), control
    cpu.close()
    return state


def _max_errors(warp, cpu, control, steps: int) -> tuple[float, float]:
    """Largest qpos error and contact-count error over ``steps`` policy steps of both backends."""
    q_err = c_err = 0.0
    for _ in range(steps):
        w, c = warp.step(control), cpu.step(control)
        q_err = max(q_err, float(np.abs(w.qpos.numpy() - c.qpos).max()))
        c_err = max(c_err, float(np.abs(w.sensordata.numpy()[..., _CONTACTS] - c.sensordata[..., _CONTACTS]).max()))
    return q_err, c_err


# ---- without MuJoCo Warp ---------------------------------------------------------------------------------
def test_asking_for_warp_without_it_is_a_clear_error(monkeypatch, robots):
    monkeypatch.setitem(sys.modules, "mujoco_warp", None)  # import mujoco_warp now raises ImportError
    monkeypatch.delitem(sys.modules, "metaloco.sim.warp_backend", raising=False)
    with pytest.raises(MetalocoError, match=r"metaloco\[warp\]"):
        make_backend("warp", [build_model(robots[0])])


def test_unknown_backend_is_refused(robots):
    with pytest.raises(MetalocoError, match="known: cpu, warp"):
        make_backend("gpu", [build_model(robots[0])])


# ---- what one Warp model can hold -------------------------------------------------------------------------
def test_robots_of_another_topology_are_refused(warp_backend, robots):
    flat, rough = build_model(robots[0]), build_model(robots[1], terrain_height=0.04)
    with pytest.raises(MetalocoError, match="different topology"):
        warp_backend.MujocoWarpBackend([flat, rough])


def test_a_shared_field_that_differs_is_named(warp_backend, robots):
    base = build_model(robots[0])
    other = copy.copy(base)
    other.geom_solref[:, 0] = 0.05
    with pytest.raises(MetalocoError, match="geom_solref"):
        warp_backend.MujocoWarpBackend([base, other])


def test_randomization_changes_only_per_world_fields(warp_backend, robots):
    """Everything domain randomization redraws per slot reaches the physics: no field it changes is one the
    backend shares among worlds (gravity and the terrain are per world too)."""
    base = build_model(robots[0], terrain_height=0.04)
    drawn = randomize_model(base, RandomizationConfig(enabled=True), np.random.default_rng(0))
    changed = {name for name in dir(base) if isinstance(getattr(base, name), np.ndarray)
               and not np.array_equal(getattr(base, name), getattr(drawn, name))}
    assert {"geom_friction", "dof_frictionloss", "body_mass", "actuator_gainprm", "hfield_data"} <= changed
    assert not changed & set(warp_backend.shared_fields())
    assert changed & set(warp_backend.PER_WORLD_FIELDS)
    assert not np.array_equal(base.opt.gravity, drawn.opt.gravity)


def test_per_world_fields_are_written_as_put_model_lays_them_out(warp_backend, robots):
    import mujoco_warp
    import warp

    models = [build_model(r) for r in robots[:2]]
    backend = warp_backend.MujocoWarpBackend(models[::-1])
    backend.set_models([0, 1], models)  # rewrite both worlds
    for i, m in enumerate(models):
        reference = mujoco_warp.put_model(warp_backend._warp_ready(m))
        for name in warp_backend.PER_WORLD_FIELDS:
            expected = warp.to_torch(getattr(reference, name))[0]
            torch.testing.assert_close(warp.to_torch(getattr(backend.model_w, name))[i], expected, msg=name)


def test_buffers_are_sized_from_the_robot(warp_backend, robots):
    backend = warp_backend.MujocoWarpBackend([build_model(robots[0])])
    # floor against 4 foot spheres (1 contact each), the trunk box (8), 4 hip cylinders (4) and 8 leg boxes (8)
    assert backend.nconmax == 4 * 1 + 8 + 4 * 4 + 8 * 8
    # 4 pyramid rows per contact (condim 3), 12 joint limits, friction loss on 18 dofs
    assert backend.njmax == backend.nconmax * 4 + 12 + 18


# ---- parity (kernels compile on first use: about 40 s) -----------------------------------------------------
@pytest.mark.slow
def test_stance_matches_cpu_mujoco(warp_backend, robots):
    models = [build_model(r) for r in robots]
    qpos, qvel, control = _settled(models)
    warp, cpu = warp_backend.MujocoWarpBackend(models), MujocoCpuBackend(models, 1)
    for b in (warp, cpu):
        b.set_state(np.arange(len(models)), qpos, qvel)
    q_err, c_err = _max_errors(warp, cpu, control, 50)  # 1 s
    assert q_err < STANCE_TOLERANCE
    assert c_err == 0  # the foot-region, leg and robot contact counts of the fall rule, every physics step
    cpu.close()


@pytest.mark.slow
def test_randomized_slots_and_a_robot_switch_match_cpu_mujoco(warp_backend, robots):
    rng = np.random.default_rng(3)
    models = [randomize_model(build_model(r), RandomizationConfig(enabled=True), rng) for r in robots]
    warp, cpu = warp_backend.MujocoWarpBackend(models), MujocoCpuBackend(models, 1)
    ids = np.arange(len(models))
    for step in range(2):  # then every slot takes its neighbour's robot, as at a meta-episode switch
        current = models[step:] + models[:step]
        qpos, qvel, control = _settled(current)
        for b in (warp, cpu):
            b.set_models(ids, current)
            b.set_state(ids, qpos, qvel)
        q_err, c_err = _max_errors(warp, cpu, control, 25)
        assert q_err < STANCE_TOLERANCE
        assert c_err == 0
    cpu.close()


@pytest.mark.slow
def test_each_world_stands_on_its_own_terrain(warp_backend, robots):
    rng = np.random.default_rng(4)
    terrain_only = RandomizationConfig(enabled=True, families=("terrain",))
    models = [randomize_model(build_model(r, terrain_height=0.04), terrain_only, rng) for r in robots[:4]]
    qpos, qvel, control = _settled(models, x0=2.0, drop=0.03)  # 2 m out, among the bumps
    warp, cpu = warp_backend.MujocoWarpBackend(models), MujocoCpuBackend(models, 1)
    for b in (warp, cpu):
        b.set_state(np.arange(4), qpos, qvel)
    q_err, _ = _max_errors(warp, cpu, control, 25)
    assert q_err < TERRAIN_TOLERANCE
    # and the check can tell: the same robots all on the first slot's terrain stand measurably otherwise
    shared = [copy.copy(m) for m in models]
    for m in shared:
        m.hfield_data[:] = models[0].hfield_data
    one_terrain = warp_backend.MujocoWarpBackend(shared)
    for b in (one_terrain, cpu):
        b.set_state(np.arange(4), qpos, qvel)
    assert _max_errors(one_terrain, cpu, control, 25)[0] > 2 * TERRAIN_TOLERANCE
    cpu.close()


@pytest.mark.slow
def test_trot_of_the_shipped_policy_matches_cpu_mujoco(warp_backend):
    from metaloco.learning.checkpoint import default_policy_path, load_checkpoint, policy_from_checkpoint

    policy, _ = policy_from_checkpoint(load_checkpoint(default_policy_path()))
    robots = generate_robots(["go1", "aliengo"], 8, 1)  # the training set
    trajectories = []
    for backend in ("cpu", "warp"):
        env = LocomotionEnv(robots, EnvConfig(num_envs=8, threads=1), backend=backend, robot_assignment=list(range(8)))
        env.set_commands(torch.full((8,), 0.5), torch.zeros(8))
        env.reset()
        # The reference puts stance feet exactly on the floor, where float32 and float64 kinematics may
        # disagree on a first contact (docs/benchmarks.md); 1 mm up, every foot starts clear of that edge.
        env.qpos[:, 2] += 1e-3
        env.backend.set_state(torch.arange(8), env.qpos, env.qvel)
        obs, state = env.observe(), torch.zeros(8, policy.actor_state_size)
        qpos = []
        for _ in range(50):  # 1 s
            with torch.no_grad():
                action, state = policy.actor_step(obs, state)
            obs, _, done, _ = env.step(action)
            assert not done.any()
            qpos.append(env.qpos.clone())
        env.close()
        trajectories.append(torch.stack(qpos))
    cpu, warp = trajectories
    assert (cpu[-1, :, 0] > 0.3).all()  # they trot forward
    assert float((cpu - warp).abs().max()) < TROT_TOLERANCE


@pytest.mark.slow
def test_a_contact_buffer_overflow_is_a_clear_error(warp_backend, robots):
    models = [build_model(r) for r in robots[:2]]
    qpos, qvel, control = _settled(models)
    backend = warp_backend.MujocoWarpBackend(models, njmax=8)  # a stance needs 4 feet x 4 rows
    backend.set_state(np.arange(2), qpos, qvel)
    with pytest.raises(MetalocoError, match="constraint rows"):
        backend.step(control)


def test_cpu_backend_takes_tensors_and_arrays_alike(robots):
    model = build_model(robots[0])
    outputs = []
    for as_tensor in (False, True):
        backend = MujocoCpuBackend([model, model], 1)
        qpos, qvel = np.tile(model.key_qpos[0], (2, 1)), np.zeros((2, model.nv))
        control = np.repeat(np.tile(model.key_ctrl[0], (2, 1))[:, None], 4, axis=1)
        args = (np.arange(2), qpos, qvel, control)
        ids, qpos, qvel, control = (torch.as_tensor(a) for a in args) if as_tensor else args
        backend.set_state(ids, qpos, qvel)
        outputs.append(backend.step(control).qpos)
        backend.close()
    np.testing.assert_array_equal(*outputs)


# ---- the command line and training -------------------------------------------------------------------------
def test_cli_refuses_an_unknown_backend_or_device():
    from typer.testing import CliRunner

    from metaloco.cli import app

    out = CliRunner().invoke(app, ["bench", "env", "--backend", "gpu"])
    assert out.exit_code == 2 and "--backend must be one of cpu, warp" in out.output
    out = CliRunner().invoke(app, ["bench", "env", "--device", "tpu"])
    assert out.exit_code == 2 and "not a device" in out.output


def test_bench_train_keeps_the_preset_minibatch_size_at_other_env_counts():
    from metaloco.benchmarks import bench_train

    result = bench_train("smoke", iterations=1, envs=16)
    # smoke: 64 envs x 32 steps = 128 sequences of 16 in 4 minibatches of 32; 16 envs give 32 sequences
    assert result["envs"] == 16 and result["minibatches"] == 1 and result["samples"] == 16 * 32


@pytest.mark.slow
def test_cli_bench_env_on_warp_reports_its_error_vs_cpu(warp_backend):
    import json

    from typer.testing import CliRunner

    from metaloco.cli import app

    out = CliRunner().invoke(app, ["bench", "env", "--backend", "warp", "--robots", "2", "--envs", "4", "--steps",
                                   "5", "--threads", "1", "--json"])
    assert out.exit_code == 0, out.output
    result = json.loads(out.output[out.output.index("{"):])
    assert result["backend"] == "warp" and result["env_steps_per_s"] > 0
    assert result["median_state_error_vs_cpu"] < 1e-3
    assert result["max_qpos_error_vs_cpu"] <= result["max_state_error_vs_cpu"]


@pytest.mark.slow
def test_training_runs_on_the_warp_backend(warp_backend, tmp_path):
    from metaloco.config import preset
    from metaloco.learning.checkpoint import load_checkpoint
    from metaloco.learning.runner import Trainer

    cfg = preset("smoke")
    cfg.num_robots, cfg.env.num_envs, cfg.total_samples = 2, 8, 2 * 8 * 32
    trainer = Trainer(cfg, tmp_path / "run", log_tensorboard=False, backend="warp")
    assert isinstance(trainer.env.backend, warp_backend.MujocoWarpBackend)
    record = trainer.train(progress=False)
    assert record["iteration"] == 2 and record["divergences"] == 0
    assert load_checkpoint(trainer.checkpoint_path)["progress"]["samples"] == 2 * 8 * 32


@pytest.mark.slow
def test_evaluation_runs_on_the_warp_backend_like_on_the_cpu_one(warp_backend, robots):
    """The walk test's episodes and the mass curriculum's trunk changes, through either backend."""
    from metaloco.evaluation.protocols import MASS_STEPS, Job, run_episodes
    from metaloco.learning.checkpoint import default_policy_path, load_checkpoint, policy_from_checkpoint

    policy, cfg = policy_from_checkpoint(load_checkpoint(default_policy_path()))
    subset = robots[:2]
    models = [build_model(r) for r in subset]
    jobs = [Job(0, 0.3, 1.2), Job(1, -0.3, 0.8)]
    cpu = run_episodes(policy, cfg.env, subset, models, jobs, MASS_STEPS // 2)
    warp = run_episodes(policy, cfg.env, subset, models, jobs, MASS_STEPS // 2, backend="warp")
    np.testing.assert_array_equal(cpu.fell, warp.fell)
    np.testing.assert_allclose(warp.returns, cpu.returns, rtol=0.02)
    np.testing.assert_allclose(warp.vx_error_sum / warp.alive_steps, cpu.vx_error_sum / cpu.alive_steps, atol=0.01)
