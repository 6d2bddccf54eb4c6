"""Reports: the paper's tables with its numbers beside ours, budgets, and plots, from evaluation results and runs.

Runs are grouped by architecture, training robot count and meta-episode length (e.g. ``GRU-32``, ``MLP-8``,
``GRU-32 K=1``); a group's cell is the mean (± std) over its seeds. The paper's simulator was ODE, ours MuJoCo:
compare orderings and bands, not digits (SPEC 10).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from metaloco import MetalocoError
from metaloco.evaluation.field_report import (
    FIELD_PLOT,
    field_fallen_table,
    field_proportions_table,
    field_tables,
    plot_field_terrain,
)
from metaloco.evaluation.protocols import MASS_SCALES, ROLL_SPEEDS, WALK_SPEEDS
from metaloco.evaluation.results import read_eval, write_text_atomic
from metaloco.robots.spec import load_template

ARCH_LABELS = {"gru": "GRU", "mlp_hist": "MLP+hist", "mlp": "MLP"}
PAPER = {
    "walk": {"gru": (103.761, 99.520, 92.162, 83.048), "mlp_hist": (95.480, 89.564, 81.708, 72.413),
             "mlp": (99.160, 95.886, 90.764, 82.610)},
    "mass": {"gru": (183.761, 187.313, 185.936, 172.843), "mlp_hist": (164.648, 167.127, 166.120, 165.581),
             "mlp": (178.338, 182.313, 179.579, 170.092)},
    "roll": {"gru": (1.405, 1.281, 1.223, 1.251, 1.144, 1.282, 1.122, 1.076, 1.090, 1.402, 1.357),
             "mlp_hist": (3.872, 3.446, 3.397, 3.268, 3.209, 3.316, 3.268, 3.397, 3.850, 4.149, 4.326),
             "mlp": (2.357, 2.291, 2.249, 2.257, 2.247, 2.272, 2.349, 2.447, 2.554, 3.194, 2.867)},
}
"""The paper's tables (32 training robots, K = 5): walk MER at ±0.1..±0.4, mass MER at s_m 0.8..1.2, roll RMSE
[deg] at -0.5..0.5 m/s."""


@dataclass(frozen=True)
class TableSpec:
    title: str
    key: str  # the row field in the results
    keys: tuple[float, ...]
    key_header: str
    metric: str
    metric_header: str


TABLES = {
    "walk": TableSpec("Walk test (4 s): mean episodic reward", "speed", WALK_SPEEDS, "v_cmd [m/s]", "mer", "MER"),
    "mass": TableSpec("Mass curriculum (8 s, v_cmd ±0.3, trunk x s_m every 2 s): mean episodic reward", "s_m",
                      MASS_SCALES, "s_m", "mer", "MER"),
    "roll": TableSpec("Roll quality (4 s): RMSE of base roll [deg], mean over test robots", "speed", ROLL_SPEEDS,
                      "v_cmd [m/s]", "roll_rmse_deg", "roll RMSE"),
}


def _key_label(protocol: str, key: float) -> str:
    return f"±{key:.1f}" if protocol == "walk" else f"{key:g}"


def _cell(values: list[float], digits: int) -> str:
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.{digits}f}"
    return f"{np.mean(values):.{digits}f} ± {np.std(values):.{digits}f}"


def _row(evaluation: dict, protocol: str, key: float) -> dict | None:
    table = evaluation["protocols"].get(protocol)
    if table is None:
        return None
    spec = TABLES[protocol]
    return next((r for r in table["rows"] if math.isclose(r[spec.key], key)), None)


def protocol_table(protocol: str, groups: dict[str, list[dict]]) -> str:
    """A markdown table in the paper's layout: one row per key, per group the metric, survival and tracking
    error, then the paper's column for each architecture."""
    spec = TABLES[protocol]
    header = [spec.key_header]
    for label in groups:
        header += [f"{label} {spec.metric_header}", f"{label} survival", f"{label} track err [m/s]"]
    header += [f"paper {ARCH_LABELS[a]}" for a in PAPER[protocol]]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    digits = 2 if protocol == "roll" else 1
    for i, key in enumerate(spec.keys):
        cells = [_key_label(protocol, key)]
        for evaluations in groups.values():
            rows = [r for r in (_row(e, protocol, key) for e in evaluations) if r is not None]
            cells += [_cell([r[spec.metric] for r in rows], digits), _cell([r["survival"] for r in rows], 3),
                      _cell([r["tracking_error"] for r in rows], 3)]
        cells += [f"{PAPER[protocol][a][i]:.{digits}f}" for a in PAPER[protocol]]
        lines.append("| " + " | ".join(cells) + " |")
    return f"### {spec.title}\n\n" + "\n".join(lines) + "\n"


