"""What the recurrent state knows about the ground (``metaloco probe``).

The actor is blind: its observation holds no height scan, so its recurrent state is its only way to know the
ground beyond what the current joint angles and base orientation show. This module measures that, on the field
test's terrain rows (``PROBE_ROWS``: flat ground, and stairs and slopes up and down at their three lowest levels;
the field's 4 m walk at 0.4 m/s, the unseen robots):

- **A linear probe.** Ridge regression from the actor's recurrent state, and for comparison from the observation
  the policy acted on at the same step, to two properties of the ground:

  - ``grade``: the ground's rise per metre under the robot now (the ground under its front feet minus under its
    rear feet, over their distance along its heading);
  - ``scene_grade``: the scene's mean rise per metre (stairs: the step height over the tread, slopes: the tangent
    of the angle; negative down, 0 on flat ground), on the samples where all four feet stand on the feature. It is
    a property of the scene, not of the instant: on a tread the feet stand level whatever the staircase, and only
    what the robot met before tells the one from the other.

  The probe is fitted on the episodes of the even-numbered robots and scored (R^2) on the others': robots and
  episodes it never saw. A state that scores above the observation holds what the policy learnt of the ground
  from the steps before.
- **Memory removed.** The rows again with the recurrent state zeroed before every step. Flat ground is the
  control: what the policy loses without memory anywhere, against what it loses on the ground it must remember.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from metaloco import MetalocoError
from metaloco.envs.math import roll_pitch_yaw
from metaloco.evaluation.field import EPISODES_PER_ROW, Job, Task, run_field, select_tasks
from metaloco.learning.policies import ActorCritic
from metaloco.terrain.scenes import SLOPE_KINDS, START, TREAD, Terrain

PROBED_KINDS = ("flat", "stairs_up", "stairs_down", "slope_up", "slope_down")  # the kinds with a mean grade
MIN_RUN = 0.1  # m: feet closer than this along the heading (a robot turned across its path) give no grade
PROBE_ROWS = ("terrain/flat", *(f"terrain/{kind}/{level:g}" for kind, levels in
                                (("stairs_up", (0.05, 0.1, 0.2)), ("stairs_down", (0.05, 0.1, 0.2)),
                                 ("slope_up", (5.0, 10.0, 15.0)), ("slope_down", (5.0, 10.0, 15.0)))
                                for level in levels))
TARGETS = ("grade", "scene_grade")
SAMPLE_EVERY = 5  # control steps between the samples the probe keeps (neighbouring steps say the same)
RIDGE = 1e-3  # ridge penalty, times the number of samples, on standardized inputs


class Memoryless:
    """A policy whose recurrent state is zeroed before every step: the same weights without memory."""

    def __init__(self, policy: ActorCritic):
        self.policy = policy
        self.actor_state_size = policy.actor_state_size

    def to(self, device) -> Memoryless:
        self.policy.to(device)
        return self

    def actor_step(self, obs: torch.Tensor, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.policy.actor_step(obs, torch.zeros_like(state))


def scene_grade(terrain: Terrain, h0: float) -> float:
    """The scene's mean rise per metre along the walk (module docstring); 0 for flat ground."""
    if terrain.kind == "flat":
        return 0.0
    rise = math.tan(math.radians(terrain.level)) if terrain.kind in SLOPE_KINDS else terrain.feature_height(h0) / TREAD
    return -rise if terrain.kind.endswith("_down") else rise


def ground_grade(env, feet_pos: torch.Tensor) -> torch.Tensor:
    """(B,) the ground's rise per metre from the rear feet to the front feet (``feet_pos`` (B, 4, 3), world); NaN
    where they lie less than ``MIN_RUN`` apart along the heading."""
    _, _, yaw = roll_pitch_yaw(env.qpos[:, 3:7])
    heading = torch.stack([torch.cos(yaw), torch.sin(yaw)], -1)
    ground = env.ground.height(feet_pos[..., :2])  # (B, 4); legs FR, FL, RR, RL
    front, rear = feet_pos[:, :2, :2].mean(1), feet_pos[:, 2:, :2].mean(1)
    run = ((front - rear) * heading).sum(-1)
    rise = ground[:, :2].mean(1) - ground[:, 2:].mean(1)
    return torch.where(run >= MIN_RUN, rise / run.clamp(min=MIN_RUN), torch.nan)


