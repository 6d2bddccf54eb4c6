"""Runtime controller: ONNX policy + gait clock + hidden state -> 12 joint targets (numpy + onnxruntime only).

Control loop at the policy's rate (50 Hz), PD at the robot's own rate::

    ctrl = Controller("policy.onnx", stance=desc.stance_pose)  # desc: the robot's RobotDescription
    ctrl.reset()
    ctrl.set_command(vx=0.5, vy=0.0, wz=0.0)  # and gait="walk", or gait="stand"; a zero command stands
    while running:
        targets = ctrl(RobotState(joint_pos=q, joint_vel=dq, base_height=h, base_lin_vel=v_b,
                                  base_ang_vel=w_b, gravity=g_b))  # canonical order FR, FL, RR, RL
        send_position_targets(targets)  # then wait for the next 20 ms tick

Vectors are in the base frame (x forward, y left, z up); joints follow the canonical convention (SPEC 3).

Gaits follow the training environment's rule (``LocomotionEnv.change_commands``): a new speed acts at once, a new
gait at the running gait's next instant with every foot on the ground, from its own such instant nearest the clock;
below the policy's ``stand_below`` the gait is ``stand``. Policies trained before gait commands know the trot only.
``state_from_qpos_qvel`` builds a RobotState from a MuJoCo free-base state of a canonical model.

A real robot measures neither base height nor base linear velocity: give the controller a state estimator
and pass what the robot measures instead (the estimator runs on every reading, the gait clock follows the
readings' time stamps)::

    desc = RobotDescription.load("robot.json")
    ctrl = Controller("policy.onnx", estimator=StateEstimator(desc), stance=desc.stance_pose)
    targets = ctrl(reading)  # a metaloco.deploy.sensors.SensorReading
    ctrl.observe(reading)  # between policy ticks: readings at a higher rate refine the estimate
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import onnxruntime as ort

from metaloco import MetalocoError
from metaloco.deploy.description import knees_of
from metaloco.deploy.estimator import Estimate, StateEstimator
from metaloco.deploy.sensors import SensorReading
from metaloco.motion.gait import Gait, start_clock, swing_lift, switch_due

# The ONNX formats this runtime reads: the second's joint targets are about the robot's own stance (``stance=``)
FORMAT, FORMAT_STANCE = "metaloco-onnx-1", "metaloco-onnx-2"


@dataclass
class RobotState:
    """What the controller needs from the robot each tick (canonical joint order, base-frame vectors)."""

    joint_pos: np.ndarray  # (12,) rad
    joint_vel: np.ndarray  # (12,) rad/s
    base_height: float  # m above the ground
    base_lin_vel: np.ndarray  # (3,) m/s, base frame
    base_ang_vel: np.ndarray  # (3,) rad/s, base frame
    gravity: np.ndarray  # (3,) unit gravity direction, base frame ((0, 0, -1) when level)


def quat_rotate_inverse(quat: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R(quat)^T v`` for a unit quaternion (w, x, y, z): a world vector in the body frame."""
    w, u = quat[0], np.asarray(quat[1:4])
    return v * (2 * w * w - 1) - 2 * w * np.cross(u, v) + 2 * u * np.dot(u, v)


def state_from_qpos_qvel(qpos: np.ndarray, qvel: np.ndarray) -> RobotState:
    """RobotState of a canonical MuJoCo model: free joint first, then the 12 leg joints in leg order.

    MuJoCo gives the free joint's linear velocity in the world frame and its angular velocity in the body frame.
    """
    qpos, qvel = np.asarray(qpos, dtype=np.float64), np.asarray(qvel, dtype=np.float64)
    quat = qpos[3:7]
    return RobotState(
        joint_pos=qpos[7:19], joint_vel=qvel[6:18], base_height=float(qpos[2]),
        base_lin_vel=quat_rotate_inverse(quat, qvel[0:3]), base_ang_vel=qvel[3:6],
        gravity=quat_rotate_inverse(quat, np.array([0.0, 0.0, -1.0])),
    )


