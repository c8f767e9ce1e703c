#!/usr/bin/env bash
# The carry-over comparison on datasets rebuilt with other seeds: builds data/<suite>-seed<S>
# for S in SEEDS (default 1 2 3; a dataset already there is reused only with --keep-datasets)
# and runs `coactive experiment carry-over` on the datasets of each suite together, into
# docs/results/carry-over-datasets-<suite>/ (the summary: carry-over-datasets.md there).
# Usage: scripts/carry-over-datasets.sh [--keep-datasets] [SEED ...]
set -euo pipefail
cd "$(dirname "$0")/.."
keep=0
seeds=()
for arg in "$@"; do
  case "${arg}" in
    --keep-datasets) keep=1 ;;
    ''|*[!0-9]*) echo "usage: scripts/carry-over-datasets.sh [--keep-datasets] [SEED ...]" >&2; exit 2 ;;
    *) seeds+=("${arg}") ;;
  esac
done
if [ "${#seeds[@]}" = 0 ]; then seeds=(1 2 3); fi
scripts/build.sh
for suite in household grocery; do
  dirs=()
  for seed in "${seeds[@]}"; do
    dir="data/${suite}-seed${seed}"
    if [ "${keep}" = 0 ] || [ ! -f "${dir}/suite.json" ]; then
      build/coactive dataset build --suite "${suite}" --seed "${seed}" --out "${dir}" --quiet
    fi
    dirs+=(--dataset "${dir}")
  done
  build/coactive experiment carry-over "${dirs[@]}" --quiet --out "docs/results/carry-over-datasets-${suite}" > /dev/null
  echo "wrote docs/results/carry-over-datasets-${suite}/carry-over-datasets.md"
done
