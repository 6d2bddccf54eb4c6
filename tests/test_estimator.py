"""Runtime robot description (FK, JSON), the state estimator on constructed motions, sensor models, the
controller's estimator path."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from metaloco import LEGS, MetalocoError
from metaloco.deploy.controller import Controller, RobotState
from metaloco.deploy.description import RobotDescription
from metaloco.deploy.estimator import EstimatorConfig, StateEstimator
from metaloco.deploy.sensors import SensorConfig, SensorModel, SensorReading, quat_from_rotvec, quat_to_matrix
from metaloco.deploy.sim_robot import MujocoRobot, describe_model
from metaloco.robots.generator import generate_robots
from metaloco.robots.importer import import_robot, load_robot_model
from metaloco.robots.mjcf import build_model
from metaloco.robots.spec import load_template

POLICY = "metaloco/policies/gru/policy.onnx"
DT = 0.005


def _go1() -> RobotDescription:
    return describe_model(build_model(load_template("go1")), "go1")


def _models():
    robots = generate_robots(["go1", "aliengo"], 2, 1000)
    return [build_model(r) for r in robots] + [load_robot_model("tests/assets/anymal_like.xml")[1]]


@pytest.mark.parametrize("index", [0, 1, 2])
def test_description_kinematics_match_mujoco(index):
    model = _models()[index]
    desc = describe_model(model)
    data = mujoco.MjData(model)
    qadr = [model.joint(f"{leg}_{j}_joint").qposadr[0] for leg in LEGS for j in ("hip", "thigh", "calf")]
    base = model.body("base").id
    rng = np.random.default_rng(index)
    for _ in range(10):
        q = rng.uniform(-1.2, 1.2, 12)
        data.qpos[:] = model.qpos0
        data.qpos[qadr] = q
        mujoco.mj_kinematics(model, data)
        rot = data.xmat[base].reshape(3, 3)
        want = np.array([(data.geom_xpos[model.geom(f"{leg}_foot").id] - data.xpos[base]) @ rot for leg in LEGS])
        feet, jac, _ = desc.kinematics(q)
        np.testing.assert_allclose(feet, want, atol=1e-12)
        for k in range(12):  # the Jacobian is the derivative of the forward kinematics
            step = np.zeros(12)
            step[k] = 1e-6
            numeric = (desc.foot_positions(q + step) - desc.foot_positions(q - step)) / 2e-6
            np.testing.assert_allclose(jac[k // 3][:, k % 3], numeric[k // 3], atol=1e-8)


def test_description_measures_the_stance_and_round_trips(tmp_path):
    robot = load_template("go1")
    desc = _go1()
    # Loaded: the foot sphere sinks a little into MuJoCo's soft floor under the robot's weight.
    assert robot.foot_radius - 0.003 < desc.foot_radius < robot.foot_radius
    assert desc.nominal_height == pytest.approx(robot.nominal_height, abs=1e-6)
    np.testing.assert_allclose(desc.stance_pose, robot.stance_pose, atol=1e-6)
    np.testing.assert_allclose(desc.kp, robot.kp)
    np.testing.assert_allclose(desc.torque_limit, np.tile(robot.torque_limit, 4))
    desc.save(tmp_path / "go1.json")
    back = RobotDescription.load(tmp_path / "go1.json")
    q = np.random.default_rng(0).uniform(-1, 1, 12)
    np.testing.assert_array_equal(back.foot_positions(q), desc.foot_positions(q))
    assert back.to_dict() == desc.to_dict()


def test_loaded_foot_radius_fits_soft_feet():
    """A published-style model whose feet sink 17-19 mm into the floor: standing, the estimated height is true."""
    result = import_robot("tests/assets/corpus/tq_spot_style.xml")
    desc = describe_model(result.model)
    robot = MujocoRobot(result.model)
    robot.send_targets(desc.stance_pose, desc.kp, desc.kd)
    robot.sleep_until(1.5)
    est = StateEstimator(desc)
    for _ in range(20):
        robot.sleep_until(robot.now() + DT)
        e = est.update(robot.read_sensors())
    assert e.base_height == pytest.approx(robot.data.qpos[2], abs=1e-3)
    foot = result.model.geom("FR_foot")
    assert desc.foot_radius < foot.size[0] - 0.015  # the geometric radius would be 1.5 cm too high


def test_description_refuses_bad_input(tmp_path):
    data = _go1().to_dict()
    with pytest.raises(MetalocoError, match="not a robot description"):
        RobotDescription.from_dict({**data, "format": "other"})
    with pytest.raises(MetalocoError, match="incomplete or malformed"):
        RobotDescription.from_dict({k: v for k, v in data.items() if k != "kp"})
    with pytest.raises(MetalocoError, match=r"kd must be \(12,\)"):
        RobotDescription.from_dict({**data, "kd": [1.0] * 11})
    bent = {**data["legs"]["FR"], "axes": [[2, 0, 0], [0, 1, 0], [0, 1, 0]]}
    with pytest.raises(MetalocoError, match="unit vectors"):
        RobotDescription.from_dict({**data, "legs": {**data["legs"], "FR": bent}})
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(MetalocoError, match="cannot read"):
        RobotDescription.load(tmp_path / "bad.json")


# ---- the estimator on constructed motions ------------------------------------------------------------------
def _solve_ik(desc: RobotDescription, targets: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Joint angles putting the feet at ``targets`` (base frame), by Newton steps from ``q``."""
    for _ in range(20):
        feet, jac, _ = desc.kinematics(q)
        if np.abs(targets - feet).max() < 1e-13:
            break
        q = q + np.concatenate([np.linalg.solve(jac[i], targets[i] - feet[i]) for i in range(4)])
    np.testing.assert_allclose(desc.foot_positions(q), targets, atol=1e-10)
    return q


