// Real-browser test of `vibrobot serve`: Debian's headless Chromium driven by playwright-core.
// VIBROBOT_BIN names the binary (default: the workspace's target/debug/vibrobot); CHROMIUM the
// browser (default /usr/bin/chromium). Screenshots (1280×900 and 390×844) and timings go to
// artefacts/.
import { test, before, after, afterEach } from "node:test";
import assert from "node:assert/strict";
import { spawn, execFileSync } from "node:child_process";
import { mkdirSync, mkdtempSync, readFileSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const here = dirname(fileURLToPath(import.meta.url));
const bin = process.env.VIBROBOT_BIN || join(here, "../../../target/debug/vibrobot");
const artefacts = join(here, "artefacts");
mkdirSync(artefacts, { recursive: true });
// The change-to-redraw and sweep times are measurements, not pass marks: they depend on the
// machine's load. The test reports them (stdout and artefacts/timings.json) and fails only on
// a redraw so slow that something hangs.
const HANG_MS = 2000;

let server, url, browser, page;
const pageErrors = [];
const timings = {};

before(async () => {
  server = spawn(bin, ["serve", "--port", "0"], { stdio: ["ignore", "pipe", "inherit"] });
  url = await new Promise((resolve, reject) => {
    let out = "";
    server.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/(http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) resolve(m[1]);
    });
    server.on("exit", (code) => reject(new Error(`vibrobot serve exited with ${code}`)));
    setTimeout(() => reject(new Error("vibrobot serve printed no address in 10 s")), 10000);
  });
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  page = await browser.newPage({ viewport: { width: 1280, height: 900 }, acceptDownloads: true });
  page.on("pageerror", (e) => pageErrors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => window.vibrobot && window.vibrobot.runs >= 1);
});

afterEach(() => {
  assert.deepEqual(pageErrors.splice(0), [], "no script error on the page");
});

after(async () => {
  writeFileSync(join(artefacts, "timings.json"), JSON.stringify(timings, null, 1));
  if (browser) await browser.close();
  if (server) server.kill();
});

const app = (f, arg) => page.evaluate(f, arg);
const runs = () => app(() => window.vibrobot.runs);
const speedPixels = () => app(() => document.querySelector('canvas[data-series="v1"]').toDataURL());
const summary = (field) => page.locator(`#summary td[data-field="${field}"]`).textContent();
const field = (key) => page.locator(`.control[data-key="${key}"] input[type=text]`);
const errorAt = (key) => page.locator(`.control[data-key="${key}"] .err`);
const stats = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return { median: s[Math.floor(s.length / 2)], max: s.at(-1), all: xs };
};

async function choose(kind, scenario) {
  const n = await runs();
  if ((await page.locator("#kind").inputValue()) !== kind) {
    await page.selectOption("#kind", kind);
    await page.waitForFunction((n) => window.vibrobot.runs > n, n);
  }
  const m = await runs();
  await page.selectOption("#scenario", scenario);
  await page.waitForFunction((m) => window.vibrobot.runs > m, m);
}

// Types `text` into the number field of `key` and commits it.
async function enter(key, text) {
  await field(key).fill(text);
  await field(key).press("Enter");
}

test("the page loads with the fig. 7 solenoid robot, labelled controls and its plots", async () => {
  assert.equal(await page.locator("#kind").inputValue(), "solenoid");
  assert.equal(await page.locator("#scenario").inputValue(), "fig7_solenoid_6hz_3s");
  for (const key of ["robot.m1", "robot.delta0", "excitation.frequency_hz", "simulation.t_end_s"]) {
    assert.ok(await page.locator(`.control[data-key="${key}"]`).isVisible(), key);
  }
  assert.equal(await page.locator('.control[data-key="robot.m1"] .name').textContent(), "body mass m1 [kg]");
  assert.match(await page.locator('.control[data-key="robot.m1"] .meaning').textContent(), /body mass/);
  // Under source = force and the clutch law, the coil's keys and the friction coefficients are not read.
  for (const key of ["coil.voltage_v", "motor.stall_torque_nm", "ground.mu_s", "robot.contact_exponent"]) {
    assert.equal(await page.locator(`.control[data-key="${key}"]`).isVisible(), false, `${key} is hidden`);
  }
  assert.equal(await page.locator('.section[data-section="coil"]').isVisible(), false, "the coil section is hidden");
  for (const series of ["a1", "v1", "x1", "x2", "v2"]) {
    const c = page.locator(`canvas[data-series="${series}"]`);
    assert.match(await c.getAttribute("data-ylabel"), /\[.+\]$/, `${series} has a unit`);
    assert.ok(Number(await c.getAttribute("data-yticks")) >= 3, `${series} has at least 3 ticks`);
  }
  assert.match(await summary("steady mean speed"), /mm\/s/);
  await page.screenshot({ path: join(artefacts, "desktop-1280.png") });
  await page.screenshot({ path: join(artefacts, "desktop-1280-full.png"), fullPage: true });
});

