#!/usr/bin/env bash
# Runs every benchmark with --json into benchmarks/results/<date>.json. Run it while nothing else runs:
# a background training halves what 2 cores can show.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p benchmarks/results
out="benchmarks/results/$(date +%Y-%m-%d_%H%M).json"
{
  echo '{"env":'
  .venv/bin/metaloco bench env --robots 32 --envs 256 --steps 500 --json
  echo ',"train_gru":'
  .venv/bin/metaloco bench train --preset laptop --arch gru --iterations 5 --json
  echo ',"train_mlp":'
  .venv/bin/metaloco bench train --preset laptop --arch mlp --iterations 5 --json
  echo '}'
} > "$out"
echo "wrote $out"
