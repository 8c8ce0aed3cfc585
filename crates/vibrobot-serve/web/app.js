// vibrobot's interactive page: the controls come from the models' key specifications
// (GET /api/models), every change runs the scenario on the server (POST /api/run) and redraws.
"use strict";

const DEBOUNCE_MS = 8;
const LABELS = {
  a1: "body acceleration a1 (m/s²)",
  v1: "body speed v1 (m/s)",
  x1: "body displacement x1 (m)",
  x2: "plunger position x2 (m)",
  v2: "plunger speed v2 (m/s)",
  i: "coil current i (A)",
  phi: "rotor angle phi (rad)",
  omega: "rotor speed omega (rad/s)",
};
const EVENT_COLOURS = ["#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#e377c2"];

// What the page knows; `window.vibrobot` lets the browser test read the timings.
const app = {
  models: {}, scenarios: [], kind: null, scenario: null,
  values: {}, lastGood: null, controller: null, timer: null, inputAt: 0,
  timings: [], runs: 0, errors: 0, anim: null,
};
window.vibrobot = app;

const $ = (id) => document.getElementById(id);

async function getJson(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: ${r.status}`);
  return r.json();
}

async function start() {
  const [models, scenarios] = await Promise.all([getJson("/api/models"), getJson("/api/scenarios")]);
  for (const m of models) app.models[m.kind] = m;
  app.scenarios = scenarios;
  const kind = $("kind");
  for (const m of models) kind.add(new Option(m.kind, m.kind));
  kind.onchange = () => chooseKind(kind.value);
  $("scenario").onchange = () => chooseScenario($("scenario").value);
  $("reset").onclick = () => chooseScenario(app.scenario);
  $("download-toml").onclick = downloadToml;
  $("download-csv").onclick = downloadCsv;
  $("sweep").onclick = sweep;
  const first = scenarios.find((s) => s.name === "fig7_solenoid_6hz_3s") || scenarios[0];
  kind.value = first.kind;
  chooseKind(first.kind, first.name);
}

function chooseKind(kind, scenarioName) {
  app.kind = kind;
  const sel = $("scenario");
  sel.innerHTML = "";
  const list = app.scenarios.filter((s) => s.kind === kind);
  for (const s of list) sel.add(new Option(s.name, s.name));
  const name = scenarioName || (list.find((s) => s.name.startsWith("fig")) || list[0]).name;
  sel.value = name;
  chooseScenario(name);
}

function chooseScenario(name) {
  app.scenario = name;
  const s = app.scenarios.find((x) => x.name === name);
  app.values = Object.assign({}, s.values);
  app.inputAt = performance.now();
  buildControls();
  buildSweepForm();
  request();
}

// ---- controls ------------------------------------------------------------------------------

function sliderRange(key, v) {
  const d = key.domain;
  if (d.lo !== null && d.hi !== null && isFinite(d.lo) && isFinite(d.hi)) return { lo: d.lo, hi: d.hi, log: false };
  const base = Math.abs(v) > 0 ? Math.abs(v) : 1;
  if (d.lo === 0 && d.lo_open) return { lo: base / 10, hi: base * 10, log: true };
  return { lo: d.lo === 0 ? 0 : -3 * base, hi: 3 * base, log: false };
}

function buildControls() {
  const box = $("controls");
  box.innerHTML = "";
  const sections = new Map();
  for (const key of app.models[app.kind].keys) {
    const sec = key.path.split(".")[0];
    if (!sections.has(sec)) sections.set(sec, []);
    sections.get(sec).push(key);
  }
  for (const [sec, keys] of sections) {
    const h = document.createElement("h3");
    h.textContent = `[${sec}]`;
    box.appendChild(h);
    for (const key of keys) box.appendChild(control(key));
  }
}

function control(key) {
  const div = document.createElement("div");
  div.className = "control";
  div.dataset.key = key.path;
  div.title = `${key.meaning}\nvalid: ${key.range}\ndefault: ${key.default_text}`;
  const label = document.createElement("label");
  label.innerHTML = `<span class="path"></span> <span class="unit"></span>`;
  label.querySelector(".path").textContent = key.path;
  label.querySelector(".unit").textContent = key.unit === "-" ? `${key.range}` : `(${key.unit}) ${key.range}`;
  div.appendChild(label);
  const row = document.createElement("div");
  row.className = "row";
  div.appendChild(row);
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
    num.type = "number";
    num.step = "any";
    num.value = shown === null ? "" : shown;
    if (shown === null) num.placeholder = key.default_text;
    if (d.type === "real") {
      const slider = document.createElement("input");
      slider.type = "range";
      slider.min = 0;
      slider.max = 1000;
      const r = sliderRange(key, shown === null ? 0 : shown);
      const toX = (p) => (r.log ? r.lo * Math.pow(r.hi / r.lo, p / 1000) : r.lo + ((r.hi - r.lo) * p) / 1000);
      const toP = (x) => (r.log ? (1000 * Math.log(x / r.lo)) / Math.log(r.hi / r.lo) : (1000 * (x - r.lo)) / (r.hi - r.lo));
      slider.value = shown === null ? 500 : Math.max(0, Math.min(1000, toP(shown)));
      slider.oninput = () => {
        const x = Number(toX(Number(slider.value)).toPrecision(4));
        num.value = x;
        set(x);
      };
      num.addEventListener("input", () => { if (num.value !== "" && isFinite(Number(num.value))) slider.value = toP(Number(num.value)); });
      row.appendChild(slider);
    }
    num.addEventListener("change", () => {
      if (num.value === "") { delete app.values[key.path]; app.inputAt = performance.now(); request(); return; }
      set(Number(num.value));
    });
    row.appendChild(num);
  } else if (d.type === "flag") {
    const box = document.createElement("input");
    box.type = "checkbox";
    box.checked = !!shown;
    box.onchange = () => set(box.checked);
    row.appendChild(box);
  } else if (d.type === "choice") {
    const sel = document.createElement("select");
    for (const c of d.choices) sel.add(new Option(c, c));
    sel.value = shown;
    sel.onchange = () => set(sel.value);
    row.appendChild(sel);
  } else {
    const text = document.createElement("input");
    text.type = "text";
    text.value = shown === null ? "" : shown;
    text.onchange = () => set(text.value);
    row.appendChild(text);
  }
  const err = document.createElement("div");
  err.className = "err";
  div.appendChild(err);
  return div;
}

function clearErrors() {
  for (const c of document.querySelectorAll(".control.bad")) {
    c.classList.remove("bad");
    c.querySelector(".err").textContent = "";
  }
  $("error").hidden = true;
}

function showError(e) {
  app.errors += 1;
  const c = e.key && document.querySelector(`.control[data-key="${e.key}"]`);
  if (c) {
    c.classList.add("bad");
    c.querySelector(".err").textContent = e.error;
  } else {
    $("error").hidden = false;
    $("error").textContent = e.error;
  }
  $("status").textContent = "refused; the plots show the last good run";
}

// ---- requests ------------------------------------------------------------------------------

function body() {
  return JSON.stringify({ scenario: app.values });
}

// Debounced; a newer request aborts the one in flight.
function request() {
  clearTimeout(app.timer);
  app.timer = setTimeout(send, DEBOUNCE_MS);
}

async function send() {
  if (app.controller) app.controller.abort();
  const controller = new AbortController();
  app.controller = controller;
  const t0 = app.inputAt || performance.now();
  app.inputAt = 0;
  let r;
  try {
    r = await fetch("/api/run", { method: "POST", headers: { "content-type": "application/json" }, body: body(), signal: controller.signal });
  } catch (e) {
    if (e.name === "AbortError") return;
    throw e;
  }
  const data = await r.json().catch(() => ({ error: `HTTP ${r.status}` }));
  if (controller.signal.aborted) return;
  app.controller = null;
  clearErrors();
  if (!r.ok) {
    showError(data);
    return;
  }
  app.lastGood = data;
  app.runs += 1;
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
  const r = await fetch("/api/csv", { method: "POST", headers: { "content-type": "application/json" }, body: body() });
  if (!r.ok) return showError(await r.json());
  download(`${app.scenario}_timeseries.csv`, await r.blob());
}

// ---- drawing -------------------------------------------------------------------------------

function niceTicks(lo, hi, n) {
  const span = hi - lo || 1;
  const step0 = span / n;
  const mag = Math.pow(10, Math.floor(Math.log10(step0)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= step0);
  const ticks = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) ticks.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return ticks;
}

function fmt(v) {
  const a = Math.abs(v);
  if (a === 0) return "0";
  if (a >= 1e4 || a < 1e-3) return v.toExponential(1);
  return Number(v.toPrecision(3)).toString();
}

// A time plot of `y` against `t` with the events marked on the time axis.
function plot(canvas, t, y, label, events, guards, xunit = "s", markers = false) {
  const ctx = canvas.getContext("2d");
  const W = canvas.width, H = canvas.height, L = 64, R = 10, T = 18, B = 26;
  ctx.clearRect(0, 0, W, H);
  let lo = Infinity, hi = -Infinity;
  for (const v of y) { if (v < lo) lo = v; if (v > hi) hi = v; }
  if (lo === hi) { lo -= 1; hi += 1; }
  const pad = (hi - lo) * 0.05;
  lo -= pad; hi += pad;
  const t0 = t[0], t1 = t[t.length - 1];
  const X = (s) => L + ((s - t0) / (t1 - t0)) * (W - L - R);
  const Y = (v) => T + ((hi - v) / (hi - lo)) * (H - T - B);
  ctx.font = "11px DejaVu Sans, sans-serif";
  ctx.strokeStyle = "#e4e4e4";
  ctx.fillStyle = "#444";
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  for (const v of niceTicks(lo, hi, 4)) {
    ctx.beginPath(); ctx.moveTo(L, Y(v)); ctx.lineTo(W - R, Y(v)); ctx.stroke();
    ctx.fillText(fmt(v), L - 4, Y(v));
  }
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  for (const s of niceTicks(t0, t1, 10)) {
    ctx.beginPath(); ctx.moveTo(X(s), T); ctx.lineTo(X(s), H - B); ctx.stroke();
    ctx.fillText(`${fmt(s)} ${xunit}`, X(s), H - B + 12);
  }
  // Events: a tick per event below the plot area, coloured by guard.
  for (const e of events) {
    ctx.strokeStyle = guards[e.guard];
    ctx.beginPath(); ctx.moveTo(X(e.t), H - B); ctx.lineTo(X(e.t), H - B + 8); ctx.stroke();
  }
  // The curve: per pixel column, the min and max of its samples.
  ctx.strokeStyle = "#1f77b4";
  ctx.lineWidth = 1.2;
  ctx.beginPath();
  let col = -1, cmin = 0, cmax = 0, first = true;
  const flush = () => {
    if (col < 0) return;
    if (first) { ctx.moveTo(col, Y(cmin)); first = false; } else ctx.lineTo(col, Y(cmin));
    ctx.lineTo(col, Y(cmax));
  };
  for (let k = 0; k < t.length; k++) {
    const c = Math.round(X(t[k]));
    if (c !== col) { flush(); col = c; cmin = cmax = y[k]; } else { if (y[k] < cmin) cmin = y[k]; if (y[k] > cmax) cmax = y[k]; }
  }
  flush();
  ctx.stroke();
  ctx.fillStyle = "#1f77b4";
  if (markers) for (let k = 0; k < t.length; k++) { ctx.beginPath(); ctx.arc(X(t[k]), Y(y[k]), 2.5, 0, 2 * Math.PI); ctx.fill(); }
  ctx.lineWidth = 1;
  ctx.fillStyle = "#222";
  ctx.textAlign = "left";
  ctx.fillText(label, L + 4, 3);
}

function drawRun(run) {
  const s = run.series;
  const names = ["a1", "v1", "x1"].concat(run.states.filter((n) => n !== "x1" && n !== "v1"));
  const guards = {};
  for (const e of run.events) if (!(e.guard in guards)) guards[e.guard] = EVENT_COLOURS[Object.keys(guards).length % EVENT_COLOURS.length];
  const box = $("plots");
  if (box.dataset.layout !== names.join()) {
    box.innerHTML = "";
    for (const n of names) {
      const c = document.createElement("canvas");
      c.width = 900; c.height = 150; c.dataset.series = n;
      box.appendChild(c);
    }
    const legend = document.createElement("div");
    legend.id = "legend";
    box.appendChild(legend);
    box.dataset.layout = names.join();
  }
  for (const c of box.querySelectorAll("canvas")) plot(c, s.t, s[c.dataset.series], LABELS[c.dataset.series] || c.dataset.series, run.events, guards);
  $("legend").innerHTML = "events on the time axis: " + Object.entries(guards).map(([g, c]) => `<span style="color:${c}">▮ ${g}</span>`).join(" ");
  drawSummary(run);
  $("notes").textContent = run.notes.join("; ");
  animate(run);
}

function drawSummary(run) {
  const m = run.summary;
  const rows = [
    ["steady mean speed", `${(m.steady_mean_speed_m_s * 1000).toFixed(3)} mm/s (from ${fmt(m.steady_window_start_s)} s)`],
    ["mean speed", `${(m.mean_speed_m_s * 1000).toFixed(3)} mm/s`],
    ["final displacement", `${(m.final_displacement_m * 1000).toFixed(3)} mm`],
    ["speed range", `${fmt(m.min_speed_m_s)} … ${fmt(m.max_speed_m_s)} m/s`],
    ["acceleration range", `${fmt(m.min_accel_m_s2)} … ${fmt(m.max_accel_m_s2)} m/s²`],
    ["events", Object.entries(m.events).map(([k, v]) => `${k} ${v}`).join(", ") || "none"],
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

// The value of key `path` in the last good run's scenario (given, else its default).
function valueOf(path) {
  if (app.values[path] !== undefined) return app.values[path];
  const k = app.models[app.kind].keys.find((x) => x.path === path);
  return k ? k.default : null;
}

// The robot from the side, replaying the run in real time.
function animate(run) {
  if (app.anim) cancelAnimationFrame(app.anim);
  const canvas = $("robot");
  const ctx = canvas.getContext("2d");
  const s = run.series, n = s.t.length, tEnd = s.t[n - 1];
  const f = valueOf("excitation.frequency_hz") || 1, phase = valueOf("excitation.phase_rad") || 0;
  const delta0 = valueOf("robot.delta0") || 0.01;
  const began = performance.now();
  const frame = () => {
    const t = ((performance.now() - began) / 1000) % tEnd;
    const k = Math.min(n - 1, Math.round((t / tEnd) * (n - 1)));
    drawRobot(ctx, canvas, run, s, k, f, phase, delta0);
    app.anim = requestAnimationFrame(frame);
  };
  frame();
}

function drawRobot(ctx, canvas, run, s, k, f, phase, delta0) {
  const W = canvas.width, H = canvas.height, ground = H - 30, scale = 4000; // px per m
  const x1 = s.x1[k], t = s.t[k];
  ctx.clearRect(0, 0, W, H);
  // Ground, with a tick per cm moving under the body (the camera follows the robot).
  ctx.strokeStyle = "#555";
  ctx.beginPath(); ctx.moveTo(0, ground); ctx.lineTo(W, ground); ctx.stroke();
  const cx = W / 2;
  const firstCm = Math.floor((x1 - cx / scale) * 100);
  ctx.fillStyle = "#555";
  ctx.font = "10px DejaVu Sans, sans-serif";
  ctx.textAlign = "center";
  for (let c = firstCm; c <= firstCm + W / (scale / 100) + 1; c++) {
    const px = cx + (c / 100 - x1) * scale;
    ctx.beginPath(); ctx.moveTo(px, ground); ctx.lineTo(px, ground + (c % 5 === 0 ? 10 : 5)); ctx.stroke();
    if (c % 5 === 0) ctx.fillText(`${c} cm`, px, ground + 12);
  }
  // Body and wheels (wheels turn with the body's displacement; the clutch lets them roll one way).
  const bw = 260, bh = 70, wr = 16, top = ground - 2 * wr - bh;
  ctx.fillStyle = "#cfd8e3"; ctx.strokeStyle = "#1f3b57"; ctx.lineWidth = 2;
  ctx.fillRect(cx - bw / 2, top, bw, bh); ctx.strokeRect(cx - bw / 2, top, bw, bh);
  for (const wx of [cx - bw / 2 + 35, cx + bw / 2 - 35]) {
    const a = -(x1 * scale) / wr;
    ctx.beginPath(); ctx.arc(wx, ground - wr, wr, 0, 2 * Math.PI); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(wx, ground - wr); ctx.lineTo(wx + wr * Math.cos(a), ground - wr + wr * Math.sin(a)); ctx.stroke();
  }
  const my = top + bh / 2;
  if (s.x2) {
    // Solenoid: the plunger on its spring, the buffer at the gap delta0 (drawn 60 px wide).
    const g = 60 / delta0, d = s.x2[k] - x1, contact = d >= delta0;
    const base = cx - 70;
    ctx.fillStyle = contact ? "#d62728" : "#888";
    ctx.fillRect(base + 60 + 30, my - 20, 10, 40); // buffer
    ctx.strokeStyle = "#666"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(cx - bw / 2 + 6, my);
    // The plunger may fall back further than the body is long: drawn at the body's wall then.
    const px = Math.max(cx - bw / 2 + 8, base + d * g);
    for (let j = 1; j <= 8; j++) ctx.lineTo(cx - bw / 2 + 6 + ((px - (cx - bw / 2 + 6)) * j) / 8, my + (j % 2 ? -8 : 8));
    ctx.stroke();
    ctx.fillStyle = "#1f77b4";
    ctx.fillRect(px, my - 12, 30, 24); // plunger
    ctx.fillStyle = "#222"; ctx.textAlign = "left";
    ctx.fillText(`d = ${(d * 1000).toFixed(2)} mm, gap ${(delta0 * 1000).toFixed(1)} mm${contact ? " — buffer contact" : ""}`, cx - bw / 2, top - 8);
  } else {
    // Rotor: the eccentric mass at its angle.
    const ang = s.phi ? s.phi[k] : 2 * Math.PI * f * t + phase, r = 24;
    ctx.strokeStyle = "#666"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.arc(cx, my, r, 0, 2 * Math.PI); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(cx, my); ctx.lineTo(cx + r * Math.cos(ang), my - r * Math.sin(ang)); ctx.stroke();
    ctx.fillStyle = "#d62728";
    ctx.beginPath(); ctx.arc(cx + r * Math.cos(ang), my - r * Math.sin(ang), 7, 0, 2 * Math.PI); ctx.fill();
  }
  ctx.fillStyle = "#222"; ctx.textAlign = "left"; ctx.font = "12px DejaVu Sans, sans-serif";
  ctx.fillText(`t = ${t.toFixed(2)} s   x1 = ${(x1 * 1000).toFixed(2)} mm   v1 = ${(s.v1[k] * 1000).toFixed(1)} mm/s`, 8, 14);
}

// ---- sweep ---------------------------------------------------------------------------------

function buildSweepForm() {
  const sel = $("sweep-key");
  sel.innerHTML = "";
  for (const k of app.models[app.kind].keys) if (k.domain.type === "real" && k.path !== "simulation.t_end_s") sel.add(new Option(k.path, k.path));
  sel.onchange = () => {
    const v = valueOf(sel.value);
    $("sweep-from").value = v ? Number((v / 2).toPrecision(3)) : 0;
    $("sweep-to").value = v ? Number((v * 2).toPrecision(3)) : 1;
  };
  sel.value = "excitation.frequency_hz";
  sel.onchange();
  $("sweep-plot").hidden = true;
}

async function sweep() {
  const req = { scenario: app.values, key: $("sweep-key").value, from: Number($("sweep-from").value), to: Number($("sweep-to").value), points: Number($("sweep-points").value) };
  $("sweep-status").textContent = "running…";
  const t0 = performance.now();
  const r = await fetch("/api/sweep", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(req) });
  const data = await r.json();
  if (!r.ok) { $("sweep-status").textContent = data.error; return; }
  $("sweep-status").textContent = `${data.points.length} runs in ${(performance.now() - t0).toFixed(0)} ms`;
  const c = $("sweep-plot");
  c.hidden = false;
  const xs = data.points.map((p) => p.x), ys = data.points.map((p) => p.steady_mean_speed_m_s);
  plot(c, xs, ys, `steady mean speed (m/s) against ${data.key} (${data.unit})`, [], {}, data.unit, true);
}

start();
