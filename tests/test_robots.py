"""Templates, the procedural generator and the MJCF builder: physical invariants and reproducibility."""

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from metaloco.robots.generator import SCALE_HIGH, SCALE_LOW, generate_robot, scale_gains
from metaloco.robots.mjcf import build_model, robot_xml
from metaloco.robots.spec import load_template, template_names

TEMPLATES = ["go1", "aliengo", "go2", "a1", "b1", "spot"]


def _all_robots(hundred_robots):
    return [load_template(t) for t in TEMPLATES] + hundred_robots


def test_shipped_templates():
    assert set(TEMPLATES) <= set(template_names())
    go1 = load_template("go1")
    assert go1.total_mass == pytest.approx(12.744, abs=1e-3)  # robot_facts.md: menagerie sum 12.7434
    assert go1.thigh_length == go1.calf_length == 0.213
    assert load_template("aliengo").total_mass == pytest.approx(20.637, abs=1e-2)
    spot = load_template("spot")  # robot_facts.md: 50.34 kg in the menagerie's masses; knees back
    assert spot.total_mass == pytest.approx(50.34, abs=1e-2) and spot.layout == "back"
    ratio = spot.total_mass * spot.leg_length / (go1.total_mass * go1.leg_length)  # the gains rule
    assert spot.kp == pytest.approx(go1.kp * ratio, rel=2e-3) and spot.kd == pytest.approx(go1.kd * ratio, rel=2e-3)


def test_scales_within_bounds_and_applied_per_link_type(hundred_robots):
    for r in hundred_robots:
        tpl = load_template(r.template)
        for link in ("base", "thigh", "calf"):
            assert all(SCALE_LOW <= s <= SCALE_HIGH for s in r.scales[link])
        sx, sy, sz, sm = r.scales["base"]
        assert r.base_size == pytest.approx((tpl.base_size[0] * sx, tpl.base_size[1] * sy, tpl.base_size[2] * sz))
        assert r.base_mass == pytest.approx(tpl.base_mass * sm)
        assert r.hip_position == pytest.approx((tpl.hip_position[0] * sx, tpl.hip_position[1] * sy))
        assert r.thigh_length == pytest.approx(tpl.thigh_length * r.scales["thigh"][2])
        assert r.calf_mass == pytest.approx(tpl.calf_mass * r.scales["calf"][3])
        assert r.hip_mass == tpl.hip_mass  # hips keep their nominal parameters
        assert 0.5 * tpl.thigh_mass <= r.thigh_mass <= 1.5 * tpl.thigh_mass


def test_reproducible_from_template_seed_index():
    a = generate_robot("go1", 3, 17)
    b = generate_robot("go1", 3, 17)
    assert a == b and robot_xml(a) == robot_xml(b)
    assert generate_robot("go1", 4, 17).scales != a.scales


def test_models_load_with_positive_definite_inertia(hundred_robots):
    for r in _all_robots(hundred_robots):
        m = build_model(r)
        assert (m.nq, m.nv, m.nu) == (19, 18, 12)
        inertia = m.body_inertia[1:]
        assert (inertia > 0).all()
        a, b, c = inertia[:, 0], inertia[:, 1], inertia[:, 2]
        assert ((a + b >= c) & (b + c >= a) & (a + c >= b)).all()  # triangle inequality
        assert m.opt.timestep == 0.005 and m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def test_home_keyframe_feet_under_thigh_joints_on_floor(hundred_robots):
    for r in _all_robots(hundred_robots):
        m = build_model(r)
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, 0)
        mujoco.mj_forward(m, d)
        for leg in ("FR", "FL", "RR", "RL"):
            foot = d.site(f"{leg}_foot_site").xpos
            thigh = d.body(f"{leg}_thigh").xpos
            assert foot[:2] == pytest.approx(thigh[:2], abs=1e-5)  # MJCF numbers carry 6 digits
            assert foot[2] == pytest.approx(r.foot_radius, abs=1e-5)  # sphere bottom on the floor


def _tilt(quat):
    w, x, y, z = quat
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1, 1))
    return abs(roll), abs(pitch)


def test_every_robot_holds_its_stance_under_its_own_pd(hundred_robots):
    """2 s of simulation holding the home pose: only feet touch, tilt < 0.35 rad, base above 60% height."""
    for r in _all_robots(hundred_robots):
        m = build_model(r)
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, 0)
        worst_tilt, nonfoot = 0.0, 0.0
        for _ in range(400):
            mujoco.mj_step(m, d)
            nonfoot = max(nonfoot, d.sensordata[28] - d.sensordata[24:28].sum())
            worst_tilt = max(worst_tilt, *_tilt(d.qpos[3:7]))
        assert nonfoot == 0, f"{r.name}: a non-foot part touches the floor"
        assert worst_tilt < 0.35, f"{r.name}: tilted {worst_tilt:.2f} rad"
        assert d.qpos[2] > 0.6 * r.nominal_height, f"{r.name}: sagged to {d.qpos[2] / r.nominal_height:.2f}"


