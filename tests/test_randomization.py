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
from metaloco.sim import terrain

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
