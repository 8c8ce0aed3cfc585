// vibrobot's page: plots on a canvas (axis titles with units, ticks that fit, a curve drawn
// as the min and max of each pixel column, events as ticks on the time axis).
"use strict";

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

