// The studio in a real browser: Debian's Chromium, headless, driven by
// puppeteer-core (which downloads nothing). Starts radiopt_studio on an
// ephemeral loopback port with the default scene and goals, clicks the desk
// (its centre projected with the page's own camera), adds a "≥ 300 lx"
// goal on it, runs, waits for ≥ 3 iterations in the plot, stops, and checks
// that the page shows the goal's achieved value and that the canvas pixels
// changed between the first and the last iteration shown (the view drawn at
// half resolution during the run, in full after it); then that the
// run's files download (report.json with model and fresh values, the
// images, baked.glb), that a run from "the last result" starts where the
// first ended, and that the weight sliders and the variables' bounds and
// ticks edit goals.json. Screenshots and the measured latencies go to
// ARTEFACT_DIR.
//
//   node web/test/studio_browser_test.mjs build/release/tools/radiopt_studio ARTEFACT_DIR
//
// Exit codes: 0 passed; 1 failed; 77 skipped (Chromium or puppeteer-core
// missing or unable to start) — never skipped when CI is set.
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { findBrowserDriver, launchChromium, quantile, startStudio, stopStudio } from './studio_harness.mjs';

const [studioBinary, artefactDir] = process.argv.slice(2);
if (!studioBinary || !artefactDir) {
  console.error('usage: node studio_browser_test.mjs RADIOPT_STUDIO ARTEFACT_DIR');
  process.exit(2);
}
const inCI = !!process.env.CI;
function skip(why) {
  if (inCI) {
    console.error(`studio_browser: FAILED (CI must run this test): ${why}`);
    process.exit(1);
  }
  console.error(`studio_browser: SKIPPED: ${why}`);
  process.exit(77);
}
function fail(why) {
  console.error(`studio_browser: FAILED: ${why}`);
  throw new Error(why);
}
const check = (ok, why) => { if (!ok) fail(why); };

const {puppeteer, why} = await findBrowserDriver();
if (!puppeteer) skip(why);
mkdirSync(artefactDir, {recursive: true});

const studio = await startStudio(studioBinary);
const url = studio.url;
let browser, closeBrowser;
try {
  ({browser, close: closeBrowser} = await launchChromium(puppeteer));
} catch (e) {
  await stopStudio(studio);
  skip(`Chromium cannot start: ${e.message.split('\n')[0]}`);
}

// A downsampled grey copy of the 3-D canvas (64 × 48), read in the page.
const canvasPixels = (page) => page.evaluate(() => {
  const src = document.getElementById('scene-canvas');
  const c = document.createElement('canvas');
  c.width = 64; c.height = 48;
  const ctx = c.getContext('2d');
  ctx.drawImage(src, 0, 0, 64, 48);
  const d = ctx.getImageData(0, 0, 64, 48).data, grey = [];
  for (let i = 0; i < d.length; i += 4) grey.push((d[i] + d[i + 1] + d[i + 2]) / 3);
  return grey;
});

// When the test itself reads the canvas or takes a screenshot ([start, end],
// Date.now()): the page's frames then wait for it, so the latency summary
// also gives the iterations shown while none was going on.
const harnessBusy = [];
const busy = async (f) => {
  const t0 = Date.now();
  try { return await f(); } finally { harnessBusy.push([t0, Date.now()]); }
};

