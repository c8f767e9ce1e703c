#!/usr/bin/env bash
# Regenerates docs/results.md and docs/results/: builds coactive, builds the household and
# grocery datasets into data/, then runs every experiment of the paper on both.
# Usage: scripts/results.sh [SEED] [--keep-datasets] (default seed 1).
# The datasets are rebuilt every time: they depend on the sampler, the suites' scenes and the
# simulated expert, any of which the code may have changed. --keep-datasets reuses
# data/<suite>-seed<SEED> when it is there (only when nothing of those has changed).
set -euo pipefail
cd "$(dirname "$0")/.."
seed=1
keep=0
for arg in "$@"; do
  case "${arg}" in
    --keep-datasets) keep=1 ;;
    ''|*[!0-9]*) echo "usage: scripts/results.sh [SEED] [--keep-datasets]" >&2; exit 2 ;;
    *) seed="${arg}" ;;
  esac
done
scripts/build.sh
for suite in household grocery; do
  dir="data/${suite}-seed${seed}"
  if [ "${keep}" = 0 ] || [ ! -f "${dir}/suite.json" ]; then
    build/coactive dataset build --suite "${suite}" --seed "${seed}" --out "${dir}"
  fi
done
# docs/discussion.md discusses the numbers of seed 1: it is appended to those only.
discussion=()
if [ "${seed}" = 1 ]; then discussion=(--discussion docs/discussion.md); fi
build/coactive report --seed "${seed}" --dataset "data/household-seed${seed}" --dataset "data/grocery-seed${seed}" \
  --out docs/results.md --figures docs/results "${discussion[@]}"
