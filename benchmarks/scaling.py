"""Scaling benchmarks (docs/scaling.md): what Ray adds per study run, and 2-process DDP speed against one process.

    .venv/bin/python benchmarks/scaling.py [--ray] [--ddp] [--iterations 6]

Ray: the same study of 4 one-iteration smoke runs, sequential and on local Ray with 2 CPUs a task (on 2 cores,
one at a time, so the difference is Ray's own: start-up, a worker process per task, its imports), per run.
DDP: laptop-preset GRU training, one process of 256 environments on 2 threads against torchrun with 2 processes
of 128 on 1 thread each (the same samples per iteration), samples/s over the iterations after the first. Run it
while nothing else runs: a background training halves what 2 cores can show.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

METALOCO = [sys.executable, "-m", "metaloco.cli"]


def ray_overhead(root: Path, runs: int = 4) -> dict:
    study = ["study", "robots", "--variants", "gru_8,mlp_8", "--seeds", str(runs // 2), "--preset", "smoke",
             "--samples", "2048", "--no-evaluate", "--no-progress"]
    root.mkdir(parents=True, exist_ok=True)
    walls = {}
    for executor in ("sequential", "ray"):
        out = root / executor
        shutil.rmtree(out, ignore_errors=True)
        # 2 cores a task: on this 2-core machine, one task at a time, with the sequential runs' thread counts
        extra = ["--executor", "ray", "--cpus-per-run", "2"] if executor == "ray" else []
        start = time.monotonic()
        subprocess.run([*METALOCO, *study, *extra, "--out", str(out)], check=True, capture_output=True)
        walls[executor] = time.monotonic() - start
    return {"runs": runs, "sequential_s": round(walls["sequential"], 1), "ray_s": round(walls["ray"], 1),
            "ray_added_per_run_s": round((walls["ray"] - walls["sequential"]) / runs, 1)}


def _samples_per_s(run: Path) -> float:
    lines = [json.loads(x) for x in (run / "metrics.jsonl").read_text().splitlines()][1:]
    return sum(x["samples_per_s"] for x in lines) / len(lines)


def ddp_speed(root: Path, iterations: int) -> dict:
    root.mkdir(parents=True, exist_ok=True)
    samples = 256 * 32 * iterations
    common = ["train", "--preset", "laptop", "--samples", str(samples), "--no-progress"]
    single = root / "single"
    subprocess.run([*METALOCO, *common, "--threads", "2", "--out", str(single)], check=True, capture_output=True)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    ddp = root / "ddp"
    subprocess.run([sys.executable, "-m", "torch.distributed.run", "--nproc-per-node", "2", "--master-port", str(port),
                    "-m", "metaloco.cli", *common, "--envs", "128", "--threads", "1", "--out", str(ddp)],
                   check=True, capture_output=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
    one, two = _samples_per_s(single), _samples_per_s(ddp)
    return {"iterations": iterations, "one_process_samples_per_s": round(one), "two_ranks_samples_per_s": round(two),
            "ratio": round(two / one, 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ray", action="store_true")
    parser.add_argument("--ddp", action="store_true")
    parser.add_argument("--iterations", type=int, default=6)
    args = parser.parse_args()
    both = not (args.ray or args.ddp)
    results = {"cpus": os.cpu_count()}
    with tempfile.TemporaryDirectory() as tmp:
        if args.ray or both:
            results["ray"] = ray_overhead(Path(tmp) / "ray")
        if args.ddp or both:
            results["ddp"] = ddp_speed(Path(tmp) / "ddp", args.iterations)
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
