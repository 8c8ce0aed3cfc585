// vibrobot's interactive page: the controls come from the models' key specifications
// (GET /api/models), every change runs the scenario on the server (POST /api/run) and redraws.
// A value that is not a number is refused at its control, never replaced; every refusal of the
// server is shown at the control (or sweep field) it names.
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
const SECTIONS = { robot: "Robot", excitation: "Excitation", coil: "Coil (source = coil)", motor: "Motor (source = motor)", ground: "Ground", simulation: "Simulation", output: "Output" };
const EVENT_COLOURS = ["#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#e377c2", "#7f7f7f", "#bcbd22"];
const SWEEP_FIELDS = ["key", "from", "to", "points"];
// A number as typed: digits with at most one point, an optional exponent.
const NUMBER = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;
// Frames of the animation at most this often, so that drawing never crowds out a request.
const FRAME_MS = 33;

// What the page knows; `window.vibrobot` lets the browser test read the timings.
const app = {
  models: {}, scenarios: [], limits: null, kind: null, scenario: null,
  values: {}, invalid: new Map(), unread: new Set(), lastGood: null,
  controller: null, sweepController: null, timer: null, inputAt: 0, inFlight: 0, lost: false,
  timings: [], sweepTimings: [], runs: 0, errors: 0, anim: null, geometry: null,
  client: Math.random().toString(36).slice(2) + Date.now().toString(36),
};
window.vibrobot = app;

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

// ---- controls ------------------------------------------------------------------------------

function keyOf(path) {
  return app.models[app.kind].keys.find((k) => k.path === path);
}

// The keys the model does not read with the current choices (source, law, waveform...).
async function refreshUnread() {
  const res = await post("/api/keys", { scenario: app.values });
  if (res.ok) applyUnread(res.data.unread);
}

function applyUnread(list) {
  app.unread = new Set(list);
  for (const c of document.querySelectorAll("#controls .control")) c.hidden = app.unread.has(c.dataset.key);
  for (const sec of document.querySelectorAll("#controls .section")) {
    sec.hidden = !sec.querySelector(".control:not([hidden])");
  }
  const sel = $("sweep-key");
  if (sel.options.length) for (const o of sel.options) o.hidden = o.disabled = app.unread.has(o.value);
}

// The slider of a real key: its range and scale, from its valid values and its value.
function sliderRange(key, v) {
  const d = key.domain;
  // An angle taken modulo 2 pi: one turn.
  if (key.unit === "rad" && d.lo !== null && d.lo <= -2 * Math.PI && d.hi >= 2 * Math.PI) return { lo: 0, hi: 2 * Math.PI, log: false };
  if (d.lo !== null && d.hi !== null) {
    const log = d.lo > 0 && d.hi / d.lo >= 1e3;
    const inset = log ? 0 : (d.hi - d.lo) * 1e-3;
    return { lo: d.lo + (d.lo_open ? inset : 0), hi: d.hi - (d.hi_open ? inset : 0), log };
  }
  const a = Math.abs(v);
  if (d.lo === null) return { lo: -3 * Math.max(a, 1), hi: 3 * Math.max(a, 1), log: false };
  // Values far from 1 in their unit span decades: a log slider two decades each way.
  if (a > 0 && (a < 1e-3 || a >= 1e3)) return { lo: a / 100, hi: a * 100, log: true };
  const hi = a > 0 ? 3 * a : 1;
  return { lo: d.lo_open ? hi / 1000 : 0, hi, log: false };
}

function buildControls() {
  const box = $("controls");
  box.innerHTML = "";
  // Sections in the order of SECTIONS (what drives the robot before the ground it runs on).
  const sections = new Map(Object.keys(SECTIONS).map((sec) => [sec, []]));
  for (const key of app.models[app.kind].keys) {
    const sec = key.path.split(".")[0];
    if (!sections.has(sec)) sections.set(sec, []);
    sections.get(sec).push(key);
  }
  for (const [sec, keys] of sections) {
    if (!keys.length) continue;
    const div = document.createElement("div");
    div.className = "section";
    div.dataset.section = sec;
    const h = document.createElement("h3");
    h.textContent = SECTIONS[sec] || sec;
    div.appendChild(h);
    for (const key of keys) div.appendChild(control(key));
    box.appendChild(div);
  }
}