class _Samples:
    """The probe's samples, gathered by ``run_field``'s ``on_step``."""

    def __init__(self, tasks: list[Task], h0: np.ndarray):
        self.tasks, self.h0 = tasks, h0
        self.state: list[np.ndarray] = []
        self.obs: list[np.ndarray] = []
        self.targets: dict[str, list[np.ndarray]] = {t: [] for t in TARGETS}
        self.on_feature: list[np.ndarray] = []
        self.robot: list[np.ndarray] = []

    def __call__(self, jobs: list[Job], t: int, env, obs: torch.Tensor, state: torch.Tensor,
                 alive: torch.Tensor) -> None:
        if t % SAMPLE_EVERY or t == 0:
            return
        keep = alive.numpy()
        robot = np.array([j.robot for j in jobs])
        feet = env.feet_pos
        self.state.append(state.numpy()[keep])
        self.obs.append(obs[:, :env.obs_dim].numpy()[keep])  # the actor's part (the critic's height scan follows)
        self.targets["grade"].append(ground_grade(env, feet).numpy()[keep])
        scene = np.array([scene_grade(self.tasks[j.task].terrain, self.h0[j.robot]) for j in jobs])
        self.targets["scene_grade"].append(scene[keep])
        flat = np.array([self.tasks[j.task].terrain.kind == "flat" for j in jobs])
        self.on_feature.append(((feet[..., 0].min(1).values.numpy() > START) | flat)[keep])
        self.robot.append(robot[keep])

    def arrays(self) -> dict[str, np.ndarray]:
        if not self.state:
            raise MetalocoError("the probe gathered no samples: every robot fell within its first steps")
        return {"state": np.concatenate(self.state), "obs": np.concatenate(self.obs),
                "on_feature": np.concatenate(self.on_feature), "robot": np.concatenate(self.robot),
                **{t: np.concatenate(v) for t, v in self.targets.items()}}


def ridge_r2(x_train: np.ndarray, y_train: np.ndarray, x_test: np.ndarray, y_test: np.ndarray,
             penalty: float = RIDGE) -> float | None:
    """R^2 on the test samples of a ridge regression fitted on the training samples (inputs standardized by the
    training samples' mean and deviation, an intercept); None where the test target does not vary."""
    mean, std = x_train.mean(0), x_train.std(0) + 1e-6
    a, b = (x_train - mean) / std, (x_test - mean) / std
    y_mean = y_train.mean()
    weights = np.linalg.solve(a.T @ a + penalty * len(a) * np.eye(a.shape[1]), a.T @ (y_train - y_mean))
    residual = y_test - (b @ weights + y_mean)
    total = ((y_test - y_test.mean()) ** 2).sum()
    return float(1.0 - (residual ** 2).sum() / total) if total > 0 else None


def probe_fit(samples: dict[str, np.ndarray]) -> dict[str, dict[str, float]]:
    """Per target: R^2 on the odd-numbered robots' samples of the probe from the state, from the observation and
    from both, fitted on the even-numbered robots' (None where either side has fewer than two samples), and the
    sample counts."""
    out = {}
    inputs = {"state": samples["state"], "observation": samples["obs"],
              "both": np.concatenate([samples["state"], samples["obs"]], 1)}
    for target in TARGETS:
        y = samples[target].astype(np.float64)
        use = np.isfinite(y) & (samples["on_feature"] if target == "scene_grade" else True)
        train, test = use & (samples["robot"] % 2 == 0), use & (samples["robot"] % 2 == 1)
        enough = train.sum() >= 2 and test.sum() >= 2
        out[target] = {source: ridge_r2(x[train].astype(np.float64), y[train], x[test].astype(np.float64), y[test])
                       if enough else None for source, x in inputs.items()}
        out[target]["train_samples"], out[target]["test_samples"] = int(train.sum()), int(test.sum())
    return out


