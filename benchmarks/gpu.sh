#!/usr/bin/env bash
# GPU figures for docs/benchmarks.md (issue #15): env steps/s and training samples/s of the paper preset on
# MuJoCo Warp at 1024, 4096 and 8192 environments, with the card's name, in one call that ends within
# 10 minutes. Each benchmark runs under a time limit; one whose limit no longer fits in what is left of the
# budget is skipped, and its line says so. The first one also compiles Warp's kernels (cached on disk after).
#
# Needs a CUDA build of torch and the warp extra in $PYTHON (default .venv/bin/python):
#   pip install torch && pip install -e ".[warp]"
# Writes one JSON object per line to ${OUT:-benchmarks/results}/gpu_<date>.jsonl (and stdout), the commands'
# stderr to gpu_<date>.log beside it.
set -uo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-.venv/bin/python}
BUDGET=${BUDGET:-570}  # s: 10 minutes less half a minute for start-up and the last write
results=${OUT:-benchmarks/results}
mkdir -p "$results"
stamp=$(date +%Y-%m-%d_%H%M)
out="$results/gpu_$stamp.jsonl"
log="$results/gpu_$stamp.log"

"$PYTHON" - >>"$out" 2>>"$log" <<'EOF' || { cat "$log"; exit 1; }
import json

import mujoco
import mujoco_warp
import torch
import warp

if not torch.cuda.is_available():
    raise SystemExit(f"this torch ({torch.__version__}) sees no CUDA device")
print(json.dumps({"card": torch.cuda.get_device_name(0), "torch": torch.__version__, "cuda": torch.version.cuda,
                  "mujoco": mujoco.__version__, "mujoco_warp": mujoco_warp.__version__, "warp": warp.__version__}))
EOF
tail -n 1 "$out"

# bench LIMIT ARGS...: `metaloco ARGS --json` as one line of $out, if LIMIT seconds are left of the budget.
bench() {
  local limit=$1
  shift
  local left=$((BUDGET - SECONDS))
  local line
  if ((left < limit)); then
    line="{\"skipped\": \"$*\", \"seconds_left\": $left}"
  elif ! line=$(timeout "$limit" "$PYTHON" -m metaloco.cli "$@" --json 2>>"$log" |
    "$PYTHON" -c 'import json, sys; print(json.dumps(json.load(sys.stdin)))' 2>>"$log"); then
    line="{\"failed\": \"$*\", \"limit_s\": $limit, \"see\": \"$log\"}"
  fi
  echo "$line" | tee -a "$out"
}

env_bench() { bench "$1" bench env --backend warp --device cuda --robots 32 --steps 200 --envs "$2"; }
train_bench() { bench "$1" bench train --backend warp --device cuda --preset paper --iterations 2 --envs "$2"; }

# The headline sizes first (the targets are for 4096+ environments), so a short budget keeps them.
env_bench 240 1024 # compiles the kernels
env_bench 90 4096
train_bench 120 4096
env_bench 120 8192
train_bench 150 8192
train_bench 90 1024
echo "wrote $out in $SECONDS s"