// A number typed into a control: {value}, {unset} (empty where the default is derived) or
// {error}.
function parseNumber(text, key) {
  const t = text.trim();
  const derived = key.default === null && key.default_text !== "(required)";
  if (t === "") {
    if (derived) return { unset: true };
    return { error: `${key.path}: empty; enter a number${key.default !== null ? ` (default ${key.default_text})` : ""}` };
  }
  if (/^[+-]?\d*,\d+$/.test(t)) return { error: `${key.path} = ${t}: use a decimal point (${t.replace(",", ".")})` };
  if (!NUMBER.test(t)) return { error: `${key.path} = ${t}: not a number` };
  const v = Number(t);
  if (!isFinite(v)) return { error: `${key.path} = ${t}: beyond the range of a floating-point number` };
  if (key.domain.type === "count" && !Number.isInteger(v)) return { error: `${key.path} = ${t}: must be a whole number` };
  return { value: v };
}

function control(key) {
  const div = document.createElement("div");
  div.className = "control";
  div.dataset.key = key.path;
  div.title = `${key.path}: ${key.meaning}\nvalid: ${key.range}\ndefault: ${key.default_text}`;
  const label = document.createElement("label");
  label.className = "name";
  label.textContent = key.label;
  div.appendChild(label);
  const row = document.createElement("div");
  row.className = "row";
  div.appendChild(row);
  const meaning = document.createElement("div");
  meaning.className = "meaning";
  meaning.textContent = `${key.meaning} · ${key.range} · default ${key.default_text}`;
  const given = app.values[key.path];
  const shown = given !== undefined ? given : key.default;
  const d = key.domain;
  const set = (v) => {
    app.values[key.path] = v;
    app.inputAt = performance.now();
    request();
  };
  if (d.type === "real" || d.type === "count") {
    const num = document.createElement("input");
    num.type = "text";
    num.inputMode = "decimal";
    num.spellcheck = false;
    num.value = shown === null ? "" : String(shown);
    num.setAttribute("aria-label", key.label);
    if (shown === null) num.placeholder = key.default_text;
    let slider = null, toP = null;
    if (d.type === "real") {
      slider = document.createElement("input");
      slider.type = "range";
      slider.min = 0;
      slider.max = 1000;
      slider.setAttribute("aria-label", key.label);
      const r = sliderRange(key, shown === null ? 0 : shown);
      const toX = (p) => (r.log ? r.lo * Math.pow(r.hi / r.lo, p / 1000) : r.lo + ((r.hi - r.lo) * p) / 1000);
      toP = (x) => (r.log ? (1000 * Math.log(x / r.lo)) / Math.log(r.hi / r.lo) : (1000 * (x - r.lo)) / (r.hi - r.lo));
      slider.value = shown === null ? 500 : Math.max(0, Math.min(1000, toP(shown)));
      slider.oninput = () => {
        const x = Number(toX(Number(slider.value)).toPrecision(4));
        num.value = String(x);
        markValid(key.path);
        set(x);
      };
      row.appendChild(slider);
    }
    num.addEventListener("change", () => {
      const p = parseNumber(num.value, key);
      if (p.error) {
        markInvalid(key.path, p.error);
        return;
      }
      markValid(key.path);
      if (p.unset) {
        delete app.values[key.path];
        app.inputAt = performance.now();
        request();
        return;
      }
      if (slider) slider.value = Math.max(0, Math.min(1000, toP(p.value)));
      set(p.value);
    });
    row.appendChild(num);
  } else if (d.type === "flag") {
    const box = document.createElement("input");
    box.type = "checkbox";
    box.checked = !!shown;
    box.setAttribute("aria-label", key.label);
    box.onchange = () => { set(box.checked); refreshUnread(); };
    row.appendChild(box);
  } else if (d.type === "choice") {
    const sel = document.createElement("select");
    for (const c of d.choices) sel.add(new Option(c, c));
    sel.value = shown;
    sel.setAttribute("aria-label", key.label);
    sel.onchange = () => { set(sel.value); refreshUnread(); };
    row.appendChild(sel);
  } else {
    const text = document.createElement("input");
    text.type = "text";
    text.value = shown === null ? "" : shown;
    text.setAttribute("aria-label", key.label);
    text.onchange = () => set(text.value);
    row.appendChild(text);
  }
  div.appendChild(meaning);
  const err = document.createElement("div");
  err.className = "err";
  err.setAttribute("role", "alert");
  div.appendChild(err);
  return div;
}

