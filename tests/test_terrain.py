"""Terrain scenes: their geometry as MuJoCo sees it (ray casts), the start pose on every kind and level, the ground
height query (numpy and torch), heights measured from the ground in the environment, and bad input."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
import torch

from metaloco import MetalocoError
from metaloco.envs.falls import contacts_above_feet
from metaloco.robots.generator import generate_robots
from metaloco.robots.mjcf import ARENA_BYTES, SENSOR_LAYOUT, robot_xml
from metaloco.robots.spec import load_template
from metaloco.terrain.floor import HeightField, set_heights, with_field
from metaloco.terrain.ground import Ground
from metaloco.terrain.scenes import (
    BOX_SIZE,
    FIELD_GRID,
    STAIR_STEPS,
    START,
    TREAD,
    Terrain,
    field_terrains,
    parse_terrain,
)

GO1 = load_template("go1")


def field_model(robot, terrain: Terrain, seed: int = 0) -> mujoco.MjModel:
    model = with_field(mujoco.MjSpec.from_string(robot_xml(robot)), FIELD_GRID)
    set_heights(model, terrain.heights(robot.nominal_height, FIELD_GRID, np.random.default_rng(seed)))
    return model


def ray_height(model: mujoco.MjModel, x: float, y: float) -> float:
    """The floor's height under (x, y) as MuJoCo's collision geometry has it (a ray cast from above)."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    top = 6.0
    dist = mujoco.mj_rayHfield(model, data, floor, np.array([x, y, top]), np.array([0.0, 0.0, -1.0]))
    assert dist >= 0, "the ray missed the floor"
    return top - dist


@pytest.mark.parametrize("kind", ["stairs_up", "stairs_down"])
def test_steps_are_where_and_as_high_as_their_level_says(kind):
    terrain = Terrain(kind, 0.3)
    h = 0.3 * GO1.nominal_height
    sign = 1 if kind == "stairs_up" else -1
    model = field_model(GO1, terrain)
    assert ray_height(model, START - 0.05, 0.3) == pytest.approx(0.0, abs=1e-6)
    for k in range(STAIR_STEPS):  # the middle of every tread, then the landing
        assert ray_height(model, START + (k + 0.5) * TREAD, -0.4) == pytest.approx(sign * (k + 1) * h, abs=1e-5)
    assert ray_height(model, 6.0, 0.0) == pytest.approx(sign * STAIR_STEPS * h, abs=1e-5)
    # the first edge: within one sample of START
    assert ray_height(model, START + FIELD_GRID.cell + 1e-3, 0.0) == pytest.approx(sign * h, abs=1e-5)


@pytest.mark.parametrize("kind", ["slope_up", "slope_down"])
def test_slopes_rise_at_their_angle(kind):
    model = field_model(GO1, Terrain(kind, 15.0))
    sign = 1 if kind == "slope_up" else -1
    for d in (0.3, 1.0, 2.5, 4.0):
        assert ray_height(model, START + d, 0.1) == pytest.approx(sign * math.tan(math.radians(15)) * d, abs=1e-5)
    assert ray_height(model, 0.0, 0.0) == pytest.approx(0.0, abs=1e-6)


def test_boxes_are_raised_by_exactly_their_height_or_not_at_all():
    h = 0.2 * GO1.nominal_height
    terrain = Terrain("boxes", 0.2)
    heights = terrain.heights(GO1.nominal_height, FIELD_GRID, np.random.default_rng(3))
    assert set(np.round(np.unique(heights), 9)) == {0.0, round(h, 9)}
    model = field_model(GO1, terrain, seed=3)
    x, y = FIELD_GRID.coordinates()
    centres = [(START + (i + 0.5) * BOX_SIZE, FIELD_GRID.y0 + (j + 0.5) * BOX_SIZE) for i in range(8) for j in range(5)]
    seen = {round(ray_height(model, cx, cy), 6) for cx, cy in centres}
    assert seen == {0.0, round(h, 6)}  # both kinds of box among 40 cells at a fill of one half
    assert (heights[:, x < START] == 0).all()