def _feet_fixed_motion(desc, velocity, quat, seconds, acc_bias=np.zeros(3), ramp=0.1):
    """Readings of a base speeding up from rest to ``velocity`` (world) over ``ramp`` s, then holding it, at a
    constant attitude over feet fixed on the ground; and the true height and base-frame velocity."""
    rot = quat_to_matrix(quat)
    start = np.array([0.0, 0.0, desc.nominal_height])
    feet_world = start + desc.foot_positions(desc.stance_pose) @ rot.T
    feet_world[:, 2] = 0.0  # point feet on the floor

    def base(t: float) -> np.ndarray:
        return start + velocity * (t * t / (2 * ramp) if t < ramp else t - ramp / 2)

    q = desc.stance_pose.copy()
    steps = round(seconds / DT)
    angles = []
    for k in range(-1, steps + 2):
        q = _solve_ik(desc, (feet_world - base(max(k, 0) * DT)) @ rot, q)
        angles.append(q)
    readings, truth = [], []
    for k in range(steps + 1):
        dq = (angles[k + 2] - angles[k]) / (2 * DT)
        acc = velocity / ramp if 0 < k * DT <= ramp + 1e-9 else np.zeros(3)  # mean over the step before t
        readings.append(SensorReading(t=k * DT, joint_pos=angles[k + 1], joint_vel=dq, imu_quat=quat,
                                      imu_gyro=np.zeros(3), imu_acc=rot.T @ (acc + np.array([0, 0, 9.81])) + acc_bias))
        truth.append((base(k * DT)[2], rot.T @ velocity * min(k * DT / ramp, 1.0)))
    return readings, truth


def test_estimator_recovers_height_and_velocity_from_stance_kinematics():
    desc = dataclasses.replace(_go1(), foot_radius=0.0)  # point feet: nothing rolls
    quat = quat_from_rotvec(np.array([0.05, 0.1, 0.7]))  # tilted and turned: frames must be handled right
    velocity = np.array([0.2, -0.05, 0.02])
    readings, truth = _feet_fixed_motion(desc, velocity, quat, 0.6)
    est = StateEstimator(desc)
    out = [est.update(r) for r in readings]  # no gait phase: standing, every foot in stance
    for e, (height, vel) in zip(out, truth):
        assert e.base_height == pytest.approx(height, abs=1e-6)
        np.testing.assert_allclose(e.base_lin_vel, vel, atol=1e-3)
    np.testing.assert_allclose(out[-1].base_lin_vel, truth[-1][1], atol=1e-5)


def test_estimator_learns_the_accelerometer_bias():
    desc = dataclasses.replace(_go1(), foot_radius=0.0)
    bias = np.array([0.15, -0.1, 0.12])
    readings, truth = _feet_fixed_motion(desc, np.zeros(3), np.array([1.0, 0, 0, 0]), 3.0, acc_bias=bias)
    est = StateEstimator(desc)
    for r in readings:
        e = est.update(r)
    np.testing.assert_allclose(est.x[18:21], bias, atol=0.01)
    np.testing.assert_allclose(e.base_lin_vel, 0.0, atol=1e-3)


