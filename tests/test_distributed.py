"""Data-parallel training on CPU processes (gloo): one update of two half rollouts equals one update of the whole;
2 ranks learn as one process of twice the environments; a killed rank stops the run with a clear message."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import socket
import subprocess
import sys
import time
from datetime import timedelta
from pathlib import Path

import pytest
import torch
import torch.distributed as dist
import torch.multiprocessing as mp

from metaloco.learning.distributed import PeerLostError, World
from metaloco.learning.normalizer import ObsNormalizer
from metaloco.learning.policies import ActorCritic, PolicyConfig
from metaloco.learning.ppo import PPO, PPOConfig
from metaloco.learning.storage import RolloutStorage

OBS, ACT, ENVS, STEPS = 56, 12, 8, 32
PPO_ONE_STEP = PPOConfig(epochs=1, minibatches=1)  # one gradient step on all sequences: comparable exactly


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _policy() -> ActorCritic:
    torch.manual_seed(0)
    return ActorCritic(PolicyConfig(arch="gru"), OBS, ACT)


def _rollout(policy: ActorCritic, envs: slice, grouped: bool = False) -> RolloutStorage:
    """A fixed random rollout of ENVS environments (meta-episode starts included), restricted to ``envs``;
    ``grouped``: with gaits 0-2 drawn per step, and gait 5 on environment 0 alone (one rank has none of it)."""
    g = torch.Generator().manual_seed(1)
    full = {
        "obs": torch.randn(STEPS, ENVS, OBS, generator=g) * 3 + 1,
        "starts": torch.rand(STEPS, ENVS, generator=g) < 0.1,
        "actions": torch.randn(STEPS, ENVS, ACT, generator=g),
        "rewards": torch.rand(STEPS, ENVS, generator=g),
        "dones": torch.rand(STEPS, ENVS, generator=g) < 0.05,
        "groups": torch.randint(0, 3, (STEPS, ENVS), generator=g),
    }
    full["starts"][0] = True
    full["groups"][:, 0] = 5
    n = len(range(ENVS)[envs])
    storage = RolloutStorage(STEPS, n, OBS, ACT, policy.state_size, grouped=grouped)
    state = policy.initial_state(n)
    with torch.no_grad():
        for t in range(STEPS):
            if grouped:
                storage.add_groups(full["groups"][t, envs])
            obs, starts = full["obs"][t, envs], full["starts"][t, envs]
            state = state * (~starts).float()[:, None]
            mean, value, next_state = policy.step(obs, state)
            log_prob = policy.distribution(mean).log_prob(full["actions"][t, envs]).sum(-1)
            storage.add(obs, state, starts, full["actions"][t, envs], log_prob, value, full["rewards"][t, envs],
                        full["dones"][t, envs])
            state = next_state
        storage.compute_returns(policy.step(obs, state)[1], 0.95, 0.95)
    return storage


def _one_update(world: World, envs: slice, grouped: bool = False) -> dict[str, torch.Tensor]:
    policy = _policy()
    storage = _rollout(policy, envs, grouped)
    normalizer = ObsNormalizer(OBS)
    normalizer.update(storage.obs.reshape(-1, OBS), world)
    PPO(policy, dataclasses.replace(PPO_ONE_STEP, advantage_by_gait=grouped), world).update(storage)
    return {**{k: v.detach().clone() for k, v in policy.state_dict().items()},
            "norm_mean": normalizer.mean.clone(), "norm_var": normalizer.var.clone()}


def _rank_main(rank: int, port: int, out: str, grouped: bool) -> None:
    os.environ.update(MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port))
    torch.set_num_threads(1)
    dist.init_process_group("gloo", rank=rank, world_size=2)
    half = ENVS // 2
    result = _one_update(World(rank, 2), slice(rank * half, (rank + 1) * half), grouped)
    torch.save(result, Path(out) / f"rank{rank}.pt")
    dist.destroy_process_group()


@pytest.mark.parametrize("grouped", [False, True])
def test_two_ranks_update_as_one_process_of_all_the_data(tmp_path, grouped):
    """Gradients averaged, advantages and observation statistics pooled (over the whole batch, or within each
    gait, one of which only rank 0 has): each rank's weights after one PPO step on half the environments equal
    one process's step on all of them (float tolerance)."""
    mp.start_processes(_rank_main, args=(_free_port(), str(tmp_path), grouped), nprocs=2, start_method="spawn")
    ranks = [torch.load(tmp_path / f"rank{r}.pt") for r in range(2)]
    whole = _one_update(World(), slice(0, ENVS), grouped)
    before = _policy().state_dict()
    moved = [k for k in before if not torch.equal(before[k], whole[k])]
    assert moved, "the update changed nothing: the comparison would be empty"
    for key, value in whole.items():
        assert torch.equal(ranks[0][key], ranks[1][key]), f"ranks disagree on {key}"
        torch.testing.assert_close(ranks[0][key], value, rtol=1e-4, atol=1e-5, msg=f"{key} differs")


def _lonely_rank(rank: int, port: int, out: str) -> None:
    """Rank 1 leaves right after joining; rank 0 then reduces and writes down what it got."""
    os.environ.update(MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port))
    dist.init_process_group("gloo", rank=rank, world_size=2, timeout=timedelta(seconds=30))
    if rank == 1:
        os._exit(0)
    try:
        World(0, 2).all_sum(torch.ones(3))
        outcome = "reduced"
    except PeerLostError as err:
        outcome = f"PeerLostError: {err}"
    (Path(out) / "outcome.txt").write_text(outcome)
    os._exit(0)  # destroying a group whose peer is gone is not what this test is about


