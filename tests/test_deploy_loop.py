"""The deploy loop (rates, phases, overruns), the safety layer, the MuJoCo robot behind the interface, and the
policy walking from simulated sensors through the estimator (play --sensors)."""

from __future__ import annotations

import dataclasses
import json
import math

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from metaloco import MetalocoError
from metaloco.cli import app
from metaloco.deploy.controller import Controller
from metaloco.deploy.estimator import StateEstimator
from metaloco.deploy.loop import DeployLoop, LoopConfig
from metaloco.deploy.play import EpisodeSetup, run_episode
from metaloco.deploy.safety import Safety, SafetyConfig
from metaloco.deploy.sensors import SENSOR_PRESETS, SensorConfig, SensorReading, quat_from_rotvec
from metaloco.deploy.sim_robot import MujocoRobot, describe_model
from metaloco.motion.commands import Entry, constant
from metaloco.robots.mjcf import build_model
from metaloco.robots.spec import load_template

POLICY = "metaloco/policies/gru/policy.onnx"


@pytest.fixture(scope="module")
def go1_desc():
    return describe_model(build_model(load_template("go1")), "go1")


class FakeClock:
    """Simulated time; each tick's work takes ``work`` seconds."""

    def __init__(self, work: float = 0.0):
        self.t, self.work = 0.0, work

    def now(self) -> float:
        return self.t

    def sleep_until(self, t: float) -> None:
        self.t = max(self.t, t)


class FakeRobot:
    """A robot standing still in a given pose; records what it is sent."""

    def __init__(self, clock: FakeClock, pose: np.ndarray, quat=(1.0, 0.0, 0.0, 0.0)):
        self.clock, self.pose, self.quat = clock, np.asarray(pose, dtype=np.float64), np.asarray(quat)
        self.sent: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def read_sensors(self) -> SensorReading:
        reading = SensorReading(t=self.clock.t, joint_pos=self.pose.copy(), joint_vel=np.zeros(12),
                                imu_quat=self.quat, imu_gyro=np.zeros(3), imu_acc=np.array([0.0, 0.0, 9.81]))
        self.clock.t += self.clock.work
        return reading

    def send_targets(self, q, kp, kd) -> None:
        self.sent.append((np.array(q), np.array(kp), np.array(kd)))


def _loop(desc, robot, clock, safety=SafetyConfig(soft_start=0.1, settle=0.05), config=LoopConfig(100.0, 2, 3)):
    controller = Controller(POLICY, estimator=StateEstimator(desc))
    return DeployLoop(robot, controller, Safety(desc, safety), clock, config)


def test_loop_runs_soft_start_settle_and_policy_at_their_rates(go1_desc):
    clock = FakeClock()
    crouch = go1_desc.stance_pose + np.tile([0.0, 0.3, -0.6], 4)
    robot = FakeRobot(clock, crouch)
    result = _loop(go1_desc, robot, clock).run(0.2, Entry(0.0, 0.3, 0.0))
    assert result.stop_reason is None and result.overruns == 0
    assert result.phases == {"soft_start": 10, "settle": 5, "policy": 20} and result.ticks == 35
    assert result.policy_steps == 10  # 100 Hz ticks, the policy every second tick
    assert len(robot.sent) == 10 + 5 + 10
    assert clock.t == pytest.approx(0.35)
    targets = np.array([s[0] for s in robot.sent])
    np.testing.assert_array_equal(targets[0], crouch)  # the soft start begins where the robot is
    np.testing.assert_allclose(targets[5], 0.5 * (crouch + go1_desc.stance_pose))  # half way at half time
    # Then the settle holds the stance plus the integral of the stance error (5/s, 10 ms ticks): this fake robot
    # stays in its crouch, so the offset grows by 0.05 (stance - crouch) per tick.
    expected = [go1_desc.stance_pose + 0.05 * j * (go1_desc.stance_pose - crouch) for j in range(1, 6)]
    np.testing.assert_allclose(targets[10:15], expected)
    assert np.all(np.diff(targets[:11, 1]) <= 1e-12)  # the thigh moves one way only, no overshoot
    np.testing.assert_array_equal(robot.sent[-1][1], go1_desc.kp)


def test_loop_stops_after_consecutive_overruns(go1_desc):
    clock = FakeClock(work=0.015)  # 15 ms of work in a 10 ms tick
    robot = FakeRobot(clock, go1_desc.stance_pose)
    result = _loop(go1_desc, robot, clock).run(1.0)
    assert result.stop_reason == "3 overruns in a row" and result.overruns == 3 and result.ticks == 3
    assert result.worst_tick == pytest.approx(0.015)
    q, kp, kd = robot.sent[-1]
    np.testing.assert_array_equal(kp, np.zeros(12))  # damping: no stiffness
    np.testing.assert_array_equal(kd, go1_desc.kd)
    # Late ticks are skipped, not bunched: tick k starts at the first 10 ms mark after the previous one ended.
    slow = FakeClock(work=0.015)
    assert _loop(go1_desc, FakeRobot(slow, go1_desc.stance_pose), slow, config=LoopConfig(100.0, 2, 100)).run(
        0.0).ticks == 8  # 15 soft start and settle ticks at 20 ms each: 8 of them