class Controller:
    """Runs an exported policy (``metaloco export``): builds the training observation, keeps the clock and state."""

    def __init__(self, onnx_path: Path | str, threads: int = 1, estimator: StateEstimator | None = None,
                 latency: float = 0.0, knees: tuple[int, ...] | None = None, stance: np.ndarray | None = None):
        """``latency``: seconds from reading the sensors to the targets acting on the motors (measured once on
        the robot). The policy was trained without it; the observation's joint angles are predicted that far
        ahead (``q + dq * latency``), which keeps it walking where 10 ms unmodelled made weak robots fall.
        ``knees``: each leg's knee direction, -1 backward, +1 forward (``RobotDescription.knees``); a knees-forward
        leg's action and swing offsets are the knees-back ones with thigh and calf negated, as in training. ``stance``:
        the robot's 12 stance joint angles (``RobotDescription.stance_pose``), the zero action of a policy trained
        with each robot's stance as its offset (the metadata's ``stance_offset``; required there); the knees follow
        from its calf angles' signs where ``knees`` is not given, and must agree with them where it is. Neither
        given: every knee back."""
        if not (latency >= 0 and math.isfinite(latency)):
            raise MetalocoError(f"latency must be a finite number of seconds >= 0, got {latency}")
        self.estimator, self.latency = estimator, float(latency)
        path = Path(onnx_path)
        if not path.exists():
            raise MetalocoError(f"policy file not found: {path}")
        options = ort.SessionOptions()
        options.intra_op_num_threads = threads
        try:
            self.session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
        except Exception as err:  # onnxruntime raises its own exception classes per failure kind
            raise MetalocoError(f"{path} is not a loadable ONNX model: {err}") from err
        raw = self.session.get_modelmeta().custom_metadata_map.get("metaloco")
        if raw is None:
            raise MetalocoError(f"{path} has no metaloco metadata; export it with `metaloco export`")
        self.meta = meta = json.loads(raw)
        if meta.get("format") not in (FORMAT, FORMAT_STANCE):
            raise MetalocoError(f"{path} is of format {meta.get('format')!r}, which this runtime does not know "
                                f"({FORMAT} or {FORMAT_STANCE}); update metaloco")
        commands = meta.get("commands") or {"gaits": {meta["gait"]["name"]: meta["gait"]}, "stand_below": 0.0,
                                            "default_gait": meta["gait"]["name"]}
        # a gait's sway moves its switch points; policies exported before it had none
        self.gaits = {name: Gait(g["name"], float(g["period"]), float(g["duty"]), tuple(g["offsets"]),
                                 float(g.get("sway", 0.0)))
                      for name, g in commands["gaits"].items()}
        self.default_gait = self.gaits[commands["default_gait"]]
        self.stand_below = float(commands["stand_below"])
        self.dt = 1.0 / float(meta["control_rate_hz"])
        self.state_size = int(meta["state_size"])
        self.layout = [(e["name"], int(e["size"])) for e in meta["observation"]]
        if stance is not None:
            try:
                stance = np.array(stance, dtype=np.float64)  # a copy: the caller's array may change
            except (TypeError, ValueError) as err:
                raise MetalocoError(f"stance must be 12 finite joint angles: {err}") from err
            if stance.shape != (12,) or not np.isfinite(stance).all():
                raise MetalocoError(f"stance must be 12 finite joint angles, got {stance.tolist()}")
            stance_knees = knees_of(stance)
            if knees is not None and tuple(knees) != stance_knees:
                raise MetalocoError(f"knees {tuple(knees)} disagree with the stance's calf angles: {stance_knees}")
            knees = stance_knees
        knees = (-1, -1, -1, -1) if knees is None else tuple(knees)
        if len(knees) != 4 or any(k not in (-1, 1) for k in knees):
            raise MetalocoError(f"knees must be four of -1 (backward) or +1 (forward), got {knees}")
        mirror = np.array([m for k in knees for m in (1.0, -k, -k)])
        if meta["format"] == FORMAT_STANCE:
            if stance is None:
                raise MetalocoError(f"{path} acts about the robot's own stance: pass its 12 stance joint angles "
                                    "(stance=RobotDescription.stance_pose)")
            self.action_offset = stance
            self._layout_shift = stance  # the graph's targets have no offset
        else:
            offset = np.tile(np.asarray(meta["action_offset"], dtype=np.float64), 4)
            self.action_offset = offset * mirror
            self._layout_shift = self.action_offset - offset  # the graph's targets assume knees-back legs
        # older policies have no swing offset: their zero action holds the stance in swing too
        self.swing_offset = np.tile(np.asarray(meta.get("swing_offset", (0.0, 0.0, 0.0)), dtype=np.float64), 4) * mirror
        self.action_scale = float(meta["action_scale"])
        self.lateral = any(name == "vy_cmd" for name, _ in self.layout)
        self.command = (0.0, 0.0, 0.0)  # vx, vy, wz
        self.reset()

    def reset(self, gait_time: float = 0.0) -> None:
        """Start over: zero hidden state, gait clock at ``gait_time`` seconds from the next action on.

        Until the first action, the previous action is the one whose targets are the measured joint angles (as
        in training: the episode starts from a robot that was holding its pose). The estimator keeps its state:
        it tracks the robot, not the episode (reset it when the robot is placed anew).
        """
        self.state = np.zeros((1, self.state_size), dtype=np.float32)
        self.prev_action: np.ndarray | None = None
        self.time0 = float(gait_time)
        self.steps = 0
        self._t_start: float | None = None
        self.gait = self.default_gait
        self.pending: Gait | None = None
        self._armed = False
        self.clock_shift = 0.0  # the current gait's clock is gait_time + clock_shift (a switch moves it)
        self._last_clock: float | None = None

    def set_command(self, vx: float, vy: float = 0.0, wz: float = 0.0, gait: str | None = None) -> None:
        """Forward and lateral speed (m/s, base heading frame, y to the left), turning rate (rad/s) and gait from
        now on. ``gait`` None keeps the moving gait, and stands below the policy's threshold; "stand" stands."""
        vx, vy, wz = float(vx), float(vy), float(wz)
        if vy and not self.lateral:
            raise MetalocoError("this policy takes no lateral command (its observation has no vy_cmd)")
        if gait is not None and gait not in self.gaits:
            raise MetalocoError(f"this policy was not trained on the gait '{gait}'; it knows {', '.join(self.gaits)}")
        if gait is None:
            moving = self.pending or self.gait
            gait = self.default_gait.name if moving.name == "stand" else moving.name
            if self.stand_below > 0 and math.hypot(vx, vy) < self.stand_below and abs(wz) < self.stand_below:
                gait = "stand"
        if gait == "stand":
            vx = vy = wz = 0.0
        self.command = (vx, vy, wz)
        target = self.gaits[gait]
        if self.steps == 0:  # before the first action the gait starts at once, as an environment episode does
            self.gait, self.pending = target, None
            return
        self.pending = None if target is self.gait else target  # from standing it acts at the next tick
        self._armed = False  # a moving gait waits for a switch point after this tick, as the environment's does

    def _switch_gait(self, clock_time: float) -> None:
        """Take the pending gait if its switch is due at gait clock time ``clock_time`` (s): the running gait's
        clock passed one of its switch points since the last tick (the stand gait: always)."""
        if self.pending is None:
            return
        if not self._armed and self.gait.duty < 1.0:
            self._armed = True
            return
        now = (clock_time + self.clock_shift) / self.gait.period
        before = now if self._last_clock is None else (self._last_clock + self.clock_shift) / self.gait.period
        if switch_due(self.gait, before, now) > 0:
            cycles = float(start_clock(self.pending, now))  # in cycles, as the environment does
            self.clock_shift = cycles * self.pending.period - clock_time
            self.gait, self.pending = self.pending, None

    def phase_at(self, clock_time: float) -> np.ndarray | None:
        """The gait phase per leg at gait clock time ``clock_time`` (None while standing: all feet in stance)."""
        if self.gait.duty >= 1.0:
            return None
        return self.gait.phase(np.asarray(clock_time + self.clock_shift))

    @property
    def gait_time(self) -> float:
        """Gait clock of the next action when actions come one control period apart."""
        return self.time0 + self.steps * self.dt

    def gait_time_at(self, t: float | None) -> float:
        """Gait clock at time ``t`` of the caller's clock (None: ``gait_time``); the first action starts it."""
        if t is None:
            return self.gait_time
        if self._t_start is None:
            self._t_start = float(t) - self.steps * self.dt
        return self.time0 + float(t) - self._t_start

    def observe(self, reading: SensorReading) -> Estimate:
        """Feed one reading to the estimator (gait phase at its time; all feet in stance before the first action)."""
        if self.estimator is None:
            raise MetalocoError("sensor readings need a state estimator: "
                                "Controller(..., estimator=StateEstimator(...))")
        phase = None if self._t_start is None else self.phase_at(self.gait_time_at(reading.t))
        return self.estimator.update(reading, phase)

    def estimated_state(self, reading: SensorReading) -> RobotState:
        """The policy's view of a reading: encoders, gyro and attitude as measured, height and velocity estimated."""
        est = self.observe(reading)
        return RobotState(joint_pos=reading.joint_pos, joint_vel=reading.joint_vel, base_height=est.base_height,
                          base_lin_vel=est.base_lin_vel, base_ang_vel=reading.imu_gyro, gravity=reading.gravity)

    def observation(self, robot_state: RobotState | Mapping, t: float | None = None) -> np.ndarray:
        """The observation the policy was trained on (its layout), for this tick. A gait change that is due now
        takes effect here; the clock itself advances with the action (``__call__``)."""
        s = robot_state if isinstance(robot_state, RobotState) else RobotState(**robot_state)
        clock = self.gait_time_at(t)
        self._switch_gait(clock)
        self._last_clock = clock
        phase = self.phase_at(clock)
        phase = np.full(4, math.pi / 2) if phase is None else phase
        self._swing_shift = np.repeat(swing_lift(phase), 3) * self.swing_offset
        joint_pos = np.asarray(s.joint_pos, dtype=np.float64)
        if self.latency:
            joint_pos = joint_pos + self.latency * np.asarray(s.joint_vel, dtype=np.float64)
        parts = {
            "joint_pos": joint_pos, "joint_vel": s.joint_vel, "base_height": [s.base_height],
            "base_lin_vel": s.base_lin_vel, "base_ang_vel": s.base_ang_vel, "gravity": s.gravity,
            "v_cmd": [self.command[0]], "vy_cmd": [self.command[1]], "w_cmd": [self.command[2]],
            "cos_phase": np.cos(phase),
            "sin_phase": np.sin(phase), "prev_action": self._prev_action(s),
        }
        values = []
        for name, size in self.layout:
            v = np.asarray(parts[name], dtype=np.float32).reshape(-1)
            if v.shape != (size,):
                raise MetalocoError(f"robot state '{name}' has {v.size} values, expected {size}")
            values.append(v)
        return np.concatenate(values)

    def _prev_action(self, s: RobotState) -> np.ndarray:
        if self.prev_action is not None:
            return self.prev_action
        q = np.asarray(s.joint_pos, dtype=np.float64).reshape(-1)
        return (q - self.action_offset - self._swing_shift) / self.action_scale if q.shape == (12,) else q

    def __call__(self, robot_state: RobotState | SensorReading | Mapping, t: float | None = None) -> np.ndarray:
        """Joint position targets (12,) for this tick; advances the gait clock by one control period.

        A ``RobotState`` is ground truth, used as is; a ``SensorReading`` goes through the estimator and stamps
        the tick with its time. ``t``: this tick's time on the caller's clock (s), for control periods that are
        not the policy's.
        """
        if isinstance(robot_state, SensorReading):
            t = robot_state.t if t is None else t
            robot_state = self.estimated_state(robot_state)
        feed = {"obs": self.observation(robot_state, t)[None]}
        if self.state_size:
            feed["state"] = self.state
        out = self.session.run(None, feed)
        targets, self.prev_action = out[0][0] + self._layout_shift + self._swing_shift, out[1][0]
        if self.state_size:
            self.state = out[2]
        self.steps += 1
        return targets.astype(np.float64)
