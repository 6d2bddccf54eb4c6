"""The deploy loop: a fixed-rate loop around any robot (``read_sensors``, ``send_targets``) with the safety layer.

Each tick (``rate_hz``, the sensor and estimator rate) reads the sensors and feeds the estimator; every
``policy_every``-th tick the policy acts. The run goes soft start -> settle -> policy (see
``metaloco.deploy.safety``); a tilt, a non-finite reading or ``max_overruns`` overruns in a row end it in
damping. A tick overruns when its work ends after the next tick was due; the loop then skips to the next
tick still ahead instead of bunching late ticks together.

The robot and the clock are small protocols, so a simulator and a vendor SDK look alike to the loop
(``metaloco.deploy.sim_robot.MujocoRobot`` is both; on hardware the clock is ``WallClock``)::

    class Go1Robot:  # the shape of a vendor SDK adapter; docs/deployment.md has the full example
        def read_sensors(self) -> SensorReading: ...  # encoders, IMU, foot contact, mapped to canonical order
        def send_targets(self, q, kp, kd) -> None: ...  # 12 position targets and PD gains to the motor drivers

    loop = DeployLoop(Go1Robot(), controller, Safety(description), WallClock())
    result = loop.run(walk_seconds=10.0, command=Entry(0.0, vx=0.3, wz=0.0))  # metaloco.motion.commands.Entry
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from metaloco import MetalocoError
from metaloco.deploy.controller import Controller, RobotState
from metaloco.deploy.safety import Safety
from metaloco.deploy.sensors import SensorReading
from metaloco.motion.commands import Entry


class Robot(Protocol):
    def read_sensors(self) -> SensorReading | RobotState: ...

    def send_targets(self, q: np.ndarray, kp: np.ndarray, kd: np.ndarray) -> None: ...


class Clock(Protocol):
    def now(self) -> float: ...

    def sleep_until(self, t: float) -> None: ...


class WallClock:
    """Real time: ``time.perf_counter`` seconds; sleeps the remainder of each tick."""

    def now(self) -> float:
        return time.perf_counter()

    def sleep_until(self, t: float) -> None:
        delay = t - time.perf_counter()
        if delay > 0:
            time.sleep(delay)


@dataclass(frozen=True)
class LoopConfig:
    rate_hz: float = 200.0  # ticks per second: sensors read and estimator updated
    policy_every: int = 4  # ticks per policy action (200 / 4 = the policy's 50 Hz)
    max_overruns: int = 5  # consecutive overrun ticks that stop the robot

    def __post_init__(self) -> None:
        if not (self.rate_hz > 0 and self.policy_every >= 1 and self.max_overruns >= 1):
            raise MetalocoError("loop: rate_hz must be > 0, policy_every and max_overruns >= 1")

    @property
    def policy_hz(self) -> float:
        return self.rate_hz / self.policy_every


@dataclass
class LoopResult:
    ticks: int = 0
    policy_steps: int = 0
    overruns: int = 0  # ticks whose work ended after the next tick was due
    worst_tick: float = 0.0  # s, the longest tick's work
    stop_reason: str | None = None  # None: ran its course
    phases: dict[str, int] = field(default_factory=dict)  # ticks per phase


class DeployLoop:
    """Runs one robot: see the module docstring. ``on_tick(phase, reading)`` may return True to end the run."""

    def __init__(self, robot: Robot, controller: Controller, safety: Safety, clock: Clock | None = None,
                 config: LoopConfig | None = None):
        self.robot, self.controller, self.safety = robot, controller, safety
        self.clock = clock if clock is not None else WallClock()
        self.config = config or LoopConfig()

    def run(self, walk_seconds: float, command: Entry = Entry(0.0, 0.0, 0.0),
            on_tick: Callable[[str, SensorReading | RobotState], bool | None] | None = None) -> LoopResult:
        cfg, safety, ctrl = self.config, self.safety, self.controller
        period = 1.0 / cfg.rate_hz
        start_ticks = math.ceil(round(safety.config.soft_start / period, 6))
        settle_ticks = math.ceil(round(safety.config.settle / period, 6))
        walk_ticks = math.ceil(round(walk_seconds / period, 6))
        total = start_ticks + settle_ticks + walk_ticks
        result = LoopResult(phases={"soft_start": 0, "settle": 0, "policy": 0})
        start_pose: np.ndarray | None = None
        offset = np.zeros(12)  # the settle's integral action
        kp, kd = safety.robot.kp, safety.robot.kd
        late = 0
        t0 = self.clock.now()
        tick = 0
        while tick < total:
            began = self.clock.now()
            reading = self.robot.read_sensors()
            reason = safety.stop_reason(reading.joint_pos, reading.joint_vel, reading.gravity)
            if reason is not None:
                self.robot.send_targets(*safety.damping(reading.joint_pos))
                result.stop_reason = reason
                break
            if start_pose is None:
                start_pose = np.asarray(reading.joint_pos, dtype=np.float64).copy()
            phase = "soft_start" if tick < start_ticks else "settle" if tick < start_ticks + settle_ticks else "policy"
            result.phases[phase] += 1
            if phase != "policy":
                if isinstance(reading, SensorReading):
                    ctrl.observe(reading)
                if phase == "soft_start":
                    targets = safety.soft_start_targets(start_pose, tick * period)
                else:
                    targets = safety.settle_targets(offset, reading.joint_pos, period)
                self.robot.send_targets(targets, kp, kd)
            else:
                k = tick - start_ticks - settle_ticks
                if k == 0:
                    ctrl.reset()
                    ctrl.set_command(command.vx, command.vy, command.wz, command.gait)
                if k % cfg.policy_every == 0:
                    # A reading carries its own time stamp; a ground-truth state is stamped with the loop's clock.
                    raw = ctrl(reading, t=None if isinstance(reading, SensorReading) else began)
                    targets = safety.limit(raw, reading.joint_pos, reading.joint_vel)
                    self.robot.send_targets(targets, kp, kd)
                    result.policy_steps += 1
                elif isinstance(reading, SensorReading):
                    ctrl.observe(reading)
            result.ticks += 1
            if on_tick is not None and on_tick(phase, reading):
                result.stop_reason = "stopped by on_tick"
                break
            done = self.clock.now()
            result.worst_tick = max(result.worst_tick, done - began)
            tick += 1
            due = t0 + tick * period
            if done > due:
                result.overruns += 1
                late += 1
                if late >= cfg.max_overruns:
                    self.robot.send_targets(*safety.damping(reading.joint_pos))
                    result.stop_reason = f"{late} overruns in a row"
                    break
                tick = max(tick, math.ceil((done - t0) / period))  # skip the ticks already past
            else:
                late = 0
            self.clock.sleep_until(t0 + tick * period)
        return result