def test_loop_stops_on_tilt_and_on_bad_readings(go1_desc):
    clock = FakeClock()
    tilted = quat_from_rotvec(np.array([math.radians(55), 0.0, 0.0]))
    robot = FakeRobot(clock, go1_desc.stance_pose, tilted)
    result = _loop(go1_desc, robot, clock).run(1.0)
    assert result.stop_reason == "tilt beyond 50 degrees" and result.ticks == 0
    assert len(robot.sent) == 1 and not robot.sent[0][1].any()
    pose = go1_desc.stance_pose.copy()
    pose[4] = np.nan
    result = _loop(go1_desc, FakeRobot(clock, pose), clock).run(1.0)
    assert result.stop_reason == "non-finite sensor reading"


def test_safety_clips_to_joint_limits_and_torque_band(go1_desc):
    desc = dataclasses.replace(go1_desc, kp=np.full(12, 20.0), kd=np.full(12, 1.0), torque_limit=np.full(12, 10.0),
                               joint_lower=np.full(12, -1.0), joint_upper=np.full(12, 0.5))
    safety = Safety(desc)
    q, dq = np.full(12, 0.1), np.full(12, 2.0)
    # Band around q: q + (+-10 + kd dq) / kp = [-0.3, 0.7]; joint range [-1, 0.5].
    targets = np.array([1.0, 0.6, 0.4, -0.2, -0.35, -2.0, 0.0, 0.1, 0.2, 0.3, 0.45, 0.5])
    out = safety.limit(targets, q, dq)
    np.testing.assert_allclose(out, [0.5, 0.5, 0.4, -0.2, -0.3, -0.3, 0.0, 0.1, 0.2, 0.3, 0.45, 0.5])
    assert safety.joint_clips == 3 and safety.torque_clips == 2
    assert np.all(np.abs(desc.kp * (out - q) - desc.kd * dq) <= 10.0 + 1e-9)
    # The settle integrates the stance error: 5/s * 5 ms * error, bounded by 0.3 rad.
    offset = np.zeros(12)
    q = desc.stance_pose - 0.1
    first = safety.settle_targets(offset, q, 0.005)
    np.testing.assert_allclose(offset, 0.0025)
    np.testing.assert_allclose(first, np.clip(desc.stance_pose + 0.0025, -1.0, 0.5))
    for _ in range(1000):
        safety.settle_targets(offset, q, 0.005)
    np.testing.assert_allclose(offset, 0.3)
    with pytest.raises(MetalocoError, match="closes a joint range"):
        Safety(desc, SafetyConfig(joint_margin=0.8))
    with pytest.raises(MetalocoError, match="max_tilt_deg"):
        SafetyConfig(max_tilt_deg=0.0)


# ---- the MuJoCo robot behind the interface --------------------------------------------------------------
def test_mujoco_robot_latency_gains_and_sensors():
    model = build_model(load_template("go1"))
    robot = MujocoRobot(model, SensorConfig(latency=0.01, foot_contact=True))
    assert robot.latency_steps == 2
    reading = robot.read_sensors()
    np.testing.assert_array_equal(reading.joint_pos, robot.data.qpos[7:19])
    np.testing.assert_allclose(reading.imu_acc, [0.0, 0.0, 9.81])  # at rest before any step
    target = robot.data.qpos[7:19] + 0.1
    before = robot.data.ctrl.copy()
    robot.send_targets(target, 50.0, 2.0)
    robot.sleep_until(robot.now() + 0.005)
    np.testing.assert_array_equal(robot.data.ctrl, before)  # one physics step: not yet
    robot.sleep_until(robot.now() + 0.005)
    np.testing.assert_array_equal(robot.data.ctrl, target)  # after 10 ms it acts, with the gains sent
    np.testing.assert_array_equal(robot.model.actuator_gainprm[:12, 0], 50.0)
    np.testing.assert_array_equal(robot.model.actuator_biasprm[:12, 1:3], [[-50.0, -2.0]] * 12)
    assert model.actuator_gainprm[0, 0] == load_template("go1").kp  # the caller's model keeps its gains
    assert robot.read_sensors().foot_contact.all()  # standing: four feet on the floor