// A value refused by the page itself: shown at its control; nothing runs until it is fixed.
function markInvalid(path, message) {
  app.invalid.set(path, message);
  const c = document.querySelector(`.control[data-key="${path}"]`);
  if (c) {
    c.classList.add("bad");
    c.querySelector(".err").textContent = message;
  }
  clearTimeout(app.timer);
  $("status").textContent = `not run: ${path} is not a valid number`;
}

function markValid(path) {
  if (!app.invalid.delete(path)) return;
  const c = document.querySelector(`.control[data-key="${path}"]`);
  if (c) {
    c.classList.remove("bad");
    c.querySelector(".err").textContent = "";
  }
}

function clearServerErrors() {
  for (const c of document.querySelectorAll(".control.bad, .sweep-field.bad")) {
    if (app.invalid.has(c.dataset.key)) continue;
    c.classList.remove("bad");
    c.querySelector(".err").textContent = "";
  }
  $("error").hidden = true;
}

// A refusal `e` = {error, key, value}: at the control or sweep field it names, else above the
// plots.
function showError(e, sweepForm = false) {
  app.errors += 1;
  const where = e.key && (sweepForm && SWEEP_FIELDS.includes(e.key)
    ? document.querySelector(`.sweep-field[data-key="${e.key}"]`)
    : document.querySelector(`.control[data-key="${e.key}"]`));
  if (where) {
    where.classList.add("bad");
    where.querySelector(".err").textContent = e.error;
    if (where.hidden) where.hidden = false;
  } else {
    $("error").hidden = false;
    $("error").textContent = e.error;
  }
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

// ---- drawing -------------------------------------------------------------------------------

// Tick values over [lo, hi]: a step of 1, 2 or 5 times a power of ten giving at least `n`.
function niceTicks(lo, hi, n) {
  const span = hi - lo || 1;
  const mag = Math.pow(10, Math.floor(Math.log10(span / n)));
  let ticks = [];
  for (const m of [5, 2, 1, 0.5, 0.2, 0.1]) {
    const step = m * mag;
    ticks = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) ticks.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    if (ticks.length >= n) break;
  }
  return ticks;
}

function fmt(v) {
  if (!isFinite(v)) return "—";
  const a = Math.abs(v);
  if (a === 0) return "0";
  if (a >= 1e4 || a < 1e-3) return v.toExponential(1);
  return Number(v.toPrecision(3)).toString();
}

// A canvas at its laid-out width, for sharp lines on any screen.
function fitCanvas(canvas, height) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(200, Math.round(canvas.parentElement.clientWidth));
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(height * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(height * dpr);
    canvas.style.height = `${height}px`;
  }
  const ctx = canvas.getContext("2d");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return { ctx, W: w, H: height };
}

