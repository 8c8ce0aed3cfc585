// vibrobot's interactive page: the controls come from the models' key specifications
// (GET /api/models), every change runs the scenario on the server (POST /api/run) and redraws.
// A value that is not a number is refused at its control, never replaced; every refusal of the
// server is shown at the control (or sweep field) it names. The page's other scripts, loaded
// before this one: plot.js (axes and curves), controls.js (the parameter controls), robot.js
// (the animated side view).
"use strict";

const DEBOUNCE_MS = 8;
// The time series: what each is, and its unit.
const SERIES = {
  a1: ["body acceleration a1", "m/s²"],
  v1: ["body speed v1", "m/s"],
  x1: ["body displacement x1", "m"],
  x2: ["plunger position x2", "m"],
  v2: ["plunger speed v2", "m/s"],
  y: ["flight height y", "m"],
  vy: ["vertical speed vy", "m/s"],
  i: ["coil current i", "A"],
  phi: ["rotor angle phi", "rad"],
  omega: ["rotor speed omega", "rad/s"],
};
const EVENT_COLOURS = ["#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#e377c2", "#7f7f7f", "#bcbd22"];

// What the page knows; `window.vibrobot` lets the browser test read the timings.
const app = {
  models: {}, scenarios: [], limits: null, kind: null, scenario: null,
  values: {}, invalid: new Map(), unread: new Set(), lastGood: null,
  controller: null, sweepController: null, timer: null, inputAt: 0, inFlight: 0, lost: false,
  timings: [], sweepTimings: [], runs: 0, errors: 0, anim: null, geometry: null,
  client: Math.random().toString(36).slice(2) + Date.now().toString(36),
};
window.vibrobot = app;
// Draws one sample of the side view; the browser test reads where the parts went.
app.drawRobotAt = drawRobotAt;

const $ = (id) => document.getElementById(id);
// ---- requests ------------------------------------------------------------------------------

// POSTs `payload` as JSON. The answer: {ok, status, data} (data parsed, or an error naming what
// came back when it is not JSON), {aborted} when a newer request replaced it, or {lost} when
// the server cannot be reached.
async function post(url, payload, signal, blob = false) {
  app.inFlight += 1;
  busy();
  try {
    const r = await fetch(url, {
      method: "POST",
      headers: { "content-type": "application/json", "x-vibrobot-client": app.client },
      body: JSON.stringify(payload),
      signal,
    });
    serverBack();
    if (r.ok && blob) return { ok: true, status: r.status, blob: await r.blob() };
    const text = await r.text();
    let data;
    try {
      data = JSON.parse(text);
    } catch (_) {
      data = { error: `the server answered ${r.status} ${r.statusText} with something that is not JSON: ${text.slice(0, 160) || "(empty)"}`, key: null };
    }
    if (!r.ok && (typeof data !== "object" || data === null || typeof data.error !== "string")) {
      data = { error: `the server answered ${r.status} ${r.statusText}`, key: null };
    }
    return { ok: r.ok, status: r.status, data };
  } catch (e) {
    if (e.name === "AbortError") return { aborted: true };
    serverLost();
    return { lost: true };
  } finally {
    app.inFlight -= 1;
    busy();
  }
}

