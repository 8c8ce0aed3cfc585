// vibrobot's page: the robot from the side, replaying the last good run in real time.
"use strict";

// Frames of the animation at most this often, so that drawing never crowds out a request.
const FRAME_MS = 33;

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
