"""The test corpus (tests/assets/corpus): robots written in the styles of public descriptions import, stand and
walk under the shipped policy, or are refused for the reason they do not fit."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from metaloco import LEGS, MetalocoError
from metaloco.envs.falls import cause_name, contacts_above_feet, fall_code
from metaloco.evaluation.protocols import FALL_NAMES, Job, run_episodes
from metaloco.learning.checkpoint import default_policy_path, load_checkpoint, policy_from_checkpoint
from metaloco.robots.importer import import_robot
from metaloco.sim.view import scene_option

CORPUS = "tests/assets/corpus"
# Robot file -> the import options it needs (and why): the knees-back robots.
WALKERS = {
    "tq_go_style.xml": {},
    "tq_spot_style.xml": {},
    "tq_barkour_style.xml": {},
    "tq_heavy.xml": {},
    "tq_unitree_style.urdf": {},
    "tq_fixed_base.urdf": {},
    "tq_bad_inertia.urdf": {"balance_inertia": True},  # thigh inertias break MuJoCo's triangle rule
    "tq_mesh_collision.urdf": {"primitives_only": True},  # collision meshes not shipped
}
# Knees facing each other (ANYmal's layout): they import, stand and walk as the others do.
FACING = {"tq_knees_inward.xml": {}, "tq_anymal_style.xml": {}, "tq_anymal_b_style.urdf": {}}


@pytest.fixture(scope="module")
def imported():
    return {name: import_robot(f"{CORPUS}/{name}", **options) for name, options in {**WALKERS, **FACING}.items()}


def test_masses_span_the_target_range(imported):
    masses = {name: r.spec.total_mass for name, r in imported.items()}
    assert all(12 <= m <= 85 for m in masses.values()), masses
    assert min(masses.values()) < 16 and max(masses.values()) > 75


@pytest.mark.parametrize("name", list(WALKERS) + list(FACING))
def test_stands_on_its_feet(imported, name):
    """From the home keyframe, 1 s of holding the stance: no fall by the fall rule, all four feet down."""
    result = imported[name]
    model, robot = result.model, result.spec
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    data.ctrl[:] = robot.stance_pose
    for _ in range(200):
        mujoco.mj_step(model, data)
        base, legs = contacts_above_feet(data.sensordata)
        code = int(fall_code(base, legs, data.qpos[3:7], np.float64(data.qpos[2]), robot.nominal_height))
        assert code == 0, f"{name} fell standing: {cause_name(code)}"
    feet = [data.sensordata[model.sensor(f"{leg}_foot_contact").adr[0]] for leg in LEGS]
    assert feet == [1, 1, 1, 1]
    assert 0.8 * result.mapping["stance_height"] < data.qpos[2] < 1.05 * result.mapping["stance_height"]


@pytest.fixture(scope="module")
def shipped():
    return policy_from_checkpoint(load_checkpoint(default_policy_path()))


# one knees-back MJCF and URDF, one ANYmal-style model in the default run; all with -m slow
FAST = ("tq_go_style.xml", "tq_unitree_style.urdf", "tq_anymal_style.xml")
def _walk_cases():
    for name in {**WALKERS, **FACING}:
        for v in (0.3, -0.3):
            marks = [] if name in FAST else [pytest.mark.slow]
            yield pytest.param(name, v, marks=marks, id=f"{name}{v:+.1f}")


@pytest.mark.parametrize("name, v", list(_walk_cases()))
def test_walks_8_s_under_the_shipped_policy(imported, shipped, name, v):
    """The product's promise, on robots nobody trained on: 8 s at +-0.3 m/s, no fall by the fall rule.
    One robot per batch: the CPU backend steps a batch's models with data shaped for its first model."""
    policy, cfg = shipped
    res = run_episodes(policy, cfg.env, [imported[name].spec], [imported[name].model], [Job(0, v)],
                       steps=round(8.0 / cfg.env.policy_dt))
    assert res.fall_code[0] == 0, FALL_NAMES[res.fall_code[0] - 1]
    # one 8 s episode: a looser bound than the 0.05 m/s that eval's 2,000-episode mean meets on every robot
    assert res.vx_error_sum[0] / res.alive_steps[0] < 0.08