async function getJson(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: ${r.status}`);
  return r.json();
}

function busy() {
  const on = app.inFlight > 0;
  $("busy").hidden = !on;
  $("results").setAttribute("aria-busy", on ? "true" : "false");
}

function serverLost() {
  app.lost = true;
  $("lost").hidden = false;
  $("results").classList.add("stale");
  $("status").textContent = "server stopped";
}

function serverBack() {
  if (!app.lost) return;
  app.lost = false;
  $("lost").hidden = true;
  $("results").classList.remove("stale");
}
// ---- start ---------------------------------------------------------------------------------

async function start() {
  let models, scenarios, status;
  try {
    [models, scenarios, status] = await Promise.all([getJson("/api/models"), getJson("/api/scenarios"), getJson("/api/status")]);
  } catch (_) {
    serverLost();
    return;
  }
  for (const m of models) app.models[m.kind] = m;
  app.scenarios = scenarios;
  app.limits = status.limits;
  const kind = $("kind");
  for (const m of models) kind.add(new Option(m.kind, m.kind));
  kind.onchange = () => chooseKind(kind.value);
  $("scenario").onchange = () => chooseScenario($("scenario").value);
  $("reset").onclick = () => chooseScenario(app.scenario);
  $("download-toml").onclick = downloadToml;
  $("download-csv").onclick = downloadCsv;
  $("sweep").onclick = sweep;
  $("sweep-points").max = app.limits.max_sweep_points;
  window.addEventListener("resize", () => { if (app.lastGood) drawRun(app.lastGood); });
  const first = scenarios.find((s) => s.name === "fig7_solenoid_6hz_3s") || scenarios[0];
  kind.value = first.kind;
  chooseKind(first.kind, first.name);
}

function chooseKind(kind, scenarioName) {
  app.kind = kind;
  const sel = $("scenario");
  sel.innerHTML = "";
  const list = app.scenarios.filter((s) => s.kind === kind);
  for (const s of list) {
    const o = new Option(s.name, s.name);
    if (s.title) o.title = s.title;
    sel.add(o);
  }
  const name = scenarioName || (list.find((s) => s.name.startsWith("fig")) || list[0]).name;
  sel.value = name;
  chooseScenario(name);
}

async function chooseScenario(name) {
  app.scenario = name;
  const s = app.scenarios.find((x) => x.name === name);
  $("title").textContent = s.title || "";
  app.values = Object.assign({}, s.values);
  app.invalid.clear();
  app.inputAt = performance.now();
  app.unread = new Set();
  buildControls();
  await refreshUnread();
  buildSweepForm();
  request();
}
// ---- the run -------------------------------------------------------------------------------

function request() {
  clearTimeout(app.timer);
  if (app.invalid.size) return;
  app.timer = setTimeout(send, DEBOUNCE_MS);
}

// Sends the current values; a newer request aborts the one in flight (and the server stops
// its run). The animation pauses meanwhile so that it takes nothing from the request.
async function send() {
  if (app.controller) app.controller.abort();
  const controller = new AbortController();
  app.controller = controller;
  const t0 = app.inputAt || performance.now();
  app.inputAt = 0;
  pauseAnimation();
  $("status").textContent = "computing…";
  const res = await post("/api/run", { scenario: app.values }, controller.signal);
  if (res.aborted || controller.signal.aborted) return;
  app.controller = null;
  if (res.lost) return;
  clearServerErrors();
  if (!res.ok) {
    showError(res.data);
    $("status").textContent = "refused: the plots show the last good run";
    resumeAnimation();
    return;
  }
  const data = res.data;
  app.lastGood = data;
  app.runs += 1;
  applyUnread(data.unread);
  drawRun(data);
  const ms = performance.now() - t0;
  app.timings.push(ms);
  $("status").textContent = `run ${app.runs}: change to redraw ${ms.toFixed(0)} ms`;
}

function download(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

function downloadToml() {
  if (app.lastGood) download(`${app.scenario}.toml`, new Blob([app.lastGood.toml], { type: "application/toml" }));
}

async function downloadCsv() {
  const res = await post("/api/csv", { scenario: app.values }, undefined, true);
  if (res.lost) return;
  if (!res.ok) return showError(res.data);
  download(`${app.scenario}_timeseries.csv`, res.blob);
}
function seriesLabel(name) {
  const [words, unit] = SERIES[name] || [name, "?"];
  return `${words} [${unit}]`;
}

function drawRun(run) {
  const s = run.series;
  const names = ["a1", "v1", "x1"].concat(run.states.filter((n) => n !== "x1" && n !== "v1"));
  const colours = {};
  for (const [k, i] of Object.keys(run.summary.events).map((k, i) => [k, i])) colours[k] = EVENT_COLOURS[i % EVENT_COLOURS.length];
  for (const e of run.events) if (!(e.kind in colours)) colours[e.kind] = EVENT_COLOURS[Object.keys(colours).length % EVENT_COLOURS.length];
  const box = $("plots");
  if (box.dataset.layout !== names.join()) {
    box.innerHTML = "";
    for (const n of names) {
      const c = document.createElement("canvas");
      c.dataset.series = n;
      c.setAttribute("aria-label", seriesLabel(n));
      box.appendChild(c);
    }
    box.dataset.layout = names.join();
  }
  for (const c of box.querySelectorAll("canvas")) {
    plot(c, s.t, s[c.dataset.series], { ylabel: seriesLabel(c.dataset.series), xlabel: "time t [s]", events: run.events, colours });
  }
  const legend = $("legend");
  legend.innerHTML = "<h4>Events</h4>";
  const counts = Object.entries(run.summary.events);
  if (!counts.length) legend.insertAdjacentHTML("beforeend", "<div class=\"none\">none</div>");
  for (const [kind, n] of counts) {
    const row = document.createElement("div");
    row.className = "entry";
    row.dataset.kind = kind;
    row.innerHTML = `<span class="swatch"></span><span class="what"></span><span class="n"></span>`;
    row.querySelector(".swatch").style.background = colours[kind];
    row.querySelector(".what").textContent = kind.replace(/_/g, " ");
    row.querySelector(".n").textContent = n;
    legend.appendChild(row);
  }
  legend.insertAdjacentHTML("beforeend", "<div class=\"hint\">ticks on each time axis</div>");
  drawSummary(run);
  $("notes").textContent = run.notes.length ? `Notes: ${run.notes.join("; ")}` : "";
  animate(run);
}

function drawSummary(run) {
  const m = run.summary;
  const mm = (v) => (isFinite(v) ? `${(v * 1000).toFixed(3)}` : "—");
  const rows = [
    ["steady mean speed", `${mm(m.steady_mean_speed_m_s)} mm/s (from ${fmt(m.steady_window_start_s)} s)`],
    ["mean speed", `${mm(m.mean_speed_m_s)} mm/s`],
    ["final displacement", `${mm(m.final_displacement_m)} mm`],
    ["speed range", `${fmt(m.min_speed_m_s)} … ${fmt(m.max_speed_m_s)} m/s`],
    ["acceleration range", `${fmt(m.min_accel_m_s2)} … ${fmt(m.max_accel_m_s2)} m/s²`],
    ["integrator", `${m.integrator.method}, ${m.integrator.accepted_steps} steps`],
  ];
  const tb = $("summary").tBodies[0];
  tb.innerHTML = "";
  for (const [k, v] of rows) {
    const tr = tb.insertRow();
    tr.insertCell().textContent = k;
    const td = tr.insertCell();
    td.textContent = v;
    td.dataset.field = k;
  }
}

// The value of key `path` in the current scenario (given, else its default).
function valueOf(path) {
  if (app.values[path] !== undefined) return app.values[path];
  const k = keyOf(path);
  return k ? k.default : null;
}
// ---- sweep ---------------------------------------------------------------------------------

function buildSweepForm() {
  const sel = $("sweep-key");
  sel.innerHTML = "";
  const keys = app.models[app.kind].keys.filter((k) => k.domain.type === "real" && k.path !== "simulation.t_end_s");
  for (const k of keys) {
    const o = new Option(k.label, k.path);
    o.hidden = o.disabled = app.unread.has(k.path);
    sel.add(o);
  }
  sel.onchange = () => {
    const v = valueOf(sel.value);
    $("sweep-from").value = v ? Number((v / 2).toPrecision(3)) : 0;
    $("sweep-to").value = v ? Number((v * 2).toPrecision(3)) : 1;
  };
  const read = keys.filter((k) => !app.unread.has(k.path)).map((k) => k.path);
  sel.value = read.includes("excitation.frequency_hz") ? "excitation.frequency_hz" : read.find((p) => p.startsWith("motor.") || p.startsWith("coil.")) || read[0];
  sel.onchange();
  $("sweep-plot").hidden = true;
  $("sweep-status").textContent = "runs the scenario at each point";
}

async function sweep() {
  for (const f of document.querySelectorAll(".sweep-field.bad")) { f.classList.remove("bad"); f.querySelector(".err").textContent = ""; }
  const key = keyOf($("sweep-key").value);
  const fields = { from: ["sweep-from", key], to: ["sweep-to", key], points: ["sweep-points", { path: "points", default: 40, default_text: "40", domain: { type: "count" } }] };
  const req = { scenario: app.values, key: key.path };
  let bad = false;
  for (const [name, [id, k]] of Object.entries(fields)) {
    const p = parseNumber($(id).value, k);
    if (p.error || p.unset) {
      showError({ key: name, error: (p.error || `${name}: empty`).replace(k.path, name) }, true);
      bad = true;
    } else req[name] = p.value;
  }
  if (app.invalid.size) { $("sweep-status").textContent = "fix the marked controls first"; return; }
  if (bad) { $("sweep-status").textContent = "not run"; return; }
  if (app.sweepController) app.sweepController.abort();
  const controller = new AbortController();
  app.sweepController = controller;
  $("sweep-status").textContent = "computing…";
  const t0 = performance.now();
  const res = await post("/api/sweep", req, controller.signal);
  if (res.aborted || controller.signal.aborted) return;
  app.sweepController = null;
  if (res.lost) { $("sweep-status").textContent = "server stopped"; return; }
  if (!res.ok) {
    showError(res.data, true);
    $("sweep-status").textContent = "refused";
    return;
  }
  const data = res.data;
  const c = $("sweep-plot");
  c.hidden = false;
  const xs = data.points.map((p) => p.x), ys = data.points.map((p) => p.steady_mean_speed_m_s * 1000);
  plot(c, xs, ys, { ylabel: "steady mean speed [mm/s]", xlabel: `${key.label}`, markers: true, height: 200 });
  const ms = performance.now() - t0;
  app.sweepTimings.push(ms);
  $("sweep-status").textContent = `${data.points.length} runs in ${ms.toFixed(0)} ms`;
}

start();
