#!/usr/bin/env bash
# The live dashboard in a real browser (docs/dashboard.md): a real GA run
# with two local workers and `--dashboard 127.0.0.1:0` (a free port, read
# from its log), its page loaded in headless Chromium by
# web/test/dashboard_test.js while it runs; then the run is stopped. The
# screenshot stays in the build folder's report-test/dashboard.png.
#   tests/report/dashboard_test.sh BUILD_DIR
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
sinew=$build/master/sinew
out=$build/report-test
for need in /usr/bin/chromium "$src/web/node_modules/playwright-core"; do
  [ -e "$need" ] || { echo "dashboard_test: $need is missing: run scripts/setup.sh --with-browser" >&2; exit 1; }
done
rm -rf "$out/dashboard-run"
mkdir -p "$out"

"$sinew" run "$src/configs/quickstart.yaml" --generations 200 --set ga.population=8 --workers 2 \
  --out "$out/dashboard-run" -q --dashboard 127.0.0.1:0 >"$out/dashboard-run.log" 2>&1 &
master=$!
trap 'kill -INT $master 2>/dev/null || true' EXIT
url=""
for _ in $(seq 100); do
  url=$(grep -o 'dashboard on http://127.0.0.1:[0-9]*/' "$out/dashboard-run.log" | head -1 | cut -d' ' -f3) || true
  [ -n "$url" ] && break
  kill -0 $master 2>/dev/null || { cat "$out/dashboard-run.log"; exit 1; }
  sleep 0.1
done
[ -n "$url" ] || { echo "dashboard_test: the master printed no dashboard address" >&2; cat "$out/dashboard-run.log"; exit 1; }

cd "$src/web"
node test/dashboard_test.js "$url" "$out/dashboard.png" 2

kill -INT $master
trap - EXIT
code=0
wait $master || code=$?
[ $code -eq 130 ] || { echo "dashboard_test: the master exited $code after SIGINT, expected 130" >&2; cat "$out/dashboard-run.log"; exit 1; }
