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


def _new_run_setting(option: str, value: float, resume: bool) -> float:
    """``value`` of an option only a new run takes (a resumed run keeps its own); at least 0."""
    if resume:
        fail(f"{option} sets up a new run; a resumed run keeps its own")
    if value < 0:
        fail(f"{option} must be >= 0, got {value}")
    return value


def emit(data, as_json: bool, text: str | None = None) -> None:
    if as_json:
        typer.echo(json.dumps(data, indent=2))
    elif text is not None:
        typer.echo(text)


def _split(csv: str) -> list[str]:
    return [t.strip() for t in csv.split(",") if t.strip()]


def _check_command(vx: float, wz: float, duration: float) -> None:
    from metaloco.motion.commands import VX_LIMIT, WZ_LIMIT

    if not -VX_LIMIT <= vx <= VX_LIMIT:
        fail(f"--vx {vx} is out of range (-{VX_LIMIT:g}..{VX_LIMIT:g} m/s)")
    if not -WZ_LIMIT <= wz <= WZ_LIMIT:
        fail(f"--wz {wz} is out of range (-{WZ_LIMIT:g}..{WZ_LIMIT:g} rad/s)")
    if not 0 < duration <= 60:
        fail(f"--duration {duration} is out of range (0..60 s)")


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
    robot: str = typer.Argument(..., help="Template name, metaloco robot .json/.xml, or any MJCF/URDF (imported)."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """One robot's summary: mass, leg lengths, nominal height, stance, leg layout, gains."""
    from metaloco.robots.importer import load_robot_spec

    spec, _ = load_robot_spec(robot)
    summary = robot_summary(spec)
    text = "\n".join(f"{k:>16}: {v}" for k, v in summary.items())
    emit(summary, as_json, text)


def robot_summary(spec) -> dict:
    return {
        "name": spec.name, "template": spec.template, "total_mass": round(spec.total_mass, 4),
        "thigh_length": round(spec.thigh_length, 4), "calf_length": round(spec.calf_length, 4),
        "leg_length": round(spec.leg_length, 4), "nominal_height": round(spec.nominal_height, 4),
        "stance_pose": [round(q, 4) for q in spec.stance_pose[:3]], "layout": spec.layout, "kp": round(spec.kp, 3),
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

    _check_command(vx, wz, duration)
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


# ---- physics backend and device -----------------------------------------------------------------------
_BACKEND_HELP = ("Physics: cpu (MuJoCo, a model per environment) | warp (MuJoCo Warp, all environments as the "
                 "worlds of one model; needs the package's optional extra 'warp').")
_DEVICE_HELP = "Where the environment math, the policy and PPO run (and warp's physics): cpu | cuda | cuda:N."


def _check_physics(backend: str, device: str) -> None:
    import torch

    from metaloco.sim.backend import BACKENDS

    if backend not in BACKENDS:
        fail(f"--backend must be one of {', '.join(BACKENDS)}, got '{backend}'")
    try:
        kind = torch.device(device).type
    except RuntimeError:
        fail(f"--device '{device}' is not a device (cpu, cuda, cuda:N)")
    if kind not in ("cpu", "cuda"):
        fail(f"--device must be cpu or cuda[:N], got '{device}'")
    if kind == "cuda" and not torch.cuda.is_available():
        fail(f"--device {device}: this torch ({torch.__version__}) sees no CUDA device")


# ---- train ------------------------------------------------------------------------------------------
@app.command("train")
def train(
    preset_name: str = typer.Option("laptop", "--preset",
                                    help="smoke | laptop | laptop_sim2real | laptop_terrain | laptop_joystick "
                                         "| laptop_layouts | paper | sim2real"),
    arch: str = typer.Option("gru", help="gru | mlp | mlp_hist"),
    robots: int | None = typer.Option(None, help="Number of training robots (preset: 32; smoke: 4)."),
    envs: int | None = typer.Option(None, help="Environments (per process under torchrun; preset: 256; smoke: 64)."),
    templates: str | None = typer.Option(None, help="Comma-separated templates (default go1,aliengo)."),
    nominal: bool = typer.Option(False, help="Train on the template robots themselves (single-robot baseline)."),
    knee_spread: float | None = typer.Option(None, help="Draw each generated robot's nominal knee angle within this "
                                                        "many rad of its template's (preset: 0)."),
    k: int | None = typer.Option(None, help="Episodes per meta-episode (K; default 5)."),
    hard_robots: float | None = typer.Option(None, help="Share of each meta-episode's robot draws weighted by the "
                                                        "robots' recent fall rates (preset: 0, uniform)."),
    samples: int | None = typer.Option(None, help="Total environment samples (overrides the preset; with --resume, "
                                                  "extends the run to this budget)."),
    seed: int = typer.Option(0, help="Seed of initialization and sampling."),
    out: Path | None = typer.Option(None, help="Run directory (default runs/<arch>_<preset>_s<seed>)."),
    resume: bool = typer.Option(False, help="Continue the run in --out from its last checkpoint."),
    init_from: Path | None = typer.Option(None, help="Start from this checkpoint's policy (a warm start; default "
                                                     "for --preset laptop_terrain and laptop_joystick: the "
                                                     "shipped default)."),
    init_std: float | None = typer.Option(None, help="With a warm start: reset the action std to this (default: "
                                                     "the preset's: 0.12 for laptop_joystick, 0.15 for "
                                                     "laptop_layouts; the source policy's for the others)."),
    clone_samples: int | None = typer.Option(None, help="Samples of reference cloning before PPO, counted in "
                                                        "--samples: the actor learns each gait's reference joint "
                                                        "angles, and the warm start's actions for the trot "
                                                        "(preset: 0; with --resume, a new budget for a cloning "
                                                        "that PPO has not ended, counted in --samples too)."),
    reference_coef: float | None = typer.Option(None, help="Weight of reference cloning's loss kept beside PPO's "
                                                           "on the cloned gaits' rows (preset: 0, PPO alone)."),
    gamma: float | None = typer.Option(None, help="Discount of PPO's returns, in (0, 1) (preset: 0.95, the paper's: "
                                                  "a horizon of 20 policy steps, 0.4 s; a warm start at another "
                                                  "rescales its critic's values to the new horizon)."),
    advantage_by_gait: bool = typer.Option(False, "--advantage-by-gait", help="Standardize PPO's advantages "
                                           "within each gait's rows (preset: over the whole batch)."),
    setting: list[str] | None = typer.Option(None, "--set", help="Any training setting of a new run, PATH=VALUE "
                                             "(repeatable): env.sigmas.swing_clearance=0.05, env.episode_length=256, "
                                             "env.terrain.kinds=flat,stairs_up; none turns an optional one off."),
    checkpoint_minutes: float | None = typer.Option(None, help="Minutes between checkpoints (preset: 3; with "
                                                          "--resume, replaces the run's)."),
    snapshot_minutes: str | None = typer.Option(None, help="Training minutes of the whole run at which a copy of "
                                                "the checkpoint is kept in RUN/snapshots/, comma-separated "
                                                "(default 30; with --resume, replaces the run's)."),
    threads: int | None = typer.Option(None, help="CPU threads for physics and for torch each (default: all cores "
                                       "and 2; 1 leaves a core free for other work)."),
    backend: str = typer.Option("cpu", help=_BACKEND_HELP),
    device: str = typer.Option("cpu", help=_DEVICE_HELP),
    progress: bool = typer.Option(True, help="Show the progress bar."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Train a policy with recurrent meta-RL PPO. Ctrl-C saves a checkpoint; --resume continues.

    Data-parallel on several processes or GPUs: `torchrun --nproc-per-node N -m metaloco.cli train ...`
    (each process runs the preset's environments on its share of the robots)."""
    from metaloco.config import WARM_STARTED, preset, with_setting
    from metaloco.learning.runner import Trainer

    _check_physics(backend, device)
    cfg = preset(preset_name, arch)
    if robots is not None:
        if robots <= 0:
            fail("--robots must be positive")
        cfg.num_robots = robots
    if envs is not None:
        if envs <= 0:
            fail("--envs must be positive")
        cfg.env.num_envs = envs
    if templates is not None:
        cfg.templates = tuple(_split(templates))
    cfg.nominal = nominal
    if knee_spread is not None:
        if knee_spread < 0:
            fail(f"--knee-spread must be >= 0 rad, got {knee_spread}")
        cfg.knee_spread = knee_spread
    if k is not None:
        if k <= 0:
            fail("-k must be positive")
        cfg.env.meta_episode_length = k
    if hard_robots is not None:
        if not 0.0 <= hard_robots <= 1.0:
            fail(f"--hard-robots must be a share in [0, 1], got {hard_robots}")
        cfg.env.hard_robot_share = hard_robots
    if samples is not None:
        cfg.total_samples = samples
    if init_from is None and preset_name in WARM_STARTED and not resume:
        from metaloco.learning.checkpoint import default_policy_path

        init_from = default_policy_path()
    if init_from is not None:
        if not init_from.is_file():
            fail(f"--init-from {init_from}: no such checkpoint")
        cfg.init_from = str(init_from)
    if init_std is not None:
        if init_from is None or not init_std > 0:
            fail("--init-std needs --init-from (or a preset that warm-starts) and a positive std")
        cfg.init_std = init_std
    if clone_samples is not None:
        if clone_samples < 0:
            fail(f"--clone-samples must be >= 0, got {clone_samples}")
        cfg.cloning.samples = clone_samples
    if reference_coef is not None:
        cfg.ppo.reference_coef = _new_run_setting("--reference-coef", reference_coef, resume)
    if gamma is not None:
        if not 0 < gamma < 1:
            fail(f"--gamma must lie in (0, 1), got {gamma}")
        cfg.ppo.gamma = _new_run_setting("--gamma", gamma, resume)
    if advantage_by_gait:
        cfg.ppo.advantage_by_gait = bool(_new_run_setting("--advantage-by-gait", 1.0, resume))
    cfg.seed = seed
    if threads is not None:
        if threads <= 0:
            fail("--threads must be positive")
        cfg.torch_threads = cfg.env.threads = threads
    if checkpoint_minutes is not None:
        if not checkpoint_minutes > 0:
            fail(f"--checkpoint-minutes must be positive, got {checkpoint_minutes}")
        cfg.checkpoint_minutes = checkpoint_minutes
    if snapshot_minutes is not None:
        try:
            cfg.snapshot_minutes = tuple(float(m) for m in _split(snapshot_minutes))
        except ValueError:
            fail(f"--snapshot-minutes must be comma-separated numbers, got '{snapshot_minutes}'")
        if any(m <= 0 for m in cfg.snapshot_minutes):
            fail("--snapshot-minutes must be positive")
    # last, so a setting given by its path wins over the options above
    if setting:
        _new_run_setting("--set", 0.0, resume)
    for item in setting or ():
        path, _, text = item.partition("=")
        if not text:
            fail(f"--set {item!r}: expected PATH=VALUE (env.episode_length=256)")
        try:
            cfg = with_setting(cfg, path, text)
        except MetalocoError as e:
            fail(f"--set {item}: {e}")
    run_dir = out or Path("runs") / f"{arch}_{preset_name}_s{seed}"
    _check_out_dir(run_dir)
    # a resumed run keeps its config; --samples then extends its budget, --clone-samples its cloning, and
    # --checkpoint-minutes / --snapshot-minutes replace its own
    trainer = Trainer(cfg, run_dir, resume=resume, backend=backend, device=device,
                      total_samples=samples if resume else None, clone_samples=clone_samples if resume else None,
                      checkpoint_minutes=checkpoint_minutes if resume else None,
                      snapshot_minutes=cfg.snapshot_minutes if resume and snapshot_minutes is not None else None)
    try:
        last = trainer.train(progress=progress and not as_json)
    except KeyboardInterrupt:
        if trainer.world.main:
            why = (" (under torchrun this is the launcher stopping every rank after one failed: its report follows)"
                   if trainer.world.distributed else "")
            typer.echo(f"interrupted{why}: checkpoint saved in {trainer.checkpoint_path}; continue with --resume",
                       err=True)
        raise typer.Exit(130) from None
    if not trainer.world.main:  # under torchrun, rank 0 speaks for the run
        return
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
    backend: str = typer.Option("cpu", help=_BACKEND_HELP),
    device: str = typer.Option("cpu", help=_DEVICE_HELP),
    terrain: bool = typer.Option(False, help="On the terrain curriculum's scenes (height fields) instead of the "
                                             "plane floor."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Environment steps/s (observations, rewards, resets included) vs the same batch's physics alone; with
    --backend warp also its largest state difference from the CPU backend after one step."""
    from metaloco.benchmarks import bench_env

    _check_physics(backend, device)
    result = bench_env(robots, envs, steps, threads, backend, device, terrain)
    emit(result, as_json, "\n".join(f"{k:>28}: {v}" for k, v in result.items()))


@bench_app.command("train")
def bench_train_cmd(
    preset_name: str = typer.Option("laptop", "--preset"),
    arch: str = typer.Option("gru"),
    iterations: int = typer.Option(5, help="Training iterations to time (after one warm-up)."),
    envs: int | None = typer.Option(None, help="Environments (default: the preset's; its minibatch size is kept)."),
    backend: str = typer.Option("cpu", help=_BACKEND_HELP),
    device: str = typer.Option("cpu", help=_DEVICE_HELP),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """End-to-end training samples/s, split into collection and update time, and peak memory."""
    from metaloco.benchmarks import bench_train

    _check_physics(backend, device)
    if envs is not None and envs <= 0:
        fail("--envs must be positive")
    result = bench_train(preset_name, arch, iterations, backend, device, envs)
    emit(result, as_json, "\n".join(f"{k:>28}: {v}" for k, v in result.items()))


# ---- evaluation -------------------------------------------------------------------------------------
def _protocols(protocol: str) -> tuple[str, ...]:
    from metaloco.evaluation.protocols import PROTOCOL_NAMES

    return PROTOCOL_NAMES if protocol == "all" else tuple(_split(protocol))


def _summary_cell(row: dict) -> str:
    """MER, survival, tracking error and fall causes of one table row, for the terminal."""
    if not row["episodes"]:
        return "no episodes"
    falls = ", ".join(f"{n} {c}" for c, n in row["falls"].items())
    return (f"MER {row['mer']:.1f} surv {row['survival']:.2f} err {row['tracking_error']:.3f}"
            + (f" (falls: {falls})" if falls else ""))


@app.command("eval")
def eval_cmd(
    policy: Path | None = typer.Option(None, help="Checkpoint (default: the shipped GRU policy)."),
    protocol: str | None = typer.Option(None, help="walk | mass | roll | speed | robust | field | all, or a comma list "
                                                   "(default: walk,mass,roll, the paper's; walk with --robot)."),
    speeds: str | None = typer.Option(None, help="Walk-test speeds |v_cmd|, comma-separated (default "
                                                 "0.1,0.2,0.3,0.4)."),
    test_robots: int = typer.Option(40, help="Robots in the generated test set."),
    episodes: int = typer.Option(2000, help="Episodes per protocol, spread over the robots (roll: one per robot "
                                            "and speed; field: up to 40 per row, one per robot at least)."),
    test_templates: str | None = typer.Option(None, help="Templates of the generated test set (default go1,aliengo;"
                                                         " e.g. go2,a1,b1 for templates never trained on)."),
    test_seed: int | None = typer.Option(None, help="Seed of the generated test set (default 1000; must differ "
                                                     "from training's)."),
    test_set: str = typer.Option("default", help="Generated test set: default (40 knees-back Go1/Aliengo robots) | "
                                                 "layouts (knees forward, facing or apart; ANYmal-C robots) | "
                                                 "mixed (every layout)."),
    robots_dir: Path | None = typer.Option(None, "--robots", help="Evaluate a folder of generated robots instead."),
    robot: Path | None = typer.Option(None, help="Evaluate one user robot (MJCF or URDF) instead."),
    arch: str | None = typer.Option(None, help="Refuse a checkpoint of another architecture (gru | mlp | mlp_hist)."),
    seed: int = typer.Option(0, help="Seed of the episodes' initial phases."),
    backend: str = typer.Option("cpu", help=_BACKEND_HELP),
    device: str = typer.Option("cpu", help=_DEVICE_HELP),
    out: Path | None = typer.Option(None, help="Output folder for eval.json and eval.md (default: beside the "
                                               "checkpoint in eval/, or ./eval for the shipped policy)."),
    sensors: str = typer.Option("truth", help="With --protocol field: also run its terrain rows through the "
                                              "deployment path, the policy seeing ideal | realistic sensors "
                                              "through the state estimator (one episode at a time: slow)."),
    field_rows: str | None = typer.Option(None, help="With --protocol field: only these rows, comma-separated: "
                                                     "groups (terrain, yaw, lateral, forward, gait, gait_switch, "
                                                     "stand, sequence) or row names and their prefixes "
                                                     "(yaw/+0.3, terrain/stairs_up, gait/walk). Default: every "
                                                     "row."),
    progress: bool = typer.Option(True, help="Show the progress bar (on stderr)."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Evaluate a policy with the paper's protocols: walk test, mass curriculum, roll quality (SPEC 10)."""
    from metaloco.deploy.play import SENSOR_MODES
    from metaloco.evaluation.evaluate import evaluate_checkpoint, write_eval
    from metaloco.evaluation.protocols import DEFAULT_PROTOCOLS, WALK_SPEEDS
    from metaloco.learning.checkpoint import default_policy_path

    if sensors not in SENSOR_MODES:
        fail(f"unknown sensors '{sensors}'; known: {', '.join(SENSOR_MODES)}")
    path = policy or default_policy_path()
    out = out or (path.parent / "eval" if policy is not None else Path("eval"))
    _check_out_dir(out)
    walk_speeds = WALK_SPEEDS
    if speeds is not None:
        try:
            walk_speeds = tuple(float(x) for x in _split(speeds))
        except ValueError:
            fail(f"--speeds must be comma-separated numbers, got '{speeds}'")
    results = evaluate_checkpoint(
        path, _protocols(protocol or ("walk" if robot is not None else ",".join(DEFAULT_PROTOCOLS))), arch=arch,
        episodes=episodes, test_robots=test_robots,
        test_templates=tuple(_split(test_templates)) if test_templates else None, test_seed=test_seed,
        robots_dir=robots_dir, robot_path=robot, seed=seed, progress=progress and not as_json,
        walk_speeds=walk_speeds, backend=backend, device=device, sensors=sensors, test_set=test_set,
        field_rows=tuple(_split(field_rows)) if field_rows is not None else None)
    json_path, md_path = write_eval(results, out)
    lines = []
    for name, table in results["protocols"].items():
        if name == "field":
            from metaloco.evaluation.field_report import field_summary_lines

            lines += field_summary_lines(table)
            continue
        key = {"mass": "s_m", "robust": "name"}.get(name, "speed")
        cells = [f"{r[key]:g}: " if isinstance(r[key], float) else f"{r[key]}: " for r in table["rows"]]
        cells = [c + _summary_cell(r) for c, r in zip(cells, table["rows"])]
        lines.append(f"{name:>6}  " + " | ".join(cells))
        if name == "roll":
            lines.append(f"{'':>6}  mean roll RMSE {table['mean_roll_rmse_deg']:.2f} deg")
        if robot is not None and "commands" in table:
            lines += [f"{'':>6}  v {c['v']:+.2f} m/s: {_summary_cell(c)}" for c in table["commands"]]
    emit({"eval_json": str(json_path), "eval_md": str(md_path), **results}, as_json,
         "\n".join(lines + [f"wrote {json_path} and {md_path}"]))


@app.command("probe")
def probe_cmd(
    policy: Path | None = typer.Option(None, help="Checkpoint (default: the shipped GRU policy)."),
    test_robots: int = typer.Option(40, help="Robots in the generated test set (two at least: the probe fits on "
                                             "half of them and scores on the others)."),
    test_set: str = typer.Option("default", help="Generated test set: default | layouts | mixed (as eval's)."),
    episodes: int = typer.Option(40, help="Episodes per terrain row, the robots in turn (one per robot at least)."),
    rows: str | None = typer.Option(None, help="The field's rows of flat ground, stairs and slopes to run, "
                                               "comma-separated, as eval's --field-rows (default: flat, and stairs "
                                               "and slopes up and down at their three lowest levels)."),
    seed: int = typer.Option(0, help="Seed of the episodes' initial phases."),
    out: Path | None = typer.Option(None, help="Output folder for probe.json, probe.md and probe.png (default: "
                                               "beside the checkpoint in probe/, or ./probe for the shipped one)."),
    progress: bool = typer.Option(True, help="Show the progress bar (on stderr)."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """What the blind policy's memory knows about the ground: a linear probe of its recurrent state on the field's
    stairs and slopes, and those rows again with the state zeroed every step."""
    import json

    from metaloco.evaluation.evaluate import select_robots
    from metaloco.evaluation.field import scene_models, select_tasks, total_steps
    from metaloco.evaluation.memory_probe import PROBE_ROWS, plot_probe, probe_markdown, probe_memory, r2_text
    from metaloco.evaluation.protocols import ProgressBar
    from metaloco.evaluation.results import write_text_atomic
    from metaloco.learning.checkpoint import default_policy_path, load_checkpoint, policy_from_checkpoint

    if test_robots < 2:
        fail(f"--test-robots {test_robots}: the probe needs two at least")
    if episodes < 1:
        fail(f"--episodes must be positive, got {episodes}")
    chosen = tuple(_split(rows)) if rows is not None else PROBE_ROWS
    tasks = select_tasks(chosen)
    path = policy or default_policy_path()
    out = out or (path.parent / "probe" if policy is not None else Path("probe"))
    _check_out_dir(out)
    data = load_checkpoint(path)
    net, cfg = policy_from_checkpoint(data)
    if net.actor_state_size == 0:
        fail(f"{path} has no recurrent state to probe ({cfg.policy.arch})")
    robots, models, _ = select_robots(data["robots"], test_robots, test_set=test_set)
    per_row = max(episodes, len(robots))
    steps = 2 * total_steps(len(robots), cfg.env, per_row, tasks)  # the rows twice
    with ProgressBar(steps, progress and not as_json) as bar:
        result = probe_memory(net, cfg.env, robots, models, scene_models(robots), seed, per_row, chosen, bar)
    out.mkdir(exist_ok=True)
    write_text_atomic(out / "probe.json", json.dumps({"policy": str(path), **result}, indent=1))
    write_text_atomic(out / "probe.md", probe_markdown(result, str(path)))
    plot_probe(result, out / "probe.png")
    lines = [f"{target}: R^2 {r2_text(r['state'])} from the recurrent state, {r2_text(r['observation'])} from the "
             f"observation, {r2_text(r['both'])} from both" for target, r in result["probe"].items()]
    lines += [" | ".join(f"{r['name'].removeprefix('terrain/')} {r['success']:.2f}/{r['success_memoryless']:.2f}"
                         for r in result["rows"]) + "  (success with / without memory)"]
    emit({**result, "out": str(out)}, as_json, "\n".join(lines + [f"wrote {out}/probe.json, probe.md, probe.png"]))


def _evaluate_missing(run_dirs: list[Path], evaluate: bool, episodes: int, test_robots: int, progress: bool) -> None:
    """Evaluate the runs that have no RUN_DIR/eval/eval.json yet (or say which, with --no-evaluate)."""
    from metaloco.evaluation.evaluate import evaluate_run
    from metaloco.evaluation.report import eval_path

    missing = [d for d in run_dirs if not eval_path(d).exists()]
    if missing and not evaluate:
        fail(f"not evaluated: {', '.join(map(str, missing))}; run `metaloco eval --policy RUN_DIR/checkpoint.pt` "
             "or drop --no-evaluate")
    for d in missing:
        typer.echo(f"evaluating {d} (no {eval_path(d)})", err=True)
        evaluate_run(d, episodes=episodes, test_robots=test_robots, progress=progress)


@app.command("report")
def report_cmd(
    run_dirs: list[Path] = typer.Argument(..., help="Run directories (from `metaloco train` or `metaloco study`)."),
    out: Path = typer.Option(Path("report"), help="Output folder for report.md and the plots."),
    evaluate: bool = typer.Option(True, "--evaluate/--no-evaluate", help="Evaluate runs lacking eval/eval.json."),
    episodes: int = typer.Option(2000, help="Episodes per protocol when a run is evaluated."),
    test_robots: int = typer.Option(40, help="Test robots when a run is evaluated."),
    progress: bool = typer.Option(True, help="Show the progress bar (on stderr)."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """The paper's tables (ours beside its numbers), budgets and plots for a set of runs."""
    from metaloco.evaluation.report import write_report

    _check_out_dir(out)
    _evaluate_missing(run_dirs, evaluate, episodes, test_robots, progress and not as_json)
    path = write_report(run_dirs, out)
    files = sorted(str(p) for p in out.glob("*.png"))
    emit({"report": str(path), "plots": files}, as_json, f"wrote {path} and {len(files)} plots")


@app.command("study")
def study_cmd(
    study: str = typer.Argument(..., help="arch (gru, mlp, mlp_hist) | robots (gru_32, gru_8, mlp_8) | k (k1, k2, k5) "
                                          "| layouts (knees_back, mixed; with --preset laptop_layouts)"),
    seeds: int = typer.Option(3, help="Seeds per variant."),
    preset_name: str = typer.Option("laptop", "--preset",
                                    help="smoke | laptop | laptop_sim2real | laptop_terrain | laptop_joystick "
                                         "| laptop_layouts | paper | sim2real"),
    samples: int | None = typer.Option(None, help="Total samples per run (overrides the preset)."),
    variants: str | None = typer.Option(None, help="Comma-separated variants to run (default: all of the study)."),
    out: Path | None = typer.Option(None, help="Study folder (default studies/<study>)."),
    resume: bool = typer.Option(False, help="Continue unfinished runs from their checkpoints."),
    reuse: list[Path] = typer.Option([], help="A finished run folder to copy in for the study run of the same "
                                         "configuration instead of training it (repeatable)."),
    executor: str = typer.Option("sequential", help="sequential (one run after another, here) | ray (one Ray "
                                 "task per run; needs the optional extra 'ray')."),
    address: str | None = typer.Option(None, help="Ray cluster address (default: start a local Ray)."),
    cpus_per_run: int = typer.Option(2, help="CPU cores a Ray task reserves (its physics and torch threads)."),
    backend: str = typer.Option("cpu", help=_BACKEND_HELP),
    device: str = typer.Option("cpu", help=_DEVICE_HELP + " A Ray task on cuda reserves a GPU."),
    evaluate: bool = typer.Option(True, "--evaluate/--no-evaluate", help="Evaluate each run after training and "
                                  "write the study's report."),
    episodes: int = typer.Option(2000, help="Episodes per evaluation protocol."),
    test_robots: int = typer.Option(40, help="Test robots of the evaluations."),
    progress: bool = typer.Option(True, help="Show progress bars (sequential executor)."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Train and evaluate a study's runs (finished ones skipped, partial ones resumed), then report them."""
    from metaloco.evaluation.report import write_report
    from metaloco.evaluation.study import EXECUTORS, execute, plan_study

    if executor not in EXECUTORS:
        fail(f"--executor must be one of {', '.join(EXECUTORS)}, got '{executor}'")
    if cpus_per_run <= 0:
        fail("--cpus-per-run must be positive")
    _check_physics(backend, device)
    folder = out or Path("studies") / study
    _check_out_dir(folder)
    show = progress and not as_json
    log = lambda text: typer.echo(text, err=True)  # noqa: E731
    settings = {"episodes": episodes, "test_robots": test_robots} if evaluate else None
    plan = plan_study(study, seeds, preset_name, folder, resume, samples, tuple(_split(variants or "")) or None,
                      tuple(reuse), settings, backend, device, log)
    results = execute(plan, executor, address, cpus_per_run, progress=show, log=log)
    data = {"runs": [str(d) for d in plan.run_dirs], "ran": [r.name for r in results]}
    if evaluate:
        data["report"] = str(write_report(plan.run_dirs, folder / "report"))
    emit(data, as_json, f"wrote {data['report']}" if evaluate else f"{len(results)} run(s) trained")


@app.command("render")
def render_cmd(
    policy: Path | None = typer.Option(None, help="Checkpoint (default: the shipped GRU policy)."),
    robots: int = typer.Option(4, help="Test robots side by side (1..16)."),
    vx: float = typer.Option(0.3, help="Forward speed command, m/s (-1.5..1.5)."),
    vy: float = typer.Option(0.0, help="Lateral speed command, m/s, to the left (-1..1; policies with a lateral "
                                       "input)."),
    wz: float = typer.Option(0.0, help="Turning rate command, rad/s (-2..2)."),
    gait: str | None = typer.Option(None, help="Gait: trot, walk, pace, bound, pronk or stand (default: the "
                                               "policy's own; policies trained on them)."),
    duration: float = typer.Option(4.0, help="Seconds (0..60]."),
    out: Path = typer.Option(..., help="Output video, .mp4 or .gif."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """A video of unseen test robots walking under the policy, one tile per robot with its name and command."""
    from metaloco.evaluation.evaluate import select_robots
    from metaloco.evaluation.render import render_video
    from metaloco.learning.checkpoint import default_policy_path, load_checkpoint, policy_from_checkpoint

    if not 1 <= robots <= 16:
        fail(f"--robots {robots} is out of range (1..16)")
    data = load_checkpoint(policy or default_policy_path())
    net, cfg = policy_from_checkpoint(data)
    specs, models, _ = select_robots(data["robots"], robots)
    info = render_video(net, cfg.env, specs, models, vx, duration, out, vy=vy, wz=wz, gait=gait)
    emit(info, as_json, f"wrote {out} ({info['frames']} frames, {info['width']}x{info['height']}, {info['fps']} fps)")


# ---- deployment ------------------------------------------------------------------------------------------
@app.command("export")
def export_cmd(
    policy: Path | None = typer.Option(None, help="Checkpoint (default: the shipped GRU policy)."),
    out: Path = typer.Option(Path("policy.onnx"), help="Output .onnx; the sidecar .json goes beside it."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Export the policy's actor to ONNX (normalizer and state inside) with a JSON sidecar, verified."""
    from metaloco.deploy.export import export_onnx
    from metaloco.learning.checkpoint import default_policy_path

    info = export_onnx(policy or default_policy_path(), out)
    emit(info, as_json, f"wrote {info['onnx']} and {info['sidecar']} ({info['arch']}, state size "
                        f"{info['state_size']}, onnxruntime matches torch to {info['max_abs_error']:.1e})")


@robots_app.command("import")
def robots_import(
    path: Path = typer.Argument(..., help="A 12-DoF quadruped, MJCF (.xml) or URDF (.urdf)."),
    out: Path = typer.Option(Path("."), help="Output folder (created; its parent must exist)."),
    kp: float | None = typer.Option(None, help="PD stiffness, N m/rad (default: scaled by the robot's mass)."),
    kd: float | None = typer.Option(None, help="PD damping, N m s/rad (give with --kp)."),
    primitives_only: bool = typer.Option(False, "--primitives-only", help="Drop mesh geoms (missing meshes)."),
    balance_inertia: bool = typer.Option(False, "--balance-inertia", help="Let MuJoCo repair inertias that break "
                                                                          "its triangle rule (A + B >= C)."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Map a robot onto the canonical convention: writes DIR/<name>.xml (MJCF) and DIR/<name>.json (parameters)."""
    from metaloco.robots.importer import import_robot, write_imported

    _check_out_dir(out.resolve())
    result = import_robot(path, kp, kd, primitives_only, balance_inertia)
    files = write_imported(result, out)
    info = {**files, "mapping": result.mapping, "robot": robot_summary(result.spec)}
    if as_json:
        emit(info, True)
        return
    lines = [f"imported {path} as '{result.spec.name}': base body '{result.mapping['base']}'"
             + (" (free joint added)" if result.mapping["free_joint_added"] else "")]
    for leg, m in result.mapping["legs"].items():
        joints = ", ".join(f"{src} -> {dst}" for src, dst in m["joints"].items())
        lines.append(f"  {leg}: {joints}; signs {m['signs']}; zero offsets {m['zero_offsets']}; foot {m['foot']}")
    lines.append(f"  mass {result.spec.total_mass:.2f} kg, stance height {result.mapping['stance_height']:.3f} m, "
                 f"kp {result.spec.kp:.1f}, kd {result.spec.kd:.2f}")
    lines.append(f"wrote {files['xml']} and {files['json']}")
    typer.echo("\n".join(lines))


@app.command("play")
def play_cmd(
    robot: str = typer.Option(..., help="Template name, metaloco robot .json/.xml, or any MJCF/URDF (imported)."),
    policy: Path | None = typer.Option(None, help="Checkpoint (default: the shipped GRU policy)."),
    vx: float = typer.Option(0.5, help="Forward speed command, m/s (-1.5..1.5)."),
    wz: float = typer.Option(0.0, help="Turning rate command, rad/s (-2..2)."),
    commands: str | None = typer.Option(None, help="A command timeline instead of --vx/--wz: 't:vx,wz' or "
                                                   "'t:vx,vy,wz' entries from t s on, optionally then a gait, e.g. "
                                                   "'0:stand;2:0.5,0;5:0.3,0.2,0.6;8:0.4,0,walk', or a file of them "
                                                   "(one per line)."),
    terrain: str = typer.Option("flat", help="The floor: flat, or KIND:LEVEL of the field scenes, e.g. "
                                             "stairs_up:0.2 (steps of 0.2 x the robot's height), slope_down:15 "
                                             "(degrees), rough:0.1, boxes:0.2; the feature starts 0.5 m ahead."),
    seed: int = typer.Option(0, help="Seed of a random terrain's layout (rough, boxes) and of sensor noise."),
    duration: float | None = typer.Option(None, help="Seconds (0..60]; default 5, or 3 s past the timeline's "
                                                     "last change."),
    video: Path | None = typer.Option(None, help="Also write a video, .mp4 or .gif (640x480, 50 fps)."),
    sensors: str = typer.Option("truth", help="What the policy sees: truth (simulator state) | ideal | realistic "
                                              "(simulated sensors through the state estimator)."),
    interactive: bool = typer.Option(False, help="Drive it from the keyboard in MuJoCo's viewer: arrows vx / wz, "
                                                 "a/d vy, space stand, 1-6 gait (needs a display)."),
    as_json: bool = typer.Option(False, "--json"),
) -> None:
    """Run the exported policy on one robot through the deploy loop (soft start, safety layer; plain MuJoCo)."""
    if interactive:
        from metaloco.deploy.interactive import drive
        from metaloco.learning.checkpoint import default_policy_path

        drive(robot, policy or default_policy_path())
        return
    from metaloco.deploy.play import SENSOR_MODES, play
    from metaloco.learning.checkpoint import default_policy_path
    from metaloco.motion.commands import constant, parse_timeline
    from metaloco.terrain.scenes import parse_terrain

    timeline = parse_timeline(commands) if commands is not None else constant(vx, wz)
    if duration is None:
        duration = 5.0 if commands is None else timeline[-1].t + 3.0
    _check_command(vx, wz, duration)
    if sensors not in SENSOR_MODES:
        fail(f"unknown sensors '{sensors}'; known: {', '.join(SENSOR_MODES)}")
    scene = parse_terrain(terrain)
    info = play(robot, policy or default_policy_path(), timeline, duration, video, sensors, scene, seed)
    state = "survived" if info["survived"] else f"fell at {info['fell_at']:.2f} s ({info['fall_cause']})"
    if info["velocity_rms"] is not None:
        state += f"; estimator error {info['velocity_rms']:.3f} m/s, {info['height_rms'] * 1000:.1f} mm"
    command = f"command {vx}" if commands is None else "commands as timed"
    emit(info, as_json, f"{info['robot']} on {info['terrain']}: {state}; tracking error {info['tracking_error']:.3f} "
                        f"m/s and {info['yaw_rate_error']:.3f} rad/s, mean forward speed "
                        f"{info['mean_forward_speed']:.3f} m/s ({command}), mean yaw rate "
                        f"{info['mean_yaw_rate']:.3f} rad/s"
                        + (f"; wrote {video} ({info['frames']} frames)" if video else ""))


# ---- demo -------------------------------------------------------------------------------------------
@app.command("demo")
def demo_cmd(
    out: Path = typer.Option(Path("demo"), help="Output folder."),
    samples: int = typer.Option(2_500_000, help="Training samples of the short universal-policy run."),
    episodes: int = typer.Option(400, help="Episodes per evaluation protocol on the unseen robots."),
    progress: bool = typer.Option(True, help="Show progress bars."),
) -> None:
    """The whole pipeline in about ten minutes on 2 cores: robots, a reference, a short GRU training run on
    32 generated robots, evaluation on 40 unseen robots, the report and a video."""
    from metaloco.config import preset
    from metaloco.evaluation.evaluate import evaluate_run, select_robots
    from metaloco.evaluation.render import render_video
    from metaloco.evaluation.report import write_report
    from metaloco.learning.checkpoint import load_checkpoint, policy_from_checkpoint
    from metaloco.learning.runner import Trainer, training_robots
    from metaloco.motion.export import reference_arrays, save_reference, save_reference_plot
    from metaloco.robots.io import write_robot_set
    from metaloco.robots.spec import load_template

    _check_out_dir(out.resolve())
    out.mkdir(exist_ok=True)
    cfg = preset("laptop", "gru")
    cfg.total_samples = samples
    step = lambda text: typer.echo(f"[demo] {text}", err=True)  # noqa: E731
    step(f"1/5 writing the {cfg.num_robots} training robots to {out / 'robots'}")
    write_robot_set(training_robots(cfg), out / "robots")
    go1 = load_template("go1")
    arrays = reference_arrays(go1, 0.5, 0.0, 2.0)
    save_reference(arrays, out / "reference_go1.npz")
    save_reference_plot(arrays, go1, out / "reference_go1.png")
    run_dir = out / "run"
    step(f"2/5 training a GRU policy for {samples:,} samples in {run_dir} (Ctrl-C stops and keeps a checkpoint)")
    resume = (run_dir / "checkpoint.pt").exists()
    trainer = Trainer(cfg, run_dir, resume=resume)
    if trainer.iteration < trainer.cfg.iterations:
        trainer.train(progress=progress)
    else:
        trainer.close()
    step(f"3/5 evaluating on 40 unseen robots ({episodes} episodes per protocol)")
    evaluate_run(run_dir, episodes=episodes, progress=progress)
    step("4/5 writing the report")
    report = write_report([run_dir], out / "report")
    step("5/5 rendering four unseen robots walking")
    data = load_checkpoint(run_dir / "checkpoint.pt")
    net, run_cfg = policy_from_checkpoint(data)
    specs, models, _ = select_robots(data["robots"], 4)
    video = out / "walk.mp4"
    render_video(net, run_cfg.env, specs, models, 0.3, 4.0, video)
    typer.echo(f"report: {report}\nvideo: {video}\nreference plot: {out / 'reference_go1.png'}")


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
