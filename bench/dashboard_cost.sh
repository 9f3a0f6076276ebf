#!/usr/bin/env bash
# What the live dashboard costs a run (docs/dashboard.md, docs/performance.md
# "The live dashboard"): the same quickstart run (seed 1, two local workers)
# without --dashboard, with it and nobody looking, and with it open in
# headless Chromium (the page polls twice a second and redraws each
# generation), the three alternating within each repeat. Prints one line per
# run: mode, wall seconds of the run (sinew's start to its exit), the run's
# evaluations per second over generations 1 and later (timings.csv;
# generation 0 waits for the workers to join) and the master's own seconds
# (breeding and recording, timings.csv), then the medians per mode. Every
# run's generations.csv must equal the first's.
#
#   bench/dashboard_cost.sh [BUILD_DIR] [REPEATS] [GENERATIONS] [POPULATION]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-build/release}" && pwd)
repeats=${2:-5}
generations=${3:-15}
population=${4:-16}
sinew=$build/master/sinew
[ -x "$sinew" ] || { echo "dashboard_cost.sh: $sinew not built" >&2; exit 2; }
work=$(mktemp -d /tmp/sinew-dashboard-cost-XXXXXX)
trap 'rm -rf "$work"' EXIT

# Keeps the dashboard at URL open in headless Chromium until the master stops.
watch() {
  (cd "$here/web" && node -e '
    const { launch } = require("./test/browser");
    (async () => {
      const { context, close } = await launch();
      const page = await context.newPage();
      await page.goto(process.argv[1]);
      for (;;) {
        await new Promise((r) => setTimeout(r, 500));
        try { await fetch(process.argv[1] + "api/run"); } catch (e) { break; }
      }
      await close();
    })().catch(() => {});' "$1") &
}

one_run() {  # MODE OUT
  local mode=$1 out=$2 extra=()
  [ "$mode" = plain ] || extra=(--dashboard 127.0.0.1:0)
  local start end
  start=$(date +%s.%N)
  "$sinew" run "$here/configs/quickstart.yaml" --generations "$generations" \
    --set ga.population="$population" --workers 2 --out "$out" -q "${extra[@]}" \
    >"$out.log" 2>&1 &
  local master=$!
  if [ "$mode" = browser ]; then
    local url=""
    while [ -z "$url" ] && kill -0 $master 2>/dev/null; do
      url=$(grep -o 'dashboard on http://127.0.0.1:[0-9]*/' "$out.log" | cut -d' ' -f3) || true
      sleep 0.05
    done
    [ -n "$url" ] && watch "$url"
  fi
  wait $master
  end=$(date +%s.%N)
  wait  # the browser, if any
  awk -F, -v mode="$mode" -v wall="$(echo "$end - $start" | bc)" '
    NR > 2 { evals += $3 * $2; secs += $2; master += $6 }
    END { printf "%-9s %8.2f %10.2f %9.3f\n", mode, wall, evals / secs, master }' "$out/timings.csv"
  cmp -s "$out/generations.csv" "$work/reference.csv" || {
    [ -f "$work/reference.csv" ] && { echo "dashboard_cost.sh: $mode: generations.csv differs" >&2; exit 1; }
    cp "$out/generations.csv" "$work/reference.csv"; }
}

echo "quickstart, $generations generations of $population, 2 local workers, $repeats repeats"
printf "%-9s %8s %10s %9s\n" mode "wall s" "evals/s" "master s"
for r in $(seq "$repeats"); do
  for mode in plain dashboard browser; do
    one_run $mode "$work/$mode-$r"
  done
done | tee "$work/rows.txt"
echo "medians:"
for mode in plain dashboard browser; do
  grep "^$mode " "$work/rows.txt" | awk -v mode="$mode" '
    { w[NR] = $2; e[NR] = $3; m[NR] = $4 }
    function med(a, n,   i, j, t) { for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
      return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2 }
    END { printf "%-9s %8.2f %10.2f %9.3f\n", mode, med(w, NR), med(e, NR), med(m, NR) }'
done