def test_estimator_without_stance_integrates_the_imu():
    """No foot trusted (mid-swing of every leg): velocity follows the accelerometer alone."""
    desc = _go1()
    est = StateEstimator(desc)
    swing = np.full(4, -math.pi / 2)
    up = np.array([0.0, 0.0, 9.81])
    est.update(SensorReading(0.0, desc.stance_pose, np.zeros(12), np.array([1.0, 0, 0, 0]), np.zeros(3), up), swing)
    for k in range(1, 21):  # 0.1 s of 1 m/s^2 forward
        e = est.update(SensorReading(k * DT, desc.stance_pose, np.zeros(12), np.array([1.0, 0, 0, 0]), np.zeros(3),
                                     up + np.array([1.0, 0, 0])), swing)
    # The encoders still tie the base to the feet, but feet in swing go along: the accelerometer decides.
    assert e.base_lin_vel[0] == pytest.approx(0.1, abs=1e-4)
    assert e.trust.tolist() == [0.0] * 4


def test_stance_trust_from_phase_and_contact():
    est = StateEstimator(_go1(), EstimatorConfig(touchdown_ramp=0.3, liftoff_ramp=0.2))
    phase = np.array([-1.0, 0.15 * math.pi, 0.5 * math.pi, 0.9 * math.pi])
    np.testing.assert_allclose(est.stance_trust(phase, None), [0.0, 0.5, 1.0, 0.5])
    np.testing.assert_allclose(est.stance_trust(phase, np.array([1, 1, 0, 1])), [0.0, 0.5, 0.0, 0.5])
    np.testing.assert_allclose(est.stance_trust(None, None), [1.0] * 4)


def test_estimator_refuses_bad_input():
    with pytest.raises(MetalocoError, match="must be positive"):
        EstimatorConfig(acc_noise=0.0)
    with pytest.raises(MetalocoError, match="must not exceed"):
        EstimatorConfig(touchdown_ramp=0.6, liftoff_ramp=0.5)
    desc = _go1()
    est = StateEstimator(desc)
    reading = SensorReading(1.0, desc.stance_pose, np.zeros(12), np.array([1.0, 0, 0, 0]), np.zeros(3),
                            np.array([0, 0, 9.81]))
    est.update(reading)
    with pytest.raises(MetalocoError, match="time order"):
        est.update(dataclasses.replace(reading, t=0.5))


# ---- sensor models ----------------------------------------------------------------------------------------
def _reading() -> SensorReading:
    return SensorReading(t=0.0, joint_pos=np.linspace(-1, 1, 12), joint_vel=np.linspace(-2, 2, 12),
                         imu_quat=np.array([1.0, 0, 0, 0]), imu_gyro=np.array([0.1, -0.2, 0.3]),
                         imu_acc=np.array([0.0, 0.0, 9.81]), foot_contact=np.array([True, False, True, True]))


def test_ideal_sensors_read_exactly():
    exact = _reading()
    got = SensorModel(SensorConfig(foot_contact=True), np.random.default_rng(0)).measure(exact)
    for field in ("joint_pos", "joint_vel", "imu_quat", "imu_gyro", "imu_acc", "foot_contact"):
        np.testing.assert_array_equal(getattr(got, field), getattr(exact, field))
    assert SensorModel(SensorConfig(), np.random.default_rng(0)).measure(exact).foot_contact is None


def test_sensor_noise_bias_and_quantization_statistics():
    cfg = SensorConfig(gyro_noise=0.02, gyro_bias=0.05, acc_noise=0.2, encoder_resolution=0.001,
                       attitude_bias=0.02)
    model = SensorModel(cfg, np.random.default_rng(1))
    samples = [model.measure(_reading()) for _ in range(4000)]
    gyro = np.array([s.imu_gyro for s in samples]) - _reading().imu_gyro
    np.testing.assert_allclose(gyro.mean(0), model.gyro_bias, atol=3 * 0.02 / math.sqrt(4000))
    np.testing.assert_allclose(gyro.std(0), 0.02, rtol=0.05)
    np.testing.assert_allclose(np.array([s.imu_acc for s in samples]).std(0), 0.2, rtol=0.05)
    q = samples[0].joint_pos
    np.testing.assert_allclose(q / 0.001, np.round(q / 0.001), atol=1e-9)
    assert np.abs(q - _reading().joint_pos).max() <= 0.0005 + 1e-12
    # A constant attitude error tilts the measured gravity by the drawn roll and pitch.
    tilt = math.degrees(math.acos(-samples[0].gravity[2]))
    assert tilt == pytest.approx(math.degrees(np.linalg.norm(model.attitude_bias)), abs=1e-9)
    with pytest.raises(MetalocoError, match="gyro_noise"):
        SensorConfig(gyro_noise=-1.0)


