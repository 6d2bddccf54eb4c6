"""Drive a robot from the keyboard in MuJoCo's viewer (``metaloco play --interactive``), through the deploy loop.

Keys: up / down change the forward speed, left / right the turning rate, a / d the lateral speed (a: left), space
stands (a zero command), 1-6 pick the gait (``GAIT_NAMES``: trot, stand, walk, pace, bound, pronk). The command
and the measured speeds print twice a second. The simulation runs at real time on the MuJoCo model as ``play``
builds it, with the policy exported to ONNX and run by the Controller (what a robot would run).

Where no display exists (no ``DISPLAY`` or ``WAYLAND_DISPLAY`` on Linux) it says so in one line: the scripted
``play --commands`` timeline covers headless use.
"""

from __future__ import annotations

import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

from metaloco import MetalocoError
from metaloco.motion.commands import VX_LIMIT, VY_LIMIT, WZ_LIMIT
from metaloco.motion.gait import GAIT_NAMES

VX_STEP, VY_STEP, WZ_STEP = 0.1, 0.1, 0.1  # per key press
KEY_UP, KEY_DOWN, KEY_LEFT, KEY_RIGHT, KEY_SPACE = 265, 264, 263, 262, 32  # GLFW key codes, as the viewer passes
KEY_A, KEY_D, KEY_1 = 65, 68, 49
PRINT_EVERY_S = 0.5


@dataclass(frozen=True)
class Joystick:
    """The command the keys have set: speeds and a gait (None: the policy's own, standing at a zero command)."""

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0
    gait: str | None = None

    def describe(self) -> str:
        return (f"command vx {self.vx:+.1f} m/s, vy {self.vy:+.1f} m/s, wz {self.wz:+.1f} rad/s, "
                f"gait {self.gait or 'auto'}")


def press(stick: Joystick, key: int) -> Joystick:
    """The command after pressing ``key`` (unknown keys change nothing)."""
    def clip(v: float, limit: float) -> float:
        return round(max(-limit, min(limit, v)), 6)

    moving = stick.gait if stick.gait != "stand" else None
    if key == KEY_UP:
        return replace(stick, vx=clip(stick.vx + VX_STEP, VX_LIMIT), gait=moving)
    if key == KEY_DOWN:
        return replace(stick, vx=clip(stick.vx - VX_STEP, VX_LIMIT), gait=moving)
    if key == KEY_LEFT:
        return replace(stick, wz=clip(stick.wz + WZ_STEP, WZ_LIMIT), gait=moving)
    if key == KEY_RIGHT:
        return replace(stick, wz=clip(stick.wz - WZ_STEP, WZ_LIMIT), gait=moving)
    if key == KEY_A:
        return replace(stick, vy=clip(stick.vy + VY_STEP, VY_LIMIT), gait=moving)
    if key == KEY_D:
        return replace(stick, vy=clip(stick.vy - VY_STEP, VY_LIMIT), gait=moving)
    if key == KEY_SPACE:
        return Joystick(gait="stand")
    if KEY_1 <= key < KEY_1 + len(GAIT_NAMES):
        gait = GAIT_NAMES[key - KEY_1]
        return Joystick(gait="stand") if gait == "stand" else replace(stick, gait=gait)
    return stick


def has_display() -> bool:
    """Whether a window can open here (Linux needs an X or Wayland display; other systems have one)."""
    return not sys.platform.startswith("linux") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def drive(robot_path: Path | str, policy_path: Path | str) -> None:
    """Open the viewer on the robot and drive it from the keyboard until the window closes."""
    if not has_display():
        raise MetalocoError("no display here: `play --interactive` needs a window (use --commands for a scripted "
                            "drive, --video to watch it)")
    import mujoco.viewer

    from metaloco.deploy.controller import Controller
    from metaloco.deploy.loop import DeployLoop, LoopConfig
    from metaloco.deploy.safety import Safety, SafetyConfig
    from metaloco.deploy.sensors import SENSOR_PRESETS
    from metaloco.deploy.sim_robot import MujocoRobot, describe_model
    from metaloco.robots.importer import load_robot_model

    robot, model = load_robot_model(robot_path)
    with tempfile.TemporaryDirectory() as tmp:
        onnx_path = Path(policy_path)
        if onnx_path.suffix != ".onnx":
            from metaloco.deploy.export import export_onnx

            onnx_path = Path(tmp) / "policy.onnx"
            export_onnx(policy_path, onnx_path)
        desc = describe_model(model)
        controller = Controller(onnx_path, knees=desc.knees, stance=desc.stance_pose)
        sim = MujocoRobot(model, SENSOR_PRESETS["ideal"], ground_truth=True, nominal_height=robot.nominal_height)
        loop = DeployLoop(sim, controller, Safety(desc, SafetyConfig()), sim, LoopConfig())
        state = {"stick": Joystick(), "changed": True}

        def on_key(key: int) -> None:
            state["stick"] = press(state["stick"], key)
            state["changed"] = True

        with mujoco.viewer.launch_passive(model, sim.data, key_callback=on_key) as viewer:
            start, last_print = time.monotonic(), -math.inf

            def on_tick(phase: str, reading) -> bool:
                nonlocal last_print
                if phase == "policy" and state["changed"]:
                    stick = state["stick"]
                    try:
                        controller.set_command(stick.vx, stick.vy, stick.wz, stick.gait)
                        state["applied"] = stick
                    except MetalocoError as err:  # a command this policy was not trained on: keep the last one
                        print(f"ignored: {err}", flush=True)
                        state["stick"] = state.get("applied", Joystick())
                    state["changed"] = False
                now = sim.now()
                if now - last_print >= PRINT_EVERY_S:
                    d = sim.data
                    w, x, y, z = d.qpos[3:7]
                    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
                    vx = math.cos(yaw) * d.qvel[0] + math.sin(yaw) * d.qvel[1]
                    vy = -math.sin(yaw) * d.qvel[0] + math.cos(yaw) * d.qvel[1]
                    print(f"{state['stick'].describe()} | gait now {controller.gait.name} | measured vx {vx:+.2f}, "
                          f"vy {vy:+.2f}, wz {d.qvel[5]:+.2f}" + (f" | fell: {sim.fell}" if sim.fell else ""),
                          flush=True)
                    last_print = now
                viewer.sync()
                ahead = now - (time.monotonic() - start)
                if ahead > 0:
                    time.sleep(ahead)  # real time
                return not viewer.is_running()

            loop.run(3600.0, on_tick=on_tick)
