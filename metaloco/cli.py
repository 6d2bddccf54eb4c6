"""The ``metaloco`` command line: the product's front door. ``--json`` output is stable for scripts."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import typer

from metaloco import MetalocoError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Train one universal locomotion policy for many quadrupeds (MetaLoco) and use it.")
robots_app = typer.Typer(no_args_is_help=True, help="Generate, inspect and import robots.")
bench_app = typer.Typer(no_args_is_help=True, help="Benchmarks: environment and training throughput.")
app.add_typer(robots_app, name="robots")
app.add_typer(bench_app, name="bench")


def fail(message: str, code: int = 2) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def emit(data, as_json: bool, text: str | None = None) -> None:
    if as_json:
        typer.echo(json.dumps(data, indent=2))
    elif text is not None:
        typer.echo(text)


def _split(csv: str) -> list[str]:
    return [t.strip() for t in csv.split(",") if t.strip()]


def _check_out_dir(out: Path) -> None:
    if not out.parent.exists():
        fail(f"the parent folder of {out} does not exist")


# ---- robots ---------------------------------------------------------------------------------------
@robots_app.command("generate")
def robots_generate(
    template: str = typer.Option("go1,aliengo", help="Comma-separated templates, used in turn."),
    count: int = typer.Option(32, help="Number of robots."),
    seed: int = typer.Option(1, help="Seed of the set; sets with different seeds are disjoint."),
    out: Path = typer.Option(..., help="Output folder (created; its parent must exist)."),
    as_json: bool = typer.Option(False, "--json", help="Machine-readable output."),
) -> None:
    """Write N procedural robots: DIR/<name>.xml (MJCF), DIR/<name>.json (parameters), DIR/index.json."""
    from metaloco.robots.generator import generate_robots
    from metaloco.robots.io import write_robot_set

    _check_out_dir(out)
    robots = generate_robots(_split(template), count, seed)
    index = write_robot_set(robots, out)
    if as_json:
        emit(index, True)
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"{len(robots)} robots in {out}")
    for col in ("name", "mass kg", "thigh m", "calf m", "height m", "kp", "kd"):
        table.add_column(col, justify="right" if col != "name" else "left")
    for r in robots:
        table.add_row(r.name, f"{r.total_mass:.2f}", f"{r.thigh_length:.3f}", f"{r.calf_length:.3f}",
                      f"{r.nominal_height:.3f}", f"{r.kp:.1f}", f"{r.kd:.2f}")
    Console().print(table)


@robots_app.command("show")
def robots_show(
    robot: str = typer.Argument(..., help="Template name, or a robot's .json/.xml written by `robots generate`."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """One robot's summary: mass, leg lengths, nominal height, gains."""
    from metaloco.robots.spec import load_robot

    spec = load_robot(robot)
    summary = robot_summary(spec)
    text = "\n".join(f"{k:>16}: {v}" for k, v in summary.items())
    emit(summary, as_json, text)


def robot_summary(spec) -> dict:
    return {
        "name": spec.name, "template": spec.template, "total_mass": round(spec.total_mass, 4),
        "thigh_length": round(spec.thigh_length, 4), "calf_length": round(spec.calf_length, 4),
        "leg_length": round(spec.leg_length, 4), "nominal_height": round(spec.nominal_height, 4),
        "stance_pose": [round(q, 4) for q in spec.stance_pose[:3]], "kp": round(spec.kp, 3),
        "kd": round(spec.kd, 3), "torque_limit": [round(t, 2) for t in spec.torque_limit],
        "scales": spec.scales,
    }


