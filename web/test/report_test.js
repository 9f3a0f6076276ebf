// Loads a `sinew report` page in headless Chromium (Debian's, driven by
// playwright-core) and checks what it drew, as read from each chart's Vega
// view: the number of series (mark instances) and points (their items).
// Also: no console error, no page error, no network request (the page is
// self-contained), and a full-page screenshot that is not blank.
//
//   node report_test.js CHECKS.json...    (one browser for them all)
//
// CHECKS.json: {"report": FILE, "screenshot": PNG, "charts": {ID: [EXPECT...]},
//               "tables": {CSS_SELECTOR: ROWS}, "links": {CSS_SELECTOR: HREF}}
//           or {"replay": FILE, "screenshot": PNG, "bodies": N, "distance": M,
//               "contacts": C (ground contacts of the last sample),
//               "water": Z (the surface's height, in water only)}
//              (a page of sinew-eval --replay)
// where EXPECT is {"type": "line", "series": N, "points": M} (points: the
// items of every instance; omitted: not checked; "name": a substring of the
// mark's name, to pick a layer).
"use strict";
const fs = require("fs");
const path = require("path");
const { inkOf, marksOfViews, openPage, withBrowser } = require("./browser");

const failures = [];

// Loads a replay of sinew-eval --replay and checks it: the scene holds the
// robot's bodies; played to the end at 16x, the torso has moved by the
// champion's distance (within 1 mm); the 3D view is not blank.
async function checkReplay(context, checks) {
  const fail = (what) => failures.push(path.basename(checks.replay) + ": " + what);
  const page = await openPage(context, checks.replay, fail);
  await page.waitForFunction(() => window.sinewReplay !== undefined, null, { timeout: 15000 });
  await page.evaluate(() => window.sinewReplay.ready);
  const got = await page.evaluate(async () => {
    const r = window.sinewReplay;
    let bodies = 0, shapes = 0;
    r.scene.traverse((o) => {
      if (o.userData.body !== undefined) {
        bodies++;
        if (o.children.some((c) => c.isMesh && c.geometry)) shapes++;
      }
    });
    r.pause();
    r.seek(0);
    const a = r.torso();
    r.setSpeed(16);
    const started = performance.now();
    await r.play();
    const b = r.torso();
    const water = r.scene.getObjectByName("water");
    const flow = r.scene.getObjectByName("flow");
    return { bodies, shapes, contacts: r.scene.getObjectByName("contacts").count,
             water: water ? water.position.z : null, flow: flow && flow.visible, moved: Math.hypot(b.x - a.x, b.y - a.y), time: r.time(),
             duration: r.duration, seconds: (performance.now() - started) / 1000,
             canvas: r.renderer.domElement.toDataURL("image/png").split(",")[1] };
  });
  if (got.bodies !== checks.bodies || got.shapes !== checks.bodies)
    fail("the scene holds " + got.bodies + " bodies (" + got.shapes + " with a shape), expected " + checks.bodies);
  if (!(Math.abs(got.moved - checks.distance) <= 0.001))
    fail("the torso moved " + got.moved + " m when played, the champion's distance is " + checks.distance + " m");
  if (got.time !== got.duration) fail("played to " + got.time + " s of " + got.duration + " s");
  if (checks.water !== undefined && (got.water !== checks.water || !got.flow))
    fail("the water's surface is at " + got.water + " (expected " + checks.water + "), its flow arrow " +
         (got.flow ? "shown" : "missing"));
  if (checks.water === undefined && got.water !== null) fail("water drawn on land");
  if (got.contacts !== checks.contacts)
    fail("the last sample shows " + got.contacts + " ground contacts, the recording has " + checks.contacts);
  const ink = await inkOf(context, Buffer.from(got.canvas, "base64"), "mode");
  if (ink.share < 0.02 || ink.colours < 8) fail("the 3D view looks blank (or holds no robot): " + JSON.stringify(ink));
  await page.screenshot({ path: checks.screenshot });
  await page.close();
  console.log(path.basename(checks.replay) + ": " + got.bodies + " bodies, moved " + got.moved.toFixed(6) +
              " m (distance " + checks.distance.toFixed(6) + ") in " + got.seconds.toFixed(2) +
              " s at 16x, view " + (100 * ink.share).toFixed(1) + "% drawn, screenshot " + checks.screenshot);
}

// Loads one report and checks it; failures go to `failures`.
async function check(context, checks) {
  if (checks.replay) return checkReplay(context, checks);
  const fail = (what) => failures.push(path.basename(checks.report) + ": " + what);
  const page = await openPage(context, checks.report, fail);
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
  for (const [selector, href] of Object.entries(checks.links || {})) {
    const got = await page.locator(selector).getAttribute("href").catch(() => null);
    if (got !== href) fail("link " + selector + ": " + got + ", expected " + href);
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
