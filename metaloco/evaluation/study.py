"""Studies (SPEC 10): the training runs of an architecture, training-set-size or meta-episode-length study, in turn.

Run ``<variant>_seed<s>`` lives in ``OUT/<variant>_seed<s>``. Finished runs are skipped; a partial run (its
checkpoint short of the configured iterations) continues with ``resume=True``; a folder holding a run of
another configuration is refused rather than mixed in.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path

from metaloco import MetalocoError
from metaloco.config import TrainConfig, preset
from metaloco.learning.checkpoint import load_checkpoint
from metaloco.learning.runner import Trainer


@dataclass(frozen=True)
class Variant:
    name: str
    arch: str
    num_robots: int | None = None  # None: the preset's
    meta_episode_length: int | None = None  # None: the preset's


STUDIES = {
    "arch": (Variant("gru", "gru"), Variant("mlp", "mlp"), Variant("mlp_hist", "mlp_hist")),
    "robots": (Variant("gru_32", "gru", 32), Variant("gru_8", "gru", 8), Variant("mlp_8", "mlp", 8)),
    "k": (Variant("k1", "gru", meta_episode_length=1), Variant("k2", "gru", meta_episode_length=2),
          Variant("k5", "gru", meta_episode_length=5)),
}


def study_runs(study: str, seeds: int, preset_name: str, samples: int | None = None) -> list[tuple[str, TrainConfig]]:
    """(run name, config) of every run of ``study``, seeds 0..seeds-1 of each variant."""
    if study not in STUDIES:
        raise MetalocoError(f"unknown study '{study}'; known: {', '.join(STUDIES)}")
    if seeds < 1:
        raise MetalocoError(f"--seeds must be positive, got {seeds}")
    if samples is not None and samples < 1:
        raise MetalocoError(f"--samples must be positive, got {samples}")
    runs = []
    for variant in STUDIES[study]:
        for seed in range(seeds):
            cfg = preset(preset_name, variant.arch)
            cfg.seed = seed
            if variant.num_robots is not None:
                cfg.num_robots = variant.num_robots
            if variant.meta_episode_length is not None:
                cfg.env.meta_episode_length = variant.meta_episode_length
            if samples is not None:
                cfg.total_samples = samples
            runs.append((f"{variant.name}_seed{seed}", cfg))
    return runs


def run_state(run_dir: Path, cfg: TrainConfig) -> str:
    """``new``, ``partial`` or ``done``; a MetalocoError if the folder holds a run of another configuration."""
    config_path = run_dir / "config.json"
    checkpoint = run_dir / "checkpoint.pt"
    if not checkpoint.exists():
        return "new"
    saved = json.loads(config_path.read_text()) if config_path.exists() else {}
    saved.pop("code_version", None)
    if saved != json.loads(json.dumps(cfg.to_dict())):
        raise MetalocoError(f"{run_dir} holds a run of another configuration; choose another --out")
    progress = load_checkpoint(checkpoint)["progress"]
    return "done" if progress["iteration"] >= cfg.iterations else "partial"


def run_study(study: str, seeds: int, preset_name: str, out: Path, resume: bool = False,
              samples: int | None = None, progress: bool = True, log=print) -> list[Path]:
    """Train every run of the study that is not finished; returns all run directories, in order."""
    out = Path(out)
    if not out.parent.exists():
        raise MetalocoError(f"the parent folder of {out} does not exist")
    runs = study_runs(study, seeds, preset_name, samples)
    states = {name: run_state(out / name, cfg) for name, cfg in runs}
    partial = [name for name, state in states.items() if state == "partial"]
    if partial and not resume:
        raise MetalocoError(f"unfinished runs in {out}: {', '.join(partial)}; pass --resume to continue them")
    out.mkdir(exist_ok=True)
    for i, (name, cfg) in enumerate(runs):
        run_dir = out / name
        state = states[name]
        log(f"[{i + 1}/{len(runs)}] {name}: {'finished, skipped' if state == 'done' else state}")
        if state == "done":
            continue
        if state == "new":
            # A run that died before its first checkpoint left logs the new run would append to.
            (run_dir / "metrics.jsonl").unlink(missing_ok=True)
            shutil.rmtree(run_dir / "tb", ignore_errors=True)
        Trainer(cfg, run_dir, resume=state == "partial").train(progress=progress)
    return [out / name for name, _ in runs]
