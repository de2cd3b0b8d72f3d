// The studio's interactive rate, measured as a designer sees it: Debian's
// headless Chromium loads the page served by radiopt_studio, presses Run on
// the scene's goals and waits for the run to finish; for every iteration
// shown it takes the time from the iteration's end on the server (before the
// studio computes its lighting) to the second animation frame after the
// page drew its colours, and its parts (the server's work, the event's
// delivery, unpacking, recolour and draw, the frames). The median is judged
// against bench/targets.json "studio". Nothing else touches the page while
// it runs (no screenshots, no canvas reads), unlike the browser test.
//
//   node web/bench/studio_latency.mjs RADIOPT_STUDIO OUT_DIR [--targets=FILE] [--full_resolution]
//        [radiopt_studio flags...]
//
// --full_resolution ticks the page's "full resolution while running" (by
// default the view is drawn at half resolution during a run).
// Writes OUT_DIR/latency.json (whole or not at all). Exit 0 when measured
// (whether or not the target holds), 1 when it could not be, 2 on bad usage.
import { mkdirSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import { loadavg } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { findBrowserDriver, launchChromium, quantile, startStudio, stopStudio } from '../test/studio_harness.mjs';

const args = process.argv.slice(2);
const [studioBinary, outDir] = args;
if (!studioBinary || !outDir || studioBinary.startsWith('--') || outDir.startsWith('--')) {
  console.error('usage: node studio_latency.mjs RADIOPT_STUDIO OUT_DIR [--targets=FILE] [--full_resolution] [radiopt_studio flags...]');
  process.exit(2);
}
const targetsFlag = args.slice(2).find((a) => a.startsWith('--targets='));
const fullResolution = args.includes('--full_resolution');
const studioFlags = args.slice(2).filter((a) => a !== targetsFlag && a !== '--full_resolution');
const targetsPath = targetsFlag ? targetsFlag.slice('--targets='.length)
  : join(dirname(fileURLToPath(import.meta.url)), '../../bench/targets.json');
let limitMs;
try {
  const studioTargets = JSON.parse(readFileSync(targetsPath, 'utf8')).studio;
  limitMs = studioTargets && studioTargets.max_latency_ms_median;
  if (!(typeof limitMs === 'number' && limitMs > 0)) throw new Error('studio.max_latency_ms_median must be a number > 0');
} catch (e) {
  console.error(`studio_latency: ${targetsPath}: ${e.message}`);
  process.exit(1);
}

const {puppeteer, why} = await findBrowserDriver();
if (!puppeteer) {
  console.error(`studio_latency: ${why}`);
  process.exit(1);
}
const load = [loadavg()[0]];
const studio = await startStudio(studioBinary, studioFlags);
let measured = null, failure = '';
try {
  const {browser, close} = await launchChromium(puppeteer);
  try {
    const page = await browser.newPage();
    await page.goto(studio.url, {waitUntil: 'load'});
    await page.waitForSelector('body[data-ready="true"]', {timeout: 120000});
    if (fullResolution) await page.click('#sharp-runs');
    const started = Date.now();
    await page.click('#run');
    await page.waitForFunction(() => /^(done|failed)/.test(document.getElementById('status').textContent),
                               {timeout: 600000, polling: 200});
    const seconds = (Date.now() - started) / 1000;
    const status = await page.$eval('#status', (e) => e.textContent);
    if (status.startsWith('failed')) throw new Error(`the run failed: ${await page.$eval('#error', (e) => e.textContent)}`);
    measured = await page.evaluate(() => {
      const s = window.studio.state, h = s.history;
      return {latencies_ms: s.latencies_ms, latency_parts_ms: s.latency_parts_ms,
              iteration_s: h.slice(1).map((e, i) => e.elapsed_s - h[i].elapsed_s), iterations: h.length};
    });
    measured.status = status;
    measured.view = await page.evaluate(() => {
      const c = document.getElementById('scene-canvas');
      return {css_px: [c.clientWidth, c.clientHeight], full_resolution_while_running: document.getElementById('sharp-runs').checked};
    });
    measured.run_s = seconds;
  } finally {
    await close();
  }
} catch (e) {
  failure = e.message;
}
const end = await stopStudio(studio);
load.push(loadavg()[0]);
if (!measured) {
  console.error(`studio_latency: ${failure}\nserver log:\n${studio.log()}`);
  process.exit(1);
}
if (measured.latencies_ms.length === 0) {
  console.error(`studio_latency: the page showed no iteration (${measured.status})`);
  process.exit(1);
}

const parts = {};
for (const key of Object.keys(measured.latency_parts_ms[0]).filter((k) => k !== 'wall_ms'))
  parts[key] = quantile(measured.latency_parts_ms.map((p) => p[key]), 0.5);
const median = quantile(measured.latencies_ms, 0.5);
const summary = {
  iterations_shown: measured.latencies_ms.length, iterations: measured.iterations, status: measured.status,
  run_s: measured.run_s, view: measured.view,
  latency_ms: {median, p90: quantile(measured.latencies_ms, 0.9), max: Math.max(...measured.latencies_ms)},
  latency_parts_ms_median: parts,
  iteration_s_median: quantile(measured.iteration_s, 0.5),
  load_average_1min: load, server_exit: end,
  target: {max_latency_ms_median: limitMs, holds: median <= limitMs},
};
mkdirSync(outDir, {recursive: true});
const path = join(outDir, 'latency.json');
writeFileSync(`${path}.tmp`, JSON.stringify({...summary, latencies_ms: measured.latencies_ms,
                                              latency_parts_ms: measured.latency_parts_ms,
                                              iteration_s: measured.iteration_s}, null, 2));
renameSync(`${path}.tmp`, path);
const f = (x) => x.toFixed(1);
console.log(`studio latency over ${summary.iterations_shown} iterations shown (${measured.status}; ` +
            `${fullResolution ? 'full' : 'half'} resolution while running): ` +
            `median ${f(median)} ms, p90 ${f(summary.latency_ms.p90)}, max ${f(summary.latency_ms.max)}; ` +
            `parts (median ms) ${Object.entries(parts).map(([k, v]) => `${k} ${f(v)}`).join(', ')}; ` +
            `iteration ${f(1000 * summary.iteration_s_median)} ms; load ${load.map(f).join(' → ')}`);
console.log(`target median <= ${limitMs} ms: ${summary.target.holds ? 'holds' : 'FAILS'}`);
console.log(`wrote ${path}`);