test("the events legend is beside the plots and names the summary's events", async () => {
  const plots = await page.locator("#plots").boundingBox();
  const legend = await page.locator("#legend").boundingBox();
  assert.ok(legend.x >= plots.x + plots.width - 1, `legend at x ${legend.x}, plots end at ${plots.x + plots.width}`);
  assert.ok(legend.y < 900, "the legend is above the fold");
  const kinds = await page.locator("#legend .entry").evaluateAll((es) => es.map((e) => e.dataset.kind));
  assert.deepEqual(kinds, Object.keys(await app(() => window.vibrobot.lastGood.summary.events)));
  assert.ok((await page.locator("#sweep").boundingBox()).y < 900, "the sweep is above the fold");
});

test("moving the frequency slider (the animation running) changes the plotted speed and the summary", async () => {
  assert.ok(await app(() => window.vibrobot.anim !== null), "the animation is running");
  const pixels0 = await speedPixels();
  const speed0 = await summary("steady mean speed");
  const runs0 = await runs();
  const slider = page.locator('.control[data-key="excitation.frequency_hz"] input[type=range]');
  await slider.scrollIntoViewIfNeeded();
  const box = await slider.boundingBox();
  await page.mouse.move(box.x + box.width * 0.5, box.y + box.height / 2);
  await page.mouse.down();
  for (let i = 1; i <= 20; i++) {
    await page.mouse.move(box.x + box.width * (0.5 + i * 0.005), box.y + box.height / 2);
    await page.waitForTimeout(30);
  }
  await page.mouse.up();
  await page.waitForFunction((n) => window.vibrobot.runs > n, runs0);
  await page.waitForTimeout(300);
  const f = Number(await field("excitation.frequency_hz").inputValue());
  assert.notEqual(f, 6, "the slider moved the frequency");
  assert.match(await app(() => window.vibrobot.lastGood.toml), new RegExp(`frequency_hz = ${f}\\b`), "the run shown is of the slider's frequency");
  assert.notEqual(await speedPixels(), pixels0, "the speed plot changed");
  assert.notEqual(await summary("steady mean speed"), speed0, "the summary changed");
  const t = stats(await app((n) => window.vibrobot.timings.slice(n), runs0));
  timings.slider_redraw_ms_animation_running = t;
  console.log(`slider (animation running): ${t.all.length} redraws for 20 moves; change to redraw median ${t.median.toFixed(1)} ms, max ${t.max.toFixed(1)} ms`);
  assert.ok(t.median < HANG_MS, `median redraw ${t.median} ms >= ${HANG_MS} ms (a hang): ${t.all}`);
  assert.ok(await app(() => window.vibrobot.anim !== null), "the animation resumed");
});

test("a bad value shows the registry's message next to its control and keeps the plots", async () => {
  const pixels0 = await speedPixels();
  const runs0 = await runs();
  await enter("robot.m1", "-1");
  await errorAt("robot.m1").filter({ hasText: "robot.m1" }).waitFor();
  assert.match(await errorAt("robot.m1").textContent(), /robot\.m1 = -1/);
  assert.equal(await runs(), runs0, "no run drawn");
  assert.equal(await speedPixels(), pixels0, "the plots keep the last good run");
  await page.screenshot({ path: join(artefacts, "bad-value.png") });
  await enter("robot.m1", "1.05");
  await page.waitForFunction((n) => window.vibrobot.runs > n, runs0);
  assert.equal(await errorAt("robot.m1").textContent(), "");
});

test("a number field never drops a value that is not a number: it says so at the control", async () => {
  const sent = [];
  const onRequest = (r) => { if (r.url().endsWith("/api/run")) sent.push(r.postData()); };
  page.on("request", onRequest);
  const toml0 = await app(() => window.vibrobot.lastGood.toml);
  for (const text of ["abc", "NaN", "--5", "Infinity", "1e400", "", "1,5"]) {
    await enter("robot.m1", text);
    await page.waitForTimeout(60);
    const err = await errorAt("robot.m1").textContent();
    assert.match(err, /robot\.m1/, `"${text}" is refused at its control`);
    if (text) assert.ok(err.includes(text), `the message names "${text}": ${err}`);
  }
  assert.match(await errorAt("robot.m1").textContent(), /decimal point \(1\.5\)/);
  assert.deepEqual(sent, [], "nothing was run");
  assert.equal(await app(() => window.vibrobot.lastGood.toml), toml0);
  page.off("request", onRequest);
  const n = await runs();
  await enter("robot.m1", "1.05");
  await page.waitForFunction((n) => window.vibrobot.runs > n, n);
  assert.equal(await errorAt("robot.m1").textContent(), "");
});

