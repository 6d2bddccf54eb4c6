"""Throughput benchmarks behind ``metaloco bench``: the environment and end-to-end training."""

from __future__ import annotations

import platform
import resource
import shutil
import tempfile
import time

import numpy as np
import torch


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _machine() -> dict:
    import os

    return {"cpu_count": os.cpu_count(), "machine": platform.machine(), "python": platform.python_version(),
            "torch": torch.__version__}


def bench_env(robots: int = 32, envs: int = 256, steps: int = 500, threads: int | None = None) -> dict:
    """Env steps/s with actions from a fixed random linear policy (robots walk, stumble and reset as in
    early training), then the same batch's physics alone from the states the env visited."""
    from metaloco.envs import EnvConfig, LocomotionEnv
    from metaloco.robots.generator import generate_robots

    torch.set_num_threads(1)
    env = LocomotionEnv(generate_robots(["go1", "aliengo"], robots, 1), EnvConfig(num_envs=envs, threads=threads))
    gen = torch.Generator().manual_seed(0)
    weights = 0.05 * torch.randn(env.obs_dim, env.action_dim, generator=gen)
    obs = env.reset()
    for _ in range(20):
        obs, *_ = env.step(torch.tanh(obs @ weights))
    controls = []
    start = time.perf_counter()
    for _ in range(steps):
        action = torch.tanh(obs @ weights)
        obs, *_ = env.step(action)
        controls.append(env.prev_targets)
    env_time = time.perf_counter() - start
    backend = env.backend
    state0 = backend.state.copy()
    nsub = env.cfg.physics_steps
    control = [np.repeat(c.double().numpy()[:, None, :], nsub, axis=1) for c in controls]
    start = time.perf_counter()
    for c in control:
        backend.step(c)
    physics_time = time.perf_counter() - start
    backend.state[:] = state0
    env.close()
    env_rate = steps * envs / env_time
    physics_rate = steps * envs / physics_time
    return {"envs": envs, "robots": robots, "steps": steps, "env_steps_per_s": round(env_rate),
            "physics_only_steps_per_s": round(physics_rate), "ratio": round(env_rate / physics_rate, 3),
            "peak_memory_mb": round(_peak_rss_mb()), **_machine()}


def bench_train(preset_name: str = "laptop", arch: str = "gru", iterations: int = 5) -> dict:
    """Time ``iterations`` training iterations after one warm-up iteration, in a throw-away run directory."""
    from metaloco.config import preset
    from metaloco.learning.runner import Trainer

    cfg = preset(preset_name, arch)
    cfg.total_samples = cfg.samples_per_iteration * (iterations + 1)
    run_dir = tempfile.mkdtemp(prefix="metaloco-bench-")
    try:
        trainer = Trainer(cfg, run_dir, log_tensorboard=False)
        trainer.train(progress=False)
        lines = (trainer.run_dir / "metrics.jsonl").read_text().splitlines()[1:]
    finally:
        shutil.rmtree(run_dir, ignore_errors=True)
    import json

    records = [json.loads(line) for line in lines]
    collect = sum(r["collect_s"] for r in records)
    update = sum(r["update_s"] for r in records)
    samples = cfg.samples_per_iteration * len(records)
    return {"preset": preset_name, "arch": arch, "iterations": len(records), "samples": samples,
            "samples_per_s": round(samples / (collect + update)),
            "collect_s_per_iteration": round(collect / len(records), 3),
            "update_s_per_iteration": round(update / len(records), 3),
            "collect_samples_per_s": round(samples / collect), "peak_memory_mb": round(_peak_rss_mb()), **_machine()}
