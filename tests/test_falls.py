"""The fall rule: contacts above the foot region, tilt and height, on constructed cases and constructed legs."""

import math

import mujoco
import numpy as np
import pytest
import torch

from metaloco.envs import falls
from metaloco.robots.mjcf import FOOT_REGION_MARGIN, NSENSOR, SENSOR_LAYOUT, robot_xml
from metaloco.robots.spec import load_template

UPRIGHT = np.array([1.0, 0.0, 0.0, 0.0])


def sensors(region=(1, 1, 1, 1), legs=(1, 1, 1, 1), robot=None, calves=None) -> np.ndarray:
    """Contact counts: inside each foot region, on each calf's subtree (default: every leg contact), on each leg,
    on the whole robot (default: the legs' sum)."""
    s = np.zeros(NSENSOR)
    s[slice(*SENSOR_LAYOUT["foot_contact"])] = region
    s[slice(*SENSOR_LAYOUT["calf_contact"])] = legs if calves is None else calves
    s[slice(*SENSOR_LAYOUT["leg_contact"])] = legs
    s[SENSOR_LAYOUT["robot_contact"][0]] = sum(legs) if robot is None else robot
    return s


def code_of(s, quat=UPRIGHT, height=0.3, nominal=0.3, uneven=False) -> int:
    base, legs = falls.contacts_above_feet(s, uneven)
    return int(falls.fall_code(base, legs, quat, np.float64(height), nominal))


def test_constructed_sensor_readings_give_exact_causes():
    assert code_of(sensors()) == 0  # four feet down
    assert code_of(sensors(region=(2, 1, 1, 1), legs=(2, 1, 1, 1))) == 0  # a calf end touching inside the region
    assert falls.cause_name(code_of(sensors(region=(1, 1, 1, 1), legs=(1, 1, 2, 1)))) == "RR leg"
    assert falls.cause_name(code_of(sensors(robot=5))) == "base"  # one contact outside the legs
    assert falls.cause_name(code_of(sensors(robot=5, legs=(1, 1, 1, 1)))) == "base"
    # the base wins over a leg, a leg over tilt
    assert falls.cause_name(code_of(sensors(robot=6, legs=(2, 1, 1, 1)))) == "base"
    tilted = np.array([math.cos(math.radians(61) / 2), math.sin(math.radians(61) / 2), 0.0, 0.0])
    nearly = np.array([math.cos(math.radians(59) / 2), 0.0, math.sin(math.radians(59) / 2), 0.0])
    assert falls.cause_name(code_of(sensors(legs=(2, 1, 1, 1), region=(1, 1, 1, 1)), quat=tilted)) == "FR leg"
    assert falls.cause_name(code_of(sensors(), quat=tilted)) == "tilt"
    assert code_of(sensors(), quat=nearly) == 0
    assert falls.cause_name(code_of(sensors(), height=0.119, nominal=0.3)) == "height"
    assert code_of(sensors(), height=0.121, nominal=0.3) == 0


def test_a_shin_may_touch_uneven_ground_and_nothing_above_it_may():
    shin = sensors(legs=(2, 1, 1, 1))  # the FR calf touches outside its foot region
    thigh = sensors(legs=(2, 1, 1, 1), calves=(1, 1, 1, 1))  # the FR contact is above the calf
    assert falls.cause_name(code_of(shin)) == "FR leg"  # a plane: SPEC 7's rule
    assert code_of(shin, uneven=True) == 0
    assert falls.cause_name(code_of(thigh, uneven=True)) == "FR leg"
    assert falls.cause_name(code_of(sensors(robot=5), uneven=True)) == "base"
    # a mask per robot, broadcast over physics steps as the environment passes it
    steps = np.stack([np.stack([sensors(), shin]), np.stack([sensors(), shin]), np.stack([thigh, sensors()])])
    uneven = np.array([False, True, True])
    _, legs = falls.contacts_above_feet(steps, uneven[:, None])
    assert legs.any(1)[:, 0].tolist() == [True, False, True]
    _, legs_t = falls.contacts_above_feet(torch.tensor(steps), torch.tensor(uneven)[:, None])
    assert legs_t.any(1)[:, 0].tolist() == [True, False, True]


def test_numpy_and_torch_agree_over_a_batch():
    batch = np.stack([sensors(), sensors(robot=5), sensors(legs=(1, 2, 1, 1)), sensors()])
    quat = np.stack([UPRIGHT, UPRIGHT, UPRIGHT, [0.0, 1.0, 0.0, 0.0]])  # the last one upside down
    height = np.array([0.3, 0.3, 0.3, 0.3])
    nominal = np.full(4, 0.3)
    expected = [0, 1, 3, 1 + falls.CAUSES.index("tilt")]
    base, legs = falls.contacts_above_feet(batch)
    np.testing.assert_array_equal(falls.fall_code(base, legs, quat, height, nominal), expected)
    base, legs = falls.contacts_above_feet(torch.tensor(batch))
    got = falls.fall_code(base, legs, torch.tensor(quat), torch.tensor(height), torch.tensor(nominal))
    assert got.tolist() == expected


