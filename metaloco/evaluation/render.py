"""Videos: test robots walking side by side, each rendered offscreen with a tracking camera, tiles in one frame.

The robots run in one LocomotionEnv with pinned slots and a fixed command, under the deterministic policy. A
robot that falls starts again from its reference (the env's reset), which the video shows as it happens.
Frames are drawn every other control step (25 fps of a 50 Hz policy), 320x240 per robot, up to 4 per row.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import torch

from metaloco import MetalocoError
from metaloco.envs.config import EnvConfig, RandomizationConfig, TerrainConfig
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.evaluation.protocols import trunk_body
from metaloco.learning.policies import ActorCritic
from metaloco.robots.spec import RobotSpec
from metaloco.sim.backend import MujocoCpuBackend
from metaloco.sim.view import scene_option

TILE_W, TILE_H = 320, 240
COLUMNS = 4
STEPS_PER_FRAME = 2
FORMATS = (".mp4", ".gif")


def _label(tile: np.ndarray, text: str) -> np.ndarray:
    from PIL import Image, ImageDraw

    image = Image.fromarray(tile)
    draw = ImageDraw.Draw(image)
    draw.rectangle((0, 0, TILE_W, 16), fill=(0, 0, 0))
    draw.text((4, 2), text, fill=(255, 255, 255))
    return np.asarray(image)


@torch.no_grad()
def render_video(policy: ActorCritic, env_cfg: EnvConfig, robots: list[RobotSpec], models: list[mujoco.MjModel],
                 vx: float, duration: float, out: Path, progress: bool = False, vy: float = 0.0, wz: float = 0.0,
                 gait: str | None = None) -> dict:
    """Write ``out`` (.mp4 or .gif) of the robots under command ``(vx, vy, wz, gait)`` (gait None: the policy's
    own); returns frames, size and fps."""
    import imageio.v2 as imageio

    from metaloco.evaluation.field import Task, supported
    from metaloco.motion.commands import check_command, constant
    from metaloco.motion.reference import gait_index

    out = Path(out)
    if out.suffix not in FORMATS:
        raise MetalocoError(f"--out must end in {' or '.join(FORMATS)}, got '{out.name}'")
    if not out.parent.exists():
        raise MetalocoError(f"the folder of {out} does not exist")
    if not 0 < duration <= 60:
        raise MetalocoError(f"--duration {duration} is out of range (0..60 s)")
    check_command(vx, wz, vy, gait)
    why = supported(Task("render", "lateral" if vy else "forward", constant(vx, wz, vy, gait), duration), env_cfg)
    if why is not None:
        raise MetalocoError(f"this policy cannot take that command ({why.removeprefix('not supported: ')})")
    label = f"vx {vx:+.2f}" + (f" vy {vy:+.2f}" if vy else "") + (f" wz {wz:+.2f}" if wz else "") + (
        f" {gait}" if gait else "")
    n = len(robots)
    steps = round(duration / env_cfg.policy_dt)
    cfg = replace(env_cfg, num_envs=n, episode_length=steps, seed=0, randomization=RandomizationConfig(),
                  terrain=TerrainConfig())
    env = LocomotionEnv(robots, cfg, models=models, backend=MujocoCpuBackend(models, cfg.threads),
                        robot_assignment=list(range(n)))
    renderers = [mujoco.Renderer(m, TILE_H, TILE_W) for m in models]
    datas = [mujoco.MjData(m) for m in models]
    options = [scene_option(m) for m in models]
    cameras = []
    for robot, model in zip(robots, models):
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        cam.trackbodyid = trunk_body(model)
        cam.distance = 1.6 * (robot.base_size[0] + robot.leg_length)
        cam.azimuth, cam.elevation = 120.0, -20.0
        cameras.append(cam)
    cols = min(n, COLUMNS)
    rows = math.ceil(n / cols)
    fps = round(1.0 / (cfg.policy_dt * STEPS_PER_FRAME))
    tmp = out.with_name(f".{out.stem}.tmp{out.suffix}")
    writer = (imageio.get_writer(tmp, format="FFMPEG", fps=fps, macro_block_size=8) if out.suffix == ".mp4"
              else imageio.get_writer(tmp, format="GIF", duration=1000 / fps, loop=0))
    frames = 0
    try:
        env.set_commands(torch.full((n,), float(vx)), torch.full((n,), float(wz)), torch.full((n,), float(vy)),
                         torch.full((n,), -1 if gait is None else gait_index(gait)))
        obs = env.reset()
        state = torch.zeros(n, policy.actor_state_size)
        for t in range(steps):
            action, state = policy.actor_step(obs, state)
            obs, _, _, _ = env.step(action)
            if t % STEPS_PER_FRAME:
                continue
            canvas = np.zeros((rows * TILE_H, cols * TILE_W, 3), dtype=np.uint8)
            for i, (renderer, data, cam, option) in enumerate(zip(renderers, datas, cameras, options)):
                data.qpos[:] = env.qpos[i].double().numpy()
                mujoco.mj_forward(models[i], data)
                renderer.update_scene(data, cam, scene_option=option)
                tile = _label(renderer.render(), f"{robots[i].name}  {label}")
                r, c = divmod(i, cols)
                canvas[r * TILE_H:(r + 1) * TILE_H, c * TILE_W:(c + 1) * TILE_W] = tile
            writer.append_data(canvas)
            frames += 1
        writer.close()
        os.replace(tmp, out)
    finally:
        writer.close()
        tmp.unlink(missing_ok=True)
        for renderer in renderers:
            renderer.close()
        env.close()
    return {"out": str(out), "frames": frames, "width": cols * TILE_W, "height": rows * TILE_H, "fps": fps,
            "robots": [r.name for r in robots], "vx": vx, "vy": vy, "wz": wz, "gait": gait, "duration": duration}