def test_refusals_name_the_reason():
    with pytest.raises(MetalocoError, match="A \\+ B >= C.*--balance-inertia"):
        import_robot(f"{CORPUS}/tq_bad_inertia.urdf")
    with pytest.raises(MetalocoError, match="trunk_collision.stl.*--primitives-only"):
        import_robot(f"{CORPUS}/tq_mesh_collision.urdf")


def test_mjcf_styles_map_back(imported):
    # Light and camera aimed at the source's trunk/torso follow it to its canonical name.
    go = ET.fromstring(imported["tq_go_style.xml"].xml)
    assert go.find("worldbody/light").get("target") == "base"
    barkour = ET.fromstring(imported["tq_barkour_style.xml"].xml)
    assert next(c for c in barkour.iter("camera") if c.get("name") == "follow").get("target") == "base"
    # Hinges about their bodies' z axes, knees over positive angles: both flipped onto the canonical axes.
    assert imported["tq_barkour_style.xml"].mapping["legs"]["FL"]["signs"] == [1, -1, -1]
    # Geared motors in shuffled order: the canonical actuators come out FR, FL, RR, RL with the gear's torque.
    heavy = imported["tq_heavy.xml"]
    assert [heavy.model.actuator(a).name for a in range(3)] == ["FR_hip", "FR_thigh", "FR_calf"]
    assert heavy.spec.torque_limit == pytest.approx((200, 200, 320))
    assert heavy.mapping["legs"]["RL"]["zero_offsets"] == pytest.approx([0, 0, np.radians(40)], abs=1e-6)
    # Its tendon, equality, contact pair and excludes name the source's bodies and geoms: dropped.
    assert heavy.model.ntendon == heavy.model.neq == heavy.model.npair == heavy.model.nexclude == 0
    # Source actuator defaults (ctrlrange, gear) do not reach the PD actuators.
    assert not heavy.model.actuator_ctrllimited.any() and (heavy.model.actuator_gear[:, 0] == 1).all()
    # Collision only through meshes, and they are shipped: kept.
    assert imported["tq_spot_style.xml"].model.nmesh == 3


def test_urdf_styles_map_back(imported):
    # A massless root link holding the trunk: the free joint's body carries the trunk's mass.
    unitree = imported["tq_unitree_style.urdf"]
    model = unitree.model
    assert unitree.mapping["free_joint_added"] and model.body("base").mass[0] == pytest.approx(6.0)
    assert [unitree.mapping["legs"][leg]["foot"] for leg in LEGS] == [f"{leg}_foot" for leg in LEGS]
    # Joints damped below the gains rule (0.01 N m s/rad in the file) get the rule's damping.
    assert model.dof_damping[6:].min() > 0.9
    # A base welded to "world": freed.
    assert imported["tq_fixed_base.urdf"].mapping["free_joint_added"]
    # Feet as spheres on the shank link, no foot link.
    assert imported["tq_bad_inertia.urdf"].spec.foot_radius == pytest.approx(0.03)
    # Mesh-only feet dropped: foot spheres added on the foot links.
    mesh = imported["tq_mesh_collision.urdf"]
    assert mesh.model.nmesh == 0 and mesh.model.geom("FR_foot").type == mujoco.mjtGeom.mjGEOM_SPHERE


def _robot_geoms_drawn(model: mujoco.MjModel, option: mujoco.MjvOption) -> int:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    scene = mujoco.MjvScene(model, maxgeom=2000)
    mujoco.mjv_updateScene(model, data, option, None, mujoco.MjvCamera(), mujoco.mjtCatBit.mjCAT_ALL, scene)
    return sum(g.objtype == mujoco.mjtObj.mjOBJ_GEOM and model.geom_bodyid[g.objid] > 0
               for g in scene.geoms[:scene.ngeom])


def test_collision_shapes_are_drawn_when_nothing_else_is(imported):
    # Only collision shapes (group 3) left: MuJoCo's defaults draw none of the robot, render and play draw them.
    go = imported["tq_go_style.xml"].model
    assert _robot_geoms_drawn(go, mujoco.MjvOption()) == 0
    assert _robot_geoms_drawn(go, scene_option(go)) == int((go.geom_bodyid > 0).sum())
    # A robot with visible geoms is drawn as MuJoCo draws it.
    heavy = imported["tq_heavy.xml"].model
    assert list(scene_option(heavy).geomgroup) == list(mujoco.MjvOption().geomgroup)
