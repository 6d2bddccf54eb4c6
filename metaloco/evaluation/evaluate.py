"""Evaluate a checkpoint: choose the test robots, run the protocols, write ``eval.json`` and ``eval.md``."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco

from metaloco import MetalocoError, __version__
from metaloco.evaluation.field_report import FALLS_PLOT, FIELD_PLOT, plot_field_terrain, plot_gait_falls
from metaloco.evaluation.protocols import (
    BATCH_SIZE,
    DEFAULT_EPISODES,
    DEFAULT_PROTOCOLS,
    FIELD,
    PROTOCOL_NAMES,
    WALK_SPEEDS,
    run_protocols,
)
from metaloco.evaluation.report import ARCH_LABELS, eval_markdown
from metaloco.evaluation.results import EVAL_FORMAT, write_text_atomic
from metaloco.evaluation.robots import TEST_COUNT, TEST_SETS, seen_in_training, unseen_robot_set
from metaloco.learning.checkpoint import load_checkpoint, policy_from_checkpoint
from metaloco.robots.importer import load_robot_model
from metaloco.robots.io import read_robot_set
from metaloco.robots.mjcf import build_model
from metaloco.robots.spec import RobotSpec


def select_robots(training: list[dict], test_robots: int = TEST_COUNT, test_templates: tuple[str, ...] | None = None,
                  test_seed: int | None = None, robots_dir: Path | None = None, robot_path: Path | None = None,
                  test_set: str = "default") -> tuple[list[RobotSpec], list[mujoco.MjModel], dict]:
    """The robots to evaluate on, their models and a JSON-able description of the set.

    By default a generated set disjoint from ``training`` (refused otherwise): ``test_set`` names one of
    ``TEST_SETS``, ``test_templates`` and ``test_seed`` override its templates and seed; ``robots_dir`` is a folder of
    generated robots (robots also seen in training are listed, not refused: evaluating on them can be the point);
    ``robot_path`` is one user robot (MJCF or URDF, through the importer).
    """
    if robots_dir is not None and robot_path is not None:
        raise MetalocoError("pass either --robots DIR or --robot PATH, not both")
    if test_templates is not None and (robots_dir is not None or robot_path is not None):
        raise MetalocoError("--test-templates builds a generated test set; it does not apply to --robots/--robot")
    if robot_path is not None:
        spec, model = load_robot_model(robot_path)
        return [spec], [model], {"source": "robot", "path": str(robot_path), "robots": [spec.name]}
    if robots_dir is not None:
        robots = read_robot_set(robots_dir)
        info = {"source": "folder", "path": str(robots_dir), "seen_in_training": seen_in_training(robots, training)}
    else:
        if test_set not in TEST_SETS:
            raise MetalocoError(f"unknown test set '{test_set}'; known: {', '.join(TEST_SETS)}")
        named = TEST_SETS[test_set]
        templates = tuple(test_templates or named.templates)
        seed = named.seed if test_seed is None else test_seed
        robots = unseen_robot_set(training, test_robots, templates, seed, named.layouts)
        info = {"source": "generated", "test_set": test_set, "templates": list(templates), "seed": seed,
                "count": test_robots, "layouts": sorted({r.layout for r in robots})}
    info["robots"] = [r.name for r in robots]
    return robots, [build_model(r) for r in robots], info


def evaluate_checkpoint(policy_path: Path, protocols: tuple[str, ...] = DEFAULT_PROTOCOLS, arch: str | None = None,
                        episodes: int = DEFAULT_EPISODES, test_robots: int = TEST_COUNT,
                        test_templates: tuple[str, ...] | None = None, test_seed: int | None = None,
                        robots_dir: Path | None = None, robot_path: Path | None = None, seed: int = 0,
                        batch_size: int = BATCH_SIZE, progress: bool = False,
                        walk_speeds: tuple[float, ...] = WALK_SPEEDS, backend: str = "cpu",
                        device: str = "cpu", sensors: str = "truth", test_set: str = "default",
                        field_rows: tuple[str, ...] | None = None) -> dict:
    """The evaluation results of one checkpoint (JSON-able). ``sensors`` other than ``truth`` also runs the field
    test's terrain rows through the deployment path with those sensors (``deploy.field``); ``field_rows`` picks
    the field test's rows (``field.select_tasks``; default every one)."""
    unknown = [p for p in protocols if p not in PROTOCOL_NAMES]
    if unknown or not protocols:
        raise MetalocoError(f"unknown protocol '{','.join(unknown)}'; known: {', '.join(PROTOCOL_NAMES)}, all")
    if episodes < 1:
        raise MetalocoError(f"--episodes must be positive, got {episodes}")
    if test_robots < 1:
        raise MetalocoError(f"--test-robots must be positive, got {test_robots}")
    if batch_size < 1:
        raise MetalocoError(f"batch size must be positive, got {batch_size}")
    if sensors != "truth" and FIELD not in protocols:
        raise MetalocoError("--sensors applies to the field test: add --protocol field")
    if field_rows is not None and FIELD not in protocols:
        raise MetalocoError("--field-rows applies to the field test: add --protocol field")
    terrain_tasks = None
    if FIELD in protocols:
        from metaloco.evaluation.field import select_tasks

        terrain_tasks = [t for t in select_tasks(field_rows) if t.group == "terrain"]  # refuses unknown rows early
        if sensors != "truth" and not terrain_tasks:
            raise MetalocoError("--sensors runs the field test's terrain rows: --field-rows selects none")
    data = load_checkpoint(policy_path)
    policy, cfg = policy_from_checkpoint(data, expect_arch=arch)
    robots, models, robot_set = select_robots(data["robots"], test_robots, test_templates, test_seed, robots_dir,
                                              robot_path, test_set)
    field_models = None
    if FIELD in protocols:
        from metaloco.evaluation.field import scene_models
        from metaloco.robots.importer import load_robot_spec

        field_models = scene_models(robots, [load_robot_spec(robot_path)[1]] if robot_path is not None else None)
    tables = run_protocols(policy, cfg.env, robots, models, list(protocols), episodes, seed, batch_size, progress,
                           walk_speeds, backend, device, field_models, field_rows)
    if sensors != "truth":
        from metaloco.deploy.field import deployed_terrain_rows
        from metaloco.evaluation.field import episodes_per_row

        tables[FIELD]["deployed"] = deployed_terrain_rows(policy_path, robots, models, field_models, sensors,
                                                          episodes_per_row(episodes), seed, tasks=terrain_tasks)
    return {
        "format": EVAL_FORMAT,
        "code_version": __version__,
        "policy": str(policy_path),
        "arch": cfg.policy.arch,
        "training": {"preset": cfg.preset, "seed": cfg.seed, "num_robots": len(data["robots"]),
                     "meta_episode_length": cfg.env.meta_episode_length, **data["progress"]},
        "test_set": robot_set,
        "settings": {"episodes": episodes, "seed": seed, "batch_size": batch_size, "walk_speeds": list(walk_speeds),
                     "backend": backend, "device": device, "sensors": sensors,
                     **({"field_rows": list(field_rows)} if field_rows is not None else {})},
        "protocols": tables,
    }


