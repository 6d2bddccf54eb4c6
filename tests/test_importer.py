"""Importer: other people's quadruped files map back onto the canonical convention, or are refused with a reason."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest
import torch

from metaloco import LEGS, MetalocoError
from metaloco.envs.config import EnvConfig
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.robots.importer import import_robot, load_robot_model, write_imported
from metaloco.robots.mjcf import NSENSOR, build_model, robot_xml
from metaloco.robots.spec import load_template

ASSETS = "tests/assets"
MENAGERIE = {"hip": "abduction", "thigh": "hip", "calf": "knee"}


def _feet_at_stance(model: mujoco.MjModel, pose) -> np.ndarray:
    """Foot sphere centres (4, 3) relative to a level base, for canonical joint angles ``pose``."""
    data = mujoco.MjData(model)
    data.qpos[:7] = (0, 0, 0, 1, 0, 0, 0)
    data.qpos[7:19] = pose
    mujoco.mj_kinematics(model, data)
    return np.array([data.geom_xpos[model.geom(f"{leg}_foot").id] for leg in LEGS])


def _foreign(tmp_path, order=("FL", "RR", "FR", "RL"), flip=(), ref=None, knee_zero=0.0, name="foreign"):
    """Go1 as someone else wrote it: menagerie joint names, other body names, legs reordered, no sensors or
    keyframe, motor actuators; ``flip`` negates joint axes, ``ref`` sets joint refs, ``knee_zero`` bends the
    knee at zero by rotating the calf bodies. Ranges follow each change, so the robot is physically the same."""
    root = ET.fromstring(robot_xml(load_template("go1")))
    for tag in ("sensor", "keyframe", "actuator"):
        root.remove(root.find(tag))
    base = next(b for b in root.iter("body") if b.get("name") == "base")
    legs = {b.get("name")[:2]: b for b in base.findall("body")}
    for b in legs.values():
        base.remove(b)
    for leg in order:
        base.append(legs[leg])
    actuators = ET.SubElement(root, "actuator")
    for body in root.iter("body"):
        n = body.get("name")
        if n != "base":
            body.set("name", n.lower() + "_link")
    for site in list(root.iter("site")):
        site.set("name", site.get("name").lower() + "_x")
    for joint in root.iter("joint"):
        leg, role = joint.get("name").split("_")[:2]
        new = f"{leg}_{MENAGERIE[role]}"
        joint.set("name", new)
        lo, hi = (float(v) for v in joint.get("range").split())
        if role == "calf" and knee_zero:
            lo, hi = lo - knee_zero, hi - knee_zero
        if new in flip:
            joint.set("axis", " ".join(str(-float(v) + 0.0) for v in joint.get("axis").split()))
            lo, hi = -hi, -lo
        if ref and new in ref:
            joint.set("ref", str(ref[new]))
            lo, hi = lo + ref[new], hi + ref[new]
        joint.set("range", f"{lo:.6g} {hi:.6g}")
        ET.SubElement(actuators, "motor", joint=new, ctrlrange="-20 20")
    if knee_zero:
        for body in root.iter("body"):
            if body.get("name").endswith("_calf_link"):
                body.set("quat", f"{math.cos(knee_zero / 2)} 0 {math.sin(knee_zero / 2)} 0")
    path = tmp_path / f"{name}.xml"
    path.write_text(ET.tostring(root, encoding="unicode"))
    return path


def test_own_model_round_trips_exactly(tmp_path):
    go1 = load_template("go1")
    path = tmp_path / "go1.xml"
    path.write_text(robot_xml(go1))
    result = import_robot(path)
    s = result.spec
    assert s.hip_position == pytest.approx(go1.hip_position, abs=1e-6)
    assert (s.thigh_length, s.calf_length, s.hip_offset, s.foot_radius) == pytest.approx(
        (go1.thigh_length, go1.calf_length, go1.hip_offset, go1.foot_radius), abs=1e-6)
    assert s.total_mass == pytest.approx(go1.total_mass, abs=1e-6)
    assert (s.kp, s.kd) == pytest.approx((go1.kp, go1.kd))  # mass-scaled gains of Go1 itself are Go1's
    assert s.stance_pose == pytest.approx(go1.stance_pose, abs=1e-6)
    assert result.mapping["stance_height"] == pytest.approx(go1.nominal_height, abs=1e-6)
    for leg in LEGS:
        assert result.mapping["legs"][leg]["signs"] == [1, 1, 1]
        assert result.mapping["legs"][leg]["zero_offsets"] == [0.0, 0.0, 0.0]


def test_renamed_reordered_flipped_shifted_model_maps_back(tmp_path):
    go1 = load_template("go1")
    ref = {"FR_hip": 0.3, "RL_knee": -0.4}
    path = _foreign(tmp_path, flip=("FL_hip", "RR_knee", "FR_abduction"), ref=ref, knee_zero=-0.6)
    result = import_robot(path)
    m = result.mapping["legs"]
    assert m["FR"]["joints"] == {"FR_abduction": "FR_hip_joint", "FR_hip": "FR_thigh_joint", "FR_knee": "FR_calf_joint"}
    assert m["FL"]["signs"] == [1, -1, 1] and m["RR"]["signs"] == [1, 1, -1] and m["FR"]["signs"] == [-1, 1, 1]
    # Zero offset = the model's angle at the canonical zero: the ref, plus the knee's built-in bend undone.
    assert m["FR"]["zero_offsets"] == pytest.approx([0.0, 0.3, 0.6], abs=1e-6)
    assert m["RL"]["zero_offsets"] == pytest.approx([0.0, 0.0, 0.6 - 0.4], abs=1e-6)
    assert m["RR"]["zero_offsets"] == pytest.approx([0.0, 0.0, -0.6], abs=1e-6)
    assert m["FL"]["foot"] == "fl_foot_link"
    model = result.model
    assert [model.joint(j).name for j in range(1, 13)] == [
        f"{leg}_{role}_joint" for leg in LEGS for role in ("hip", "thigh", "calf")]
    assert model.nu == 12 and model.nsensordata == NSENSOR and model.opt.timestep == 0.005
    np.testing.assert_allclose(_feet_at_stance(model, result.spec.stance_pose),
                               _feet_at_stance(build_model(go1), go1.stance_pose), atol=1e-6)
    np.testing.assert_allclose(model.jnt_range[1:4], [go1.joint_range[r] for r in ("hip", "thigh", "calf")], atol=1e-6)
    # A few canonical joint angles away from the stance too: the mapping holds everywhere, not only at one pose.
    pose = np.array([0.2, 0.3, -1.0, -0.1, 1.1, -2.0, 0.15, 0.5, -1.2, -0.2, 0.9, -1.7])
    np.testing.assert_allclose(_feet_at_stance(model, pose), _feet_at_stance(build_model(go1), pose), atol=1e-6)


def test_imported_model_runs_in_the_training_env(tmp_path):
    result = import_robot(_foreign(tmp_path, flip=("FR_knee",), knee_zero=-0.5))
    env = LocomotionEnv([result.spec], EnvConfig(num_envs=2, threads=1), models=[result.model])
    env.reset()
    for _ in range(5):
        obs, _, done, info = env.step(torch.zeros(2, 12))
    env.close()
    assert obs.shape == (2, 56) and torch.isfinite(obs).all() and not info["diverged"].any()


def test_home_keyframe_stands_on_its_feet(tmp_path):
    result = import_robot(f"{ASSETS}/anymal_like.xml")
    model = result.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for _ in range(100):
        mujoco.mj_step(model, data)
    contacts = data.sensordata[24:29]
    assert list(contacts[:4]) == [1, 1, 1, 1] and contacts[4] == 4  # every foot down, nothing else touching
    # Standing, only sagging on its PD springs (kp scaled by mass), starting neither in the floor nor above it.
    assert 0.85 * result.mapping["stance_height"] < data.qpos[2] < result.mapping["stance_height"]


def test_anymal_style_model(tmp_path):
    result = import_robot(f"{ASSETS}/anymal_like.xml")
    m = result.mapping
    assert m["base"] == "trunk" and not m["free_joint_added"]
    assert m["legs"]["RL"]["joints"] == {
        "LH_HAA": "RL_hip_joint", "LH_HFE": "RL_thigh_joint", "LH_KFE": "RL_calf_joint"}
    assert m["legs"]["FR"]["signs"] == [-1, 1, 1] and m["legs"]["FL"]["signs"] == [1, 1, 1]
    assert m["legs"]["FL"]["zero_offsets"] == pytest.approx([0, 0, math.radians(30)], abs=1e-6)
    s = result.spec
    assert (s.thigh_length, s.calf_length, s.hip_offset, s.foot_radius) == pytest.approx((0.25, 0.25, 0.08, 0.03))
    assert s.hip_position == pytest.approx((0.34, 0.12))  # forward: the thigh joint, which the foot stands under
    assert s.total_mass == pytest.approx(20 + 4 * (4.0 + 1000 * 4 / 3 * math.pi * 0.03**3))  # feet: geom density
    assert s.joint_range["calf"] == pytest.approx((math.radians(-160), math.radians(-50)))
    feet = _feet_at_stance(result.model, s.stance_pose)
    assert feet[:, 0] == pytest.approx([0.34, 0.34, -0.34, -0.34], abs=1e-6)  # under the thigh joints
    assert feet[:, 1] == pytest.approx([-0.2, 0.2, -0.2, 0.2], abs=1e-6)
    written = write_imported(result, tmp_path)
    spec, model = load_robot_model(written["xml"])
    assert spec == s and model.nq == 19 and model.nsensordata == NSENSOR


def test_urdf(tmp_path):
    result = import_robot(f"{ASSETS}/small_quadruped.urdf")
    m = result.mapping
    assert m["base"] == "base_link" and m["free_joint_added"]
    assert [list(m["legs"][leg]["joints"])[0] for leg in LEGS] == [f"{leg}_hip_joint" for leg in LEGS]
    s = result.spec
    assert (s.thigh_length, s.calf_length, s.hip_offset, s.foot_radius) == pytest.approx((0.2, 0.2, 0.08, 0.02))
    assert s.hip_position == pytest.approx((0.19, 0.047))
    assert s.torque_limit == pytest.approx((23.7, 23.7, 35.5))  # the URDF's effort limits
    assert s.total_mass == pytest.approx(6.0 + 4 * (0.7 + 1.0 + 0.15 + 0.06))
    feet = _feet_at_stance(result.model, s.stance_pose)
    assert feet[:, 2] == pytest.approx([-(s.nominal_height - s.foot_radius)] * 4, abs=1e-6)


def test_gains_from_the_user(tmp_path):
    result = import_robot(f"{ASSETS}/small_quadruped.urdf", kp=55.0, kd=1.5)
    assert (result.spec.kp, result.spec.kd) == (55.0, 1.5)
    assert result.model.actuator_gainprm[0, 0] == 55.0 and result.model.actuator_biasprm[0, 2] == -1.5
    with pytest.raises(MetalocoError, match="both --kp and --kd"):
        import_robot(f"{ASSETS}/small_quadruped.urdf", kp=55.0)


def _edit(tmp_path, change, name):
    root = ET.fromstring(robot_xml(load_template("go1")))
    for tag in ("sensor", "keyframe", "actuator"):
        root.remove(root.find(tag))
    change(root)
    path = tmp_path / f"{name}.xml"
    path.write_text(ET.tostring(root, encoding="unicode"))
    return path


def _drop_calf_joints(root):
    for body in root.iter("body"):
        for joint in body.findall("joint"):
            if joint.get("name").endswith("calf_joint"):
                body.remove(joint)


def _rail(root):
    base = next(b for b in root.iter("body") if b.get("name") == "base")
    base.remove(base.find("freejoint"))
    ET.SubElement(base, "joint", name="rail", type="slide", axis="1 0 0")


def _mirror_knees(root, legs=("RR", "RL")):
    for joint in root.iter("joint"):
        if joint.get("name") in [f"{leg}_calf_joint" for leg in legs]:
            lo, hi = (float(v) for v in joint.get("range").split())
            joint.set("range", f"{-hi} {-lo}")


def _mirror_one_rear_knee(root):
    _mirror_knees(root, ("RR",))


def _no_feet(root):
    for body in list(root.iter("body")):
        for child in body.findall("body"):
            if child.get("name").endswith("_foot"):
                body.remove(child)


@pytest.mark.parametrize("change, reason", [
    (_drop_calf_joints, "expected 12 leg hinge joints .* found 8"),
    (_rail, "no floating base: no free joint, and the root body 'base' is attached to the world by joint 'rail'"),
    (_mirror_one_rear_knee, "left and right knees bend opposite ways.*RR forward, RL backward"),
    (_no_feet, "feet not found"),
])
def test_refusals(tmp_path, change, reason):
    with pytest.raises(MetalocoError, match=reason):
        import_robot(_edit(tmp_path, change, change.__name__))


def test_missing_meshes_name_the_files_and_primitives_only_imports(tmp_path):
    root = ET.fromstring(robot_xml(load_template("go1")))
    ET.SubElement(root.find("asset"), "mesh", name="shell", file="meshes/trunk_shell.stl")
    base = next(b for b in root.iter("body") if b.get("name") == "base")
    ET.SubElement(base, "geom", type="mesh", mesh="shell")
    path = tmp_path / "meshy.xml"
    path.write_text(ET.tostring(root, encoding="unicode"))
    with pytest.raises(MetalocoError, match="trunk_shell.stl.*--primitives-only"):
        import_robot(path)
    result = import_robot(path, primitives_only=True)
    assert result.model.nmesh == 0 and result.model.nsensordata == NSENSOR