_SPLITS = {"layouts": "leg layout", "templates": "template"}


def split_table(protocol: str, table: dict, group: str) -> str:
    """Per leg layout or template of the test robots (``group``: ``layouts`` or ``templates``): survival /
    tracking error [m/s] / MER at each of the protocol's keys."""
    spec = TABLES[protocol]
    keys = [r[spec.key] for r in next(iter(table[group].values()))]  # the run's own (eval --speeds)
    header = [_SPLITS[group], "robots"] + [_key_label(protocol, k) for k in keys]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name, rows in table[group].items():
        cells = [name, str(rows[0]["robots"])]
        cells += [f"{r['survival']:.3f} / {r['tracking_error']:.3f} / {r[spec.metric]:.1f}" for r in rows]
        lines.append("| " + " | ".join(cells) + " |")
    return (f"### {spec.title.split(':')[0]} per {_SPLITS[group]}: survival / tracking error [m/s] / MER "
            f"({spec.key_header})\n\n" + "\n".join(lines) + "\n")


def direction_table(protocol: str, table: dict) -> str:
    """Backward beside forward at each commanded speed: survival / tracking error [m/s] / MER (the protocol's rows
    pool the two directions, which a robot need not walk alike)."""
    by_command = {round(c["v"], 6): c for c in table["commands"]}

    def cell(c: dict | None) -> str:
        return "-" if c is None or not c["episodes"] else (
            f"{c['survival']:.3f} / {c['tracking_error']:.3f} / {c['mer']:.1f}")

    lines = ["| \\|v_cmd\\| [m/s] | backward | forward |", "|---|---|---|"]
    for speed in sorted({abs(v) for v in by_command}):
        lines.append(f"| {speed:.1f} | {cell(by_command.get(-speed))} | {cell(by_command.get(speed))} |")
    return (f"### {TABLES[protocol].title.split(':')[0]} per direction: survival / tracking error [m/s] / MER\n\n"
            + "\n".join(lines) + "\n")


def fallen_table(protocol: str, fallen: list[dict]) -> str:
    """The test robots that fell in ``protocol``, most falls first: falls, causes and the commands they fell at."""
    lines = ["| robot | template | leg layout | falls / episodes | causes | commands fallen at |",
             "|---|---|---|---|---|---|"]
    for r in fallen:
        causes = ", ".join(f"{n} {name}" for name, n in r["causes"].items())
        commands = ", ".join(f"{v:+.1f}" for v in r["commands"])
        lines.append(f"| {r['robot']} | {r['template']} | {r['layout']} | {r['falls']} / {r['episodes']} | {causes} | "
                     f"{commands} |")
    return f"### {TABLES[protocol].title.split(':')[0]}: the robots that fell\n\n" + "\n".join(lines) + "\n"


EXTRA_TABLES = {
    "speed": ("Whole command range (4 s, one signed command per row); episodes beyond the robot's reach apart",
              "speed", "v_cmd [m/s]"),
    "robust": ("Robustness (4 s walk at ±0.1..0.4 m/s): domain randomization at the sim2real ranges, all families "
               "and each alone; push recovery: pushes at 1.5 s and 3 s", "name", "randomization"),
}
"""Tables beyond the paper's: protocol -> (title, row key, key header)."""


def extra_table(protocol: str, groups: dict[str, list[dict]]) -> str:
    """A markdown table of the ``speed`` or ``robust`` protocol: per group survival, tracking error and MER
    (mean ± std over seeds); ``speed`` adds the episodes beyond reach."""
    title, key, key_header = EXTRA_TABLES[protocol]
    header = [key_header]
    for label in groups:
        header += [f"{label} survival", f"{label} track err [m/s]", f"{label} MER"]
        if protocol == "speed":
            header.append(f"{label} beyond reach")
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    tables = [e["protocols"][protocol] for evs in groups.values() for e in evs if protocol in e["protocols"]]
    for name in [r[key] for r in tables[0]["rows"]]:
        cells = [f"{name:+.1f}" if protocol == "speed" else name]
        for evaluations in groups.values():
            rows = [r for e in evaluations if protocol in e["protocols"]
                    for r in e["protocols"][protocol]["rows"] if r[key] == name]
            cells += [_cell([r["survival"] for r in rows if r["episodes"]], 3),
                      _cell([r["tracking_error"] for r in rows if r["episodes"]], 3),
                      _cell([r["mer"] for r in rows if r["episodes"]], 1)]
            if protocol == "speed":
                cells.append(_cell([r["beyond_reach"]["episodes"] for r in rows], 0))
        lines.append("| " + " | ".join(cells) + " |")
    return f"### {title}\n\n" + "\n".join(lines) + "\n"


