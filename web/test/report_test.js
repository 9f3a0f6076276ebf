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
const os = require("os");
const path = require("path");
const { chromium } = require("playwright-core");

const failures = [];

// Every data mark of a view's scene graph: {type, name, items} per instance.
function marksOfViews() {
  const out = {};
  for (const [id, view] of Object.entries(window.sinewViews)) {
    const marks = [];
    const walk = (mark) => {
      if (mark.role === "mark") marks.push({ type: mark.marktype, name: mark.name || "", items: mark.items.length });
      for (const item of mark.items || []) for (const child of item.items || []) walk(child);
    };
    walk(view.scenegraph().root);
    out[id] = marks;
  }
  return out;
}

// The share of pixels of a PNG that are not the page's white, drawn in a canvas.
async function inkOf(context, png) {
  const page = await context.newPage();
  await page.setContent("<canvas id=c></canvas>");
  const ink = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = "data:image/png;base64," + b64;
    await img.decode();
    const c = document.getElementById("c");
    c.width = img.width; c.height = img.height;
    const g = c.getContext("2d");
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let ink = 0;
    const colours = new Set();
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] < 240 || d[i + 1] < 240 || d[i + 2] < 240) ink++;
      if (i % 64 === 0) colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    }
    return { share: ink / (d.length / 4), colours: colours.size, width: c.width, height: c.height };
  }, png.toString("base64"));
  await page.close();
  return ink;
}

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

(async () => {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "sinew-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--no-first-run"],
    viewport: { width: 1200, height: 900 },
  });
  try {
    for (const file of process.argv.slice(2))
      await check(context, JSON.parse(fs.readFileSync(file, "utf8")));
  } finally {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  if (failures.length) {
    for (const f of failures) console.error("FAIL " + f);
    process.exit(1);
  }
})().catch((e) => { console.error(e); process.exit(1); });