// A plot of `y` against `x` with axis titles, ticks inside the canvas, and the events marked
// on the time axis.
function plot(canvas, x, y, o) {
  const { ctx, W, H } = fitCanvas(canvas, o.height || 118);
  const L = 62, R = 12, T = 20, B = 30;
  ctx.clearRect(0, 0, W, H);
  let lo = Infinity, hi = -Infinity;
  for (const v of y) { if (v < lo) lo = v; if (v > hi) hi = v; }
  if (!isFinite(lo)) { lo = -1; hi = 1; }
  if (lo === hi) { const d = Math.abs(lo) * 0.1 || 1; lo -= d; hi += d; }
  const pad = (hi - lo) * 0.06;
  lo -= pad; hi += pad;
  const x0 = x[0], x1 = x[x.length - 1] === x0 ? x0 + 1 : x[x.length - 1];
  const X = (s) => L + ((s - x0) / (x1 - x0)) * (W - L - R);
  const Y = (v) => T + ((hi - v) / (hi - lo)) * (H - T - B);
  ctx.font = "11px DejaVu Sans, sans-serif";
  ctx.lineWidth = 1;
  ctx.strokeStyle = "#e6e6e6";
  ctx.fillStyle = "#444";
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  const yt = niceTicks(lo, hi, Math.max(3, Math.floor((H - T - B) / 22)));
  for (const v of yt) {
    ctx.beginPath(); ctx.moveTo(L, Y(v)); ctx.lineTo(W - R, Y(v)); ctx.stroke();
    ctx.fillText(fmt(v), L - 4, Y(v));
  }
  ctx.textBaseline = "top";
  const xt = niceTicks(x0, x1, Math.max(3, Math.floor((W - L - R) / 70)));
  for (const s of xt) {
    ctx.beginPath(); ctx.moveTo(X(s), T); ctx.lineTo(X(s), H - B); ctx.stroke();
    const label = fmt(s), w = ctx.measureText(label).width;
    ctx.textAlign = "center";
    ctx.fillText(label, Math.min(W - 2 - w / 2, Math.max(L, X(s))), H - B + 4);
  }
  ctx.strokeStyle = "#999";
  ctx.strokeRect(L, T, W - L - R, H - T - B);
  // Events: a tick per event just above the time axis, coloured by kind.
  for (const e of o.events || []) {
    ctx.strokeStyle = o.colours[e.kind];
    ctx.beginPath(); ctx.moveTo(X(e.t), H - B); ctx.lineTo(X(e.t), H - B - 7); ctx.stroke();
  }
  // The curve: per pixel column, the min and max of its samples.
  ctx.save();
  ctx.beginPath(); ctx.rect(L, T, W - L - R, H - T - B); ctx.clip();
  ctx.strokeStyle = "#1f77b4";
  ctx.lineWidth = 1.3;
  ctx.beginPath();
  let col = -1, cmin = 0, cmax = 0, first = true;
  const flush = () => {
    if (col < 0) return;
    if (first) { ctx.moveTo(col, Y(cmin)); first = false; } else ctx.lineTo(col, Y(cmin));
    ctx.lineTo(col, Y(cmax));
  };
  for (let k = 0; k < x.length; k++) {
    const c = Math.round(X(x[k]));
    if (c !== col) { flush(); col = c; cmin = cmax = y[k]; } else { if (y[k] < cmin) cmin = y[k]; if (y[k] > cmax) cmax = y[k]; }
  }
  flush();
  ctx.stroke();
  ctx.fillStyle = "#1f77b4";
  if (o.markers) for (let k = 0; k < x.length; k++) { ctx.beginPath(); ctx.arc(X(x[k]), Y(y[k]), 2.5, 0, 2 * Math.PI); ctx.fill(); }
  ctx.restore();
  ctx.fillStyle = "#222";
  ctx.textAlign = "left";
  ctx.textBaseline = "top";
  ctx.font = "12px DejaVu Sans, sans-serif";
  ctx.fillText(o.ylabel, L + 4, 3);
  ctx.textAlign = "right";
  ctx.textBaseline = "bottom";
  ctx.font = "11px DejaVu Sans, sans-serif";
  ctx.fillText(o.xlabel, W - R, H - 1);
  canvas.dataset.ylabel = o.ylabel;
  canvas.dataset.xlabel = o.xlabel;
  canvas.dataset.yticks = yt.length;
  canvas.dataset.xticks = xt.length;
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

// ---- animation -----------------------------------------------------------------------------

// The robot from the side, replaying the run in real time, at most one frame per FRAME_MS.
function animate(run) {
  pauseAnimation();
  const s = run.series;
  const dmin = s.x2 ? Math.min(...s.x2.map((v, k) => v - s.x1[k])) : 0;
  app.animRun = { run, began: performance.now(), last: 0, dmin };
  resumeAnimation();
}

function pauseAnimation() {
  if (app.anim) cancelAnimationFrame(app.anim);
  app.anim = null;
}

function resumeAnimation() {
  if (!app.animRun || app.anim) return;
  const a = app.animRun;
  const n = a.run.series.t.length, tEnd = a.run.series.t[n - 1];
  const frame = (now) => {
    app.anim = requestAnimationFrame(frame);
    if (now - a.last < FRAME_MS) return;
    a.last = now;
    // A frame's time stamp may precede the run's arrival.
    const t = (Math.max(0, now - a.began) / 1000) % tEnd;
    drawRobotAt(Math.max(0, Math.min(n - 1, Math.round((t / tEnd) * (n - 1)))));
  };
  app.anim = requestAnimationFrame(frame);
}

// Draws sample `k` of the last good run; returns where the parts were drawn (for the
// browser test).
function drawRobotAt(k) {
  const a = app.animRun;
  drawRobot($("robot"), a.run, k, a.dmin);
  return app.geometry;
}
app.drawRobotAt = drawRobotAt;

function drawRobot(canvas, run, k, dmin) {
  const { ctx, W, H } = fitCanvas(canvas, 170);
  const s = run.series, ground = H - 28, scale = 4000; // px per m
  const x1 = s.x1[k], t = s.t[k];
  const lift = s.y ? s.y[k] * scale : 0;
  ctx.clearRect(0, 0, W, H);
  // Ground, with a tick per cm moving under the body (the camera follows the robot).
  ctx.strokeStyle = "#555"; ctx.lineWidth = 1;
  ctx.beginPath(); ctx.moveTo(0, ground); ctx.lineTo(W, ground); ctx.stroke();
  const cx = W / 2;
  const firstCm = Math.floor((x1 - cx / scale) * 100);
  ctx.fillStyle = "#555";
  ctx.font = "10px DejaVu Sans, sans-serif";
  ctx.textAlign = "center"; ctx.textBaseline = "top";
  for (let c = firstCm; c <= firstCm + W / (scale / 100) + 1; c++) {
    const px = cx + (c / 100 - x1) * scale;
    ctx.beginPath(); ctx.moveTo(px, ground); ctx.lineTo(px, ground + (c % 5 === 0 ? 9 : 4)); ctx.stroke();
    if (c % 5 === 0) ctx.fillText(`${c} cm`, px, ground + 11);
  }
  // The body: on wheels with the overrunning clutch, a capsule sliding on the floor under
  // dry friction; lifted by the flight height.
  const wheels = valueOf("ground.law") !== "coulomb";
  const bw = Math.min(300, W - 40), bh = 64, wr = 15;
  const bottom = ground - (wheels ? 2 * wr : 0) - lift, top = bottom - bh, left = cx - bw / 2, right = cx + bw / 2;
  ctx.fillStyle = "#dde5ee"; ctx.strokeStyle = "#1f3b57"; ctx.lineWidth = 2;
  ctx.beginPath();
  if (wheels) ctx.rect(left, top, bw, bh); else ctx.roundRect(left, top, bw, bh, bh / 2);
  ctx.fill(); ctx.stroke();
  if (wheels) {
    for (const wx of [left + 40, right - 40]) {
      const ang = -(x1 * scale) / wr;
      ctx.beginPath(); ctx.arc(wx, bottom + wr, wr, 0, 2 * Math.PI); ctx.stroke();
      ctx.beginPath(); ctx.moveTo(wx, bottom + wr); ctx.lineTo(wx + wr * Math.cos(ang), bottom + wr + wr * Math.sin(ang)); ctx.stroke();
    }
  }
  const my = top + bh / 2;
  const geometry = { body: [left, right], top, bottom, wheels: wheels ? 2 : 0, lift };
  let caption = "";
  if (s.x2) {
    // Solenoid: the plunger on its spring against the buffer, all inside the body. The gap
    // is drawn to scale so that the plunger's whole travel over the run fits.
    const delta0 = valueOf("robot.delta0") ?? 0.009;
    const d = s.x2[k] - x1, contact = d >= delta0;
    const pw = 34, inner = left + (wheels ? 10 : bh / 2), bufW = 10, bufX = right - (wheels ? 10 : bh / 2) - bufW;
    const room = bufX - inner - pw - 20;
    const travel = Math.max(delta0 - dmin, delta0, 1e-9);
    const g = room / travel;
    const face = Math.min(bufX + 6, bufX - (delta0 - d) * g);
    const px = Math.max(inner + 12, face - pw);
    ctx.fillStyle = contact ? "#d62728" : "#888";
    ctx.fillRect(bufX + Math.max(0, face - bufX), my - 20, bufW - Math.max(0, face - bufX), 40);
    ctx.strokeStyle = "#666"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(inner, my);
    for (let j = 1; j <= 8; j++) ctx.lineTo(inner + ((px - inner) * j) / 8, my + (j % 2 ? -8 : 8));
    ctx.stroke();
    ctx.fillStyle = "#1f77b4";
    ctx.fillRect(px, my - 12, pw, 24);
    geometry.plunger = [px, px + pw];
    geometry.contact = contact;
    caption = `plunger d = ${(d * 1000).toFixed(2)} mm, gap ${(delta0 * 1000).toFixed(1)} mm${contact ? ", buffer contact" : ""}`;
  } else {
    // Rotor: the eccentric mass at its angle.
    const f = valueOf("excitation.frequency_hz") || 1, phase = valueOf("excitation.phase_rad") || 0;
    const ang = s.phi ? s.phi[k] : 2 * Math.PI * f * t + phase, r = 22;
    ctx.strokeStyle = "#666"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.arc(cx, my, r, 0, 2 * Math.PI); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(cx, my); ctx.lineTo(cx + r * Math.cos(ang), my - r * Math.sin(ang)); ctx.stroke();
    ctx.fillStyle = "#d62728";
    ctx.beginPath(); ctx.arc(cx + r * Math.cos(ang), my - r * Math.sin(ang), 7, 0, 2 * Math.PI); ctx.fill();
  }
  if (s.y) {
    caption += `${caption ? ", " : ""}flight height y = ${(s.y[k] * 1000).toFixed(2)} mm`;
    ctx.strokeStyle = "#9467bd"; ctx.setLineDash([3, 3]);
    ctx.beginPath(); ctx.moveTo(right + 8, ground - (wheels ? 2 * wr : 0)); ctx.lineTo(right + 8, bottom); ctx.stroke();
    ctx.setLineDash([]);
  }
  app.geometry = geometry;
  ctx.fillStyle = "#222"; ctx.textAlign = "left"; ctx.textBaseline = "top"; ctx.font = "12px DejaVu Sans, sans-serif";
  ctx.fillText(`t = ${t.toFixed(2)} s   x1 = ${(x1 * 1000).toFixed(2)} mm   v1 = ${(s.v1[k] * 1000).toFixed(1)} mm/s`, 8, 6);
  ctx.fillText(caption, 8, 22);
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
