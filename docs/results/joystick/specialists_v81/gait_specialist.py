"""A gait specialist: a checkpoint warm-started on one gait alone, on the training generator's robots whose support
ratio RATIO_INDEX (0: stance height over half the wheelbase, 1: over half the track) exceeds RATIO, those the
universal policies fall on at that gait: the first 128 of its first 1,024 robots above it, with the checkpoint's own
templates, layouts and seed. Its checkpoint teaches the gait to a universal run (``--set cloning.specialists=...``).
Every draw is the gait; a zero command still stands (the joystick's ``stand_below``). The run's robots are the script's
(``robots.json``), not its config's: ``metaloco train --resume`` of it would draw the config's robots instead.

    python gait_specialist.py GAIT CHECKPOINT OUT_DIR SAMPLES RATIO_INDEX RATIO [NUM_ENVS]

docs/results.md, "### v81-v89": the pace specialist, `python docs/results/joystick/specialists_v81/gait_specialist.py
pace docs/results/joystick/clearance_v75_v79/v76/checkpoint.pt runs/spec_pace 5000000 1 3.15`; the bound's, `bound
... runs/spec_bound 5000000 0 2.8`.
"""
import sys
from dataclasses import replace
from pathlib import Path

from metaloco.config import TrainConfig
from metaloco.learning import runner
from metaloco.learning.checkpoint import load_checkpoint
from metaloco.robots.generator import generate_robots

gait, src, out, samples = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
index, ratio = int(sys.argv[5]), float(sys.argv[6])
cfg = TrainConfig.from_dict(load_checkpoint(src)["config"])
pool = generate_robots(list(cfg.templates), 1024, cfg.robot_seed, cfg.layouts, cfg.knee_spread)
chosen = [r for r in pool if r.support_ratios[index] > ratio][:128]
print(f"{len(chosen)} robots with support ratio {index} above {ratio} of {len(pool)}", flush=True)
runner.training_robots = lambda _cfg: chosen
cfg.num_robots = len(chosen)
cfg.init_from = src
cfg.total_samples = samples
cfg.env.joystick = replace(cfg.env.joystick, gaits=(gait,), gait_share=1.0, stand_share=0.0)  # checked as a config
cfg.snapshot_minutes = ()
if len(sys.argv) > 7:
    cfg.env.num_envs = int(sys.argv[7])
runner.Trainer(cfg, Path(out)).train()
