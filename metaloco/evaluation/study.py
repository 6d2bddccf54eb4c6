"""Studies (SPEC 10): the training runs of an architecture, training-set-size or meta-episode-length study.

Run ``<variant>_seed<s>`` lives in ``OUT/<variant>_seed<s>``. Finished runs are skipped; a partial run (its
checkpoint short of the configured samples) continues from its checkpoint; a folder holding a run of another
configuration is refused rather than mixed in. Each run is trained, then evaluated (``RUN/eval/eval.json``)
when evaluation is asked for, as one job. Jobs go to an executor: ``sequential`` (one after another, in this
process) or ``ray`` (one Ray task per run, with its CPU cores and a GPU when it trains on one; local Ray, or a
cluster at ``address``). The folder's state is the only bookkeeping, so a study stopped under one executor
resumes under the other.
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import dataclass, field, fields
from functools import reduce
from pathlib import Path

from metaloco import MetalocoError
from metaloco.config import WARM_STARTED, TrainConfig, preset
from metaloco.evaluation.report import eval_path
from metaloco.learning.checkpoint import SHIPPED_POLICY, default_policy_path, load_checkpoint
from metaloco.learning.runner import training_robots

EXECUTORS = ("sequential", "ray")


@dataclass(frozen=True)
class Variant:
    name: str
    arch: str
    num_robots: int | None = None  # None: the preset's
    meta_episode_length: int | None = None  # None: the preset's
    templates: tuple[str, ...] | None = None  # None: the preset's
    layouts: tuple[str, ...] | None = None  # None: the preset's
    # (dotted config field, value) pairs set after the preset's: what a study holds where the preset has moved on
    pinned: tuple[tuple[str, object], ...] = ()


# The policy both arms start from: the knees-back default they were first run from, shipped beside the mixed-layout
# default that replaced it (a warm-started study would otherwise start from whatever default is shipped).
LAYOUTS_STUDY_START = SHIPPED_POLICY.parent.parent / "gru_sim2real" / "checkpoint.pt"
_LAYOUTS_STUDY_SETTINGS = (("ppo.desired_kl", None), ("env.v_cmd_range", (-0.5, 1.0)),
                           ("init_from", str(LAYOUTS_STUDY_START)))

STUDIES = {
    "arch": (Variant("gru", "gru"), Variant("mlp", "mlp"), Variant("mlp_hist", "mlp_hist")),
    "robots": (Variant("gru_32", "gru", 32), Variant("gru_8", "gru", 8), Variant("mlp_8", "mlp", 8)),
    "k": (Variant("k1", "gru", meta_episode_length=1), Variant("k2", "gru", meta_episode_length=2),
          Variant("k5", "gru", meta_episode_length=5)),
    # What mixing leg layouts costs or gains (with --preset laptop_layouts): the same budget and number of robots
    # (48) on knees-back Go1 and Aliengo robots only, and on every layout of them with ANYmal-C robots, each
    # template and layout once. Both mixes are pinned here, and so are the preset's settings both were first run
    # with (a fixed learning rate, the default's command range) and the policy both start from, so the study means
    # the same whatever the preset's own mix and settings and the shipped default become.
    "layouts": (Variant("knees_back", "gru", 48, templates=("go1", "aliengo"), layouts=("back",),
                        pinned=_LAYOUTS_STUDY_SETTINGS),
                Variant("mixed", "gru", 48, templates=("go1", "aliengo", "anymal_c"),
                        layouts=("back", "forward", "facing", "apart"), pinned=_LAYOUTS_STUDY_SETTINGS)),
}
STUDY_PRESETS = {"layouts": ("laptop_layouts",)}
"""Studies whose pinned settings belong to certain presets, and those presets (the rest run on any)."""


@dataclass
class RunJob:
    """One run of a study: train it (unless finished), then evaluate it (unless evaluated or not asked)."""

    name: str
    cfg: TrainConfig
    run_dir: Path
    resume: bool
    train: bool
    evaluate: dict | None = None  # evaluate_run settings; None: no evaluation
    backend: str = "cpu"
    device: str = "cpu"


@dataclass
class JobResult:
    name: str
    seconds: float


@dataclass
class StudyPlan:
    jobs: list[RunJob] = field(default_factory=list)
    run_dirs: list[Path] = field(default_factory=list)


def study_runs(study: str, seeds: int, preset_name: str, samples: int | None = None,
               variants: tuple[str, ...] | None = None) -> list[tuple[str, TrainConfig]]:
    """(run name, config) of every run of ``study``, seeds 0..seeds-1 of each variant (all, or those named)."""
    if study not in STUDIES:
        raise MetalocoError(f"unknown study '{study}'; known: {', '.join(STUDIES)}")
    if seeds < 1:
        raise MetalocoError(f"--seeds must be positive, got {seeds}")
    if samples is not None and samples < 1:
        raise MetalocoError(f"--samples must be positive, got {samples}")
    if preset_name not in STUDY_PRESETS.get(study, (preset_name,)):
        raise MetalocoError(f"study '{study}' runs on --preset {' or '.join(STUDY_PRESETS[study])} (it pins settings "
                            f"of that preset's), not '{preset_name}'")
    known = [v.name for v in STUDIES[study]]
    unknown = sorted(set(variants or ()) - set(known))
    if unknown:
        raise MetalocoError(f"unknown variant {', '.join(unknown)} of study '{study}'; known: {', '.join(known)}")
    runs = []
    for variant in STUDIES[study]:
        if variants and variant.name not in variants:
            continue
        for seed in range(seeds):
            cfg = preset(preset_name, variant.arch)
            cfg.seed = seed
            if variant.num_robots is not None:
                cfg.num_robots = variant.num_robots
            if variant.meta_episode_length is not None:
                cfg.env.meta_episode_length = variant.meta_episode_length
            if variant.templates is not None:
                cfg.templates = variant.templates
            if variant.layouts is not None:
                cfg.layouts = variant.layouts
            if preset_name in WARM_STARTED:  # as `metaloco train` starts them: every variant from the same policy
                cfg.init_from = str(default_policy_path())
            for path, value in variant.pinned:
                *parents, name = path.split(".")
                parent = reduce(getattr, parents, cfg)
                if name not in {f.name for f in fields(parent)}:  # setattr would add an attribute no run reads
                    raise MetalocoError(f"study '{study}' pins {path}, which is no config field")
                setattr(parent, name, value)
            if samples is not None:
                cfg.total_samples = samples
            runs.append((f"{variant.name}_seed{seed}", cfg))
    return runs


def experiment(config: dict) -> dict:
    """What decides a run's result, from a saved or a new config: the saved one is read through today's
    ``TrainConfig`` (keys added since take their defaults); the budget (a run short of it is partial, and
    continues), execution settings (threads, checkpoint and snapshot times) and the ranges of a randomization
    that is off are left out."""
    data = TrainConfig.from_dict({k: v for k, v in config.items() if k != "code_version"}).to_dict()
    for key in ("total_samples", "torch_threads", "checkpoint_minutes", "snapshot_minutes"):
        data.pop(key)
    data["env"].pop("threads")
    if not data["env"]["randomization"]["enabled"]:
        data["env"]["randomization"] = {"enabled": False}
    return json.loads(json.dumps(data))  # tuples as lists, like a saved config


def run_state(run_dir: Path, cfg: TrainConfig) -> str:
    """``new``, ``partial`` or ``done``; a MetalocoError if the folder holds a run of another configuration."""
    checkpoint = Path(run_dir) / "checkpoint.pt"
    if not checkpoint.exists():
        return "new"
    data = load_checkpoint(checkpoint)
    if experiment(data["config"]) != experiment(cfg.to_dict()):
        raise MetalocoError(f"{run_dir} holds a run of another configuration; choose another --out")
    _refuse_stale(run_dir, data, cfg)
    return "done" if data["progress"]["samples"] >= cfg.total_samples else "partial"


def _refuse_stale(run_dir: Path, data: dict, cfg: TrainConfig) -> None:
    """A run of the same configuration whose robots its config no longer generates (a template changed since) is not
    the study's run: counting it would compare arms trained on different robots."""
    if data["robots"] != [r.to_dict() for r in training_robots(cfg)]:
        raise MetalocoError(f"{run_dir} was trained on robots its configuration no longer generates (a template "
                            "changed since); move it away to train that run again")


