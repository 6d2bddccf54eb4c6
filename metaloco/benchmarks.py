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


def primitive_quadruped_xml() -> str:
    """A primitive Go1-sized quadruped (box trunk, capsule legs, sphere feet in the calf, no sensors): the kind
    of model SPEC 14's feasibility run timed. Stepping it measures the machine, not our robot model."""
    legs = []
    for name, x, y in (("FR", 0.19, -0.05), ("FL", 0.19, 0.05), ("RR", -0.19, -0.05), ("RL", -0.19, 0.05)):
        side = 1 if y > 0 else -1
        legs.append(
            f'<body pos="{x} {y} 0"><joint name="{name}_hip" axis="1 0 0" range="-0.8 0.8"/>'
            f'<geom type="capsule" size="0.04" fromto="0 0 0 0 {side * 0.08} 0" contype="0" conaffinity="0"/>'
            f'<body pos="0 {side * 0.08} 0"><joint name="{name}_thigh" axis="0 1 0" range="-1 3"/>'
            '<geom type="capsule" size="0.02" fromto="0 0 0 0 0 -0.2" mass="1"/>'
            f'<body pos="0 0 -0.2"><joint name="{name}_calf" axis="0 1 0" range="-2.7 -0.9"/>'
            '<geom type="capsule" size="0.015" fromto="0 0 0 0 0 -0.2" mass="0.2"/>'
            '<geom type="sphere" size="0.02" pos="0 0 -0.2" mass="0.05"/></body></body></body>')
    actuators = "".join(f'<position joint="{leg}_{j}" kp="40" kv="1"/>' for leg in ("FR", "FL", "RR", "RL")
                        for j in ("hip", "thigh", "calf"))
    pose = " ".join(["0 0.8 -1.6"] * 4)
    return (f'<mujoco><compiler angle="radian"/><option timestep="0.005"/><size memory="256K"/><worldbody>'
            f'<geom type="plane" size="0 0 1"/><body pos="0 0 0.3"><freejoint/>'
            f'<geom type="box" size="0.19 0.05 0.05" mass="6"/>{"".join(legs)}</body></worldbody>'
            f'<actuator>{actuators}</actuator><keyframe><key qpos="0 0 0.3 1 0 0 0 {pose}" ctrl="{pose}"/>'
            '</keyframe></mujoco>')


def primitive_physics_rate(envs: int, steps: int, physics_steps: int, threads: int | None) -> float:
    """Policy steps/s of ``envs`` primitive quadrupeds batched like the env (``physics_steps`` per policy
    step, targets jittered around the stance, restarted every 50 steps)."""
    import mujoco

    from metaloco.sim.backend import MujocoCpuBackend

    model = mujoco.MjModel.from_xml_string(primitive_quadruped_xml())
    backend = MujocoCpuBackend([model] * envs, threads)
    home = np.tile(model.key_qpos[0], (envs, 1))
    rng = np.random.default_rng(0)
    elapsed = 0.0
    try:
        for step in range(steps):
            if step % 50 == 0:
                backend.set_state(np.arange(envs), home, np.zeros((envs, model.nv)))
            targets = model.key_ctrl[0] + 0.25 * rng.standard_normal((envs, model.nu))
            control = np.repeat(targets[:, None, :], physics_steps, axis=1)
            start = time.perf_counter()
            backend.step(control)
            elapsed += time.perf_counter() - start
    finally:
        backend.close()
    return steps * envs / elapsed


_BLOCK_STEPS = 25


def bench_env(robots: int = 32, envs: int = 256, steps: int = 500, threads: int | None = None) -> dict:
    """Env steps/s with actions from a fixed random linear policy (robots walk, stumble and reset as in
    early training), and the same batch's physics alone: every step's physics call again, from the state
    that step started from, in alternating blocks; then the physics of a primitive quadruped
    (``primitive_quadruped_xml``) batched the same way, to calibrate the machine."""
    from metaloco.envs import EnvConfig, LocomotionEnv
    from metaloco.robots.generator import generate_robots

    torch.set_num_threads(1)
    env = LocomotionEnv(generate_robots(["go1", "aliengo"], robots, 1), EnvConfig(num_envs=envs, threads=threads))
    gen = torch.Generator().manual_seed(0)
    weights = 0.05 * torch.randn(env.obs_dim, env.action_dim, generator=gen)
    obs = env.reset()
    for _ in range(20):
        obs, *_ = env.step(torch.tanh(obs @ weights))
    backend, nsub = env.backend, env.cfg.physics_steps
    env_time = physics_time = 0.0
    # Env steps and the physics alone alternate in short blocks, so the machine's drift in speed (large on
    # shared machines) weighs on both alike.
    for block in range(0, steps, _BLOCK_STEPS):
        states, controls = [], []
        start = time.perf_counter()
        for _ in range(min(_BLOCK_STEPS, steps - block)):
            states.append(backend.state.copy())  # what the physics starts from, resets included
            obs, *_ = env.step(torch.tanh(obs @ weights))
            controls.append(env.prev_targets.clone())  # a buffer the env rewrites each step
        env_time += time.perf_counter() - start
        end_state = backend.state.copy()
        # The same physics calls again, each from the state the env's step started from.
        for state, targets in zip(states, controls):
            backend.state[:] = state
            control = np.repeat(targets.double().numpy()[:, None, :], nsub, axis=1)
            start = time.perf_counter()
            backend.step(control)
            physics_time += time.perf_counter() - start
        backend.state[:] = end_state
    env.close()
    env_rate = steps * envs / env_time
    physics_rate = steps * envs / physics_time
    primitive_rate = primitive_physics_rate(envs, steps, nsub, threads)
    return {"envs": envs, "robots": robots, "steps": steps, "env_steps_per_s": round(env_rate),
            "physics_only_steps_per_s": round(physics_rate), "ratio": round(env_rate / physics_rate, 3),
            "primitive_model_physics_steps_per_s": round(primitive_rate),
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
