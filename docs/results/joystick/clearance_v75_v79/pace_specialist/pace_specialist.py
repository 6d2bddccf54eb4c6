"""Is the pace feasible on the generator's tall, narrow robots? A checkpoint warm-started on the pace alone, on the
training generator's robots whose stance height over half track exceeds RATIO (those the universal policies fall
on): the first 128 of its first 1,024 robots above it, with the checkpoint's own templates, layouts and seed.

    python pace_specialist.py CHECKPOINT OUT_DIR SAMPLES RATIO [NUM_ENVS]

docs/results.md, "### v75-v79": `python docs/results/joystick/clearance_v75_v79/pace_specialist/pace_specialist.py
docs/results/joystick/discount_stand_v66_v73/v74/checkpoint.pt runs/pace_spec 5000000 3.15`, then
`metaloco eval --policy runs/pace_spec/checkpoint.pt --protocol field --field-rows gait [--test-set layouts]`.
"""
import sys
from pathlib import Path

from metaloco.config import TrainConfig
from metaloco.learning import runner
from metaloco.learning.checkpoint import load_checkpoint
from metaloco.robots.generator import generate_robots

src, out, samples, ratio = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
cfg = TrainConfig.from_dict(load_checkpoint(src)["config"])
pool = generate_robots(list(cfg.templates), 1024, cfg.robot_seed, cfg.layouts, cfg.knee_spread)
narrow = [r for r in pool if r.support_ratios[1] > ratio][:128]
print(f"{len(narrow)} robots above {ratio} of {len(pool)}", flush=True)
runner.training_robots = lambda _cfg: narrow
cfg.num_robots = len(narrow)
cfg.init_from = src
cfg.total_samples = samples
cfg.env.joystick.gaits = ("pace",)
cfg.env.joystick.gait_share = 1.0
cfg.env.joystick.stand_share = 0.0
cfg.snapshot_minutes = ()
if len(sys.argv) > 5:
    cfg.env.num_envs = int(sys.argv[5])
runner.Trainer(cfg, Path(out)).train()
