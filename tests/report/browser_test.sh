#!/usr/bin/env bash
# The report in a real browser (docs/report.md): a short real GA run and a
# small NEAT sweep study, `sinew report` of the run, of one study run and of
# the study, each loaded in headless Chromium by web/test/report_test.js,
# which reads the charts' series and points from their Vega views. The
# screenshots stay in OUT (the build folder's report-test/).
#   tests/report/browser_test.sh BUILD_DIR
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
sinew=$build/master/sinew
out=$build/report-test
for need in /usr/bin/chromium "$src/web/node_modules/playwright-core"; do
  [ -e "$need" ] || { echo "browser_test: $need is missing: run scripts/setup.sh --with-browser" >&2; exit 1; }
done
rm -rf "$out/run" "$out/study" "$out/xor"
mkdir -p "$out"

"$sinew" run "$src/configs/quickstart.yaml" --generations 3 --set ga.population=10 \
  --workers 2 --out "$out/run" -q >"$out/run.log" 2>&1 || { cat "$out/run.log"; exit 1; }
"$sinew" experiment "$src/tests/report/sweep.plan.yaml" --workers 2 --out "$out/study" -q \
  >"$out/study.log" 2>&1 || { cat "$out/study.log"; exit 1; }
# NEAT on XOR, with a low compatibility threshold: many species.
"$sinew" run "$src/configs/benchmarks/xor_stanley.yaml" --generations 10 --set neat.population=40 \
  --set stop_when_solved=false --set neat.compatibility_threshold=1.0 --workers 1 \
  --out "$out/xor" -q >"$out/xor.log" 2>&1 || { cat "$out/xor.log"; exit 1; }
# The champion's 3D replay and its recording, which the run's report draws
# the gait plots from (docs/report.md); sinew-eval fails if its fitness is
# not the recorded one bit for bit.
"$build/worker/sinew-eval" --config "$out/run/config.yaml" --champion "$out/run/champions/best.json" \
  --replay "$out/run/replay.html" --record "$out/run/replay.json" >"$out/replay.log" 2>&1 ||
  { cat "$out/replay.log"; exit 1; }
"$sinew" report "$out/run"
"$sinew" report "$out/xor"
"$sinew" report "$out/study"
# The study by budget: its summary as two budgets' folders (the page draws
# what the folders hold; tests/master/ReportTest.cpp checks its numbers).
rm -rf "$out/budget" && mkdir -p "$out/budget/g2" "$out/budget/g20"
cp "$out/study/summary.csv" "$out/budget/g2/" && cp "$out/study/summary.csv" "$out/budget/g20/"
"$sinew" report "$out/budget"
neat_run=$out/study/sc-j3/seed_2
"$sinew" report "$neat_run" -o "$out/neat-run.html"

