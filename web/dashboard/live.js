// The live part of `sinew run --dashboard` (docs/dashboard.md). The master
// serves the report's page of the run (web/report/template.html, drawn by
// its own script) with this script after it. It adds the live section (the
// run's state, the workers table, the dispatch counters, a study's runs),
// polls the master's /api/run and /api/workers every second, and when a
// generation was recorded fetches /api/page and hands each chart its new
// datasets (or reloads the page if the charts themselves changed). It asks
// nothing of any host but the dashboard's. window.sinewLive counts its
// polls and redraws, for the browser test.
(function () {
  "use strict";
  const token = new URLSearchParams(window.location.search).get("token");
  const api = async (path) => {
    const response = await fetch(path + (token ? "?token=" + encodeURIComponent(token) : ""),
                                 { cache: "no-store" });
    if (!response.ok) throw new Error(path + ": HTTP " + response.status);
    return response.json();
  };
  const live = { polls: 0, redraws: 0, version: window.sinewPageVersion, run: null, workers: null };
  window.sinewLive = live;

  const main = document.getElementById("report");
  const make = (tag, text, id) => {
    const el = document.createElement(tag);
    if (text) el.textContent = text;
    if (id) el.id = id;
    return el;
  };
  const section = make("section", null, "live");
  section.appendChild(make("h2", "Live"));
  const status = section.appendChild(make("p", "Connecting to the master...", "live-status"));
  status.className = "note";
  const runsTitle = section.appendChild(make("h3", "Runs"));
  const runsTable = section.appendChild(make("div", null, "live-runs"));
  section.appendChild(make("h3", "Workers"));
  const workersTable = section.appendChild(make("div", null, "live-workers"));
  section.appendChild(make("h3", "Dispatch counters"));
  const dispatchTable = section.appendChild(make("div", null, "live-dispatch"));
  runsTitle.hidden = true;
  const firstSection = main.querySelector("section");
  main.insertBefore(section, firstSection);

  const fmt = (v, digits) => (typeof v === "number" ? Number(v.toPrecision(digits || 5)).toString() : String(v));
  const hms = (s) => {
    const t = Math.round(s);
    return Math.floor(t / 3600) + ":" + String(Math.floor(t / 60) % 60).padStart(2, "0") + ":" +
           String(t % 60).padStart(2, "0");
  };
  // A table of rows of cells (text only: worker names come from the network).
  const table = (target, header, rows) => {
    const t = make("table");
    const head = t.appendChild(make("thead")).appendChild(make("tr"));
    for (const h of header) head.appendChild(make("th", h));
    const body = t.appendChild(make("tbody"));
    for (const row of rows) {
      const tr = body.appendChild(make("tr"));
      for (const cell of row) tr.appendChild(make("td", fmt(cell)));
    }
    target.replaceChildren(t);
  };

  const showRun = (run) => {
    let text = run.kind === "study" ? "Study " : "Run ";
    text += run.name + " (" + run.dir + "): " + run.state;
    if (run.kind === "run" && run.last) {
      const g = run.last;
      text += ", generation " + g.generation + " of " + g.generations + " (0-based), best " +
              fmt(g.best) + ", mean " + fmt(g.mean) + ", " + fmt(g.evaluations_per_second, 4) +
              " evaluations/s, " + hms(g.remaining_seconds) + " left";
    }
    if (run.progress) {
      const p = run.progress;
      text += ", " + p.done + " of " + p.runs + " runs done, " + p.running + " running, " +
              fmt(p.evaluations_per_second, 4) + " evaluations/s, " +
              fmt(100 * p.utilisation, 3) + "% busy, " + hms(p.remaining_seconds) + " left";
    }
    status.textContent = text + ".";
    if (run.runs) {
      runsTitle.hidden = false;
      table(runsTable, ["treatment", "seed", "state", "generation", "of", "best"],
            run.runs.map((r) => [r.treatment, r.seed, r.state, r.generation < 0 ? "" : r.generation,
                                 r.generations, r.best === undefined ? "" : r.best]));
    }
  };

  const showWorkers = (w) => {
    table(workersTable, ["id", "host", "slots", "evaluations", "rate (per s)", "tasks held", "last seen (s ago)"],
          w.workers.map((x) => [x.id + (x.calibrating ? " (calibrating)" : ""), x.host, x.slots,
                                x.evaluations, fmt(x.rate, 3), x.held, fmt(x.last_seen_seconds, 2)]));
    if (w.dispatch) {
      const d = w.dispatch;
      table(dispatchTable, ["counter", "value"], Object.keys(d).map((k) => [k.replace(/_/g, " "), d[k]]));
    }
  };

  // The charts of a page, by id, and its datasets' names.
  const chartIds = (page) => page.sections.flatMap((s) => (s.charts || []).map((c) => c.id)).sort();

  const redraw = async () => {
    const answer = await api("/api/page");
    const page = answer.page;
    const drawn = Object.keys(window.sinewViews || {}).sort();
    if (JSON.stringify(chartIds(page)) !== JSON.stringify(drawn)) {
      window.location.reload();  // a section came or went: draw the page again
      return;
    }
    document.querySelector("#report > h1").textContent = page.title;
    const subtitle = document.querySelector("#report > p.note");
    if (subtitle && page.subtitle) subtitle.textContent = page.subtitle;
    for (const s of page.sections) {
      const el = document.getElementById(s.id);
      if (!el) continue;
      const note = el.querySelector(":scope > p.note");
      if (note && s.text) note.textContent = s.text;
      const tables = el.querySelector(":scope > div:not(.chart)");
      if (tables && s.html) tables.innerHTML = s.html;  // escaped by the master
    }
    const runs = [];
    for (const view of Object.values(window.sinewViews)) {
      for (const [name, rows] of Object.entries(page.datasets)) {
        let has = true;
        try { view.data(name); } catch (e) { has = false; }
        if (has) view.data(name, structuredClone(rows));  // each view ingests its own
      }
      runs.push(view.runAsync());
    }
    await Promise.all(runs);
    live.version = answer.version;
    live.redraws++;
  };

  const poll = async () => {
    try {
      const [run, workers] = await Promise.all([api("/api/run"), api("/api/workers")]);
      live.run = run;
      live.workers = workers;
      showRun(run);
      showWorkers(workers);
      if (run.page_version !== live.version) await redraw();
      live.polls++;
    } catch (e) {
      status.textContent = "The master does not answer (" + e.message +
                           "): the run may be over. The page shows what it last sent.";
    }
    window.setTimeout(poll, 1000);
  };
  (window.sinewReady || Promise.resolve()).then(poll, poll);
})();
