#!/usr/bin/env bash
# Prints a markdown table comparing learners where learning can fail: held-out (untrained) and
# cross-task (pre-trained on the suite's other tasks) nDCG@1, each with its shuffled-label
# control, on every dataset given, mean +- sd over the datasets (built with different seeds).
# Usage: scripts/compare-learners.sh "learner1 learner2 ..." dataset-dir... (uses build/coactive)
#   e.g. scripts/compare-learners.sh "bayes-blocks bayes-kernel" data/household-seed{1,2,3}
# Extra eval options (for example --user rules-1) go in COACTIVE_EVAL_OPTIONS.
set -euo pipefail
cd "$(dirname "$0")/.."
coactive="${COACTIVE:-build/coactive}"
learners="$1"
shift
scratch="$(mktemp -d)"
trap 'rm -rf "${scratch}"' EXIT
read -r -a extra <<< "${COACTIVE_EVAL_OPTIONS:-}"
echo "| learner | held-out nDCG@1 | control | cross-task nDCG@1 at t = 0 | mean over iterations | control: t = 0 |"
echo "|---|---|---|---|---|---|"
for learner in ${learners}; do
  rows=()
  for dataset in "$@"; do
    out="${scratch}/$(basename "${dataset}")"
    "${coactive}" eval --quiet --json --dataset "${dataset}" --learner "${learner}" --protocol held-out "${extra[@]}" > "${out}-h.json"
    "${coactive}" eval --quiet --json --dataset "${dataset}" --learner "${learner}" --protocol held-out --shuffle-labels "${extra[@]}" > "${out}-hs.json"
    "${coactive}" eval --quiet --json --dataset "${dataset}" --learner "${learner}" --protocol held-out --setting pretrained "${extra[@]}" > "${out}-c.json"
    "${coactive}" eval --quiet --json --dataset "${dataset}" --learner "${learner}" --protocol held-out --setting pretrained --shuffle-labels "${extra[@]}" > "${out}-cs.json"
    rows+=("${out}")
  done
  python3 - "${learner}" "${rows[@]}" <<'PY'
import json, statistics, sys
learner, runs = sys.argv[1], sys.argv[2:]
def read(suffix, key):
    return [json.load(open(f"{r}-{suffix}.json"))[key] for r in runs]
def cell(values):
    mean = statistics.fmean(values)
    return f"{mean:.3f}" if len(values) < 2 else f"{mean:.3f} +-{statistics.stdev(values):.3f}"
print(f"| {learner} | {cell(read('h', 'mean_ndcg1'))} | {cell(read('hs', 'mean_ndcg1'))} | "
      f"{cell(read('c', 'initial_ndcg1'))} | {cell(read('c', 'mean_ndcg1'))} | {cell(read('cs', 'initial_ndcg1'))} |")
PY
done