def eval_markdown(evaluation: dict) -> str:
    """The summary of one evaluation (``eval.md``)."""
    label = ARCH_LABELS.get(evaluation["arch"], evaluation["arch"])
    test_set = evaluation["test_set"]
    lines = [f"# Evaluation of {evaluation['policy']}", "",
             f"- policy: {label}, trained {evaluation['training']['samples']:,} samples on "
             f"{evaluation['training']['num_robots']} robots",
             f"- test set: {test_set['source']}, {len(test_set['robots'])} robots"
             + (f" (templates {', '.join(test_set['templates'])}, seed {test_set['seed']})"
                if test_set["source"] == "generated" else f" ({test_set['path']})"),
             f"- episodes: {evaluation['settings']['episodes']} per protocol (roll: one per robot and speed; field: "
             "40 per row, the robots in turn)", ""]
    if test_set.get("seen_in_training"):
        lines += [f"**{len(test_set['seen_in_training'])} of these robots were training robots.**", ""]
    for protocol in TABLES:
        if protocol in evaluation["protocols"]:
            lines.append(protocol_table(protocol, {label: [evaluation]}))
    for protocol in EXTRA_TABLES:
        if protocol in evaluation["protocols"]:
            lines.append(extra_table(protocol, {label: [evaluation]}))
    for protocol in ("walk", "mass"):
        if evaluation["protocols"].get(protocol, {}).get("commands"):  # older eval.json files have none
            lines.append(direction_table(protocol, evaluation["protocols"][protocol]))
        for group in ("layouts", "templates"):
            if group in evaluation["protocols"].get(protocol, {}):
                lines.append(split_table(protocol, evaluation["protocols"][protocol], group))
        if evaluation["protocols"].get(protocol, {}).get("fallen_robots"):  # older eval.json files have none
            lines.append(fallen_table(protocol, evaluation["protocols"][protocol]["fallen_robots"]))
    if "field" in evaluation["protocols"]:
        lines.append(field_tables({label: [evaluation]}))
        lines.append(field_proportions_table(evaluation["protocols"]["field"]))
        lines.append(field_fallen_table(evaluation["protocols"]["field"]))
    roll = evaluation["protocols"].get("roll")
    if roll is not None:
        lines += ["### Roll RMSE per test robot [deg]", "", "| robot | roll RMSE |", "|---|---|"]
        lines += [f"| {r['robot']} | {r['roll_rmse_deg']:.2f} |" for r in roll["per_robot"]]
        lines.append("")
    return "\n".join(lines)


# ---- runs ---------------------------------------------------------------------------------------------------
@dataclass
class Run:
    path: Path
    config: dict
    metrics: list[dict]
    evaluation: dict

    @property
    def label(self) -> str:
        arch = ARCH_LABELS.get(self.config["policy"]["arch"], self.config["policy"]["arch"])
        robots = self.evaluation["training"]["num_robots"]
        k = self.config["env"]["meta_episode_length"]
        randomized = self.config["env"].get("randomization", {}).get("enabled", False)
        # robots of other knee layouts are another experiment (the layouts study's arms differ in this alone): drawn
        # for knees-back templates (`layouts`; None or absent: none drawn) or a template's own (ANYmal-C's)
        drawn = set(self.config.get("layouts") or ("back",))
        mixed = drawn | {load_template(t).layout for t in self.config.get("templates", ())} != {"back"}
        # so are a terrain curriculum and the joystick's commands (the field test compares them with the default)
        terrain = self.config["env"].get("terrain", {}).get("enabled", False)
        joystick = self.config["env"].get("observation", "forward") == "joystick"
        return (f"{arch}-{robots}" + ("" if k == 5 else f" K={k}") + (" DR" if randomized else "")
                + (" layouts" if mixed else "") + (" terrain" if terrain else "") + (" joystick" if joystick else ""))

    @property
    def budget(self) -> dict:
        training = self.evaluation["training"]
        return {"iterations": training["iteration"], "samples": training["samples"],
                "wall_time_s": training["wall_time"]}


