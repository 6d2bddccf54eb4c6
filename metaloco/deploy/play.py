"""Play: drive one robot (any MJCF/URDF or metaloco robot) with an exported policy through the deploy loop.

This is the deployment path end to end, in plain ``mujoco.mj_step``: the policy is exported to ONNX and run by
the Controller inside ``DeployLoop`` (soft start, safety layer, fixed rate) on a ``MujocoRobot``. What the
policy sees (``sensors``):

- ``truth``: the simulator's state, as in training;
- ``ideal``: exact encoders and IMU through the state estimator (base height and velocity estimated);
- ``realistic``: noisy, biased, quantized sensors and a control latency (``SENSOR_PRESETS``) through the estimator.

Starts from the ``home`` stance keyframe; the walk (``duration``) follows the soft start and settle, under a command
timeline (``metaloco.motion.commands``; its times count from the walk's start). ``terrain`` puts the robot on a
field scene (``metaloco.terrain.scenes``: the protocol's floors, the feature 0.5 m ahead). Falls follow
``metaloco.envs.falls`` at every physics step; a safety stop (tilt) counts as a fall.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from metaloco import MetalocoError
from metaloco.deploy.controller import Controller
from metaloco.deploy.estimator import EstimatorConfig, StateEstimator
from metaloco.deploy.loop import DeployLoop, LoopConfig
from metaloco.deploy.safety import Safety, SafetyConfig
from metaloco.deploy.sensors import SENSOR_PRESETS, SensorConfig
from metaloco.deploy.sim_robot import MujocoRobot, describe_model
from metaloco.motion.commands import Timeline, command_at
from metaloco.sim.view import scene_option
from metaloco.terrain.scenes import Terrain

VIDEO_SIZE = (640, 480)
VIDEO_FPS = 50
SENSOR_MODES = ("truth", *SENSOR_PRESETS)


@dataclass(frozen=True)
class EpisodeSetup:
    """How one simulated deployment runs: sensors, loop rates, safety and estimator settings."""

    sensors: str = "truth"  # truth | ideal | realistic
    sensor_config: SensorConfig | None = None  # overrides the preset named by ``sensors`` (not with truth)
    loop: LoopConfig = LoopConfig()
    safety: SafetyConfig = SafetyConfig()
    estimator: EstimatorConfig = EstimatorConfig()
    compensate_latency: bool = True  # the controller predicts joint angles over the sensors' latency
    seed: int = 0  # sensor noise and biases

    def __post_init__(self) -> None:
        if self.sensors not in SENSOR_MODES:
            raise MetalocoError(f"unknown sensors '{self.sensors}'; known: {', '.join(SENSOR_MODES)}")


def run_episode(model: mujoco.MjModel, onnx_path: Path | str, commands: Timeline, duration: float,
                setup: EpisodeSetup = EpisodeSetup(), nominal_height: float | None = None,
                on_step: Callable[[MujocoRobot], bool | None] | None = None, warmup: float = 0.0) -> dict:
    """One walk of ``duration`` s after the soft start on a canonical model; survival, tracking, estimator error.

    ``on_step(robot)`` runs after each policy action is sent (video frames); when it returns True the walk ends
    there (the robot got where it was going). Errors are over the policy steps
    from ``warmup`` s into the walk until a fall: tracking ``|v_forward - vx|`` in the heading frame and
    ``|yaw rate - wz|`` against the command in force, and for the estimator the RMS of the base velocity error
    (3-D norm) and of the height error, as the policy saw them.
    """
    desc = describe_model(model)
    truth = setup.sensors == "truth"
    sensors = setup.sensor_config or SENSOR_PRESETS["ideal" if truth else setup.sensors]
    robot = MujocoRobot(model, sensors, seed=setup.seed, ground_truth=truth, nominal_height=nominal_height)
    estimator = None if truth else StateEstimator(desc, setup.estimator)
    controller = Controller(onnx_path, estimator=estimator,
                            latency=sensors.latency if setup.compensate_latency else 0.0, knees=desc.knees,
                            stance=desc.stance_pose)
    tick_physics = 1.0 / setup.loop.rate_hz / model.opt.timestep
    if abs(tick_physics - round(tick_physics)) > 1e-6:
        raise MetalocoError(f"the loop rate {setup.loop.rate_hz:g} Hz is not a whole number of physics steps "
                            f"({model.opt.timestep:g} s)")
    loop = DeployLoop(robot, controller, Safety(desc, setup.safety), robot, setup.loop)
    speeds, yaw_rates, vel_err, height_err, speed_err, yaw_err = [], [], [], [], [], []
    policy_ticks = 0
    warmup_ticks = round(warmup * setup.loop.rate_hz)
    ended = False

    def on_tick(phase: str, reading) -> bool:
        nonlocal policy_ticks, ended
        if phase != "policy":
            return False
        if policy_ticks % setup.loop.policy_every == 0:
            d = robot.data
            vx, wz = command_at(commands, policy_ticks / setup.loop.rate_hz)[1:3]
            if robot.fell is None and policy_ticks >= warmup_ticks:
                w, x, y, z = d.qpos[3:7]
                yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
                speeds.append(math.cos(yaw) * d.qvel[0] + math.sin(yaw) * d.qvel[1])
                yaw_rates.append(float(d.qvel[5]))
                speed_err.append(abs(speeds[-1] - vx))
                yaw_err.append(abs(yaw_rates[-1] - wz))
                if estimator is not None:
                    true = robot.true_state()
                    vel_err.append(float(np.sum((estimator.last.base_lin_vel - true.base_lin_vel) ** 2)))
                    height_err.append((estimator.last.base_height - true.base_height) ** 2)
            if on_step is not None and on_step(robot):
                ended = True
                return True
        policy_ticks += 1
        entry = command_at(commands, policy_ticks / setup.loop.rate_hz)  # for the next action
        controller.set_command(entry.vx, entry.vy, entry.wz, entry.gait)
        return False

    result = loop.run(duration, commands[0], on_tick)
    stopped = result.stop_reason if not ended else None
    fell_cause = robot.fell or (f"safety stop: {stopped}" if stopped else None)
    fell_at = robot.fell_at if robot.fell else (robot.now() if stopped else None)
    return {
        "sensors": setup.sensors, "steps": result.policy_steps, "duration": result.policy_steps * controller.dt,
        "commands": [c._asdict() for c in commands], "survived": fell_cause is None, "fell_at": fell_at,
        "fall_cause": fell_cause, "tracking_error": float(np.mean(speed_err)) if speed_err else float("nan"),
        "yaw_rate_error": float(np.mean(yaw_err)) if yaw_err else float("nan"),
        "mean_forward_speed": float(np.mean(speeds)) if speeds else float("nan"),
        "mean_yaw_rate": float(np.mean(yaw_rates)) if yaw_rates else float("nan"),
        "velocity_rms": float(np.sqrt(np.mean(vel_err))) if vel_err else None,
        "height_rms": float(np.sqrt(np.mean(height_err))) if height_err else None,
        "torque_clips": loop.safety.torque_clips, "joint_clips": loop.safety.joint_clips,
        "overruns": result.overruns, "soft_start_s": setup.safety.soft_start + setup.safety.settle,
    }


def play(robot_path: Path | str, policy_path: Path | str, commands: Timeline, duration: float,
         video: Path | None = None, sensors: str = "truth", terrain: Terrain | None = None, seed: int = 0) -> dict:
    """Simulate ``duration`` seconds of walking under the ``commands`` timeline, on ``terrain`` (default: the flat
    plane; ``seed`` draws a random kind's layout); returns survival and tracking.

    ``policy_path``: a checkpoint (exported here) or an exported ``.onnx``.
    """
    from metaloco.robots.importer import load_robot_model, load_robot_spec

    if video is not None and Path(video).suffix.lower() not in (".mp4", ".gif"):
        raise MetalocoError(f"video must be .mp4 or .gif, got {video}")
    if video is not None and not Path(video).parent.is_dir():
        raise MetalocoError(f"the folder of {video} does not exist")
    flat = terrain is None or terrain.kind == "flat"
    setup = EpisodeSetup(sensors=sensors, seed=seed, estimator=EstimatorConfig(flat_ground=flat))
    if terrain is None or terrain.kind == "flat":
        robot, model = load_robot_model(robot_path)
    else:
        from metaloco.terrain.floor import set_heights, with_field
        from metaloco.terrain.scenes import FIELD_GRID

        robot, spec = load_robot_spec(robot_path)
        model = with_field(spec, FIELD_GRID)
        set_heights(model, terrain.heights(robot.nominal_height, FIELD_GRID, np.random.default_rng(seed)))
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home") < 0:
        raise MetalocoError(f"robot model {robot_path} has no 'home' keyframe")
    renderer, camera, frames, option = None, None, [], scene_option(model)
    if video is not None:
        renderer = mujoco.Renderer(model, VIDEO_SIZE[1], VIDEO_SIZE[0])
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        camera.trackbodyid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base")
        camera.distance, camera.elevation, camera.azimuth = 4.0 * robot.leg_length + 0.5, -20.0, 120.0

    def frame(sim: MujocoRobot) -> None:
        renderer.update_scene(sim.data, camera, scene_option=option)
        frames.append(renderer.render())

    with tempfile.TemporaryDirectory() as tmp:
        onnx_path = Path(policy_path)
        if onnx_path.suffix != ".onnx":
            from metaloco.deploy.export import export_onnx

            onnx_path = Path(tmp) / "policy.onnx"
            export_onnx(policy_path, onnx_path)
        info = run_episode(model, onnx_path, commands, duration, setup, robot.nominal_height,
                           frame if renderer is not None else None)
    if renderer is not None:
        renderer.close()
        _write_video(frames, Path(video))
    return {"robot": robot.name, "terrain": terrain.name if terrain else "flat", **info,
            "video": str(video) if video else None, "frames": len(frames)}


def _write_video(frames: list[np.ndarray], path: Path) -> None:
    import imageio.v2 as imageio

    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        if path.suffix.lower() == ".gif":
            imageio.mimsave(tmp, frames, duration=1000.0 / VIDEO_FPS, loop=0)
        else:
            imageio.mimsave(tmp, frames, fps=VIDEO_FPS, macro_block_size=1)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
