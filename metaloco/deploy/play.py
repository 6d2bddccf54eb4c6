"""Play: drive one robot (any MJCF/URDF or metaloco robot) with an exported policy through the Controller.

This is the deployment path end to end, in plain ``mujoco.mj_step``: the policy is exported to ONNX, the
Controller reads the robot state from MjData like it would from a real robot's estimator, and its targets
go to the model's PD position actuators. Starts from the ``home`` stance keyframe.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import mujoco
import numpy as np

from metaloco import MetalocoError
from metaloco.deploy.controller import Controller, state_from_qpos_qvel
from metaloco.envs.falls import cause_name, contacts_above_feet, fall_code
from metaloco.sim.view import scene_option

VIDEO_SIZE = (640, 480)
VIDEO_FPS = 50


def play(robot_path: Path | str, policy_path: Path | str, vx: float, wz: float, duration: float,
         video: Path | None = None) -> dict:
    """Simulate ``duration`` seconds under command (vx, wz); returns survival and speed tracking."""
    from metaloco.deploy.export import export_onnx
    from metaloco.robots.importer import load_robot_model

    if video is not None and Path(video).suffix.lower() not in (".mp4", ".gif"):
        raise MetalocoError(f"video must be .mp4 or .gif, got {video}")
    if video is not None and not Path(video).parent.is_dir():
        raise MetalocoError(f"the folder of {video} does not exist")
    robot, model = load_robot_model(robot_path)
    with tempfile.TemporaryDirectory() as tmp:
        export_onnx(policy_path, Path(tmp) / "policy.onnx")
        controller = Controller(Path(tmp) / "policy.onnx")
    substeps = max(1, round(controller.dt / model.opt.timestep))
    data = mujoco.MjData(model)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key < 0:
        raise MetalocoError(f"robot model {robot_path} has no 'home' keyframe")
    mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_forward(model, data)
    controller.reset()
    controller.set_command(vx, wz)
    renderer, camera, frames, option = None, None, [], scene_option(model)
    if video is not None:
        renderer = mujoco.Renderer(model, VIDEO_SIZE[1], VIDEO_SIZE[0])
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        camera.trackbodyid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base")
        camera.distance, camera.elevation, camera.azimuth = 4.0 * robot.leg_length + 0.5, -20.0, 120.0
    steps = max(1, round(duration / controller.dt))
    fell_at, fall_cause, speeds, yaw_rates = None, None, [], []
    for step in range(steps):
        data.ctrl[:] = controller(state_from_qpos_qvel(data.qpos, data.qvel))
        touched = np.zeros((substeps, model.nsensordata))
        for k in range(substeps):
            mujoco.mj_step(model, data)
            touched[k] = data.sensordata
        if not np.isfinite(data.qpos).all():
            raise MetalocoError("the simulation diverged (non-finite state)")
        w, x, y, z = data.qpos[3:7]
        yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        speeds.append(math.cos(yaw) * data.qvel[0] + math.sin(yaw) * data.qvel[1])
        yaw_rates.append(float(data.qvel[5]))
        base_touch, legs_touch = contacts_above_feet(touched)
        code = int(fall_code(base_touch.any(0), legs_touch.any(0), data.qpos[3:7], np.float64(data.qpos[2]),
                             robot.nominal_height))
        if fell_at is None and code:
            fell_at, fall_cause = (step + 1) * controller.dt, cause_name(code)
        if renderer is not None:
            renderer.update_scene(data, camera, scene_option=option)
            frames.append(renderer.render())
    if renderer is not None:
        renderer.close()
        _write_video(frames, Path(video))
    alive = steps if fell_at is None else max(1, round(fell_at / controller.dt))
    return {
        "robot": robot.name, "steps": steps, "duration": steps * controller.dt, "vx_cmd": vx, "wz_cmd": wz,
        "survived": fell_at is None, "fell_at": fell_at, "fall_cause": fall_cause,
        # over the steps before a fall: what the robot did while it walked
        "tracking_error": float(np.mean(np.abs(np.array(speeds[:alive]) - vx))),
        "mean_forward_speed": float(np.mean(speeds)),
        "mean_yaw_rate": float(np.mean(yaw_rates)), "video": str(video) if video else None, "frames": len(frames),
    }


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
