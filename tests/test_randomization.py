"""Domain randomization: drawn model parameters stay in their ranges and the terrain is a real floor."""

import mujoco
import numpy as np
import pytest
import torch

from metaloco.envs import EnvConfig, LocomotionEnv
from metaloco.envs.config import RandomizationConfig
from metaloco.envs.randomization import randomize_model
from metaloco.motion.reference import reference_joint_angles
from metaloco.robots.mjcf import build_model
from metaloco.terrain import randomized as terrain

DR = RandomizationConfig(enabled=True)


def test_drawn_parameters_stay_in_range_and_leave_the_base_model_alone(train_robots):
    base = build_model(train_robots[0])
    nominal_mass = base.body_mass.copy()
    rng = np.random.default_rng(0)
    for _ in range(20):
        m = randomize_model(base, DR, rng)
        assert DR.friction[0] <= m.geom_friction[0, 0] <= DR.friction[1]
        g = np.linalg.norm(m.opt.gravity)
        assert 9.81 * DR.gravity_scale[0] - 1e-9 <= g <= 9.81 * DR.gravity_scale[1] + 1e-9
        assert np.arccos(-m.opt.gravity[2] / g) <= DR.gravity_tilt + 1e-9
        ratio = m.body_mass[1:] / base.body_mass[1:]
        assert ratio.min() >= DR.link_mass_scale[0] - 1e-9 and ratio.max() <= DR.link_mass_scale[1] + 1e-9
        strength = m.actuator_gainprm[:, 0] / base.actuator_gainprm[:, 0]
        np.testing.assert_allclose(m.actuator_biasprm[:, 1] / base.actuator_biasprm[:, 1], strength)
        assert (m.dof_frictionloss[6:] <= DR.joint_frictionloss[1]).all()
    np.testing.assert_array_equal(base.body_mass, nominal_mass)


def test_terrain_heights_are_bounded_flat_at_the_start_and_reproducible():
    xy = terrain.grid_coordinates()
    radius = np.hypot(*np.meshgrid(xy, xy))
    heights = terrain.random_heights(np.random.default_rng(3))
    assert heights.shape == (terrain.CELLS, terrain.CELLS)
    assert heights.min() >= 0.0 and heights.max() <= 1.0
    np.testing.assert_array_equal(heights[radius <= terrain.FLAT_RADIUS], 0.5)
    assert heights[radius > terrain.FLAT_RADIUS + terrain.RAMP].std() > 0.1
    np.testing.assert_array_equal(heights, terrain.random_heights(np.random.default_rng(3)))
    assert not np.array_equal(heights, terrain.random_heights(np.random.default_rng(4)))


def test_a_robot_standing_on_a_plateau_stands_higher_by_its_elevation(train_robots):
    """Rows of the stored field are y and columns x: a plateau at x in [2, 3], y in [-1, 0] of stored height 1
    on a 0.06 m field rises 0.03 m above the flat floor (stored 0.5)."""
    robot = train_robots[0]
    model = build_model(robot, terrain_height=0.06)
    xy = terrain.grid_coordinates()
    heights = np.full((terrain.CELLS, terrain.CELLS), 0.5)
    heights[np.ix_((xy >= -1) & (xy <= 0), (xy >= 2) & (xy <= 3))] = 1.0
    model.hfield_data[:] = heights.ravel()

    def settled_height(x: float, y: float) -> float:
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        data.qpos[:3] = x, y, data.qpos[2] + 0.04
        mujoco.mj_step(model, data, nstep=400)
        return float(data.qpos[2])

    flat = settled_height(0.0, 0.0)
    assert settled_height(2.5, -0.5) - flat == pytest.approx(0.03, abs=0.003)
    assert settled_height(-2.5, 0.5) == pytest.approx(flat, abs=0.003)  # the mirrored spot is flat