def write_eval(results: dict, out: Path) -> tuple[Path, Path]:
    """``out/eval.json`` and ``out/eval.md``, each written whole or not at all; with the field test also its plots
    ``out/field_terrain.png`` (success against terrain level, with terrain rows) and ``out/field_gait_falls.png``
    (each gait's falls by the robots' proportions, with gait rows), which eval.md shows."""
    out = Path(out)
    if not out.parent.exists():
        raise MetalocoError(f"the parent folder of {out} does not exist")
    out.mkdir(exist_ok=True)
    json_path, md_path = out / "eval.json", out / "eval.md"
    write_text_atomic(json_path, json.dumps(results, indent=2) + "\n")
    label = ARCH_LABELS.get(results["arch"], results["arch"])
    field = results["protocols"].get(FIELD)
    plots = [] if field is None else [
        f"![{alt}]({name})" for name, alt, drawn in
        ((FIELD_PLOT, "success against terrain level", lambda p: plot_field_terrain({label: [results]}, p)),
         (FALLS_PLOT, "falls by the robots' proportions", lambda p: plot_gait_falls(field, p))) if drawn(out / name)]
    write_text_atomic(md_path, eval_markdown(results) + "".join(f"\n{p}\n" for p in plots))
    return json_path, md_path



def evaluate_run(run_dir: Path, **settings) -> dict:
    """Evaluate a run directory's checkpoint into ``RUN_DIR/eval`` (where reports look for it)."""
    results = evaluate_checkpoint(Path(run_dir) / "checkpoint.pt", **settings)
    write_eval(results, Path(run_dir) / "eval")
    return results