def test_mujoco_robot_refuses_models_outside_the_contract():
    pendulum = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><joint type="hinge"/><geom size="0.1"/></body></worldbody></mujoco>')
    with pytest.raises(MetalocoError, match="free joint"):
        MujocoRobot(pendulum)
    with pytest.raises(MetalocoError, match="no FR_hip_joint"):
        describe_model(pendulum)


def test_mujoco_robot_accelerometer_reads_specific_force(go1_desc):
    """Dropped in the air, the base falls freely: the accelerometer reads (close to) zero; standing again, it
    reads g opposite to gravity, whatever the tilt."""
    model = build_model(load_template("go1"))
    robot = MujocoRobot(model, SensorConfig(foot_contact=True))
    robot.data.qpos[2] += 0.3
    mujoco.mj_forward(model, robot.data)
    robot.send_targets(go1_desc.stance_pose, go1_desc.kp, go1_desc.kd)
    robot.read_sensors()
    robot.sleep_until(0.1)
    falling = robot.read_sensors()
    assert np.linalg.norm(falling.imu_acc) < 0.05 and not falling.foot_contact.any()
    robot.sleep_until(2.0)
    robot.read_sensors()
    robot.sleep_until(2.1)
    standing = robot.read_sensors()
    assert standing.foot_contact.all()
    np.testing.assert_allclose(standing.imu_acc, -9.81 * standing.gravity, atol=0.05)


def test_soft_start_and_settle_bring_a_crouched_robot_to_its_stance(go1_desc):
    """From a crouch, the soft start and the settle's integral action end nearer the stance than PD alone holding
    it from the start (PD sags under the robot's weight), at the stance height."""
    reference = MujocoRobot(build_model(load_template("go1")))
    reference.send_targets(go1_desc.stance_pose, go1_desc.kp, go1_desc.kd)
    reference.sleep_until(1.5)
    sag = np.abs(reference.data.qpos[7:19] - go1_desc.stance_pose).mean()
    model = build_model(load_template("go1"))
    robot = MujocoRobot(model, SENSOR_PRESETS["realistic"])
    crouch = go1_desc.stance_pose + np.tile([0.0, 0.35, -0.7], 4)
    robot.data.qpos[7:19] = crouch
    robot.data.qpos[2] = go1_desc.foot_radius - go1_desc.foot_positions(crouch)[:, 2].mean()  # feet on the floor
    mujoco.mj_forward(model, robot.data)
    controller = Controller(POLICY, estimator=StateEstimator(go1_desc))
    loop = DeployLoop(robot, controller, Safety(go1_desc), robot, LoopConfig())
    result = loop.run(0.0)
    assert result.stop_reason is None and robot.fell is None and robot.now() == pytest.approx(1.5)
    assert np.abs(robot.data.qpos[7:19] - go1_desc.stance_pose).mean() < 0.6 * sag
    assert robot.data.qpos[2] == pytest.approx(go1_desc.nominal_height, abs=0.005)
    assert reference.data.qpos[2] < go1_desc.nominal_height - 0.02
    # The estimator followed the robot up from the crouch.
    assert controller.estimator.last.base_height == pytest.approx(robot.data.qpos[2], abs=0.005)


# ---- the shipped policy from simulated sensors -----------------------------------------------------------
@pytest.mark.parametrize("sensors,rate,every,contact", [("realistic", 200.0, 4, False), ("realistic", 200.0, 4, True),
                                                        ("ideal", 50.0, 1, False)])
def test_policy_walks_from_simulated_sensors(sensors, rate, every, contact):
    robot = load_template("go1")
    config = dataclasses.replace(SENSOR_PRESETS[sensors], foot_contact=contact)
    setup = EpisodeSetup(sensors=sensors, sensor_config=config, loop=LoopConfig(rate, every),
                         safety=SafetyConfig(soft_start=0.2, settle=0.2), seed=3)
    info = run_episode(build_model(robot), POLICY, constant(0.4, 0.0), 2.0, setup, robot.nominal_height)
    assert info["survived"] and info["steps"] == 100
    assert info["velocity_rms"] < 0.05 and info["height_rms"] < 0.01
    assert info["tracking_error"] < 0.1


def test_cli_play_with_realistic_sensors(tmp_path):
    result = CliRunner().invoke(app, ["play", "--robot", "go1", "--policy", POLICY, "--vx", "0.3", "--duration", "1",
                                      "--sensors", "realistic", "--json"])
    assert result.exit_code == 0, result.output
    info = json.loads(result.output)
    assert info["sensors"] == "realistic" and info["survived"] and info["steps"] == 50
    assert 0 < info["velocity_rms"] < 0.05
    bad = CliRunner().invoke(app, ["play", "--robot", "go1", "--policy", POLICY, "--sensors", "noisy"])
    assert bad.exit_code == 2 and "error: unknown sensors 'noisy'" in bad.output