def test_randomized_env_with_terrain_stands_and_draws_a_field_per_slot(train_robots):
    env = LocomotionEnv(train_robots, EnvConfig(num_envs=8, threads=1, randomization=DR, seed=5))
    env.set_commands(torch.zeros(8), torch.zeros(8))
    obs = env.reset()
    fields = np.stack([env.backend.model(i).hfield_data for i in range(8)])
    assert all(not np.array_equal(fields[0], f) for f in fields[1:])
    for _ in range(25):
        tau = (env.step_count.float() + 1) * env.cfg.policy_dt
        q = reference_joint_angles(env.params, env.reference(env.params, env.cmd, tau))
        obs, reward, _, info = env.step((q - env.action_offset) / env.cfg.action_scale)
        assert not info["fell"].any()
        assert torch.isfinite(obs).all() and torch.isfinite(reward).all()
    env.close()


def test_terrain_needs_models_with_a_height_field(train_robots):
    flat = [build_model(r) for r in train_robots]
    with pytest.raises(ValueError, match="height-field"):
        LocomotionEnv(train_robots, EnvConfig(num_envs=4, threads=1, randomization=DR), models=flat)


# ---- every family acts where it should and nowhere else ---------------------------------------------------------
FAMILY_FIELDS = {
    "friction": {"geom_friction"},
    "gravity": {"opt.gravity"},
    "joint_dynamics": {"dof_damping", "dof_armature", "dof_frictionloss", "actuator_gainprm", "actuator_biasprm",
                       "actuator_forcerange"},
    "masses": {"body_mass", "body_inertia", "body_ipos"},
    "terrain": {"hfield_data"},
}
WATCHED = ("geom_friction", "opt.gravity", "dof_damping", "dof_armature", "dof_frictionloss", "actuator_gainprm",
           "actuator_biasprm", "actuator_forcerange", "body_mass", "body_inertia", "body_ipos", "hfield_data",
           "geom_size", "body_pos", "jnt_range")


def _field(model, name):
    obj, _, attr = name.rpartition(".")
    return getattr(getattr(model, obj) if obj else model, attr)


@pytest.mark.parametrize("family", sorted(FAMILY_FIELDS))
def test_each_model_family_changes_its_own_fields_in_every_slot_and_nothing_else(train_robots, family):
    cfg = RandomizationConfig(enabled=True, families=(family,))
    env = LocomotionEnv(train_robots, EnvConfig(num_envs=4, threads=1, randomization=cfg, seed=2))
    env.reset()
    for slot in range(4):
        base = env.base_models[int(env.env_robot[slot])]
        model = env.backend.model(slot)
        changed = {name for name in WATCHED if not np.array_equal(_field(base, name), _field(model, name))}
        assert changed == FAMILY_FIELDS[family], (slot, changed)
    env.close()


def test_mass_randomization_keeps_derived_constants_consistent(train_robots):
    base = build_model(train_robots[0])
    m = randomize_model(base, RandomizationConfig(enabled=True, families=("masses",)), np.random.default_rng(1))
    assert m.body_subtreemass[0] == pytest.approx(m.body_mass.sum())
    assert m.body_subtreemass[0] != pytest.approx(base.body_subtreemass[0])


class RecordingBackend:
    """Wraps a backend and records what the env sends it (torch tensors), as float64 numpy arrays."""

    def __init__(self, backend):
        self.inner, self.controls, self.states = backend, [], []

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def step(self, control):
        self.controls.append(control.double().numpy())
        return self.inner.step(control)

    def set_state(self, ids, qpos, qvel):
        self.states.append((ids.clone().numpy(), qvel.double().numpy()))
        self.inner.set_state(ids, qpos, qvel)


def _recording_env(robots, families, n=8, seed=4, **ranges):
    cfg = EnvConfig(num_envs=n, threads=1, seed=seed,
                    randomization=RandomizationConfig(enabled=True, families=families, **ranges))
    env = LocomotionEnv(robots, cfg)
    env.backend = RecordingBackend(env.backend)
    return env


def _reference_action(env):
    tau = (env.step_count.float() + 1) * env.cfg.policy_dt
    q = reference_joint_angles(env.params, env.reference(env.params, env.cmd, tau))
    return (q - env.action_offset) / env.cfg.action_scale