def test_a_collective_with_a_departed_peer_raises_peer_lost(tmp_path):
    """gloo reports a dead peer as a plain RuntimeError; the world names it PeerLostError, the one exception the
    runner turns into a saved checkpoint and a clear message."""
    ctx = mp.get_context("spawn")
    port = _free_port()
    ranks = [ctx.Process(target=_lonely_rank, args=(r, port, str(tmp_path))) for r in range(2)]
    for p in ranks:
        p.start()
    for p in ranks:
        p.join(timeout=120)
    outcome = (tmp_path / "outcome.txt").read_text()
    assert outcome.startswith("PeerLostError: ") and len(outcome) > len("PeerLostError: ")


def _train(out: Path, envs: int, procs: int, iterations: int) -> list[dict]:
    """A smoke run of ``iterations`` x ``procs`` x ``envs`` x 32 samples, on ``procs`` processes (torchrun if > 1)."""
    args = ["train", "--preset", "smoke", "--envs", str(envs), "--samples", str(procs * envs * 32 * iterations),
            "--threads", "1", "--out", str(out), "--no-progress"]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    if procs == 1:
        cmd = [sys.executable, "-m", "metaloco.cli", *args]
    else:
        cmd = [sys.executable, "-m", "torch.distributed.run", "--nproc-per-node", str(procs),
               "--master-port", str(_free_port()), "-m", "metaloco.cli", *args]
    result = subprocess.run(cmd, env=env, capture_output=True, text=True)
    assert result.returncode == 0, f"{' '.join(cmd)} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return [json.loads(x) for x in (out / "metrics.jsonl").read_text().splitlines()]


def test_two_ranks_learn_as_one_process_of_twice_the_environments(tmp_path):
    """Same samples (30 iterations x 64 environments x 32 steps), same seed: 2 ranks of 32 environments learn
    like 1 process of 64. Tolerance: the last 5 iterations' mean step reward within a factor 2 of one process's
    (one process, seeds 0-2, spans a factor 2.6 at this point) and above 1.5x its first 5 iterations'."""
    def rewards(lines):
        r = [x["step_reward"] for x in lines if x["step_reward"] is not None]
        return sum(r[:5]) / 5, sum(r[-5:]) / 5

    single = _train(tmp_path / "single", envs=64, procs=1, iterations=30)
    ddp = _train(tmp_path / "ddp", envs=32, procs=2, iterations=30)
    assert [x["samples"] for x in ddp] == [x["samples"] for x in single]
    (_, single_last), (ddp_first, ddp_last) = rewards(single), rewards(ddp)
    assert ddp_last > 1.5 * ddp_first
    assert 0.5 < ddp_last / single_last < 2.0
    assert json.loads((tmp_path / "ddp" / "robots.json").read_text()) == \
        json.loads((tmp_path / "single" / "robots.json").read_text())  # the ranks shared the same 4 robots


def _rank_pid(rank: int, parent: subprocess.Popen) -> int | None:
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            environ = (entry / "environ").read_bytes().split(b"\0")
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == parent.pid and f"RANK={rank}".encode() in environ:
            return int(entry.name)
    return None


def test_a_killed_rank_stops_the_run_which_then_resumes(tmp_path):
    run = tmp_path / "run"
    args = ["-m", "torch.distributed.run", "--nproc-per-node", "2", "--master-port", str(_free_port()),
            "-m", "metaloco.cli", "train", "--preset", "smoke", "--envs", "32", "--samples", str(2048 * 1000),
            "--threads", "1", "--checkpoint-minutes", "0.01", "--out", str(run), "--no-progress"]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, *args], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    metrics = run / "metrics.jsonl"
    deadline = time.time() + 120
    while time.time() < deadline and not (metrics.exists() and len(metrics.read_text().splitlines()) >= 3):
        time.sleep(0.2)
    pid = _rank_pid(1, proc)
    assert pid is not None, "rank 1 not found"
    os.kill(pid, signal.SIGKILL)
    output, _ = proc.communicate(timeout=120)
    assert proc.returncode != 0
    # rank 0 sees the dead peer itself or gets the launcher's SIGTERM first (a race): either way, one line that
    # says where the state went
    assert f"checkpoint saved in {run / 'checkpoint.pt'}; continue with --resume" in output
    assert "SIGKILL" in output  # the launcher names the rank that died
    saved = torch.load(run / "checkpoint.pt", weights_only=True)["progress"]["samples"]
    assert saved < 2048 * 1000
    resumed = [a if a != str(2048 * 1000) else str(saved + 2 * 2048) for a in args]
    resumed[resumed.index("--master-port") + 1] = str(_free_port())
    result = subprocess.run([sys.executable, *resumed, "--resume"], env=env, capture_output=True, text=True)
    assert result.returncode == 0, f"the resumed run failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    iterations = [json.loads(x)["iteration"] for x in metrics.read_text().splitlines()]
    assert iterations == list(range(1, len(iterations) + 1)) and iterations[-1] == saved // 2048 + 2
