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

// The share of pixels of a PNG that are not the background, and how many
// colours it has. The background: the page's white, or with "mode" the
// picture's most common colour (a 3D view's ground, sky or water).
async function inkOf(context, png, background = "white") {
  const page = await context.newPage();
  await page.setContent("<canvas id=c></canvas>");
  const ink = await page.evaluate(async ([b64, mode]) => {
    const img = new Image();
    img.src = "data:image/png;base64," + b64;
    await img.decode();
    const c = document.getElementById("c");
    c.width = img.width; c.height = img.height;
    const g = c.getContext("2d");
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const counts = new Map();
    for (let i = 0; i < d.length; i += 4) {
      const key = (d[i] << 16) | (d[i + 1] << 8) | d[i + 2];
      counts.set(key, (counts.get(key) || 0) + 1);
    }
    let bg = [255, 255, 255];
    if (mode === "mode") {
      const top = [...counts.entries()].reduce((a, b) => (b[1] > a[1] ? b : a))[0];
      bg = [top >> 16, (top >> 8) & 255, top & 255];
    }
    let ink = 0;
    for (let i = 0; i < d.length; i += 4)
      if (Math.abs(d[i] - bg[0]) > 15 || Math.abs(d[i + 1] - bg[1]) > 15 || Math.abs(d[i + 2] - bg[2]) > 15) ink++;
    return { share: ink / (d.length / 4), colours: counts.size, width: c.width, height: c.height };
  }, [png.toString("base64"), background]);
  await page.close();
  return ink;
}

// A page, opened with every console error or warning, page error and
// network request counted as a failure (the pages are self-contained).
async function openPage(context, file, fail) {
  const page = await context.newPage();
  page.on("console", (m) => { if (m.type() === "error" || m.type() === "warning") fail("console " + m.type() + ": " + m.text()); });
  page.on("pageerror", (e) => fail("page error: " + e));
  await page.route("**/*", (route) => {
    const url = route.request().url();
    if (url.startsWith("file:") || url.startsWith("data:")) return route.continue();
    fail("network request (the page must be self-contained): " + url);
    return route.abort();
  });
  await page.goto("file://" + path.resolve(file));
  return page;
}

// Headless Chromium with a fresh profile; close() ends it and removes the profile.
async function launch() {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "sinew-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: "/usr/bin/chromium",
    headless: true,
    // WebGL for the replay, drawn by the CPU (SwiftShader): no GPU needed.
    args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--disable-background-networking",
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

module.exports = { marksOfViews, inkOf, openPage, launch, withBrowser };
