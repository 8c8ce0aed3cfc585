// Real-browser test of `vibrobot serve`: Debian's headless Chromium driven by playwright-core.
// VIBROBOT_BIN names the binary (default: the workspace's target/debug/vibrobot); CHROMIUM the
// browser (default /usr/bin/chromium). Screenshots go to artefacts/.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { spawn, execFileSync } from "node:child_process";
import { mkdirSync, mkdtempSync, existsSync, readFileSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const here = dirname(fileURLToPath(import.meta.url));
const bin = process.env.VIBROBOT_BIN || join(here, "../../../target/debug/vibrobot");
const artefacts = join(here, "artefacts");
mkdirSync(artefacts, { recursive: true });
// The slider's change-to-redraw time is a measurement, not a pass mark: it depends on the
// machine's load. The test reports it (stdout and artefacts/timings.json) and fails only on a
// redraw so slow that something hangs.
const HANG_MS = 2000;

let server, url, browser, page;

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
  page = await browser.newPage({ viewport: { width: 1400, height: 1100 }, acceptDownloads: true });
  page.on("pageerror", (e) => { throw e; });
  await page.goto(url);
  await page.waitForFunction(() => window.vibrobot && window.vibrobot.runs >= 1);
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill();
});

const speedPixels = () => page.evaluate(() => document.querySelector('canvas[data-series="v1"]').toDataURL());
const summary = (field) => page.locator(`#summary td[data-field="${field}"]`).textContent();

test("the page loads with the fig. 7 solenoid robot, its controls and its plots", async () => {
  assert.equal(await page.locator("#kind").inputValue(), "solenoid");
  assert.equal(await page.locator("#scenario").inputValue(), "fig7_solenoid_6hz_3s");
  for (const key of ["robot.m1", "robot.delta0", "excitation.frequency_hz", "simulation.t_end_s"]) {
    assert.equal(await page.locator(`.control[data-key="${key}"]`).count(), 1, key);
  }
  for (const series of ["a1", "v1", "x1", "x2", "v2"]) {
    assert.equal(await page.locator(`canvas[data-series="${series}"]`).count(), 1, series);
  }
  assert.match(await summary("steady mean speed"), /mm\/s/);
  await page.screenshot({ path: join(artefacts, "loaded.png"), fullPage: true });
});

test("moving the frequency slider changes the plotted speed and the summary", async () => {
  const pixels0 = await speedPixels();
  const speed0 = await summary("steady mean speed");
  const runs0 = await page.evaluate(() => window.vibrobot.runs);
  const slider = page.locator('.control[data-key="excitation.frequency_hz"] input[type=range]');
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
  const f = Number(await page.locator('.control[data-key="excitation.frequency_hz"] input[type=number]').inputValue());
  assert.notEqual(f, 6, "the slider moved the frequency");
  assert.match(await page.evaluate(() => window.vibrobot.lastGood.toml), new RegExp(`frequency_hz = ${f}\\b`), "the run shown is of the slider's frequency");
  assert.notEqual(await speedPixels(), pixels0, "the speed plot changed");
  assert.notEqual(await summary("steady mean speed"), speed0, "the summary changed");
  const timings = await page.evaluate((n) => window.vibrobot.timings.slice(n), runs0);
  const sorted = [...timings].sort((a, b) => a - b);
  const median = sorted[Math.floor(sorted.length / 2)];
  console.log(`slider: ${timings.length} redraws for 20 moves; change to redraw median ${median.toFixed(1)} ms, max ${sorted.at(-1).toFixed(1)} ms`);
  writeFileSync(join(artefacts, "timings.json"), JSON.stringify({ slider_redraw_ms: { median, max: sorted.at(-1), all: timings } }, null, 1));
  assert.ok(median < HANG_MS, `median redraw ${median} ms >= ${HANG_MS} ms (a hang): ${timings}`);
  await page.screenshot({ path: join(artefacts, "slider-moved.png"), fullPage: true });
});

test("a bad value shows the registry's message next to its control and keeps the plots", async () => {
  const pixels0 = await speedPixels();
  const runs0 = await page.evaluate(() => window.vibrobot.runs);
  const field = page.locator('.control[data-key="robot.m1"] input[type=number]');
  await field.fill("-1");
  await field.press("Enter");
  const err = page.locator('.control[data-key="robot.m1"] .err');
  await err.filter({ hasText: "robot.m1" }).waitFor();
  assert.match(await err.textContent(), /robot\.m1 = -1/);
  assert.equal(await page.evaluate(() => window.vibrobot.runs), runs0, "no run drawn");
  assert.equal(await speedPixels(), pixels0, "the plots keep the last good run");
  await page.screenshot({ path: join(artefacts, "bad-value.png"), fullPage: true });
  await field.fill("1.05");
  await field.press("Enter");
  await page.waitForFunction((n) => window.vibrobot.runs > n, runs0);
  assert.equal(await err.textContent(), "");
});

test("the TOML download is a scenario that `vibrobot run` accepts", async () => {
  const f = Number(await page.locator('.control[data-key="excitation.frequency_hz"] input[type=number]').inputValue());
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("#download-toml")]);
  const dir = mkdtempSync(join(tmpdir(), "vibrobot-browser-"));
  const file = join(dir, download.suggestedFilename());
  await download.saveAs(file);
  assert.match(readFileSync(file, "utf8"), new RegExp(`frequency_hz = ${f}\\b`));
  execFileSync(bin, ["run", file, "--out", join(dir, "run")], { stdio: "inherit" });
  const s = JSON.parse(readFileSync(join(dir, "run", "summary.json"), "utf8"));
  const shown = await page.evaluate(() => window.vibrobot.lastGood.summary.steady_mean_speed_m_s);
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

test("a sweep draws the speed against the frequency", async () => {
  await page.fill("#sweep-points", "30");
  await page.click("#sweep");
  await page.locator("#sweep-status").filter({ hasText: "runs in" }).waitFor();
  assert.ok(await page.locator("#sweep-plot").isVisible());
  await page.screenshot({ path: join(artefacts, "sweep.png"), fullPage: true });
  assert.ok(existsSync(join(artefacts, "sweep.png")));
});

test("the centrifugal robot gets its own controls, plots and drawing", async () => {
  const runs0 = await page.evaluate(() => window.vibrobot.runs);
  await page.selectOption("#kind", "centrifugal");
  await page.waitForFunction((n) => window.vibrobot.runs > n, runs0);
  assert.equal(await page.locator('.control[data-key="robot.delta0"]').count(), 0);
  assert.equal(await page.locator('canvas[data-series="x2"]').count(), 0);
  assert.equal(await page.locator('canvas[data-series="v1"]').count(), 1);
  await page.waitForTimeout(400);
  await page.screenshot({ path: join(artefacts, "centrifugal.png"), fullPage: true });
});
