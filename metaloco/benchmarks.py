"""Throughput benchmarks behind ``metaloco bench``: the environment and end-to-end training, on either backend."""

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


def _machine(device: str = "cpu") -> dict:
    import os

    info = {"cpu_count": os.cpu_count(), "machine": platform.machine(), "python": platform.python_version(),
            "torch": torch.__version__}
    if torch.device(device).type == "cuda":
        info["gpu"] = torch.cuda.get_device_name(torch.device(device))
    return info


def _sync(device: str) -> None:
    """Wait for the device's queued work, so a timer stops when the work is done."""
    if torch.device(device).type == "cuda":
        torch.cuda.synchronize(torch.device(device))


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


def primitive_physics_rate(envs: int, steps: int, physics_steps: int, threads: int | None, backend: str = "cpu",
                           device: str = "cpu") -> float:
    """Policy steps/s of ``envs`` primitive quadrupeds batched like the env (``physics_steps`` per policy
    step, targets jittered around the stance, restarted every 50 steps) on ``backend``."""
    import mujoco

    from metaloco.sim.backend import make_backend

    model = mujoco.MjModel.from_xml_string(primitive_quadruped_xml())
    physics = make_backend(backend, [model] * envs, threads, device)
    home = np.tile(model.key_qpos[0], (envs, 1))
    rng = np.random.default_rng(0)
    elapsed = 0.0
    try:
        for step in range(steps):
            if step % 50 == 0:
                physics.set_state(np.arange(envs), home, np.zeros((envs, model.nv)))
            targets = model.key_ctrl[0] + 0.25 * rng.standard_normal((envs, model.nu))
            control = np.repeat(targets[:, None, :], physics_steps, axis=1)
            if step == 0:
                physics.step(control)  # untimed: compiles the warp backend's kernels
            start = time.perf_counter()
            physics.step(control)
            _sync(device)
            elapsed += time.perf_counter() - start
    finally:
        _close(physics)
    return steps * envs / elapsed


def _close(backend) -> None:
    close = getattr(backend, "close", None)
    if close:
        close()


def _reload(backend, models: list) -> None:
    """Give ``backend`` the slot models ``models`` where it holds others (untimed bookkeeping of the replay)."""
    changed = [i for i, m in enumerate(models) if backend.model(i) is not m]
    if changed:
        backend.set_models(np.array(changed), [models[i] for i in changed])


_BLOCK_STEPS = 25


def bench_env(robots: int = 32, envs: int = 256, steps: int = 500, threads: int | None = None, backend: str = "cpu",
              device: str = "cpu", terrain: bool = False) -> dict:
    """Env steps/s with actions from a fixed random linear policy (robots walk, stumble and reset as in
    early training), and the same batch's physics alone: every step's physics call again, from the state
    that step started from, in alternating blocks; then the physics of a primitive quadruped
    (``primitive_quadruped_xml``) batched the same way, to calibrate the machine.

    With ``backend="warp"`` the replayed calls also go through the CPU backend, from the same states with the
    same controls and models: ``max_state_error_vs_cpu`` is the largest difference in qpos or qvel after one
    policy step over environments that did not diverge, ``median_state_error_vs_cpu`` the median over
    environments and steps of each one's largest difference, ``max_qpos_error_vs_cpu`` the largest in qpos.
    The largest come from contacts that one engine makes a physics step before the other (a foot grazing
    the floor), the median from float32 arithmetic.

    ``terrain``: on the training curriculum's scenes (every kind, at the first level: height fields of 281 x 161
    samples per slot) instead of the plane floor."""
    from metaloco.envs import EnvConfig, LocomotionEnv
    from metaloco.envs.config import TerrainConfig
    from metaloco.robots.generator import generate_robots
    from metaloco.sim.backend import MujocoCpuBackend

    torch.set_num_threads(1)
    cfg = EnvConfig(num_envs=envs, threads=threads, terrain=TerrainConfig(enabled=terrain))
    env = LocomotionEnv(generate_robots(["go1", "aliengo"], robots, 1), cfg, backend=backend, device=device)
    gen = torch.Generator().manual_seed(0)
    weights = (0.05 * torch.randn(env.obs_dim, env.action_dim, generator=gen)).to(device)
    obs = env.reset()
    for _ in range(20):
        obs, *_ = env.step(torch.tanh(obs @ weights))
    physics, nsub = env.backend, env.cfg.physics_steps
    reference = MujocoCpuBackend([physics.model(i) for i in range(envs)], threads) if backend != "cpu" else None
    errors = []  # per replayed call: each environment's largest qpos and qvel differences from the CPU backend
    env_time = physics_time = 0.0
    # Env steps and the physics alone alternate in short blocks, so the machine's drift in speed (large on
    # shared machines) weighs on both alike.
    for block in range(0, steps, _BLOCK_STEPS):
        calls = []
        for _ in range(min(_BLOCK_STEPS, steps - block)):
            # what the physics starts from (resets included) and the models it steps
            calls.append((_snapshot(physics.qpos), _snapshot(physics.qvel), [physics.model(i) for i in range(envs)]))
            _sync(device)
            start = time.perf_counter()
            obs, *_ = env.step(torch.tanh(obs @ weights))
            _sync(device)
            env_time += time.perf_counter() - start
            calls[-1] += (env.prev_targets.clone(),)  # a buffer the env rewrites each step
        end = _snapshot(physics.qpos), _snapshot(physics.qvel), [physics.model(i) for i in range(envs)]
        # The same physics calls again, each from the state the env's step started from.
        for qpos, qvel, models, targets in calls:
            _reload(physics, models)
            physics.set_state(np.arange(envs), qpos, qvel)
            control = targets[:, None, :].expand(-1, nsub, -1)
            _sync(device)
            start = time.perf_counter()
            out = physics.step(control)
            _sync(device)
            physics_time += time.perf_counter() - start
            if reference is not None:
                _reload(reference, models)
                reference.set_state(np.arange(envs), qpos, qvel)
                errors.append(_state_errors(out, reference.step(control)))
        _reload(physics, end[2])
        physics.set_state(np.arange(envs), end[0], end[1])
    env.close()
    env_rate = steps * envs / env_time
    physics_rate = steps * envs / physics_time
    primitive_rate = primitive_physics_rate(envs, steps, nsub, threads, backend, device)
    result = {"envs": envs, "robots": robots, "steps": steps, "backend": backend, "device": device, "terrain": terrain,
              "env_steps_per_s": round(env_rate), "physics_only_steps_per_s": round(physics_rate),
              "ratio": round(env_rate / physics_rate, 3), "primitive_model_physics_steps_per_s": round(primitive_rate)}
    if reference is not None:
        reference.close()
        errors = np.concatenate(errors)  # (calls x finite environments, 2)
        result |= {"max_state_error_vs_cpu": float(errors.max()), "max_qpos_error_vs_cpu": float(errors[:, 0].max()),
                   "median_state_error_vs_cpu": float(np.median(errors.max(1)))}
    return result | {"peak_memory_mb": round(_peak_rss_mb()), **_machine(device)}


