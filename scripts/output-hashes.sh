#!/usr/bin/env bash
# Prints SHA-256 hashes of outputs that must stay byte for byte the same across a refactoring
# (docs/benchmarks.md, the readability work): candidate sets sampled on every built-in scene
# (deterministic budgets only, two seeds, one and two threads), their features, a run of the
# main job, and a suite's scenes. Run it before and after a change and compare:
#   scripts/output-hashes.sh > before.txt; (change, rebuild); scripts/output-hashes.sh | diff before.txt -
# Usage: scripts/output-hashes.sh [path/to/coactive] (default build/coactive).
set -euo pipefail
cd "$(dirname "$0")/.."
coactive="${1:-build/coactive}"
scratch="$(mktemp -d)"
trap 'rm -rf "${scratch}"' EXIT
budgets=(--time-per-trajectory 600 --time-budget 36000 --quiet)
for scene in default baxter-checkout panda-kitchen; do
  for seed in 1 2; do
    for threads in 1 2; do
      out="${scratch}/${scene}-${seed}-${threads}.json"
      "${coactive}" sample --scene "${scene}" --count 12 --seed "${seed}" --threads "${threads}" "${budgets[@]}" --out "${out}"
      echo "$(sha256sum < "${out}" | cut -c1-64)  sample ${scene} seed ${seed} threads ${threads}"
    done
    "${coactive}" features --scene "${scene}" --trajectories "${scratch}/${scene}-${seed}-1.json" --out "${scratch}/phi.json"
    echo "$(sha256sum < "${scratch}/phi.json" | cut -c1-64)  features ${scene} seed ${seed}"
  done
done
"${coactive}" run --json > "${scratch}/run.json"
echo "$(sha256sum < "${scratch}/run.json" | cut -c1-64)  run (the main job on the default scene)"
for suite in household grocery; do
  "${coactive}" suite scenes --suite "${suite}" --out "${scratch}/${suite}" > /dev/null
  echo "$(cd "${scratch}/${suite}" && find . -type f | LC_ALL=C sort | xargs sha256sum | sha256sum | cut -c1-64)  suite scenes ${suite}"
done
