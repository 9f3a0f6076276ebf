// What the browser tests share (report_test.js, dashboard_test.js): Debian's
// headless Chromium driven by playwright-core, the marks a page's Vega views
// drew, and how much of a screenshot is not blank.
"use strict";
const fs = require("fs");
const os = require("os");
const path = require("path");
const { chromium } = require("playwright-core");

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

// Headless Chromium with a fresh profile; close() ends it and removes the profile.
async function launch() {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "sinew-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--no-first-run"],
    viewport: { width: 1200, height: 900 },
  });
  const close = async () => {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  };
  return { context, close };
}

// Runs body(context) in a fresh browser, then prints every failure (an
// array body filled) and exits 1 if there is one, or if body threw.
function withBrowser(failures, body) {
  (async () => {
    const { context, close } = await launch();
    try {
      await body(context);
    } finally {
      await close();
    }
    for (const f of failures) console.error("FAIL " + f);
    if (failures.length) process.exit(1);
  })().catch((e) => { console.error(e); process.exit(1); });
}

module.exports = { marksOfViews, inkOf, launch, withBrowser };
