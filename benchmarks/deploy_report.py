"""Deployment report (docs/deployment.md): the shipped policy through the deploy loop, from the simulator's state
beside simulated sensors through the state estimator, on the 40 unseen test robots and the imported corpus.

Each episode: a MujocoRobot from its ``home`` stance, soft start 1 s and settle 0.5 s, then ``--walk`` s of
walking at one speed command; survival over the whole walk (``metaloco.envs.falls``, or a safety stop), tracking
``|v_forward - v_cmd|`` and estimator errors (RMS of the 3-D base-velocity error, of the height error) over the
policy steps after ``--warmup`` s, before any fall. Results go to a JSON per part, so a long run can be cut into
parts of a few minutes (``--robots 0:10``), and ``--table`` prints the markdown of all parts found::

    .venv/bin/python benchmarks/deploy_report.py --set unseen --robots 0:5 --modes truth,realistic
    .venv/bin/python benchmarks/deploy_report.py --table
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from metaloco.deploy.loop import LoopConfig
from metaloco.deploy.play import EpisodeSetup, run_episode
from metaloco.deploy.safety import SafetyConfig
from metaloco.deploy.sensors import SENSOR_PRESETS
from metaloco.motion.commands import constant

POLICY = "metaloco/policies/gru/policy.onnx"
SPEEDS = (0.1, -0.1, 0.2, -0.2, 0.3, -0.3, 0.4, -0.4)
# The imported robots of the test corpus that fit the template (tests/test_corpus.py), with the options they need.
CORPUS = {
    "tests/assets/corpus/tq_go_style.xml": {},
    "tests/assets/corpus/tq_spot_style.xml": {},
    "tests/assets/corpus/tq_barkour_style.xml": {},
    "tests/assets/corpus/tq_heavy.xml": {},
    "tests/assets/corpus/tq_unitree_style.urdf": {},
    "tests/assets/corpus/tq_fixed_base.urdf": {},
    "tests/assets/corpus/tq_bad_inertia.urdf": {"balance_inertia": True},
    "tests/assets/corpus/tq_mesh_collision.urdf": {"primitives_only": True},
    "tests/assets/anymal_like.xml": {},
    "tests/assets/small_quadruped.urdf": {},
}
# The corpus models whose knees do not all point back (tests/test_corpus.py), for policies trained on every layout.
CORPUS_LAYOUTS = {
    "tests/assets/corpus/tq_anymal_style.xml": {},
    "tests/assets/corpus/tq_anymal_b_style.urdf": {},
    "tests/assets/corpus/tq_knees_inward.xml": {},
}
IMPORTED_SETS = {"imported": CORPUS, "imported_layouts": CORPUS_LAYOUTS}
SETS = ("unseen", *IMPORTED_SETS)
SAFETY = SafetyConfig()  # play's: 1 s soft start, 0.5 s settle
REALISTIC = SENSOR_PRESETS["realistic"]
IDEAL = SENSOR_PRESETS["ideal"]
# What the policy sees, as EpisodeSetup fields (sensors, sensor settings, loop, latency compensation).
MODES = {
    "truth": dict(sensors="truth"),
    "truth, 10 ms latency": dict(sensors="truth", sensor_config=dataclasses.replace(IDEAL, latency=0.01)),
    "ideal sensors + estimator": dict(sensors="ideal"),
    "realistic, no latency": dict(sensors="realistic", sensor_config=dataclasses.replace(REALISTIC, latency=0.0)),
    "realistic": dict(sensors="realistic"),
    "realistic + foot contact": dict(sensors="realistic",
                                     sensor_config=dataclasses.replace(REALISTIC, foot_contact=True)),
    "realistic, latency not compensated": dict(sensors="realistic", compensate_latency=False),
    "realistic, 5 ms latency": dict(sensors="realistic", sensor_config=dataclasses.replace(REALISTIC, latency=0.005)),
    "realistic, 20 ms latency": dict(sensors="realistic", sensor_config=dataclasses.replace(REALISTIC, latency=0.02)),
    "realistic, 40 ms latency": dict(sensors="realistic", sensor_config=dataclasses.replace(REALISTIC, latency=0.04)),
    "realistic, estimator at 50 Hz": dict(sensors="realistic", loop=LoopConfig(rate_hz=50.0, policy_every=1)),
    "realistic, policy at 40 Hz": dict(sensors="realistic", loop=LoopConfig(rate_hz=200.0, policy_every=5)),
    "realistic, policy at 25 Hz": dict(sensors="realistic", loop=LoopConfig(rate_hz=200.0, policy_every=8)),
}
MODE_KEYS = {"truth": "truth", "truth10": "truth, 10 ms latency", "ideal": "ideal sensors + estimator",
             "noise": "realistic, no latency", "realistic": "realistic", "contact": "realistic + foot contact",
             "uncomp": "realistic, latency not compensated", "lat5": "realistic, 5 ms latency",
             "lat20": "realistic, 20 ms latency", "lat40": "realistic, 40 ms latency",
             "est50": "realistic, estimator at 50 Hz", "pol40": "realistic, policy at 40 Hz",
             "pol25": "realistic, policy at 25 Hz"}


def robot_models(name: str, policy: str) -> list[tuple[str, object, float]]:
    """(name, canonical MjModel, nominal height) of the set: 'unseen' (40 generated test robots, disjoint from the
    training robots in ``robots.json`` beside the exported ``policy``) or imported corpus models ('imported': knees
    back; 'imported_layouts': the other layouts)."""
    if name == "unseen":
        from metaloco.evaluation.robots import unseen_robot_set
        from metaloco.robots.mjcf import build_model

        robots_file = Path(policy).with_name("robots.json")
        if not robots_file.is_file():
            raise SystemExit(f"error: {robots_file} not found: the unseen set is checked against the policy's "
                             "training robots (copy its run's robots.json beside the .onnx)")
        training = json.loads(robots_file.read_text())
        return [(r.name, build_model(r), r.nominal_height) for r in unseen_robot_set(training)]
    from metaloco.robots.importer import import_robot

    out = []
    for path, options in IMPORTED_SETS[name].items():
        result = import_robot(path, **options)
        out.append((result.spec.name, result.model, result.spec.nominal_height))
    return out


def run_part(policy: str, robot_set: str, start: int, stop: int, modes: list[str], speeds: tuple[float, ...],
             walk: float, warmup: float) -> dict:
    robots = robot_models(robot_set, policy)[start:stop]
    episodes = []
    began = time.time()
    for name, model, height in robots:
        for mode in modes:
            for i, v in enumerate(speeds):
                setup = EpisodeSetup(**MODES[mode], safety=SAFETY, seed=i)
                info = run_episode(model, policy, constant(v, 0.0), walk, setup, height, warmup=warmup)
                episodes.append({"robot": name, "mode": mode, "v": v, **{k: info[k] for k in (
                    "survived", "fall_cause", "tracking_error", "velocity_rms", "height_rms", "torque_clips")}})
        print(f"{name}: {time.time() - began:.0f} s", flush=True)
    return {"policy": policy, "set": robot_set, "robots": [r[0] for r in robots], "modes": modes,
            "speeds": list(speeds), "walk": walk,
            "warmup": warmup, "wall_s": time.time() - began, "machine": f"{os.cpu_count()} CPUs, {platform.machine()}",
            "episodes": episodes}


def _mean_worst(values: list[float], scale: float = 1.0, digits: int = 3) -> str:
    return f"{scale * np.mean(values):.{digits}f} ({scale * np.max(values):.{digits}f})" if values else "-"


def tables(parts: list[dict]) -> str:
    """Markdown per robot set: survival and tracking per mode, and the estimator's error during trot at +-0.4 m/s.

    Tracking is over surviving episodes, its worst the worst robot's mean; estimator errors are per surviving
    episode at +-0.4 m/s (a fall is no trot), mean (worst episode).
    """
    lines = []
    for robot_set in SETS:
        eps = [e for p in parts if p["set"] == robot_set for e in p["episodes"]]
        if not eps:
            continue
        lines += [f"### {robot_set} robots ({len({e['robot'] for e in eps})})", "",
                  "| what the policy sees | commands m/s | episodes | survival | tracking m/s | "
                  "velocity RMS m/s at +-0.4 | height RMS mm at +-0.4 | falls |", "|---|---|---|---|---|---|---|---|"]
        for mode in MODES:
            m = [e for e in eps if e["mode"] == mode]
            if not m:
                continue
            alive = [e for e in m if e["survived"]]
            per_robot = {r: np.mean([e["tracking_error"] for e in alive if e["robot"] == r]) for r in
                         {e["robot"] for e in alive}}
            fast = [e for e in alive if abs(e["v"]) == 0.4 and e["velocity_rms"] is not None]
            fallen = [f"{e['robot']} {e['v']:+.1f} ({e['fall_cause']})" for e in m if not e["survived"]]
            falls = ", ".join(fallen) if len(fallen) <= 4 else f"{len(fallen)}, e.g. {', '.join(fallen[:3])}"
            speeds = sorted({abs(e["v"]) for e in m})
            commands = f"+-{speeds[0]:g}" + (f"..{speeds[-1]:g}" if len(speeds) > 1 else "")
            lines.append(
                f"| {mode} | {commands} | {len(m)} | {np.mean([e['survived'] for e in m]):.3f} | "
                f"{np.mean([e['tracking_error'] for e in alive]):.3f} ({max(per_robot.values()):.3f}) | "
                f"{_mean_worst([e['velocity_rms'] for e in fast])} | "
                f"{_mean_worst([e['height_rms'] for e in fast], 1000.0, 1)} | {falls or 'none'} |")
        lines.append("")
    return "\n".join(lines)


def timing(calls: int = 2000) -> dict:
    """Microseconds per call of the runtime's parts on Go1 readings from a realistic-sensor walk."""
    from metaloco.deploy.controller import Controller
    from metaloco.deploy.estimator import StateEstimator
    from metaloco.deploy.safety import Safety
    from metaloco.deploy.sim_robot import MujocoRobot, describe_model
    from metaloco.robots.mjcf import build_model
    from metaloco.robots.spec import load_template

    model = build_model(load_template("go1"))
    desc = describe_model(model)
    robot = MujocoRobot(model, REALISTIC)
    readings = []
    for k in range(calls):
        robot.sleep_until((k + 1) * 0.005)
        readings.append(robot.read_sensors())
    estimator, safety = StateEstimator(desc), Safety(desc)
    controller = Controller(POLICY, estimator=StateEstimator(desc), stance=desc.stance_pose)
    out = {}
    began = time.perf_counter()
    for r in readings:
        estimator.update(r)
    out["estimator update"] = (time.perf_counter() - began) / calls * 1e6
    began = time.perf_counter()
    for r in readings:
        targets = controller(r)
    out["controller call (estimator + observation + ONNX policy)"] = (time.perf_counter() - began) / calls * 1e6
    began = time.perf_counter()
    for r in readings:
        safety.limit(targets, r.joint_pos, r.joint_vel)
    out["safety limit"] = (time.perf_counter() - began) / calls * 1e6
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", choices=SETS, default="unseen")
    parser.add_argument("--robots", default=":", help="slice of the set, START:STOP")
    parser.add_argument("--modes", default="truth,truth10,ideal,noise,realistic",
                        help="comma-separated keys: " + ", ".join(f"{k} ({v})" for k, v in MODE_KEYS.items()))
    parser.add_argument("--speeds", default=",".join(str(v) for v in SPEEDS))
    parser.add_argument("--walk", type=float, default=5.0, help="seconds of walking per episode")
    parser.add_argument("--warmup", type=float, default=1.0, help="seconds of the walk before measuring")
    parser.add_argument("--policy", default=POLICY, help="exported policy (.onnx)")
    parser.add_argument("--out", type=Path, default=Path("docs/results/deployment"),
                        help="results folder; each policy gets a subfolder named after the policy's folder")
    parser.add_argument("--table", action="store_true", help="print the tables of every part in --out")
    parser.add_argument("--timing", action="store_true", help="time the runtime's parts per call")
    args = parser.parse_args()
    if args.timing:
        for name, us in timing().items():
            print(f"{name}: {us:.0f} us")
        return
    out = args.out / Path(args.policy).parent.name
    if args.table:
        parts = [json.loads(p.read_text()) for p in sorted(out.glob("*.json"))]
        print(tables(parts))
        return
    keys = [m.strip() for m in args.modes.split(",")]
    unknown = [m for m in keys if m not in MODE_KEYS]
    if unknown:
        parser.error(f"unknown modes {unknown}; known: {', '.join(MODE_KEYS)}")
    modes = [MODE_KEYS[k] for k in keys]
    start, _, stop = args.robots.partition(":")
    part = run_part(args.policy, args.set, int(start or 0), int(stop) if stop else 10**6, modes,
                    tuple(float(v) for v in args.speeds.split(",")), args.walk, args.warmup)
    out.mkdir(parents=True, exist_ok=True)
    tag = f"{args.set}_{args.robots.replace(':', '-')}_{'_'.join(keys)}"
    path = out / f"{tag}.json"
    episodes = ",\n".join(json.dumps(e) for e in part.pop("episodes"))  # one episode a line
    path.write_text(json.dumps(part)[:-1] + f', "episodes": [\n{episodes}\n]}}\n')
    print(f"wrote {path} ({part['wall_s']:.0f} s)")


if __name__ == "__main__":
    main()
