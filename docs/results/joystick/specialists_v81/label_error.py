"""How far a universal policy's actions lie from a gait specialist's labels on the policy's own states: the field
test's gait row ROW (default gait/pace/0.2) on the 40 knees-back test robots, the specialist labelling each step as
PPO's reference term does (``TeacherLabels``, its recurrent state carried along). Per robot group, those tall for
their track (stance height over half track above 3.15) and the rest: the mean squared action difference over the
steps before a fall (actions in the policy's units, 12 joints) and the row's survival.

    python label_error.py SPECIALIST CHECKPOINT [CHECKPOINT ...] [--row ROW]

docs/results.md, "### v81-v89": `python docs/results/joystick/specialists_v81/label_error.py
docs/results/joystick/specialists_v81/spec_pace/checkpoint.pt
docs/results/joystick/specialists_v81/v84/checkpoint.pt`.
"""
import argparse

import numpy as np
import torch

from metaloco.evaluation.evaluate import select_robots
from metaloco.evaluation.field import run_field, scene_models, select_tasks
from metaloco.learning.checkpoint import load_checkpoint, policy_from_checkpoint
from metaloco.learning.cloning import CloningConfig, Teacher, TeacherLabels, cloned_gaits, teacher_knowledge
from metaloco.robots.spec import RobotSpec

TALL = 3.15

parser = argparse.ArgumentParser()
parser.add_argument("specialist")
parser.add_argument("checkpoints", nargs="+")
parser.add_argument("--row", default="gait/pace/0.2")
args = parser.parse_args()

source = load_checkpoint(args.specialist)
teacher_policy, teacher_cfg = policy_from_checkpoint(source)
layouts = {RobotSpec.from_dict(r).layout for r in source["robots"]}
teacher = Teacher(teacher_policy.requires_grad_(False), teacher_cfg.env, teacher_knowledge(teacher_cfg.env, layouts),
                  first=True)
tasks = select_tasks((args.row,))


class LabelError:
    """The policy as ``run_field`` steps it, keeping its last action, and the ``on_step`` that compares it with the
    specialist's label (``on_step`` sees the step before the physics)."""

    def __init__(self, policy, num_robots: int):
        self.policy, self.actor_state_size = policy, policy.actor_state_size
        self.labels = TeacherLabels((teacher,), cloned_gaits(CloningConfig(), warm_started=True))
        self.error, self.steps = np.zeros(num_robots), np.zeros(num_robots)
        self.action = None

    def to(self, device):
        self.policy.to(device)
        return self

    def actor_step(self, obs, state):
        self.action, state = self.policy.actor_step(obs, state)
        return self.action, state

    def __call__(self, jobs, t, env, obs, state, alive):
        if t == 0:  # a new batch: the specialist's state sized to it
            self.labels.states = None
        label, labeller = self.labels(env, obs, torch.full((env.num_envs,), t == 0))
        mine = (alive & (labeller == 0)).numpy()
        diff = ((self.action - label) ** 2).mean(1).numpy()
        for k, job in enumerate(jobs):
            if mine[k]:
                self.error[job.robot] += diff[k]
                self.steps[job.robot] += 1


for path in args.checkpoints:
    data = load_checkpoint(path)
    policy, cfg = policy_from_checkpoint(data)
    if cfg.env.layout != teacher_cfg.env.layout:
        raise SystemExit(f"{path}: its observation is not the specialist's")
    robots, models, _ = select_robots(data["robots"])
    tall = np.array([r.support_ratios[1] > TALL for r in robots])
    probe = LabelError(policy, len(robots))
    with torch.no_grad():
        result = run_field(probe, cfg.env, robots, models, scene_models(robots), tasks=tasks, on_step=probe)
    falls = {fr["robot"]: fr["rows"].get(args.row, 0) for fr in result["fallen_robots"]}
    survived = np.array([1 - falls.get(r.name, 0) for r in robots], dtype=float)
    print(path)
    for name, group in (("tall", tall), ("others", ~tall)):
        mse = probe.error[group].sum() / max(probe.steps[group].sum(), 1)
        print(f"  {name} ({group.sum()} robots): label error {mse:.4f}, survival {survived[group].mean():.3f}")