def _state_errors(out, expected) -> np.ndarray:
    """(environments finite in both, 2): each one's largest |qpos| and |qvel| difference between two backends'
    step outputs."""
    diffs = torch.stack([(torch.as_tensor(a).cpu().double() - torch.as_tensor(b).cpu().double()).abs().amax(1)
                         for a, b in ((out.qpos, expected.qpos), (out.qvel, expected.qvel))], dim=1).numpy()
    return diffs[np.isfinite(diffs).all(1)]


def _snapshot(x) -> torch.Tensor:
    """A copy of a backend's qpos or qvel (numpy or a torch tensor on its device)."""
    return torch.as_tensor(x).clone()


def bench_train(preset_name: str = "laptop", arch: str = "gru", iterations: int = 5, backend: str = "cpu",
                device: str = "cpu", envs: int | None = None) -> dict:
    """Time ``iterations`` training iterations after one warm-up iteration, in a throw-away run directory.
    ``envs`` overrides the preset's environments, keeping its minibatch size (in sequences)."""
    from metaloco.config import preset
    from metaloco.learning.runner import Trainer

    cfg = preset(preset_name, arch)
    if envs is not None:
        sequences = cfg.samples_per_iteration // cfg.ppo.sequence_length
        per_minibatch = sequences // cfg.ppo.minibatches
        cfg.env.num_envs = envs
        cfg.ppo.minibatches = max(1, cfg.samples_per_iteration // cfg.ppo.sequence_length // per_minibatch)
    cfg.total_samples = cfg.samples_per_iteration * (iterations + 1)
    run_dir = tempfile.mkdtemp(prefix="metaloco-bench-")
    try:
        trainer = Trainer(cfg, run_dir, log_tensorboard=False, backend=backend, device=device)
        trainer.train(progress=False)
        lines = (trainer.run_dir / "metrics.jsonl").read_text().splitlines()[1:]
    finally:
        shutil.rmtree(run_dir, ignore_errors=True)
    import json

    records = [json.loads(line) for line in lines]
    collect = sum(r["collect_s"] for r in records)
    update = sum(r["update_s"] for r in records)
    samples = cfg.samples_per_iteration * len(records)
    return {"preset": preset_name, "arch": arch, "backend": backend, "device": device, "envs": cfg.env.num_envs,
            "minibatches": cfg.ppo.minibatches, "iterations": len(records), "samples": samples,
            "samples_per_s": round(samples / (collect + update)),
            "collect_s_per_iteration": round(collect / len(records), 3),
            "update_s_per_iteration": round(update / len(records), 3),
            "collect_samples_per_s": round(samples / collect), "peak_memory_mb": round(_peak_rss_mb()),
            **_machine(device)}