test("a run length beyond the page's bound, or of one sample, is refused at its control", async () => {
  await enter("simulation.t_end_s", "1e308");
  await errorAt("simulation.t_end_s").filter({ hasText: "at most 30 s" }).waitFor();
  await enter("simulation.t_end_s", "0.0001");
  await errorAt("simulation.t_end_s").filter({ hasText: "one sample" }).waitFor();
  const n = await runs();
  await enter("simulation.t_end_s", "3");
  await page.waitForFunction((n) => window.vibrobot.runs > n, n);
  assert.equal(await errorAt("simulation.t_end_s").textContent(), "");
});

test("the phase slider spans one turn", async () => {
  const slider = page.locator('.control[data-key="excitation.phase_rad"] input[type=range]');
  const n = await runs();
  await slider.fill("1000");
  await page.waitForFunction((n) => window.vibrobot.runs > n, n);
  assert.ok(Math.abs(Number(await field("excitation.phase_rad").inputValue()) - 2 * Math.PI) < 1e-3);
  const m = await runs();
  await enter("excitation.phase_rad", "0");
  await page.waitForFunction((m) => window.vibrobot.runs > m, m);
});

test("a reply that is not JSON, and a slow one, are shown as such", async () => {
  await page.route("**/api/run", (r) => r.fulfill({ status: 502, contentType: "text/plain", body: "Bad gateway" }));
  await enter("robot.m1", "1.06");
  await page.locator("#error").filter({ hasText: "not JSON" }).waitFor();
  assert.match(await page.locator("#error").textContent(), /502/);
  await page.unroute("**/api/run");
  await page.route("**/api/run", async (r) => { await new Promise((ok) => setTimeout(ok, 600)); await r.continue(); });
  const n = await runs();
  await enter("robot.m1", "1.05");
  await page.locator("#busy").waitFor({ state: "visible" });
  assert.ok(await app(() => window.vibrobot.anim === null), "the animation pauses while a run is in flight");
  await page.waitForFunction((n) => window.vibrobot.runs > n, n);
  assert.equal(await page.locator("#busy").isVisible(), false, "the busy sign goes once the run is drawn");
  assert.equal(await page.locator("#error").isVisible(), false);
  await page.unroute("**/api/run");
});

test("the TOML download is a scenario that `vibrobot run` accepts, with the user's keys only", async () => {
  const f = Number(await field("excitation.frequency_hz").inputValue());
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("#download-toml")]);
  const dir = mkdtempSync(join(tmpdir(), "vibrobot-browser-"));
  const file = join(dir, download.suggestedFilename());
  await download.saveAs(file);
  const text = readFileSync(file, "utf8");
  assert.match(text, new RegExp(`frequency_hz = ${f}\\b`));
  assert.doesNotMatch(text, /max_bytes/, "no key the server added");
  execFileSync(bin, ["run", file, "--out", join(dir, "run")], { stdio: "inherit" });
  const s = JSON.parse(readFileSync(join(dir, "run", "summary.json"), "utf8"));
  const shown = await app(() => window.vibrobot.lastGood.summary.steady_mean_speed_m_s);
  assert.equal(s.steady_mean_speed_m_s, shown, "the command line runs what the page showed");
});

test("the CSV download is the run's time series", async () => {
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("#download-csv")]);
  const file = join(mkdtempSync(join(tmpdir(), "vibrobot-browser-")), "t.csv");
  await download.saveAs(file);
  const lines = readFileSync(file, "utf8").trim().split("\n");
  assert.equal(lines[0], "t,x1,v1,a1,x2,v2");
  assert.equal(lines.length, 6002);
});

test("a sweep draws the speed against the frequency; bad sweep fields are refused at the field", async () => {
  await page.fill("#sweep-points", "30");
  await page.click("#sweep");
  await page.locator("#sweep-status").filter({ hasText: "runs in" }).waitFor();
  assert.ok(await page.locator("#sweep-plot").isVisible());
  assert.match(await page.locator("#sweep-plot").getAttribute("data-xlabel"), /frequency f \[Hz\]/);
  const ms = await app(() => window.vibrobot.sweepTimings.at(-1));
  timings.sweep_30_points_ms = ms;
  console.log(`sweep of 30 points: ${ms.toFixed(0)} ms from click to plot`);
  await page.screenshot({ path: join(artefacts, "sweep.png") });
  await page.fill("#sweep-points", "2.5");
  await page.click("#sweep");
  await page.locator('.sweep-field[data-key="points"] .err').filter({ hasText: "whole number" }).waitFor();
  await page.fill("#sweep-points", "10");
  await page.fill("#sweep-to", await page.locator("#sweep-from").inputValue());
  await page.click("#sweep");
  await page.locator('.sweep-field[data-key="to"] .err').filter({ hasText: "nothing to sweep" }).waitFor();
  assert.equal(await page.locator("#sweep-status").textContent(), "refused");
});