# ---- reference --------------------------------------------------------------------------------------
@app.command("reference")
def reference(
    robot: str = typer.Option(..., help="Template name or robot file."),
    vx: float = typer.Option(0.5, help="Forward speed command, m/s (-1.5..1.5)."),
    wz: float = typer.Option(0.0, help="Turning rate command, rad/s (-2..2)."),
    duration: float = typer.Option(2.0, help="Seconds (0..60]."),
    gait: str = typer.Option("trot"),
    out: Path = typer.Option(..., help="Output .npz."),
    plot: Path | None = typer.Option(None, help="Also write a plot (feet paths and contact timeline)."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """The reference motion of a robot for a command, at 50 Hz (legs FR, FL, RR, RL)."""
    from metaloco.motion.export import reference_arrays, save_reference, save_reference_plot
    from metaloco.robots.spec import load_robot

    if not -1.5 <= vx <= 1.5:
        fail(f"--vx {vx} is out of range (-1.5..1.5 m/s)")
    if not -2.0 <= wz <= 2.0:
        fail(f"--wz {wz} is out of range (-2..2 rad/s)")
    if not 0 < duration <= 60:
        fail(f"--duration {duration} is out of range (0..60 s)")
    for path in (out, plot):
        if path is not None and not path.parent.exists():
            fail(f"the folder of {path} does not exist")
    spec = load_robot(robot)
    arrays = reference_arrays(spec, vx, wz, duration, gait)
    save_reference(arrays, out)
    if plot is not None:
        save_reference_plot(arrays, spec, plot)
    info = {"robot": spec.name, "steps": int(arrays["t"].shape[0]), "out": str(out),
            "plot": str(plot) if plot else None, "distance": float(arrays["base_pos"][-1, 0])}
    emit(info, as_json, f"wrote {out} ({info['steps']} steps)" + (f" and {plot}" if plot else ""))


# ---- train ------------------------------------------------------------------------------------------
@app.command("train")
def train(
    preset_name: str = typer.Option("laptop", "--preset", help="smoke | laptop | paper | sim2real"),
    arch: str = typer.Option("gru", help="gru | mlp | mlp_hist"),
    robots: int | None = typer.Option(None, help="Number of training robots (preset: 32; smoke: 4)."),
    templates: str | None = typer.Option(None, help="Comma-separated templates (default go1,aliengo)."),
    nominal: bool = typer.Option(False, help="Train on the template robots themselves (single-robot baseline)."),
    k: int | None = typer.Option(None, help="Episodes per meta-episode (K; default 5)."),
    samples: int | None = typer.Option(None, help="Total environment samples (overrides the preset)."),
    seed: int = typer.Option(0, help="Seed of initialization and sampling."),
    out: Path | None = typer.Option(None, help="Run directory (default runs/<arch>_<preset>_s<seed>)."),
    resume: bool = typer.Option(False, help="Continue the run in --out from its last checkpoint."),
    progress: bool = typer.Option(True, help="Show the progress bar."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Train a policy with recurrent meta-RL PPO. Ctrl-C saves a checkpoint; --resume continues."""
    from metaloco.config import preset
    from metaloco.learning.runner import Trainer

    cfg = preset(preset_name, arch)
    if robots is not None:
        if robots <= 0:
            fail("--robots must be positive")
        cfg.num_robots = robots
    if templates is not None:
        cfg.templates = tuple(_split(templates))
    cfg.nominal = nominal
    if k is not None:
        if k <= 0:
            fail("-k must be positive")
        cfg.env.meta_episode_length = k
    if samples is not None:
        cfg.total_samples = samples
    cfg.seed = seed
    run_dir = out or Path("runs") / f"{arch}_{preset_name}_s{seed}"
    _check_out_dir(run_dir)
    trainer = Trainer(cfg, run_dir, resume=resume)
    try:
        last = trainer.train(progress=progress and not as_json)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: checkpoint saved in {trainer.checkpoint_path}; continue with --resume", err=True)
        raise typer.Exit(130) from None
    summary = {"run_dir": str(run_dir), "checkpoint": str(trainer.checkpoint_path), "iterations": trainer.iteration,
               "samples": trainer.samples, "wall_time_s": round(trainer.wall_time, 1), "last": last}
    emit(summary, as_json, f"done: {trainer.samples} samples in {trainer.wall_time / 60:.1f} min; "
                           f"checkpoint {trainer.checkpoint_path}")


# ---- bench ------------------------------------------------------------------------------------------
@bench_app.command("env")
def bench_env_cmd(
    robots: int = typer.Option(32, help="Generated robots in the batch (go1 and aliengo)."),
    envs: int = typer.Option(256, help="Environments."),
    steps: int = typer.Option(500, help="Policy steps to time."),
    threads: int | None = typer.Option(None, help="Physics threads (default: all cores)."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Environment steps/s (observations, rewards, resets included) vs the same batch's physics alone."""
    from metaloco.benchmarks import bench_env

    result = bench_env(robots, envs, steps, threads)
    emit(result, as_json, "\n".join(f"{k:>28}: {v}" for k, v in result.items()))


@bench_app.command("train")
def bench_train_cmd(
    preset_name: str = typer.Option("laptop", "--preset"),
    arch: str = typer.Option("gru"),
    iterations: int = typer.Option(5, help="Training iterations to time (after one warm-up)."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """End-to-end training samples/s, split into collection and update time, and peak memory."""
    from metaloco.benchmarks import bench_train

    result = bench_train(preset_name, arch, iterations)
    emit(result, as_json, "\n".join(f"{k:>28}: {v}" for k, v in result.items()))


def main() -> None:
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        app()
    except MetalocoError as err:
        typer.echo(f"error: {err}", err=True)
        sys.exit(2)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)


if __name__ == "__main__":
    main()
