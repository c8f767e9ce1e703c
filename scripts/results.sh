#!/usr/bin/env bash
# Regenerates docs/results.md and docs/results/: builds coactive, builds the household and
# grocery datasets into data/ (kept when already there for the same seed), then runs every
# experiment of the paper on both. Usage: scripts/results.sh [SEED] (default 1).
set -euo pipefail
cd "$(dirname "$0")/.."
seed="${1:-1}"
scripts/build.sh
for suite in household grocery; do
  dir="data/${suite}-seed${seed}"
  if [ ! -f "${dir}/suite.json" ]; then
    build/coactive dataset build --suite "${suite}" --seed "${seed}" --out "${dir}"
  fi
done
build/coactive report --seed "${seed}" --dataset "data/household-seed${seed}" --dataset "data/grocery-seed${seed}" \
  --out docs/results.md --figures docs/results