def eval_path(run_dir: Path) -> Path:
    return Path(run_dir) / "eval" / "eval.json"


def load_run(run_dir: Path) -> Run:
    """A run directory with its config, metrics and evaluation (``RUN_DIR/eval/eval.json``)."""
    run_dir = Path(run_dir)
    config_path = run_dir / "config.json"
    if not config_path.exists():
        raise MetalocoError(f"{run_dir} is not a run directory (no config.json)")
    if not eval_path(run_dir).exists():
        raise MetalocoError(f"{run_dir} has not been evaluated: run `metaloco eval --policy "
                            f"{run_dir / 'checkpoint.pt'} --out {run_dir / 'eval'}`")
    metrics_path = run_dir / "metrics.jsonl"
    metrics = ([json.loads(line) for line in metrics_path.read_text().splitlines() if line.strip()]
               if metrics_path.exists() else [])
    return Run(run_dir, json.loads(config_path.read_text()), metrics, read_eval(eval_path(run_dir)))


_PREFERRED_ORDER = ("GRU-32", "GRU-8", "MLP-8")


def group_runs(runs: list[Run]) -> dict[str, list[Run]]:
    """Runs by label, the paper's GRU-32 / GRU-8 / MLP-8 comparison first, then in the order given."""
    groups: dict[str, list[Run]] = {}
    for run in runs:
        groups.setdefault(run.label, []).append(run)
    rank = {g: i for i, g in enumerate(_PREFERRED_ORDER)}
    order = sorted(groups, key=lambda g: rank.get(g, len(rank)))
    return {g: groups[g] for g in order}


def report_markdown(runs: list[Run], plots: list[str]) -> str:
    groups = group_runs(runs)
    evaluations = {label: [r.evaluation for r in members] for label, members in groups.items()}
    lines = ["# MetaLoco report", "",
             "Ours: mean ± std over seeds; paper: its tables (32 training robots, K = 5, ODE simulator) — "
             "compare orderings and bands, not digits.", ""]
    for protocol in TABLES:
        if any(protocol in e["protocols"] for evs in evaluations.values() for e in evs):
            lines.append(protocol_table(protocol, evaluations))
    for protocol in EXTRA_TABLES:
        if any(protocol in e["protocols"] for evs in evaluations.values() for e in evs):
            lines.append(extra_table(protocol, evaluations))
    if any("field" in e["protocols"] for evs in evaluations.values() for e in evs):
        lines.append(field_tables(evaluations))
    lines += ["### Budgets", "", "| run | group | seed | preset | iterations | samples | wall-clock [min] |",
              "|---|---|---|---|---|---|---|"]
    for label, members in groups.items():
        for r in members:
            b = r.budget
            lines.append(f"| {r.path.name} | {label} | {r.config['seed']} | {r.config['preset']} | {b['iterations']} "
                         f"| {b['samples']:,} | {b['wall_time_s'] / 60:.1f} |")
    lines += ["", "### Plots", ""] + [f"![{p}]({p})" for p in plots] + [""]
    return "\n".join(lines)


def write_report(run_dirs: list[Path], out: Path) -> Path:
    """``out/report.md`` and its plots ``out/*.png`` from evaluated run directories."""
    if not run_dirs:
        raise MetalocoError("no run directories given")
    runs = [load_run(d) for d in run_dirs]
    out = Path(out)
    if not out.parent.exists():
        raise MetalocoError(f"the parent folder of {out} does not exist")
    out.mkdir(exist_ok=True)
    groups = group_runs(runs)
    plots = [name for name, draw in (("learning_curves.png", _plot_learning_curves),
                                     ("roll_per_robot.png", _plot_roll_per_robot),
                                     ("mer_groups.png", _plot_mer_groups),
                                     (FIELD_PLOT, _plot_field_terrain)) if draw(groups, out / name)]
    path = out / "report.md"
    write_text_atomic(path, report_markdown(runs, plots))
    return path


# ---- plots ----------------------------------------------------------------------------------------------
def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    os.replace(tmp, path)