@torch.no_grad()
def probe_memory(policy: ActorCritic, env_cfg, robots, models, field_models, seed: int = 0,
                 per_row: int = EPISODES_PER_ROW, rows: tuple[str, ...] = PROBE_ROWS, bar=None) -> dict:
    """The probe and the memory-removed rows (module docstring), JSON-able."""
    tasks = select_tasks(rows)
    other = sorted({t.name for t in tasks if t.group != "terrain" or t.terrain.kind not in PROBED_KINDS})
    if other:
        raise MetalocoError(f"the probe runs flat ground, stairs and slopes, whose grade it knows; not "
                            f"{', '.join(other)}")
    if len(robots) < 2:
        raise MetalocoError("the probe needs two test robots at least (it fits on one half and scores on the other)")
    h0 = np.array([r.nominal_height for r in robots])
    samples = _Samples(tasks, h0)
    advance, describe = (bar.advance, bar.describe) if bar is not None else (None, None)
    with_memory = run_field(policy, env_cfg, robots, models, field_models, seed, advance=advance, describe=describe,
                            per_row=per_row, tasks=tasks, on_step=samples)
    without = run_field(Memoryless(policy), env_cfg, robots, models, field_models, seed, advance=advance,
                        describe=describe, per_row=per_row, tasks=tasks)
    table = [{"name": a["name"], "success": a["success"], "success_memoryless": b["success"]}
             for a, b in zip(with_memory["rows"], without["rows"])]
    return {"rows": table, "probe": probe_fit(samples.arrays()), "robots": len(robots),
            "state_size": policy.actor_state_size, "sample_every": SAMPLE_EVERY}


def r2_text(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def probe_markdown(result: dict, source: str) -> str:
    lines = [f"# What the recurrent state knows about the ground: {source}", "",
             f"{result['robots']} robots; a ridge probe fitted on the even-numbered robots, R^2 on the others "
             f"(every {result['sample_every']}th control step).", "",
             "| target | from the recurrent state | from the observation | from both | test samples |",
             "|---|---|---|---|---|"]
    for target, r in result["probe"].items():
        lines.append(f"| {target} | {r2_text(r['state'])} | {r2_text(r['observation'])} | {r2_text(r['both'])} | "
                     f"{r['test_samples']} |")
    lines += ["", "| row | success | success, state zeroed every step |", "|---|---|---|"]
    lines += [f"| {r['name']} | {r['success']:.3f} | {r['success_memoryless']:.3f} |" for r in result["rows"]]
    return "\n".join(lines) + "\n"


def plot_probe(result: dict, path) -> None:
    from metaloco.evaluation.report import _figure, _save

    plt = _figure()
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.5), gridspec_kw={"width_ratios": [1, 2.5]})
    targets = list(result["probe"])
    x = np.arange(len(targets))
    sources = (("state", "recurrent state"), ("observation", "observation"), ("both", "both"))
    for k, (source, label) in enumerate(sources):
        left.bar(x + (k - 1) * 0.27, [result["probe"][t][source] or 0.0 for t in targets], 0.27, label=label)
    left.set_xticks(x, [t.replace("_", " ") for t in targets])
    left.set_ylabel("probe R^2 on unseen robots")
    left.set_ylim(min(0.0, *[result["probe"][t][s] or 0.0 for t in targets for s, _ in sources]) - 0.05, 1.0)
    left.legend(fontsize=8, loc="lower left")
    left.grid(axis="y", alpha=0.3)
    names = [r["name"].removeprefix("terrain/") for r in result["rows"]]
    x = np.arange(len(names))
    right.bar(x - 0.2, [r["success"] for r in result["rows"]], 0.4, label="with memory")
    right.bar(x + 0.2, [r["success_memoryless"] for r in result["rows"]], 0.4, label="state zeroed every step")
    right.set_xticks(x, names, rotation=45, ha="right", fontsize=8)
    right.set_ylabel("success (4 m without a fall)")
    right.set_ylim(0, 1.05)
    right.legend(fontsize=8)
    right.grid(axis="y", alpha=0.3)
    fig.suptitle("What the blind policy's memory knows about the ground")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