# ---- constructed legs: a generated robot with extra collision shapes, contacts found by MuJoCo itself ---------
def _robot_with(extra: str, body: str) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """Go1 with ``extra`` geom XML added to ``body``, placed at its stance 2 mm into the floor (soft contact)."""
    robot = load_template("go1")
    xml = robot_xml(robot)
    anchor = f'<body name="{body}"'
    start = xml.index(anchor)
    line_end = xml.index("\n", xml.index("<geom", start))
    xml = xml[:line_end + 1] + extra + "\n" + xml[line_end + 1:]
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.qpos[2] -= 0.002
    mujoco.mj_forward(model, data)
    return model, data


def _cause(model, data, uneven: bool = False) -> str | None:
    base, legs = falls.contacts_above_feet(data.sensordata.copy(), uneven)
    nominal = load_template("go1").nominal_height
    return falls.cause_name(int(falls.fall_code(base, legs, data.qpos[3:7], np.float64(data.qpos[2]), nominal)))


def test_a_calf_capsule_ending_a_centimetre_above_the_foot_is_foot():
    go1 = load_template("go1")
    l2, r = go1.calf_length, go1.foot_radius
    # Capsule of radius 1.5 cm whose lower cap ends 1 cm above the foot sphere; a 5 cm margin makes it touch the
    # floor in stance, as a soft foot contact lets it in published descriptions.
    low = -(l2 - r - 0.01 - 0.015)
    capsule = (f'<geom name="calf_capsule" type="capsule" fromto="0 0 {low:.4f} 0 0 {-0.1:.4f}" size="0.015" '
               'margin="0.05"/>')
    model, data = _robot_with(capsule, "FR_calf")
    geom = model.geom("calf_capsule").id
    touching = [c for c in data.contact[:data.ncon] if geom in (c.geom1, c.geom2)]
    assert touching, "the construction must make the capsule touch the floor"
    foot = data.site_xpos[model.site("FR_foot_site").id]
    assert all(np.linalg.norm(c.pos - foot) < r + FOOT_REGION_MARGIN for c in touching)
    assert _cause(model, data) is None


def test_a_thigh_or_base_on_the_floor_is_a_fall_named_by_its_part():
    thigh = '<geom name="thigh_pad" type="sphere" size="0.02" pos="0 0 -0.1" margin="1"/>'
    model, data = _robot_with(thigh, "RL_thigh")
    assert _cause(model, data) == "RL leg"
    trunk = '<geom name="trunk_pad" type="sphere" size="0.02" margin="1"/>'
    model, data = _robot_with(trunk, "base")
    assert _cause(model, data) == "base"


def test_the_calf_sensors_tell_a_shin_from_a_thigh():
    """MuJoCo's own contacts: a pad on the shin counts on its calf's subtree (a fall on a plane, none on uneven
    ground); a pad on the thigh does not (a fall on either)."""
    shin = '<geom name="shin_pad" type="sphere" size="0.02" pos="0 0 -0.08" margin="1"/>'
    model, data = _robot_with(shin, "FR_calf")
    calves = data.sensordata[slice(*SENSOR_LAYOUT["calf_contact"])]
    regions = data.sensordata[slice(*SENSOR_LAYOUT["foot_contact"])]
    assert calves[0] > regions[0] and (calves[1:] == regions[1:]).all()
    assert _cause(model, data) == "FR leg" and _cause(model, data, uneven=True) is None
    thigh = '<geom name="thigh_pad" type="sphere" size="0.02" pos="0 0 -0.1" margin="1"/>'
    model, data = _robot_with(thigh, "RL_thigh")
    assert _cause(model, data) == "RL leg" and _cause(model, data, uneven=True) == "RL leg"


def test_a_robot_held_in_the_air_falls_only_by_tilt():
    model, data = _robot_with("", "base")
    data.qpos[2] = 2.0
    angle = math.radians(70)
    data.qpos[3:7] = (math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0)
    mujoco.mj_forward(model, data)
    assert data.ncon == 0
    assert _cause(model, data) == "tilt"


@pytest.mark.parametrize("template", ["go1", "aliengo"])
def test_generated_calf_boxes_end_outside_the_foot_region(template):
    """Why generated robots' falls are unchanged: the calf box's bottom corners lie outside the region."""
    robot = load_template(template)
    r, l2 = robot.foot_radius, robot.calf_length
    box_len = max(l2 - 2.5 * r, 0.5 * l2)
    clx, cly, _ = robot.calf_size
    corner = math.sqrt((l2 - box_len) ** 2 + (clx / 2) ** 2 + (cly / 2) ** 2)
    assert corner > r + FOOT_REGION_MARGIN