def _finish(plt, fig, ax, path: Path, xlabel: str, ylabel: str, title: str) -> None:
    """Labels, legend and grid of a one-axis plot, then write it and free the figure."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    _save(fig, path)
    plt.close(fig)


CURVE_SMOOTHING = 20  # iterations: one iteration's step reward swings with the robots whose episodes ended


def _moving_mean(y: np.ndarray, window: int) -> np.ndarray:
    """Trailing mean of each row over its last ``window`` values (fewer at the start), missing values skipped."""
    present = ~np.isnan(y)
    sums = np.cumsum(np.where(present, y, 0.0), axis=1)
    counts = np.cumsum(present, axis=1)
    sums[:, window:] = sums[:, window:] - sums[:, :-window]
    counts[:, window:] = counts[:, window:] - counts[:, :-window]
    return np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)


def _plot_learning_curves(groups: dict[str, list[Run]], path: Path) -> bool:
    """Step reward vs samples per group: mean and std over seeds (curves cut to the shortest seed)."""
    curves = {label: [r.metrics for r in members if r.metrics] for label, members in groups.items()}
    curves = {k: v for k, v in curves.items() if v}
    if not curves:
        return False
    plt = _figure()
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, runs in curves.items():
        length = min(len(m) for m in runs)
        x = np.array([rec["samples"] for rec in runs[0][:length]], dtype=float)
        y = np.array([[np.nan if rec.get("step_reward") is None else rec["step_reward"] for rec in m[:length]]
                      for m in runs])
        logged = ~np.isnan(y).all(axis=0)  # the first iterations, before any episode ended, have no reward
        x, y = x[logged], _moving_mean(y[:, logged], CURVE_SMOOTHING)
        mean, std = np.nanmean(y, axis=0), np.nanstd(y, axis=0)
        ax.plot(x, mean, label=f"{label} ({len(runs)} seed{'s' * (len(runs) > 1)})")
        ax.fill_between(x, mean - std, mean + std, alpha=0.25)
    _finish(plt, fig, ax, path, "samples", "mean step reward",
            f"Learning curves (moving mean over {CURVE_SMOOTHING} iterations)")
    return True


def _plot_roll_per_robot(groups: dict[str, list[Run]], path: Path) -> bool:
    """Roll RMSE of each test robot (mean over speeds, then over seeds), per group."""
    series, names = {}, []
    for label, members in groups.items():
        tables = [m.evaluation["protocols"]["roll"]["per_robot"] for m in members
                  if "roll" in m.evaluation["protocols"]]
        if tables:
            length = min(len(t) for t in tables)
            series[label] = np.mean([[r["roll_rmse_deg"] for r in t[:length]] for t in tables], axis=0)
            names = names or [r["robot"] for r in tables[0]]
    if not series:
        return False
    plt = _figure()
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for label, values in series.items():
        ax.plot(np.arange(len(values)), values, "o-", ms=3, label=label)
    ax.set_xticks(np.arange(len(names)), names, rotation=90, fontsize=6)
    _finish(plt, fig, ax, path, "test robot", "roll RMSE [deg]", "Roll RMSE per test robot")
    return True


def _plot_field_terrain(groups: dict[str, list[Run]], path: Path) -> bool:
    return plot_field_terrain({label: [r.evaluation for r in members] for label, members in groups.items()}, path)


def _plot_mer_groups(groups: dict[str, list[Run]], path: Path) -> bool:
    """MER of the groups side by side (the paper's GRU-32 vs GRU-8 vs MLP-8 figure) for walk and mass."""
    protocols = [p for p in ("walk", "mass")
                 if any(p in r.evaluation["protocols"] for members in groups.values() for r in members)]
    if not protocols:
        return False
    plt = _figure()
    fig, axes = plt.subplots(1, len(protocols), figsize=(6 * len(protocols), 3.5), squeeze=False)
    width = 0.8 / len(groups)
    for ax, protocol in zip(axes[0], protocols):
        spec = TABLES[protocol]
        for g, (label, members) in enumerate(groups.items()):
            means = []
            for key in spec.keys:
                rows = [r for r in (_row(m.evaluation, protocol, key) for m in members) if r is not None]
                means.append(np.mean([r["mer"] for r in rows]) if rows else np.nan)
            ax.bar(np.arange(len(spec.keys)) + g * width, means, width, label=label)
        ax.set_xticks(np.arange(len(spec.keys)) + 0.4 - width / 2, [_key_label(protocol, k) for k in spec.keys])
        ax.set_xlabel(spec.key_header)
        ax.set_ylabel("MER")
        ax.set_title(f"{protocol} test")
        ax.legend()
    _save(fig, path)
    plt.close(fig)
    return True