def test_rough_ground_stays_within_its_level_and_starts_flat():
    h = 0.2 * GO1.nominal_height
    heights = Terrain("rough", 0.2).heights(GO1.nominal_height, FIELD_GRID, np.random.default_rng(1))
    x, _ = FIELD_GRID.coordinates()
    assert heights.min() >= 0 and heights.max() <= h + 1e-12
    assert heights.max() > 0.9 * h and (heights[:, x <= START] == 0).all()
    other = Terrain("rough", 0.2).heights(GO1.nominal_height, FIELD_GRID, np.random.default_rng(2))
    assert not np.allclose(heights, other)  # the layout follows the seed


@pytest.fixture(scope="module")
def extreme_robots():
    """The smallest and the largest robots of a generated set, and the two templates."""
    robots = generate_robots(["go1", "aliengo"], 40, 1000)
    by_height = sorted(robots, key=lambda r: r.nominal_height)
    longest = max(robots, key=lambda r: max(abs(p[0]) for p in r.hip_positions()))
    return [by_height[0], by_height[-1], longest, GO1, load_template("aliengo")]


def test_the_start_pose_touches_every_floor_with_its_feet_only(extreme_robots):
    foot_region = slice(*SENSOR_LAYOUT["foot_contact"])
    for robot in extreme_robots:
        base = with_field(mujoco.MjSpec.from_string(robot_xml(robot)), FIELD_GRID)
        for terrain in field_terrains():
            model = base
            set_heights(model, terrain.heights(robot.nominal_height, FIELD_GRID, np.random.default_rng(0)))
            data = mujoco.MjData(model)
            mujoco.mj_resetDataKeyframe(model, data, 0)
            for _ in range(20):  # 0.1 s holding the stance
                mujoco.mj_step(model, data)
            base_touch, legs_touch = contacts_above_feet(data.sensordata)
            assert not base_touch and not legs_touch.any(), (robot.name, terrain.name)
            assert (data.sensordata[foot_region] > 0.5).all(), (robot.name, terrain.name)


def test_a_robot_lying_on_stairs_fits_its_arena():
    """A shin may rest on a step, so robots lie on terrain with hundreds of contacts before they count as fallen;
    an arena overflow would stop the process (256 KB did, at 149 contacts)."""
    robot = load_template("anymal_c")
    model = field_model(robot, Terrain("stairs_up", 0.5))
    assert model.narena == ARENA_BYTES
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.qpos[0], data.qpos[2] = 2.0, 0.6
    data.qpos[3:7] = (math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0)  # on its side
    for _ in range(400):
        mujoco.mj_step(model, data)
    assert data.maxuse_con > 500  # the construction lies on the steps
    assert data.maxuse_arena < ARENA_BYTES / 2


def test_ground_height_matches_the_collision_geometry_off_the_edges():
    rng = np.random.default_rng(0)
    for terrain in (Terrain("slope_down", 20.0), Terrain("rough", 0.3), Terrain("stairs_up", 0.5)):
        model = field_model(GO1, terrain, seed=4)
        field = HeightField(model)
        for x, y in rng.uniform((-1.0, -1.5), (5.5, 1.5), size=(12, 2)):
            if terrain.kind == "stairs_up" and (x - START) % TREAD < 2 * FIELD_GRID.cell:
                continue  # within a sample of an edge the ray sees MuJoCo's triangles, the query its bilinear patch
            assert field.height(np.array(x), np.array(y)) == pytest.approx(ray_height(model, x, y), abs=2e-3)


def test_torch_ground_matches_numpy_per_slot_and_a_plane_reads_zero_exactly():
    plane = mujoco.MjModel.from_xml_string(robot_xml(GO1))
    stairs, slope = field_model(GO1, Terrain("stairs_up", 0.2)), field_model(GO1, Terrain("slope_up", 10.0))
    ground = Ground([stairs, plane, slope])
    xy = torch.tensor([[[1.234, 0.2], [3.0, -1.0]], [[1.234, 0.2], [3.0, -1.0]], [[1.234, 0.2], [9.0, 9.0]]])
    heights = ground.height(xy)
    for slot, model in ((0, stairs), (2, slope)):
        expect = HeightField(model).height(xy[slot, :, 0].double().numpy(), xy[slot, :, 1].double().numpy())
        assert heights[slot].numpy() == pytest.approx(expect, abs=1e-5)
    assert (heights[1] == 0).all()
    assert heights[2, 1] == pytest.approx(math.tan(math.radians(10)) * (FIELD_GRID.x1 - START), abs=1e-4)  # edge
    flat = Ground([plane, plane])
    assert flat.flat and (flat.height(xy[:2]) == 0).all()
    # where the fall rule lets a shin touch: relief, not a height field as such (the field's flat floor has none)
    level = field_model(GO1, Terrain("flat"))
    assert Ground([stairs, plane, slope, level]).uneven.tolist() == [True, False, True, False]
    assert flat.uneven.tolist() == [False, False]