def test_pushes_change_the_base_velocity_at_the_drawn_times_inside_every_long_episode(train_robots):
    env = _recording_env(train_robots, ("pushes",), push_interval_s=(1.0, 2.5), push_velocity=(0.4, 0.4))
    env.reset()
    env.backend.states.clear()  # the resets' initial states
    pushes_in_episode = torch.zeros(env.num_envs, dtype=torch.long)
    full_episodes, pushed_inside = 0, 0
    for _ in range(3 * env.cfg.episode_length):
        before = env.qvel.clone()
        timer = env.push_timer.clone()
        step_count = env.step_count.clone()
        n_states = len(env.backend.states)
        _, _, done, info = env.step(_reference_action(env))
        due = (timer == 1).nonzero().squeeze(-1)  # the clock runs out on this step
        push_calls = env.backend.states[n_states:n_states + (1 if len(due) else 0)]
        if len(due):
            ids, qvel = push_calls[0]
            np.testing.assert_array_equal(ids, due.numpy())
            delta = qvel - before[due].double().numpy()
            np.testing.assert_allclose(np.hypot(delta[:, 0], delta[:, 1]), 0.4, atol=1e-6)
            np.testing.assert_allclose(delta[:, 2:], 0.0, atol=1e-6)  # horizontal only
            pushed_inside += int((step_count[due] > 0).sum())
            pushes_in_episode[due] += 1
        ended = done.nonzero().squeeze(-1)
        full = ended[info["timeout"][ended]]
        full_episodes += len(full)
        assert (pushes_in_episode[full] >= 1).all(), "every 2.56 s episode sees a push"
        pushes_in_episode[ended] = 0
    assert full_episodes >= env.num_envs and pushed_inside > 0
    env.close()


def test_noise_reaches_the_observation_only(train_robots):
    clean = _recording_env(train_robots, ())
    noisy = _recording_env(train_robots, ("noise",))
    obs_c, obs_n = clean.reset(), noisy.reset()
    for _ in range(20):
        action = _reference_action(clean)
        obs_c, rew_c, _, _ = clean.step(action)
        obs_n, rew_n, _, _ = noisy.step(action)
        assert torch.equal(clean.qpos, noisy.qpos) and torch.equal(rew_c, rew_n)
        differs = (obs_c != obs_n).any(0)
        noisy_terms = noisy._obs_noise > 0
        assert torch.equal(differs, noisy_terms)  # every noisy term, and only those
    clean.close()
    noisy.close()


def test_delay_holds_the_previous_targets_for_the_drawn_physics_steps(train_robots):
    env = _recording_env(train_robots, ("delay",), actuator_delay_steps=(0, 3))
    env.reset()
    assert set(env.delay.tolist()) > {0}  # some slots are delayed
    for _ in range(5):
        previous = env.prev_targets.double().numpy().copy()
        action = _reference_action(env)
        targets = (env.action_offset + env.cfg.action_scale * action).double().numpy()
        delay = env.delay.numpy().copy()
        env.step(action)
        control = env.backend.controls[-1]
        for slot, d in enumerate(delay):
            np.testing.assert_allclose(control[slot, :d], np.broadcast_to(previous[slot], (d, 12)), atol=1e-6)
            np.testing.assert_allclose(control[slot, d:], np.broadcast_to(targets[slot], (4 - d, 12)), atol=1e-6)
    env.close()


def test_terrain_lies_under_the_feet(train_robots):
    env = LocomotionEnv(train_robots, EnvConfig(num_envs=4, threads=1, seed=1,
                                                randomization=RandomizationConfig(enabled=True, families=("terrain",))))
    env.reset()
    floor = env.backend.model(0).geom("floor")
    assert floor.type[0] == mujoco.mjtGeom.mjGEOM_HFIELD
    env.close()


def test_unknown_family_is_refused():
    with pytest.raises(ValueError, match="unknown randomization families: wind"):
        RandomizationConfig(enabled=True, families=("wind",))
