// Loads the live dashboard of a running master (`sinew run --dashboard`,
// docs/dashboard.md) in headless Chromium and checks, as read from the
// page: the report's charts are drawn and gain points as generations
// arrive (from each chart's Vega view), the workers table holds the run's
// workers, no console error or warning, no page error, no request to any
// host but the dashboard, and a full-page screenshot that is not blank.
//
//   node dashboard_test.js URL SCREENSHOT.png WORKERS
"use strict";
const { marksOfViews, inkOf, withBrowser } = require("./browser");

const [url, screenshot, workersWanted] = process.argv.slice(2);
const origin = new URL(url).origin;
const failures = [];
const fail = (what) => failures.push("dashboard: " + what);
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// The fewest points of a chart's line series (each series one line mark).
const linePoints = (marks, id) => {
  const lines = (marks[id] || []).filter((m) => m.type === "line");
  return lines.length ? Math.min(...lines.map((m) => m.items)) : -1;
};

// Waits until the master has recorded `generation` (so the page has charts).
async function waitForGeneration(generation, seconds) {
  const end = Date.now() + seconds * 1000;
  while (Date.now() < end) {
    try {
      const run = await (await fetch(url + "api/run")).json();
      if (run.generation >= generation) return run;
    } catch (e) { /* not listening yet */ }
    await sleep(200);
  }
  throw new Error("the master at " + url + " recorded no generation " + generation + " in " + seconds + " s");
}

withBrowser(failures, async (context) => {
  await waitForGeneration(1, 120);
  const page = await context.newPage();
  page.on("console", (m) => { if (m.type() === "error" || m.type() === "warning") fail("console " + m.type() + ": " + m.text()); });
  page.on("pageerror", (e) => fail("page error: " + e));
  await page.route("**/*", (route) => {
    const request = route.request().url();
    if (request.startsWith(origin + "/") || request.startsWith("data:")) return route.continue();
    fail("network request beyond the dashboard: " + request);
    return route.abort();
  });
  await page.goto(url);
  await page.waitForFunction(() => window.sinewReady !== undefined && window.sinewLive !== undefined,
                             null, { timeout: 15000 });
  await page.evaluate(() => window.sinewReady);
  await page.waitForFunction(() => window.sinewLive.polls >= 1, null, { timeout: 15000 });

  const charts = ["fitness", "outcomes", "height", "throughput"];
  const before = await page.evaluate(marksOfViews);
  for (const id of charts)
    if (linePoints(before, id) < 1) fail(id + ": no points drawn " + JSON.stringify(before[id]));
  // The charts gain points as generations arrive: three more, drawn in place.
  const first = linePoints(before, "fitness");
  const end = Date.now() + 90000;
  let after = before;
  while (Date.now() < end && linePoints(after, "fitness") < first + 3) {
    await sleep(500);
    after = await page.evaluate(marksOfViews);
  }
  for (const id of charts) {
    if (linePoints(after, id) < linePoints(before, id) + 3)
      fail(id + ": points went from " + linePoints(before, id) + " to " + linePoints(after, id) + ", expected 3 more");
  }
  const live = await page.evaluate(() => ({ redraws: window.sinewLive.redraws, run: window.sinewLive.run }));
  // Drawn again in place (a reload would start the count again), at least once.
  if (live.redraws < 1) fail("redrawn " + live.redraws + " times in place, expected at least once");
  // The page shows no generation the master has not recorded.
  const drawn = linePoints(after, "fitness");
  if (drawn > live.run.generation + 2) fail(drawn + " points drawn but the master is at generation " + live.run.generation);

  const workers = await page.locator("#live-workers tbody tr").count();
  if (workers !== Number(workersWanted)) fail("workers table: " + workers + " rows, expected " + workersWanted);
  const counters = await page.locator("#live-dispatch tbody tr").count();
  if (counters < 10) fail("dispatch counters: " + counters + " rows");
  const status = await page.locator("#live-status").textContent();
  if (!/running, generation \d+ of/.test(status)) fail("status line: " + status);

  const png = await page.screenshot({ path: screenshot, fullPage: true });
  const ink = await inkOf(context, png);
  if (ink.share < 0.02 || ink.colours < 8) fail("screenshot looks blank: " + JSON.stringify(ink));
  await page.close();
  console.log("dashboard: fitness points " + first + " -> " + drawn + ", " + live.redraws + " redraws, " +
              workers + " workers, screenshot " + ink.width + "x" + ink.height + " (" +
              (100 * ink.share).toFixed(1) + "% ink) in " + screenshot);
});