def test_env_heights_are_above_the_ground_under_the_feet():
    from metaloco.envs.config import EnvConfig
    from metaloco.envs.locomotion import LocomotionEnv
    from metaloco.sim.backend import make_backend

    h = 0.3 * GO1.nominal_height
    models = [field_model(GO1, Terrain("stairs_up", 0.3)), field_model(GO1, Terrain("flat"))]
    env = LocomotionEnv([GO1], EnvConfig(num_envs=2, threads=1), backend=make_backend("cpu", models, 1),
                        robot_assignment=[0, 0])
    env.reset()
    qpos = env.qpos.clone()
    qpos[:, 0] = START + 1.5 * TREAD  # the base over the second tread ...
    qpos[:, 2] = 2 * h + 0.3
    feet = torch.zeros(2, 4, 3)
    feet[:, :2, 0] = START + 1.5 * TREAD  # ... the front feet on it, the hind feet on the first (height h)
    feet[:, 2:, 0] = START + 0.5 * TREAD
    assert env.base_height(qpos, feet).tolist() == pytest.approx([2 * h + 0.3 - 1.5 * h, 2 * h + 0.3], abs=1e-5)
    env.qpos.copy_(qpos)
    env.feet_pos.copy_(feet)
    height_index = 24
    assert env.observe()[:, height_index].tolist() == pytest.approx([0.5 * h + 0.3, 2 * h + 0.3], abs=1e-5)


def test_clearance_reads_the_ground_a_foot_is_moving_over():
    from metaloco.envs.config import EnvConfig, RewardSigmas
    from metaloco.envs.locomotion import CLEARANCE_LOOK_AHEAD_S, LocomotionEnv
    from metaloco.sim.backend import make_backend

    h = 0.3 * GO1.nominal_height
    models = [field_model(GO1, Terrain("stairs_up", 0.3)), field_model(GO1, Terrain("flat"))]
    env = LocomotionEnv([GO1], EnvConfig(num_envs=2, threads=1, sigmas=RewardSigmas(swing_clearance=0.05)),
                        backend=make_backend("cpu", models, 1), robot_assignment=[0, 0])
    z = GO1.foot_radius + 0.08
    feet = torch.zeros(2, 4, 3)
    feet[:, :, 0] = START - 0.04  # every foot 4 cm short of the first riser, 8 cm above the floor ...
    feet[:, :, 2] = z
    vel = torch.zeros(2, 4, 3)
    vel[:, 0, 0] = 0.04 / CLEARANCE_LOOK_AHEAD_S[-1] + 0.1  # ... the first moving over the riser within the look
    vel[:, 1, 0] = -1.0  # the second moving away from it
    clearance = env._clearance(feet, vel)["feet_clearance"]
    assert clearance[0].tolist() == pytest.approx([0.08 - h, 0.08, 0.08, 0.08], abs=1e-5)
    assert clearance[1].tolist() == pytest.approx([0.08] * 4, abs=1e-5)  # flat ground


def test_parse_terrain_and_bad_levels():
    assert parse_terrain("stairs_up:0.2") == Terrain("stairs_up", 0.2)
    assert parse_terrain("flat") == Terrain("flat")
    assert parse_terrain("slope_down:15").name == "slope_down/15"
    for text, message in (("stairs:0.2", "unknown terrain 'stairs'"), ("boxes", "needs a level"),
                          ("rough:x", "must be a number"), ("rough:2", "fraction of the robot's height"),
                          ("slope_up:60", "angle in degrees")):
        with pytest.raises(MetalocoError, match=message):
            parse_terrain(text)


def test_a_model_without_a_floor_is_refused():
    spec = mujoco.MjSpec.from_string("<mujoco><worldbody><geom name='ground' type='plane' size='1 1 .1'/>"
                                     "</worldbody></mujoco>")
    with pytest.raises(MetalocoError, match="no geom named 'floor'"):
        with_field(spec, FIELD_GRID)