# What the page must draw, from what the runs were: 3 generations; the
# quadruped's 4 legs of two 2-DOF joints (8 muscle groups) of 4 nodes; the
# champion network's neurons and enabled links (its genome, in best.json);
# the species the NEAT run had (species.csv), one stacked area each.
read -r neurons links < <(node -e '
  const g = require(process.argv[1]).genome.neat;
  console.log(g.neurons.length, g.links.filter((l) => l.enabled !== false).length);' \
  "$neat_run/champions/best.json")
species=$(tail -n +2 "$neat_run/species.csv" | cut -d, -f2 | sort -u | wc -l)
read -r xor_neurons xor_links < <(node -e '
  const g = require(process.argv[1]).genome.neat;
  console.log(g.neurons.length, g.links.filter((l) => l.enabled !== false).length);' \
  "$out/xor/champions/best.json")
xor_species=$(tail -n +2 "$out/xor/species.csv" | cut -d, -f2 | sort -u | wc -l)
[ "$xor_species" -ge 3 ] || { echo "browser_test: the XOR run has $xor_species species; want several" >&2; exit 1; }

# The gait charts' series and points, from the recording: one line per
# motor axis of every sample; one bar per run of samples with a foot down
# (a foot: a touch-sensor body); the torso's path through every sample. The
# replay: the robot's bodies, the champion's distance (best.json) and the
# ground contacts of its last sample.
read -r axes samples footfalls bodies distance contacts < <(node -e '
  const r = require(process.argv[1]);
  const champion = require(process.argv[2]);
  const n = r.bodies.length;
  let runs = 0;
  r.bodies.forEach((b, i) => {
    if (!b.touch_sensor) return;
    for (let k = 0; k < r.time.length; k++)
      if (r.ground[k * n + i] && (k === 0 || !r.ground[(k - 1) * n + i])) runs++;
  });
  const d = champion.metrics.find((m) => m.name === "distance").value;
  console.log(r.axes.length, r.time.length, runs, n, d, r.contact_counts[r.time.length - 1]);' "$out/run/replay.json" "$out/run/champions/best.json")
[ "$footfalls" -ge 1 ] || { echo "browser_test: the champion never puts a foot down" >&2; exit 1; }
cat >"$out/replay.checks.json" <<JSON
{"replay": "$out/run/replay.html", "screenshot": "$out/replay.png", "bodies": $bodies, "distance": $distance,
 "contacts": $contacts}
JSON
# In water: the chapter 3 fish in the sweeping flow, held still
# (--physics-only), 3 s; its surface 2 m up and the flow's arrow drawn.
echo '{}' >"$out/empty-genome.json"
"$build/worker/sinew-eval" --config "$src/configs/chapter3/sweeping.yaml" --genome "$out/empty-genome.json" \
  --physics-only --set scenario.duration=3 --set scenario.station_keeping.transient=1 \
  --replay "$out/fish-replay.html" --record "$out/fish-replay.json" >"$out/fish.log" 2>&1 ||
  { cat "$out/fish.log"; exit 1; }
read -r fish_bodies fish_contacts fish_surface < <(node -e '
  const r = require(process.argv[1]);
  console.log(r.bodies.length, r.contact_counts[r.time.length - 1], r.water.surface);' "$out/fish-replay.json")
fish_distance=$(sed -n 's/^distance //p' "$out/fish.log")
cat >"$out/fish-replay.checks.json" <<JSON
{"replay": "$out/fish-replay.html", "screenshot": "$out/fish-replay.png", "bodies": $fish_bodies,
 "distance": $fish_distance, "contacts": $fish_contacts, "water": $fish_surface}
JSON
cat >"$out/run.checks.json" <<JSON
{"report": "$out/run/report.html", "screenshot": "$out/run-report.png",
 "charts": {
  "fitness": [{"type": "line", "series": 3, "points": 3}],
  "outcomes": [{"type": "line", "series": 3, "points": 3}],
  "height": [{"type": "line", "series": 2, "points": 3}],
  "muscles": [{"type": "symbol", "series": 8, "points": 4}, {"type": "rule", "series": 8, "points": 4}],
  "muscle_curves": [{"type": "line", "series": 32, "points": 81}],
  "gait_angles": [{"type": "line", "series": $axes, "points": $samples}],
  "gait_footfall": [{"type": "rect", "series": 1, "points": $footfalls}],
  "gait_path": [{"type": "line", "series": 1, "points": $samples}, {"type": "symbol", "series": 1, "points": 1}],
  "throughput": [{"type": "line", "series": 2, "points": 3}]},
 "links": {"#replay-link": "replay.html"}}
JSON
cat >"$out/neat-run.checks.json" <<JSON
{"report": "$out/neat-run.html", "screenshot": "$out/neat-run-report.png",
 "charts": {
  "fitness": [{"type": "line", "series": 3, "points": 2}],
  "outcomes": [{"type": "line", "series": 3, "points": 2}],
  "height": [{"type": "line", "series": 2, "points": 2}],
  "species": [{"type": "area", "series": $species, "points": 2}],
  "network_size": [{"type": "line", "series": 2, "points": 2}],
  "network": [{"type": "line", "series": $links}, {"type": "symbol", "series": 1, "points": $neurons},
              {"type": "text", "series": 1, "points": $neurons}],
  "muscles": [{"type": "symbol", "series": 3, "points": 4}],
  "muscle_curves": [{"type": "line", "series": 12, "points": 81}],
  "throughput": [{"type": "line", "series": 2, "points": 2}]}}
JSON
cat >"$out/xor.checks.json" <<JSON
{"report": "$out/xor/report.html", "screenshot": "$out/xor-report.png",
 "charts": {
  "fitness": [{"type": "line", "series": 3, "points": 10}],
  "outcomes": [{"type": "line", "series": 3, "points": 10}],
  "species": [{"type": "area", "series": $xor_species, "points": 10}],
  "network_size": [{"type": "line", "series": 2, "points": 10}],
  "network": [{"type": "line", "series": $xor_links}, {"type": "symbol", "series": 1, "points": $xor_neurons}],
  "throughput": [{"type": "line", "series": 2, "points": 10}]}}
JSON
# 4 treatments (sc, ann x 2, 3 joints) x 2 replicates, 2 generations; 4
# metrics (fitness, height, connections, hidden nodes); tests between the
# treatments at the same joint count: 2.
cat >"$out/study.checks.json" <<JSON
{"report": "$out/study/report.html", "screenshot": "$out/study-report.png",
 "charts": {
  "best_curve": [{"type": "line", "series": 4, "points": 2}, {"type": "area", "series": 4, "points": 2}],
  "mean_curve": [{"type": "line", "series": 4, "points": 2}, {"type": "area", "series": 4, "points": 2}],
  "box": [{"type": "symbol", "series": 4, "points": 8}],
  "sweep": [{"type": "line", "series": 8, "points": 2}, {"type": "area", "series": 8, "points": 2}]},
 "tables": {"#treatments table tbody tr": 4, "#tests table tbody tr": 2}}
JSON
# The budget page: 4 treatments at 2 budgets; 2 pairs (the same joint count).
cat >"$out/budget.checks.json" <<JSON
{"report": "$out/budget/report.html", "screenshot": "$out/budget-report.png",
 "charts": {
  "budget_means": [{"type": "line", "series": 4, "points": 2}, {"type": "area", "series": 4, "points": 2}],
  "budget_gap": [{"type": "line", "series": 2, "points": 2}],
  "budget_p": [{"type": "line", "series": 2, "points": 2}]},
 "tables": {"#budgets table tbody tr": 2, "#gaps table tbody tr": 2}}
JSON
cd "$src/web"
node test/report_test.js "$out/replay.checks.json" "$out/fish-replay.checks.json" "$out/run.checks.json" "$out/neat-run.checks.json" "$out/xor.checks.json" \
  "$out/study.checks.json" "$out/budget.checks.json"