let passed = false;
try {
  const page = await browser.newPage();
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  // Nothing but the studio itself may be fetched.
  const foreign = [];
  page.on('request', (r) => { if (!r.url().startsWith(url) && !r.url().startsWith('data:')) foreign.push(r.url()); });
  await page.goto(url, {waitUntil: 'load'});
  await page.waitForSelector('body[data-ready="true"]', {timeout: 60000});
  const loaded = await busy(() => canvasPixels(page));
  check(loaded.some((v) => v > 20), 'the 3-D view is black after loading (WebGL did not draw)');
  await busy(() => page.screenshot({path: join(artefactDir, 'loaded.png')}));

  // Click the desk where the page's camera projects it.
  const point = await page.evaluate(() => window.studio.clickPointOf('DeskTop'));
  check(point, 'the page cannot place DeskTop on screen');
  await page.mouse.click(point.x, point.y);
  await page.waitForSelector('#selected-name', {timeout: 5000});
  const selected = await page.$eval('#selected-name', (e) => e.textContent);
  check(selected === 'DeskTop', `clicking the desk selected '${selected}'`);
  const selection = await page.$eval('#selection', (e) => e.textContent);
  check(/area [0-9.]+ m²/.test(selection) && /illuminance mean [0-9.]+ lx/.test(selection),
        `the selection does not show area and illuminance: ${selection}`);
  // Names from a scene file are shown as text, never parsed as markup.
  const markupName = await page.evaluate(() => {
    const s = window.studio.state.scene.surfaces[window.studio.state.selected];
    const name = s.name;
    s.name = 'Desk <img id="injected" src="x"> & "top"';
    window.studio.showSelection();
    const shown = {text: document.getElementById('selected-name').textContent, injected: !!document.getElementById('injected')};
    s.name = name;
    window.studio.showSelection();
    return shown;
  });
  check(!markupName.injected && markupName.text === 'Desk <img id="injected" src="x"> & "top"',
        `a surface name was parsed as markup: ${JSON.stringify(markupName)}`);

  // A "≥ 300 lx" goal on it.
  await page.select('#goal-type', 'min');
  await page.$eval('#goal-value', (e) => { e.value = '300'; });
  await page.click('#add-goal');
  await page.waitForFunction(() => [...document.querySelectorAll('#goals li')].some((li) => li.textContent.includes('DeskTop mean ≥ 300 lx')), {timeout: 10000});
  const goalIndex = await page.evaluate(() => window.studio.state.goals.constraints.length - 1);

  await page.click('#run');
  await page.waitForFunction(() => window.studio.state.lastShownIteration >= 0, {timeout: 90000, polling: 20});
  const first = await busy(() => canvasPixels(page));
  const firstIteration = await page.evaluate(() => window.studio.state.lastShownIteration);
  await busy(() => page.screenshot({path: join(artefactDir, 'first_iteration.png')}));
  // While it runs the view is drawn at half resolution, at full once it ends.
  const drawnScale = () => page.$eval('#scene-canvas', (c) => c.width / (c.clientWidth * window.devicePixelRatio));
  const runScale = await drawnScale();
  check(Math.abs(runScale - 0.5) < 0.01, `during the run the view is drawn at ${runScale} of its size, not half`);
  await page.waitForFunction((f) => Number(document.getElementById('plot').dataset.iterations || 0) >= 4 &&
                                   window.studio.state.lastShownIteration >= f + 3, {timeout: 60000, polling: 20}, firstIteration);
  const last = await busy(() => canvasPixels(page));
  const lastIteration = await page.evaluate(() => window.studio.state.lastShownIteration);
  await busy(() => page.screenshot({path: join(artefactDir, 'mid_run.png')}));
  await page.click('#stop');
  await page.waitForFunction(() => document.getElementById('report').textContent.includes('iterations'), {timeout: 30000});
  await busy(() => page.screenshot({path: join(artefactDir, 'stopped.png')}));
  const doneScale = await drawnScale();
  check(Math.abs(doneScale - 1) < 0.01, `after the run the view is drawn at ${doneScale} of its size, not in full`);

  const achieved = await page.evaluate((i) => {
    const li = document.querySelectorAll('#goals li')[i];
    const a = li && li.querySelector('.achieved');
    return a ? a.textContent : null;
  }, goalIndex);
  check(achieved && /^achieved [0-9.]+ lx/.test(achieved), `the desk goal shows no achieved value: ${achieved}`);
  const reported = await page.$$eval('#report .report-goal', (l) => l.map((e) => e.textContent));
  check(reported.some((t) => t.startsWith('DeskTop mean') && /→ [0-9.]+ lx/.test(t)), `the report lacks the desk goal: ${reported}`);

  let changed = 0, sum = 0;
  for (let i = 0; i < first.length; ++i) { const d = Math.abs(first[i] - last[i]); sum += d; if (d > 2) ++changed; }
  check(changed > 0.05 * first.length,
        `the canvas barely changed between iteration ${firstIteration} and ${lastIteration}: ${changed} of ${first.length} samples, mean |Δ| ${(sum / first.length).toFixed(2)}`);
  // False-colour lux with its legend.
  const displayMapped = await busy(() => canvasPixels(page));
  await page.select('#shading', 'lux');
  const legend = await page.$eval('#legend', (e) => (e.hidden ? '' : e.textContent));
  check(/illuminance, lx/.test(legend), `no false-colour legend: '${legend}'`);
  const falseColour = await busy(() => canvasPixels(page));
  check(falseColour.some((v, i) => Math.abs(v - displayMapped[i]) > 10), 'false colour looks like the display-mapped view');
  await busy(() => page.screenshot({path: join(artefactDir, 'false_colour.png')}));

  // The run's files, offered once it has ended, as radiopt_optimize writes them.
  check(await page.$eval('#downloads', (e) => !e.hidden), 'the downloads are not shown after the run');
  const files = await page.evaluate(async () => {
    const out = {};
    for (const a of document.querySelectorAll('#downloads a')) {
      const r = await fetch(a.getAttribute('href'));
      const b = new Uint8Array(await r.arrayBuffer());
      out[a.getAttribute('download')] = {status: r.status, head: String.fromCharCode(...b.slice(0, 4)), size: b.length};
    }
    return out;
  });
  for (const name of ['report.json', 'optimized.gltf', 'baked.glb', 'after.png', 'falsecolor_after.png', 'before.png', 'solution.json'])
    check(files[name] && files[name].status === 200 && files[name].size > 0, `download ${name}: ${JSON.stringify(files[name])}`);
  check(files['after.png'].head.slice(1) === 'PNG' && files['falsecolor_after.png'].head.slice(1) === 'PNG' &&
        files['before.png'].head.slice(1) === 'PNG', `the images are not PNG: ${JSON.stringify(files)}`);
  check(files['baked.glb'].head === 'glTF', `baked.glb is not binary glTF: ${files['baked.glb'].head}`);
  const downloaded = await page.evaluate(async () => (await fetch('/api/download/report.json')).json());
  check(downloaded.constraints.length > 0 && downloaded.constraints.every((c) => 'model' in c && 'achieved' in c && 'satisfied' in c),
        `report.json lacks model/achieved/satisfied: ${JSON.stringify(downloaded.constraints)}`);
  await busy(() => page.screenshot({path: join(artefactDir, 'report_and_downloads.png')}));

  // A second run from the last result: it starts where the first ended.
  check(await page.$eval('#start option[value="last"]', (e) => !e.disabled), '"the last result" cannot be chosen after a run');
  const previous = await page.evaluate(() => window.studio.state.report);
  const reportsBefore = await page.evaluate(() => window.studio.state.reports.length);
  await page.select('#start', 'last');
  await page.click('#run');
  await page.waitForFunction(() => /from the last result/.test(document.getElementById('status').textContent), {timeout: 60000, polling: 20});
  await page.waitForFunction(() => window.studio.state.history.length >= 2, {timeout: 60000, polling: 20});
  await page.click('#stop').catch(() => {});
  await page.waitForFunction((n) => window.studio.state.reports.length > n, {timeout: 60000}, reportsBefore);
  const resumed = await page.evaluate(() => window.studio.state.report);
  check(/started from the last result/.test(await page.$eval('#report', (e) => e.textContent)), 'the report does not say where the run started');
  check(resumed.variables.length === previous.variables.length, 'the resumed run has other variables');
  resumed.variables.forEach((v, i) => {
    const a = [].concat(v.initial), b = [].concat(previous.variables[i].final);
    a.forEach((x, k) => check(Math.abs(x - b[k]) <= 1e-6 * Math.abs(b[k]) + 1e-9,
                              `${v.target} ${v.kind} starts at ${x}, the last result was ${b[k]}`));
  });
  await page.select('#start', 'scene');

  // A slider for every objective term, and bounds and ticks for the free variables.
  const terms = await page.$$eval('#weights label', (l) => l.map((e) => e.dataset.term));
  check(JSON.stringify(terms) === JSON.stringify(['energy', 'brightness', 'non_uniform', 'peripheral', 'clear', 'pleasant', 'private']),
        `weight sliders: ${terms}`);
  await page.$eval('#weights label[data-term="brightness"] input', (e) => { e.value = '0'; e.dispatchEvent(new Event('change')); });
  await page.waitForFunction(() => (window.studio.state.goals.objective || {}).brightness === 1, {timeout: 10000});
  const spotFlux = await page.evaluate(() => {
    const label = [...document.querySelectorAll('#variables label')].find((l) => l.textContent.trim().startsWith('Spot1 flux'));
    if (!label) return null;
    const [tick, , max] = label.querySelectorAll('input');
    max.value = '4000';
    max.dispatchEvent(new Event('change'));
    return tick.checked;
  });
  check(spotFlux === true, `Spot1 flux is not listed as free: ${spotFlux}`);
  await page.waitForFunction(() => {
    const v = (window.studio.state.goals.variables || []).find((e) => e.light === 'Spot1');
    return v && v.flux && v.flux.max === 4000;
  }, {timeout: 10000});
  const untick = await page.evaluate(() => {
    const label = [...document.querySelectorAll('#variables label')].find((l) => l.textContent.trim().startsWith('Spot2 exponent'));
    if (!label) return false;
    const tick = label.querySelector('input');
    tick.checked = false;
    tick.dispatchEvent(new Event('change'));
    return true;
  });
  check(untick, 'Spot2 exponent has no tick');
  await page.waitForFunction(() => {
    const v = (window.studio.state.goals.variables || []).find((e) => e.light === 'Spot2');
    return v && v.exponent === undefined && v.flux;
  }, {timeout: 10000});

  check(foreign.length === 0, `the page fetched from elsewhere: ${foreign.join(', ')}`);
  check(consoleErrors.length === 0, `console errors: ${consoleErrors.join(' | ')}`);

  // Interactive rates: from an iteration's end (server clock) to its colours
  // on screen (browser clock, same machine), and seconds per BFGS iteration.
  const timing = await page.evaluate(() => {
    const h = window.studio.state.history;
    return {latencies_ms: window.studio.state.latencies_ms, latency_parts_ms: window.studio.state.latency_parts_ms,
            iteration_s: h.slice(1).map((e, i) => e.elapsed_s - h[i].elapsed_s)};
  });
  const median = (a) => quantile(a, 0.5);
  const undisturbed = timing.latencies_ms.filter((l, i) => {
    const from = timing.latency_parts_ms[i].wall_ms, to = from + l;
    return !harnessBusy.some(([a, b]) => a < to && b > from);
  });
  const summary = {
    iterations_shown: timing.latencies_ms.length,
    latency_ms_median: median(timing.latencies_ms), latency_ms_max: Math.max(...timing.latencies_ms),
    iterations_shown_undisturbed: undisturbed.length, latency_ms_median_undisturbed: median(undisturbed),
    iteration_s_median: median(timing.iteration_s), iteration_s_max: Math.max(...timing.iteration_s),
    first_iteration: firstIteration, last_iteration: lastIteration,
    canvas_samples_changed: changed, achieved,
  };
  writeFileSync(join(artefactDir, 'timing.json'), JSON.stringify({...summary, ...timing, harness_busy_ms: harnessBusy}, null, 2));
  console.log(`studio_browser: ${JSON.stringify(summary)}`);
  passed = true;
} catch (e) {
  console.error(`studio_browser: ${e.stack || e}\nserver log:\n${studio.log()}`);
} finally {
  await closeBrowser();
}

// Ctrl-C in the middle of a run stops the run and the server cleanly.
if (passed) {
  try {
    const started = await fetch(`${url}api/run`, {method: 'POST'});
    check(started.status === 202, `a second run did not start: ${started.status} ${await started.text()}`);
    const deadline = Date.now() + 60000;
    for (;;) {
      const lighting = await (await fetch(`${url}api/lighting`)).json();
      if (lighting.run === 2 && lighting.iteration >= 1) break;
      check(Date.now() < deadline, 'the second run showed no iteration within 60 s');
      await new Promise((r) => setTimeout(r, 100));
    }
  } catch (e) {
    console.error(`studio_browser: ${e.stack || e}`);
    passed = false;
  }
}
const end = await stopStudio(studio);
if (!end) {
  console.error('studio_browser: FAILED: radiopt_studio did not exit within 15 s of SIGINT');
  process.exit(1);
}
if (end.code !== 0) {
  console.error(`studio_browser: FAILED: radiopt_studio exited with ${end.code} (${end.signal}) after SIGINT:\n${studio.log()}`);
  process.exit(1);
}
console.log(passed ? 'studio_browser: 1 passed, 0 failed' : 'studio_browser: 0 passed, 1 failed');
process.exit(passed ? 0 : 1);