test("at buffer contact the plunger is drawn inside the body", async () => {
  await choose("solenoid", "fig5_solenoid_6hz_1s");
  const k = await app(() => {
    const s = window.vibrobot.lastGood.series, d0 = window.vibrobot.values["robot.delta0"] ?? 0.009;
    return s.x2.findIndex((x2, k) => x2 - s.x1[k] >= d0);
  });
  assert.ok(k > 0, "the run has a buffer contact");
  const g = await app((k) => window.vibrobot.drawRobotAt(k), k);
  assert.ok(g.contact, "drawn at contact");
  assert.ok(g.plunger[0] >= g.body[0] && g.plunger[1] <= g.body[1], `plunger ${g.plunger} inside body ${g.body}`);
});

test("the capsule on dry friction is drawn without wheels", async () => {
  await choose("solenoid", "capsule_forward");
  await page.waitForTimeout(100);
  assert.equal(await app(() => window.vibrobot.geometry.wheels), 0);
  await page.screenshot({ path: join(artefacts, "capsule.png") });
});

test("a hopping motor robot: flight plots with units, the height in the side view, no frequency sweep", async () => {
  await choose("centrifugal", "motor_coulomb");
  for (const [series, unit] of [["y", "[m]"], ["vy", "[m/s]"], ["omega", "[rad/s]"]]) {
    assert.ok((await page.locator(`canvas[data-series="${series}"]`).getAttribute("data-ylabel")).endsWith(unit), series);
  }
  const k = await app(() => window.vibrobot.lastGood.series.y.findIndex((y) => y > 1e-4));
  assert.ok(k > 0, "the robot flies");
  assert.ok((await app((k) => window.vibrobot.drawRobotAt(k), k)).lift > 0, "lifted in the side view");
  const options = await page.locator("#sweep-key option").evaluateAll((os) => os.filter((o) => !o.disabled).map((o) => o.value));
  assert.ok(!options.includes("excitation.frequency_hz"), `the motor ignores the frequency: ${options}`);
  assert.notEqual(await page.locator("#sweep-key").inputValue(), "excitation.frequency_hz");
  assert.equal(await page.locator('.control[data-key="excitation.frequency_hz"]').isVisible(), false);
  await page.screenshot({ path: join(artefacts, "motor-flight.png") });
});

test("the centrifugal robot gets its own controls, plots and drawing", async () => {
  await choose("centrifugal", "fig8_centrifugal_6hz_3s");
  assert.equal(await page.locator('.control[data-key="robot.delta0"]').count(), 0);
  assert.equal(await page.locator('canvas[data-series="x2"]').count(), 0);
  assert.equal(await page.locator('canvas[data-series="v1"]').count(), 1);
  assert.equal(await page.locator('.control[data-key="motor.stall_torque_nm"]').isVisible(), false);
  await page.waitForTimeout(400);
  await page.screenshot({ path: join(artefacts, "centrifugal.png") });
});

test("on a phone-sized screen the page fits its width", async () => {
  const phone = await browser.newPage({ viewport: { width: 390, height: 844 }, deviceScaleFactor: 2 });
  phone.on("pageerror", (e) => pageErrors.push(String(e)));
  await phone.goto(url);
  await phone.waitForFunction(() => window.vibrobot && window.vibrobot.runs >= 1);
  await phone.waitForTimeout(300);
  const width = await phone.evaluate(() => document.documentElement.scrollWidth);
  assert.ok(width <= 390, `no sideways scrolling: ${width} px`);
  await phone.screenshot({ path: join(artefacts, "phone-390.png") });
  await phone.screenshot({ path: join(artefacts, "phone-390-full.png"), fullPage: true });
  await phone.close();
});

test("a stopped server is reported, not waited for", async () => {
  server.kill();
  await new Promise((ok) => server.once("exit", ok));
  server = null;
  await enter("robot.m1", "1.1");
  await page.locator("#lost").filter({ hasText: "server stopped: restart vibrobot serve" }).waitFor();
  assert.equal(await page.locator("#busy").isVisible(), false);
  await page.screenshot({ path: join(artefacts, "server-stopped.png") });
});
