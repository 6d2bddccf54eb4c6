"""Domain randomization of a robot's MuJoCo model (per slot) — see RandomizationConfig for the ranges."""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from metaloco.envs.config import RandomizationConfig
from metaloco.terrain.randomized import random_heights


def randomize_model(base: mujoco.MjModel, cfg: RandomizationConfig, rng: np.random.Generator) -> mujoco.MjModel:
    """A copy of ``base`` with the per-slot families of ``cfg`` that act redrawn (friction, gravity, joint
    dynamics, masses and, when ``base`` has a height-field floor, the terrain); the others as in ``base``."""
    m = copy.copy(base)
    if cfg.acts("friction"):
        m.geom_friction[:, 0] = rng.uniform(*cfg.friction)
    if cfg.acts("gravity"):
        tilt_dir = rng.uniform(0, 2 * np.pi)
        tilt = rng.uniform(0, cfg.gravity_tilt)
        g = 9.81 * rng.uniform(*cfg.gravity_scale)
        m.opt.gravity[:] = g * np.array([np.sin(tilt) * np.cos(tilt_dir), np.sin(tilt) * np.sin(tilt_dir),
                                         -np.cos(tilt)])
    if cfg.acts("joint_dynamics"):
        legs = slice(6, m.nv)  # the free joint's 6 dofs come first
        # Added damping scales with the robot's own (the gains rule), so small and large robots get alike.
        damping_unit = np.maximum(base.dof_damping[legs], 1e-3) / max(base.dof_damping[legs].max(), 1e-3)
        m.dof_damping[legs] = base.dof_damping[legs] + damping_unit * rng.uniform(*cfg.joint_damping_add,
                                                                                  size=m.nv - 6)
        m.dof_armature[legs] = base.dof_armature[legs] + rng.uniform(*cfg.joint_armature_add, size=m.nv - 6)
        m.dof_frictionloss[legs] = rng.uniform(*cfg.joint_frictionloss, size=m.nv - 6)
        strength = rng.uniform(*cfg.motor_strength, size=m.nu)
        m.actuator_gainprm[:, 0] = base.actuator_gainprm[:, 0] * strength
        m.actuator_biasprm[:, 1:3] = base.actuator_biasprm[:, 1:3] * strength[:, None]
        m.actuator_forcerange[:] = base.actuator_forcerange * strength[:, None]
    if cfg.acts("masses"):
        mass_scale = rng.uniform(*cfg.link_mass_scale, size=m.nbody)
        mass_scale[0] = 1.0
        m.body_mass[:] = base.body_mass * mass_scale
        m.body_inertia[:] = base.body_inertia * mass_scale[:, None]
        base_id = mujoco.mj_name2id(base, mujoco.mjtObj.mjOBJ_BODY, "base")
        m.body_ipos[base_id] = base.body_ipos[base_id] + rng.uniform(-cfg.base_com_shift, cfg.base_com_shift, size=3)
        # Derived constants (subtree masses, inverse weights) follow the new masses, as MuJoCo requires.
        mujoco.mj_setConst(m, mujoco.MjData(m))
    if cfg.acts("terrain") and m.nhfield:
        m.hfield_data[:] = random_heights(rng).ravel()
    return m
