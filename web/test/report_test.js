// Loads a `sinew report` page in headless Chromium (Debian's, driven by
// playwright-core) and checks what it drew, as read from each chart's Vega
// view: the number of series (mark instances) and points (their items).
// Also: no console error, no page error, no network request (the page is
// self-contained), and a full-page screenshot that is not blank.
//
//   node report_test.js CHECKS.json...    (one browser for them all)
//
// CHECKS.json: {"report": FILE, "screenshot": PNG, "charts": {ID: [EXPECT...]},
//               "tables": {CSS_SELECTOR: ROWS}}
// where EXPECT is {"type": "line", "series": N, "points": M} (points: the
// items of every instance; omitted: not checked; "name": a substring of the
// mark's name, to pick a layer).
"use strict";
const fs = require("fs");
const path = require("path");
const { marksOfViews, inkOf, withBrowser } = require("./browser");

const failures = [];

// Loads one report and checks it; failures go to `failures`.
async function check(context, checks) {
  const fail = (what) => failures.push(path.basename(checks.report) + ": " + what);
  const page = await context.newPage();
  page.on("console", (m) => { if (m.type() === "error" || m.type() === "warning") fail("console " + m.type() + ": " + m.text()); });
  page.on("pageerror", (e) => fail("page error: " + e));
  await page.route("**/*", (route) => {
    const url = route.request().url();
    if (url.startsWith("file:") || url.startsWith("data:")) return route.continue();
    fail("network request (the page must be self-contained): " + url);
    return route.abort();
  });
  await page.goto("file://" + path.resolve(checks.report));
  await page.waitForFunction(() => window.sinewReady !== undefined, null, { timeout: 15000 });
  await page.evaluate(() => window.sinewReady);
  const marks = await page.evaluate(marksOfViews);

  const wanted = Object.keys(checks.charts).sort();
  const drawn = Object.keys(marks).sort();
  if (JSON.stringify(wanted) !== JSON.stringify(drawn))
    fail("charts drawn " + JSON.stringify(drawn) + ", expected " + JSON.stringify(wanted));
  for (const [id, expects] of Object.entries(checks.charts)) {
    for (const e of expects) {
      const got = (marks[id] || []).filter((m) => m.type === e.type && m.name.includes(e.name || ""));
      const what = id + ": " + e.type + (e.name ? " '" + e.name + "'" : "");
      if (e.series !== undefined && got.length !== e.series)
        fail(what + ": " + got.length + " series, expected " + e.series);
      if (e.points !== undefined) {
        const bad = got.filter((m) => m.items !== e.points);
        if (bad.length || !got.length)
          fail(what + ": points per series " + JSON.stringify(got.map((m) => m.items)) + ", expected " + e.points);
      }
    }
  }
  for (const [selector, rows] of Object.entries(checks.tables || {})) {
    const n = await page.locator(selector).count();
    if (n !== rows) fail("table " + selector + ": " + n + " rows, expected " + rows);
  }
  const png = await page.screenshot({ path: checks.screenshot, fullPage: true });
  await page.close();
  const ink = await inkOf(context, png);
  if (ink.share < 0.02 || ink.colours < 8)
    fail("screenshot looks blank: " + JSON.stringify(ink));
  console.log(path.basename(checks.report) + ": " + drawn.length + " charts, screenshot " +
              ink.width + "x" + ink.height + " (" + (100 * ink.share).toFixed(1) + "% ink) in " + checks.screenshot);
}

withBrowser(failures, async (context) => {
  for (const file of process.argv.slice(2))
    await check(context, JSON.parse(fs.readFileSync(file, "utf8")));
});