# ---- the controller's estimator path -----------------------------------------------------------------------
def test_controller_feeds_readings_through_the_estimator():
    desc = _go1()
    reading = SensorReading(t=3.0, joint_pos=desc.stance_pose, joint_vel=np.zeros(12),
                            imu_quat=np.array([1.0, 0, 0, 0]), imu_gyro=np.array([0.01, 0.0, 0.0]),
                            imu_acc=np.array([0.0, 0.0, 9.81]))
    with_estimator = Controller(POLICY, estimator=StateEstimator(desc))
    with_estimator.set_command(0.3, 0.0)
    targets = with_estimator(reading)
    est = with_estimator.estimator.last
    assert est.base_height == pytest.approx(desc.foot_radius - desc.foot_positions(desc.stance_pose)[:, 2].mean())
    plain = Controller(POLICY)
    plain.set_command(0.3, 0.0)
    state = RobotState(joint_pos=reading.joint_pos, joint_vel=reading.joint_vel, base_height=est.base_height,
                       base_lin_vel=est.base_lin_vel, base_ang_vel=reading.imu_gyro, gravity=np.array([0, 0, -1.0]))
    np.testing.assert_allclose(targets, plain(state), atol=1e-6)
    # The gait clock follows the readings' time stamps: 0.1 s later is 0.1 s into the gait.
    with_estimator(dataclasses.replace(reading, t=3.1))
    assert with_estimator.gait_time_at(3.1) == pytest.approx(0.1)
    with pytest.raises(MetalocoError, match="need a state estimator"):
        plain(reading)


def test_controller_predicts_joint_angles_over_the_latency():
    state = RobotState(joint_pos=np.linspace(-0.5, 0.5, 12), joint_vel=np.linspace(-3.0, 3.0, 12), base_height=0.3,
                       base_lin_vel=np.zeros(3), base_ang_vel=np.zeros(3), gravity=np.array([0, 0, -1.0]))
    plain, delayed = Controller(POLICY), Controller(POLICY, latency=0.02)
    obs, ahead = plain.observation(state), delayed.observation(state)
    np.testing.assert_allclose(ahead[:12], state.joint_pos + 0.02 * state.joint_vel, atol=1e-6)
    np.testing.assert_array_equal(ahead[12:], obs[12:])
    with pytest.raises(MetalocoError, match="latency"):
        Controller(POLICY, latency=-0.01)


def test_runtime_imports_neither_torch_nor_mujoco():
    code = ("import sys, metaloco.deploy.controller, metaloco.deploy.estimator, metaloco.deploy.loop, "
            "metaloco.deploy.safety, metaloco.deploy.sensors, metaloco.deploy.description; "
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'torch', 'mujoco'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert json.loads(out.strip().replace("'", '"')) == []


def test_on_a_step_the_height_is_measured_from_the_stance_feet():
    """Front feet 10 cm up a step, rear feet on the floor, the front pair then the rear pair in stance (a bound):
    with ``flat_ground`` off the height is the base's above its stance feet, exactly, and no vertical speed
    appears; the flat-ground filter, pulling each stance foot to z = 0, drifts and sees the base move."""
    desc = dataclasses.replace(_go1(), foot_radius=0.0)  # point feet
    quat = quat_from_rotvec(np.array([0.0, -0.2, 0.3]))  # pitched up the step, turned
    rot = quat_to_matrix(quat)
    base = np.array([0.0, 0.0, desc.nominal_height])
    feet_world = base + desc.foot_positions(desc.stance_pose) @ rot.T
    feet_world[:, 2] = [0.1, 0.1, 0.0, 0.0]  # FR, FL on the step
    q = _solve_ik(desc, (feet_world - base) @ rot, desc.stance_pose.copy())
    front, rear = np.array([1.5, 1.5, -1.5, -1.5]), np.array([-1.5, -1.5, 1.5, 1.5])  # gait phases: stance >= 0
    schedule = [(None, None)] * 20 + [(front, 0.1)] * 40 + [(rear, 0.0)] * 40  # (phase, stance feet's height)
    terrain, flat = StateEstimator(desc, EstimatorConfig(flat_ground=False)), StateEstimator(desc)
    worst_flat = 0.0
    for k, (phase, ground) in enumerate(schedule):
        r = SensorReading(t=k * DT, joint_pos=q, joint_vel=np.zeros(12), imu_quat=quat, imu_gyro=np.zeros(3),
                          imu_acc=rot.T @ np.array([0.0, 0.0, 9.81]))
        on_terrain, on_flat = terrain.update(r, phase), flat.update(r, phase)
        truth = desc.nominal_height - (0.05 if ground is None else ground)
        assert on_terrain.base_height == pytest.approx(truth, abs=1e-6)
        np.testing.assert_allclose(on_terrain.base_lin_vel, np.zeros(3), atol=1e-6)
        worst_flat = max(worst_flat, abs(on_flat.base_height - truth))
    assert worst_flat > 0.03
