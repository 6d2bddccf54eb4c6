"""The field test's terrain rows through the deployment path (``eval --protocol field --sensors ideal|realistic``).

Each episode is ``deploy.play.run_episode`` on the robot's model with the row's scene: the exported policy in the
Controller, the state estimator fed by simulated sensors, the deploy loop's soft start and safety layer, plain
MuJoCo stepping. The walk is scored as the batched protocol scores it (``evaluation.field.terrain_row``): success
is getting ``TERRAIN_DISTANCE`` m ahead without a fall within ``TERRAIN_SECONDS`` of walking, and the episode
ends there. A safety stop counts as a fall by tilt. One episode at a time in Python: about 0.3 s of wall clock
per simulated second on the 2-core machine.
"""

from __future__ import annotations

import copy
import math
import tempfile
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np

from metaloco.deploy.estimator import EstimatorConfig
from metaloco.deploy.play import EpisodeSetup, run_episode
from metaloco.deploy.sim_robot import MujocoRobot
from metaloco.envs.falls import CAUSES
from metaloco.evaluation.field import (
    FIELD_SPEED,
    TERRAIN_DISTANCE,
    TERRAIN_SECONDS,
    Task,
    Traces,
    field_tasks,
    terrain_row,
)
from metaloco.motion.commands import constant
from metaloco.robots.spec import RobotSpec
from metaloco.terrain.floor import set_heights
from metaloco.terrain.scenes import FIELD_GRID

POLICY_DT = 0.02


def deployed_terrain_rows(policy_path: Path | str, robots: list[RobotSpec], models: list[mujoco.MjModel],
                          field_models: list[mujoco.MjModel], sensors: str, per_row: int, seed: int = 0,
                          advance: Callable[[int], None] | None = None, tasks: list[Task] | None = None) -> dict:
    """The terrain rows (default: all, ``tasks`` names some) with ``per_row`` episodes each (robots in turn, at
    least one per robot) through the deploy path with ``sensors``; ``policy_path`` a checkpoint (exported here) or
    an ``.onnx``."""
    tasks = tasks or [t for t in field_tasks() if t.group == "terrain"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        onnx_path = Path(policy_path)
        if onnx_path.suffix != ".onnx":
            from metaloco.deploy.export import export_onnx

            onnx_path = Path(tmp) / "policy.onnx"
            export_onnx(policy_path, onnx_path)
        for t, task in enumerate(tasks):
            parts, heights = [], []
            for e in range(max(per_row, len(robots))):
                r = e % len(robots)
                episode_seed = seed + 1000 * t + e
                model = models[r]
                if task.terrain.kind != "flat":
                    model = copy.copy(field_models[r])
                    set_heights(model, task.terrain.heights(robots[r].nominal_height, FIELD_GRID,
                                                            np.random.default_rng(episode_seed)))
                setup = EpisodeSetup(sensors=sensors, seed=episode_seed,
                                     estimator=EstimatorConfig(flat_ground=task.terrain.kind == "flat"))
                parts.append(_walk(model, onnx_path, setup, robots[r].nominal_height))
                heights.append(robots[r].nominal_height)
                if advance is not None:
                    advance(1)
            rows.append(terrain_row(task, Traces.concat(parts), np.array(heights), 0.0))
    return {"sensors": sensors, "rows": rows}


def _walk(model: mujoco.MjModel, onnx_path: Path, setup: EpisodeSetup, h0: float) -> Traces:
    """One terrain walk's traces (one episode, a sample per policy step until it ended)."""
    steps = round(TERRAIN_SECONDS / POLICY_DT)
    xy, vx, wz = np.zeros((1, steps, 2)), np.zeros((1, steps)), np.zeros((1, steps))
    alive = np.zeros((1, steps), dtype=bool)
    count = 0

    def on_step(robot: MujocoRobot) -> bool:
        nonlocal count
        if count >= steps:
            return True
        d = robot.data
        w, x, y, z = d.qpos[3:7]
        yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        xy[0, count] = d.qpos[:2]
        vx[0, count] = math.cos(yaw) * d.qvel[0] + math.sin(yaw) * d.qvel[1]
        wz[0, count] = d.qvel[5]
        alive[0, count] = robot.fell is None
        count += 1
        return robot.fell is not None or d.qpos[0] >= TERRAIN_DISTANCE

    info = run_episode(model, onnx_path, constant(FIELD_SPEED, 0.0), TERRAIN_SECONDS, setup, h0, on_step)
    code = 0
    if not info["survived"]:
        cause = info["fall_cause"]
        code = 1 + (CAUSES.index(cause) if cause in CAUSES else CAUSES.index("tilt"))
        alive[0, count - 1:] = False
    zeros = np.zeros((1, steps))
    return Traces(POLICY_DT, xy=xy, vx=vx, wz=wz, height=zeros, feet_clearance=np.zeros((1, steps, 4)),
                  v_cmd=np.full((1, steps), FIELD_SPEED), w_cmd=zeros, vy=zeros, vy_cmd=zeros,
                  contact=np.zeros((1, steps, 4)), ref_contact=np.zeros((1, steps, 4)), alive=alive,
                  fall_code=np.array([code]))