def test_gains_rule_scales_with_weight_and_leg_length():
    tpl = load_template("go1")
    r = generate_robot(tpl, 0, 0)
    w = (r.total_mass * r.leg_length) / (tpl.total_mass * tpl.leg_length)
    assert r.torque_limit[2] == pytest.approx(tpl.torque_limit[2] * w)
    assert r.kp >= tpl.kp * w - 1e-9  # the corrections never lower the gains


def test_gains_rule_exact_on_constructed_legs():
    """Go1 with its calf 1.5x and thigh 0.5x as long (same leg length, same hips, same mass): w = 1 and the
    slenderness is 1, so only the knee lever acts, squared: 2.25x. Doubling the hip spacing as well leaves it
    (slenderness below 1 is ignored); doubling the trunk mass doubles w. Halving the trunk mass scales the
    torque limits by w < 1 but leaves kp and kd at the template's floor."""
    tpl = load_template("go1")
    long_calf = dataclasses.replace(
        tpl, thigh_size=(*tpl.thigh_size[:2], 0.5 * tpl.thigh_length),
        calf_size=(*tpl.calf_size[:2], 1.5 * tpl.calf_length))
    assert scale_gains(long_calf, tpl).kp == pytest.approx(2.25 * tpl.kp)
    assert scale_gains(long_calf, tpl).kd == pytest.approx(2.25 * tpl.kd)
    wide = dataclasses.replace(long_calf, hip_position=(2 * tpl.hip_position[0], tpl.hip_position[1]))
    assert scale_gains(wide, tpl).kp == pytest.approx(2.25 * tpl.kp)
    heavy = dataclasses.replace(tpl, base_mass=tpl.base_mass + tpl.total_mass)
    assert scale_gains(heavy, tpl).kp == pytest.approx(2 * tpl.kp)
    assert scale_gains(heavy, tpl).torque_limit[0] == pytest.approx(2 * tpl.torque_limit[0])
    light = dataclasses.replace(tpl, base_mass=tpl.base_mass - 0.5 * tpl.total_mass)
    assert scale_gains(light, tpl).kp == pytest.approx(tpl.kp)
    assert scale_gains(light, tpl).kd == pytest.approx(tpl.kd)
    assert scale_gains(light, tpl).torque_limit[0] == pytest.approx(0.5 * tpl.torque_limit[0])


def _cli(*args, check=True):
    return subprocess.run([sys.executable, "-m", "metaloco.cli", *args], capture_output=True, text=True, check=check)


def test_cli_generate_is_byte_identical_and_loads(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    _cli("robots", "generate", "--template", "go1,aliengo", "--count", "3", "--seed", "5", "--out", str(a))
    out = _cli("robots", "generate", "--template", "go1,aliengo", "--count", "3", "--seed", "5", "--out", str(b),
               "--json")
    index = json.loads(out.stdout)
    assert [e["name"] for e in index["robots"]] == ["go1_s5_000", "aliengo_s5_001", "go1_s5_002"]
    for entry in index["robots"]:
        for key in ("xml", "json"):
            assert (a / entry[key]).read_bytes() == (b / entry[key]).read_bytes()
        mujoco.MjModel.from_xml_path(str(a / entry["xml"]))
    shown = json.loads(_cli("robots", "show", str(a / "go1_s5_000.json"), "--json").stdout)
    assert shown["name"] == "go1_s5_000" and shown["total_mass"] > 0


def test_cli_shows_a_description_through_the_importer():
    corpus = Path(__file__).parent / "assets" / "corpus"
    shown = json.loads(_cli("robots", "show", str(corpus / "tq_anymal_style.xml"), "--json").stdout)
    assert shown["template"] == "imported" and shown["layout"] == "facing" and shown["stance_pose"][2] == -1.5
    assert json.loads(_cli("robots", "show", "go1", "--json").stdout)["layout"] == "back"


@pytest.mark.parametrize("args, message", [
    (["robots", "generate", "--template", "nope", "--count", "2", "--out", "OUT"], "unknown template"),
    (["robots", "generate", "--count", "0", "--out", "OUT"], "must be positive"),
    (["robots", "generate", "--count", "2", "--out", "/no/such/parent/out"], "does not exist"),
    (["robots", "show", "missing_robot.json"], "no robot named"),
    (["reference", "--robot", "go1", "--vx", "9", "--out", "OUT.npz"], "out of range"),
])
def test_cli_bad_input_fails_cleanly(tmp_path, args, message):
    args = [a.replace("OUT", str(tmp_path / "out")) for a in args]
    result = _cli(*args, check=False)
    assert result.returncode != 0
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists() and not (tmp_path / "out.npz").exists()


def test_cli_rejects_a_file_that_is_not_a_robot(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x"}')
    result = _cli("robots", "show", str(bad), check=False)
    assert result.returncode == 2 and "incomplete or malformed" in result.stderr