def adopt_runs(runs: list[tuple[str, TrainConfig]], out: Path, reuse: list[Path], log=print) -> None:
    """Copy each finished run in ``reuse`` into the study folder, in place of every new study run of the same
    configuration (its evaluation comes along), so a study does not train again what was trained already."""
    for source in reuse:
        source = Path(source)
        checkpoint = source / "checkpoint.pt"
        if not checkpoint.exists():
            raise MetalocoError(f"--reuse {source}: no checkpoint.pt in it")
        data = load_checkpoint(checkpoint)
        _refuse_stale(source, data, TrainConfig.from_dict(data["config"]))
        source_experiment = experiment(data["config"])
        matches = [(name, cfg) for name, cfg in runs if experiment(cfg.to_dict()) == source_experiment]
        if not matches:
            raise MetalocoError(f"--reuse {source}: its configuration is none of this study's runs")
        for name, cfg in matches:
            if data["progress"]["samples"] < cfg.total_samples:
                raise MetalocoError(f"--reuse {source}: unfinished ({data['progress']['samples']} of "
                                    f"{cfg.total_samples} samples)")
            target = out / name
            if run_state(target, cfg) != "new":
                continue
            shutil.rmtree(target, ignore_errors=True)
            tmp = out / f".{name}.copy"
            shutil.rmtree(tmp, ignore_errors=True)
            shutil.copytree(source, tmp, ignore=shutil.ignore_patterns("tb", "snapshots"))
            tmp.rename(target)
            log(f"{name}: reused {source}")


