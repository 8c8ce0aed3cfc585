// vibrobot's page: the parameter controls, built from the key registry (GET /api/models),
// and where refusals are shown. A typed number is parsed strictly: what is not a number is
// refused at its control and nothing runs.
"use strict";

const SECTIONS = { robot: "Robot", excitation: "Excitation", coil: "Coil (source = coil)", motor: "Motor (source = motor)", ground: "Ground", initial: "Initial state (empty: at rest)", simulation: "Simulation", output: "Output" };
const SWEEP_FIELDS = ["key", "from", "to", "points"];
// A number as typed: digits with at most one point, an optional exponent.
const NUMBER = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;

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
