#!/usr/bin/env bash
# Follows the dissertation's reversed findings with budget (docs/findings.md):
# each study's runs are evolved to 1x, then continued exactly to 4x and 10x
# the reduced study's generations. Run it again to continue where it stopped
# (a finished budget costs nothing; an interrupted run resumes from its last
# checkpoint). After each budget the study's summary.csv, curves.csv and
# comparison.md are copied to a folder named by its generations (g300, ...)
# in docs/results/chapter6-budget, worm-budget or hopper-budget, its report
# (sinew report: gap and p against generations) is written again there, and
# docs/findings.md is written again (scripts/findings.py) to table them.
#
# Usage: scripts/budget-studies.sh [chapter6|worm|hopper ...]   (default: all three)
# Environment: SINEW_BIN (default build/release/master/sinew; the studies'
# binary), SINEW_REPORT_BIN (the reports', default build/release/master/sinew), SINEW_NICE
# (default 19), SINEW_STUDIES (default studies/), SINEW_BUDGETS (default "1 4 10").
#
# The studies run at the lowest CPU priority beside other work, so their
# liveness window and task deadline are a minute and five minutes: a worker
# starved of CPU by other processes is never taken for a dead one. They are
# part of each run's config, so every continuation passes the same values.
set -euo pipefail
cd "$(dirname "$0")/.."
sinew=${SINEW_BIN:-build/release/master/sinew}
studies=${SINEW_STUDIES:-studies}
budgets=${SINEW_BUDGETS:-1 4 10}
# The budget report needs a sinew that has it (a frozen SINEW_BIN may not).
reporter=${SINEW_REPORT_BIN:-build/release/master/sinew}
[ -x "$reporter" ] || reporter=$sinew
[ -x "$sinew" ] || { echo "budget-studies: no sinew binary at $sinew (scripts/build.sh release)" >&2; exit 2; }

# name: plan, output folder, the reduced study's generations
declare -A plan=([chapter6]=configs/studies/chapter6_reduced.plan.yaml
                 [worm]=configs/studies/worm_budget.plan.yaml
                 [hopper]=configs/studies/hopper_budget.plan.yaml)
declare -A folder=([chapter6]=chapter6-budget [worm]=worm-budget [hopper]=hopper-budget)
declare -A base=([chapter6]=300 [worm]=50 [hopper]=30)

which=("$@")
[ ${#which[@]} -gt 0 ] || which=(chapter6 worm hopper)
for w in "${which[@]}"; do
  [ -n "${plan[$w]:-}" ] || { echo "budget-studies: unknown study '$w' (chapter6, worm, hopper)" >&2; exit 2; }
done

# Budgets in turn, every study at a budget before any goes further, so each
# finding gets its 4x answer before any gets its 10x one.
for b in $budgets; do
  for w in "${which[@]}"; do
    g=$((base[$w] * b))
    out="$studies/${folder[$w]}"
    dest="docs/results/${folder[$w]}/g$g"
    # A budget already copied out is finished: its runs have gone further
    # since, and a run never shrinks back to fewer generations.
    if [ -f "$dest/summary.csv" ]; then
      echo "budget-studies: $w at ${b}x ($g generations) done already ($dest)"
      continue
    fi
    echo "budget-studies: $w at ${b}x ($g generations) in $out, $(date -u +%FT%TZ)"
    nice -n "${SINEW_NICE:-19}" "$sinew" experiment "${plan[$w]}" -g "$g" --out "$out" --quiet \
      --set dispatch.liveness=60 --set dispatch.min_task_deadline_ms=300000
    mkdir -p "$dest"
    cp "$out/summary.csv" "$out/curves.csv" "$out/comparison.md" "$dest/"
    echo "budget-studies: $w at ${b}x done, $(date -u +%FT%TZ); outputs in $dest"
    # The gap and p against generations, over every budget copied so far.
    "$reporter" report "docs/results/${folder[$w]}" ||
      echo "budget-studies: sinew report docs/results/${folder[$w]} failed; run it again before committing" >&2
    # docs/findings.md tables every budget committed: write it again with them.
    scripts/findings.py --sinew "$sinew" ||
      echo "budget-studies: scripts/findings.py failed; run it again before committing $dest" >&2
  done
done