def plan_study(study: str, seeds: int, preset_name: str, out: Path, resume: bool = False,
               samples: int | None = None, variants: tuple[str, ...] | None = None, reuse: tuple[Path, ...] = (),
               evaluate: dict | None = None, backend: str = "cpu", device: str = "cpu", log=print) -> StudyPlan:
    """The jobs left to do in the study folder ``out`` (created), after adopting ``reuse`` runs."""
    out = Path(out)
    if not out.parent.exists():
        raise MetalocoError(f"the parent folder of {out} does not exist")
    runs = study_runs(study, seeds, preset_name, samples, variants)
    states = {name: run_state(out / name, cfg) for name, cfg in runs}
    partial = [name for name, state in states.items() if state == "partial"]
    if partial and not resume:
        raise MetalocoError(f"unfinished runs in {out}: {', '.join(partial)}; pass --resume to continue them")
    out.mkdir(exist_ok=True)
    if reuse:
        adopt_runs(runs, out, list(reuse), log)
        states = {name: run_state(out / name, cfg) for name, cfg in runs}
    plan = StudyPlan(run_dirs=[out / name for name, _ in runs])
    for i, (name, cfg) in enumerate(runs):
        run_dir = out / name
        state = states[name]
        needs_eval = evaluate is not None and not eval_path(run_dir).exists()
        if state == "done" and not needs_eval:
            log(f"[{i + 1}/{len(runs)}] {name}: finished, skipped")
            continue
        log(f"[{i + 1}/{len(runs)}] {name}: {'finished, to evaluate' if state == 'done' else state}")
        plan.jobs.append(RunJob(name, cfg, run_dir, resume=state == "partial", train=state != "done",
                                evaluate=evaluate if needs_eval else None, backend=backend, device=device))
    return plan


def run_job(job: RunJob, progress: bool = False) -> JobResult:
    """Train and evaluate one run (in this process: the sequential executor, or a Ray worker)."""
    from metaloco.evaluation.evaluate import evaluate_run
    from metaloco.learning.runner import Trainer

    start = time.monotonic()
    if job.train:
        if not job.resume:
            # A run that died before its first checkpoint left logs the new run would append to.
            (job.run_dir / "metrics.jsonl").unlink(missing_ok=True)
            shutil.rmtree(job.run_dir / "tb", ignore_errors=True)
        Trainer(job.cfg, job.run_dir, resume=job.resume, backend=job.backend, device=job.device,
                total_samples=job.cfg.total_samples if job.resume else None).train(progress=progress)
    if job.evaluate is not None:
        evaluate_run(job.run_dir, **job.evaluate, progress=progress)
    return JobResult(job.name, time.monotonic() - start)


def run_sequential(jobs: list[RunJob], progress: bool = True, log=print) -> list[JobResult]:
    results = []
    for job in jobs:
        results.append(run_job(job, progress))
        log(f"{job.name}: done in {results[-1].seconds:.0f} s")
    return results


def run_on_ray(jobs: list[RunJob], address: str | None = None, cpus_per_run: int = 2, gpus_per_run: float = 0.0,
               num_cpus: int | None = None, log=print) -> list[JobResult]:
    """One Ray task per job; the runs' folders must be on a filesystem every node sees. Every job is waited
    for; the ones that failed are named together at the end (their folders resume on the next call)."""
    try:
        import ray
    except ImportError as err:
        raise MetalocoError("--executor ray needs Ray: pip install 'metaloco[ray]'") from err
    if not jobs:
        return []
    started_here = not ray.is_initialized()
    if started_here:
        if address:
            ray.init(address=address, log_to_driver=True)
        else:
            ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=True)
    try:
        task = ray.remote(num_cpus=cpus_per_run, num_gpus=gpus_per_run, max_retries=0)(run_job)
        pending = {task.remote(job): job for job in jobs}
        results, failed = [], []
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            job = pending.pop(ready[0])
            try:
                results.append(ray.get(ready[0]))
                log(f"{job.name}: done in {results[-1].seconds:.0f} s (Ray task)")
            except Exception as err:  # a Ray task error wraps whatever the run raised
                cause = getattr(err, "cause", None) or err
                failed.append(f"{job.name} ({type(cause).__name__}: {str(cause).strip().splitlines()[-1]})")
        if failed:
            raise MetalocoError(f"{len(failed)} run(s) failed: {'; '.join(failed)}; rerun with --resume")
        return results
    finally:
        if started_here:
            ray.shutdown()


def execute(plan: StudyPlan, executor: str = "sequential", address: str | None = None, cpus_per_run: int = 2,
            num_cpus: int | None = None, progress: bool = True, log=print) -> list[JobResult]:
    if executor not in EXECUTORS:
        raise MetalocoError(f"unknown executor '{executor}'; known: {', '.join(EXECUTORS)}")
    if executor == "sequential":
        return run_sequential(plan.jobs, progress, log)
    for job in plan.jobs:
        # A Ray task uses exactly the cores it reserved: physics and torch threads both.
        job.cfg.torch_threads = job.cfg.env.threads = cpus_per_run
    gpus = 1.0 if any(job.device.startswith("cuda") for job in plan.jobs) else 0.0
    return run_on_ray(plan.jobs, address, cpus_per_run, gpus, num_cpus, log)
