"""Reference playback: how well each gait's reference can be followed with no policy at all, its own joint angles
(leg IK of the reference feet) sent as the PD targets, on 40 unseen test robots at one speed.

It tells a reference that no body can follow from a policy that has not learned to follow it: the steps a robot
stays up (of ``--steps``), the imitation reward per step, the mean |forward speed - command| and how far the base
sits below its nominal height while up, per gait. ``--test-set`` picks the robots (``eval --test-set``: default,
layouts, mixed); ``--no-sway`` holds every base on its stance centre (``Gait.sway`` 0), for comparison;
``--weight-borne`` adds the PD offsets that make the stance legs carry the robot's weight
(``reference.gravity_offsets``, reference cloning's ``CloningConfig.weight_borne``)::

    .venv/bin/python benchmarks/reference_playback.py [--speed 0.2] [--steps 250] [--gaits walk,pace] \
        [--test-set layouts] [--no-sway] [--weight-borne]
"""

from __future__ import annotations

import argparse
import dataclasses

import torch

from metaloco.config import preset
from metaloco.envs.locomotion import LocomotionEnv
from metaloco.evaluation.evaluate import select_robots
from metaloco.motion import gait as gait_module
from metaloco.motion.gait import GAIT_NAMES


def playback(gait: str, speed: float, steps: int, test_set: str,
             weight_borne: bool = False) -> tuple[float, float, float, float, float]:
    """(mean steps alive, share alive at the end, reward per step alive, tracking error alive, base height below
    nominal alive) of ``gait`` on the 40 robots of ``test_set``."""
    robots, models, _ = select_robots([], 40, test_set=test_set)
    n = len(robots)
    cfg = preset("laptop_joystick").env
    cfg = dataclasses.replace(cfg, num_envs=n, episode_length=steps + 1,
                              randomization=dataclasses.replace(cfg.randomization, enabled=False),
                              joystick=dataclasses.replace(cfg.joystick, change_share=0.0))
    env = LocomotionEnv(robots, cfg, models=models, robot_assignment=list(range(n)))
    command = 0.0 if gait == "stand" else speed
    env.set_commands(torch.full((n,), command), torch.zeros(n),
                     gait=torch.full((n,), GAIT_NAMES.index(gait)))
    env.reset()
    alive, life, total, error, sink = torch.ones(n, dtype=torch.bool), torch.zeros(n), 0.0, 0.0, 0.0
    try:
        for _ in range(steps):
            _, reward, _, info = env.step(env.reference_action(weight_borne))
            total += float((reward * alive).sum())
            error += float(((env.qvel[:, 0] - command).abs() * alive).sum())  # no turning: heading stays +x
            sink += float(((env.params.nominal_height - env.qpos[:, 2]) * alive).sum())  # flat floor: z is height
            life += alive.float()
            alive &= ~info["fell"]
    finally:
        env.close()
    lived = float(life.sum())
    return float(life.mean()), float(alive.float().mean()), total / lived, error / lived, sink / lived


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--speed", type=float, default=0.2)
    parser.add_argument("--steps", type=int, default=250)
    parser.add_argument("--gaits", default=",".join(GAIT_NAMES))
    parser.add_argument("--test-set", default="default")
    parser.add_argument("--no-sway", action="store_true")
    parser.add_argument("--weight-borne", action="store_true")
    args = parser.parse_args()
    if args.no_sway:
        for name, gait in gait_module.GAITS.items():
            gait_module.GAITS[name] = dataclasses.replace(gait, sway=0.0)
    chosen = (("no sway", args.no_sway), ("weight borne", args.weight_borne))
    options = "".join(f", {name}" for name, on in chosen if on)
    print(f"| gait ({args.speed} m/s, {args.test_set} test set{options}) | steps alive (of {args.steps}) | alive at "
          "the end | reward per step | tracking error [m/s] | base below nominal [m] |\n|---|---|---|---|---|---|")
    for gait in args.gaits.split(","):
        life, alive, reward, error, sink = playback(gait, args.speed, args.steps, args.test_set, args.weight_borne)
        print(f"| {gait} | {life:.1f} | {alive:.2f} | {reward:.3f} | {error:.3f} | {sink:.4f} |")


if __name__ == "__main__":
    main()
