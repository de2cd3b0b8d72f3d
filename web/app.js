// radiopt studio: the page. Talks to radiopt_studio's JSON API (README
// "radiopt studio"): loads the leaf mesh and its lighting, lets the designer
// pick surfaces and edit goals.json, runs the optimiser and shows every
// BFGS iteration (colours, plot, values) from the server's events.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);
const TERMS = ['energy', 'brightness', 'non_uniform', 'peripheral', 'clear', 'pleasant', 'private'];

const state = {
  scene: null,       // GET /api/scene
  geometry: null,    // GET /api/geometry
  lighting: null,    // GET /api/lighting.bin on loading, then `lighting` events
  goals: {},         // the goals.json document being edited
  selected: -1,      // surface index
  shading: 'display',
  history: [],       // iteration events of the current run
  latencies_ms: [],  // iteration end (server) -> colours on screen (browser)
  latency_parts_ms: [],
  lastShownIteration: -1,
  running: false,
  report: null,
  reports: [],       // every report this page has seen, oldest first
};

async function api(method, path, body) {
  const response = await fetch(path, {method, body, headers: body ? {'Content-Type': 'application/json'} : {}});
  const text = await response.text();
  const json = text ? JSON.parse(text) : null;
  if (!response.ok) throw new Error(json && json.error ? json.error : `${method} ${path}: ${response.status}`);
  return json;
}

// The lighting of a design, packed (StudioSession::LightingBinary):
// int32 run, iteration, leaves, 0; float32 lux per leaf; 3 sRGB bytes per leaf.
function unpackLighting(buffer, source) {
  const view = new DataView(buffer);
  const leaves = view.getInt32(8, true);
  if (buffer.byteLength !== 16 + 7 * leaves) throw new Error(`${source}: ${buffer.byteLength} bytes for ${leaves} leaves`);
  return {run: view.getInt32(0, true), iteration: view.getInt32(4, true), leaves,
          illuminance_lux: new Float32Array(buffer, 16, leaves), display_srgb: new Uint8Array(buffer, 16 + 4 * leaves, 3 * leaves)};
}

// On loading; during a run the lighting comes in the event stream.
async function fetchLighting() {
  const response = await fetch('/api/lighting.bin');
  if (!response.ok) throw new Error(`GET /api/lighting.bin: ${response.status}`);
  return unpackLighting(await response.arrayBuffer(), 'GET /api/lighting.bin');
}

function base64Bytes(text) {
  const s = atob(text), bytes = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) bytes[i] = s.charCodeAt(i);
  return bytes.buffer;
}

function showError(message) { $('error').textContent = message || ''; }

// --- 3-D view -------------------------------------------------------------
const canvas = $('scene-canvas');
const renderer = new THREE.WebGLRenderer({canvas, antialias: false, preserveDrawingBuffer: true});
renderer.outputColorSpace = THREE.SRGBColorSpace;
const world = new THREE.Scene();
world.background = new THREE.Color(0x000000);
const camera = new THREE.PerspectiveCamera(50, 1, 0.05, 200);
const controls = new OrbitControls(camera, canvas);
let mesh = null;

// While a run goes on the view is drawn at half resolution unless the
// designer asks otherwise: with software WebGL (SwiftShader, as on machines
// without a GPU) drawing and compositing the frames are most of the time
// from an iteration's end to its colours on screen, and they scale with the
// pixels (README "Interactive rates").
const RUN_PIXEL_SCALE = 0.5;
const viewPixelRatio = () => window.devicePixelRatio * (state.running && !$('sharp-runs').checked ? RUN_PIXEL_SCALE : 1);

function resize() {
  const w = canvas.clientWidth, h = canvas.clientHeight;
  renderer.setPixelRatio(viewPixelRatio());
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  render();
}

function render() { renderer.render(world, camera); }

function buildMesh() {
  const g = state.geometry;
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(g.positions_m, 3));
  geometry.setAttribute('color', new THREE.Float32BufferAttribute(new Float32Array(g.leaves * 9), 3));
  geometry.computeBoundingSphere();
  if (mesh) { world.remove(mesh); mesh.geometry.dispose(); }
  mesh = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({vertexColors: true, side: THREE.DoubleSide}));
  world.add(mesh);
}

function placeCamera() {
  const cam = state.scene.cameras[0];
  const sphere = mesh.geometry.boundingSphere;
  if (cam) {
    const p = new THREE.Vector3(...cam.position_m), f = new THREE.Vector3(...cam.forward);
    camera.position.copy(p);
    camera.up.set(...cam.up);
    camera.fov = THREE.MathUtils.radToDeg(cam.yfov_rad);
    controls.target.copy(p.clone().add(f.multiplyScalar(sphere.radius * 0.5)));
  } else {
    camera.position.copy(sphere.center).add(new THREE.Vector3(0, 0, 2.5 * sphere.radius));
    controls.target.copy(sphere.center);
  }
  camera.updateProjectionMatrix();
  controls.update();
}

const srgbToLinear = (c) => (c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4));
const SRGB_TABLE = Array.from({length: 256}, (_, i) => srgbToLinear(i / 255));

// A perceptual ramp (dark blue -> cyan -> green -> yellow -> red), linear RGB.
const RAMP = [[0.0, 0.0, 0.35], [0.0, 0.6, 0.9], [0.1, 0.8, 0.2], [1.0, 0.9, 0.0], [0.9, 0.1, 0.0]];
function rampColour(t) {
  const x = Math.min(Math.max(t, 0), 1) * (RAMP.length - 1), i = Math.min(Math.floor(x), RAMP.length - 2);
  const f = x - i;
  return RAMP[i].map((a, k) => a + f * (RAMP[i + 1][k] - a));
}

function luxRange() {
  const lux = state.lighting.illuminance_lux.filter((v) => v > 0);
  const sorted = Float32Array.from(lux).sort();
  const lo = sorted.length ? sorted[Math.floor(sorted.length * 0.02)] : 1;
  const hi = sorted.length ? sorted[Math.floor(sorted.length * 0.98)] : 10;
  return [Math.max(lo, 0.1), Math.max(hi, lo * 1.01, 0.2)];
}

function applyColours() {
  if (!mesh || !state.lighting || state.lighting.leaves !== state.geometry.leaves) return;
  const colours = mesh.geometry.getAttribute('color').array;
  const L = state.lighting;
  let range = null;
  if (state.shading === 'lux') range = luxRange();
  for (let i = 0; i < L.leaves; ++i) {
    let rgb;
    if (range) {
      const t = Math.log(Math.max(L.illuminance_lux[i], 1e-6) / range[0]) / Math.log(range[1] / range[0]);
      rgb = rampColour(t);
    } else {
      rgb = [SRGB_TABLE[L.display_srgb[3 * i]], SRGB_TABLE[L.display_srgb[3 * i + 1]], SRGB_TABLE[L.display_srgb[3 * i + 2]]];
    }
    if (state.geometry.leaf_surface[i] === state.selected) rgb = rgb.map((c, k) => 0.6 * c + 0.4 * [0.2, 0.5, 1.0][k]);
    for (let k = 0; k < 3; ++k) colours.set(rgb, 9 * i + 3 * k);
  }
  mesh.geometry.getAttribute('color').needsUpdate = true;
  updateLegend(range);
  render();
}

function updateLegend(range) {
  const legend = $('legend');
  legend.hidden = !range;
  if (!range) return;
  const stops = RAMP.map((c, i) => `rgb(${c.map((v) => Math.round(255 * Math.pow(v, 1 / 2.2))).join(',')}) ${(100 * i) / (RAMP.length - 1)}%`);
  const ticks = [0, 0.25, 0.5, 0.75, 1].map((t) => range[0] * Math.pow(range[1] / range[0], t));
  legend.innerHTML = `<div class="ramp" style="background: linear-gradient(to right, ${stops.join(',')})"></div>` +
    `<div class="ticks">${ticks.map((v) => `<span>${v < 10 ? v.toFixed(1) : Math.round(v)}</span>`).join('')}</div><div>illuminance, lx (log)</div>`;
}

// --- picking --------------------------------------------------------------
const raycaster = new THREE.Raycaster();

function surfaceAt(clientX, clientY) {
  const rect = canvas.getBoundingClientRect();
  const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  const hit = raycaster.intersectObject(mesh, false)[0];
  return hit ? state.geometry.leaf_surface[hit.faceIndex] : -1;
}

// Client coordinates where `name` can be clicked: its area-weighted centre
// projected with the page's camera, else the nearest of its leaf centres
// that is not hidden behind something.
function clickPointOf(name) {
  const s = state.scene.surfaces.findIndex((x) => x.name === name);
  if (s < 0) return null;
  const g = state.geometry, centres = [], centre = new THREE.Vector3();
  let area = 0;
  for (let i = 0; i < g.leaves; ++i) {
    if (g.leaf_surface[i] !== s) continue;
    const p = g.positions_m.slice(9 * i, 9 * i + 9);
    const a = new THREE.Vector3(p[0], p[1], p[2]), b = new THREE.Vector3(p[3], p[4], p[5]), c = new THREE.Vector3(p[6], p[7], p[8]);
    const w = b.clone().sub(a).cross(c.clone().sub(a)).length() / 2;
    const m = a.add(b).add(c).divideScalar(3);
    centres.push(m);
    centre.addScaledVector(m, w);
    area += w;
  }
  centre.divideScalar(area);
  centres.sort((u, v) => u.distanceTo(centre) - v.distanceTo(centre));
  const rect = canvas.getBoundingClientRect();
  for (const p of [centre, ...centres]) {
    const q = p.clone().project(camera);
    if (Math.abs(q.x) > 0.98 || Math.abs(q.y) > 0.98 || q.z > 1) continue;
    const x = rect.left + ((q.x + 1) / 2) * rect.width, y = rect.top + ((1 - q.y) / 2) * rect.height;
    if (surfaceAt(x, y) === s) return {x, y};
  }
  return null;
}

let pointerDown = null;
canvas.addEventListener('pointerdown', (e) => { pointerDown = [e.clientX, e.clientY]; });
canvas.addEventListener('pointerup', (e) => {
  if (!pointerDown || Math.hypot(e.clientX - pointerDown[0], e.clientY - pointerDown[1]) > 4) return;  // an orbit drag
  select(surfaceAt(e.clientX, e.clientY));
});

function select(surface) {
  state.selected = surface;
  $('add-goal').disabled = surface < 0;
  showSelection();
  applyColours();
}

function fmt(v, digits = 3) {
  if (v === null || v === undefined || !isFinite(v)) return 'n/a';
  return Math.abs(v) >= 1000 ? Math.round(v).toString() : Number(v.toPrecision(digits)).toString();
}

// Names come from the scene file and goals.json: text, never markup.
const esc = (text) => String(text).replace(/[&<>"']/g, (c) => ({'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;'}[c]));

function showSelection() {
  const box = $('selection');
  if (state.selected < 0) { box.textContent = 'Click a surface.'; return; }
  const s = state.scene.surfaces[state.selected];
  box.innerHTML = `<b id="selected-name">${esc(s.name)}</b><br>area ${fmt(s.area_m2)} m²<br>` +
    `illuminance mean ${fmt(s.illuminance_lux.mean)} lx, min ${fmt(s.illuminance_lux.min)}, max ${fmt(s.illuminance_lux.max)}<br>` +
    `luminance mean ${fmt(s.luminance_cd_per_m2.mean)} cd/m², min ${fmt(s.luminance_cd_per_m2.min)}, max ${fmt(s.luminance_cd_per_m2.max)}`;
}

// --- goals ----------------------------------------------------------------
async function putGoals(next) {
  try {
    await api('PUT', '/api/goals', JSON.stringify(next, null, 2));
    state.goals = next;
    showError('');
  } catch (e) {
    showError(e.message);  // The reader's message; the document stays as it was.
  }
  showGoals();
  showWeights();
  showVariables();
}

const clone = (x) => JSON.parse(JSON.stringify(x));

$('goal-type').addEventListener('change', () => { $('goal-value2').hidden = $('goal-type').value !== 'range'; });
$('goal-form').addEventListener('submit', (e) => {
  e.preventDefault();
  if (state.selected < 0) return;
  const name = state.scene.surfaces[state.selected].name, type = $('goal-type').value;
  const v = Number($('goal-value').value), v2 = Number($('goal-value2').value);
  const goal = {surfaces: [name], quantity: 'illuminance', aggregate: $('goal-aggregate').value, weight: Number($('goal-weight').value)};
  if (type === 'range') { goal.min = v; goal.max = v2; } else goal[type] = v;
  const next = clone(state.goals);
  next.constraints = [...(next.constraints || []), goal];
  putGoals(next);
});

function goalText(c) {
  const target = c.equal !== undefined ? `= ${c.equal}` : c.min !== undefined && c.max !== undefined ? `in [${c.min}, ${c.max}]`
    : c.min !== undefined ? `≥ ${c.min}` : `≤ ${c.max}`;
  // A goal on a calculation grid (goals.json "grid"): mean, maintained mean (lx) or uniformity U0.
  if (c.grid !== undefined) {
    const quantity = c.quantity || 'mean';
    return `grid ${c.grid} ${quantity.replace('_', ' ')} ${target}${quantity === 'uniformity' ? '' : ' lx'}`;
  }
  const unit = (c.quantity || 'illuminance') === 'illuminance' ? 'lx' : 'lm/m²';
  return `${(c.surfaces || []).join(' + ')} ${c.aggregate || 'mean'} ${target} ${unit}`;
}

function showGoals() {
  const list = $('goals');
  list.innerHTML = '';
  const last = state.history[state.history.length - 1];
  (state.goals.constraints || []).forEach((c, i) => {
    const li = document.createElement('li');
    li.className = 'goal';
    li.innerHTML = `<span>${esc(goalText(c))}</span> weight <input type="number" step="any" value="${c.weight ?? 1}">`;
    // Each progress row names its goal's place in goals.json (surface and grid goals).
    const progress = last && last.goals.find((g) => g.constraint === i);
    if (progress && progress.achieved !== null) {
      const span = document.createElement('span');
      span.className = 'achieved' + (progress.satisfied ? ' met' : '');
      const unit = c.quantity === 'uniformity' ? '' : c.quantity === 'radiosity' ? ' lm/m²' : ' lx';
      span.textContent = `achieved ${fmt(progress.achieved, 4)}${unit} ${progress.satisfied ? '✓' : '✗'}`;
      li.append(span);
    }
    const del = document.createElement('button');
    del.textContent = '✕';
    del.title = 'delete goal';
    del.onclick = () => { const next = clone(state.goals); next.constraints.splice(i, 1); putGoals(next); };
    li.querySelector('input').onchange = (e) => { const next = clone(state.goals); next.constraints[i].weight = Number(e.target.value); putGoals(next); };
    li.append(' ', del);
    list.append(li);
  });
}

// Objective weights on a log slider: |w| = 10^s for s in [-6, 2]; leftmost
// = off. A negative weight (goals.json allows one: maximise the term) keeps
// its sign.
function showWeights() {
  const box = $('weights');
  box.innerHTML = '';
  for (const term of TERMS) {
    const w = (state.goals.objective || {})[term] || 0;
    const label = document.createElement('label');
    label.dataset.term = term;
    const s = w !== 0 ? Math.log10(Math.abs(w)) : -6.5;
    label.innerHTML = `<input type="range" min="-6.5" max="2" step="0.25" value="${s}"> ${term} <span>${w !== 0 ? w.toExponential(1) : 'off'}</span>`;
    label.querySelector('input').onchange = (e) => {
      const v = Number(e.target.value), next = clone(state.goals);
      next.objective = {...(next.objective || {})};
      if (v < -6) delete next.objective[term]; else next.objective[term] = (w < 0 ? -1 : 1) * Number(Math.pow(10, v).toPrecision(3));
      putGoals(next);
    };
    box.append(label);
  }
}

// Which parameters are free, and their bounds: lights' flux (and spots'
// aim and beam), and the emission / reflectance of surfaces already free
// or selected.
function showVariables() {
  const box = $('variables');
  box.innerHTML = '';
  const vars = state.goals.variables || [];
  const entryOf = (key, name) => vars.find((v) => v[key] === name);
  const row = (key, name, parameter, defaults) => {
    const entry = entryOf(key, name), spec = entry && entry[parameter];
    const label = document.createElement('label');
    const bounds = spec && typeof spec === 'object' ? spec : defaults;
    label.innerHTML = `<input type="checkbox" ${spec ? 'checked' : ''}> ${esc(name)} ${parameter}` +
      (defaults ? ` <input type="number" step="any" value="${bounds.min ?? 0}"> – <input type="number" step="any" value="${bounds.max}">` : '');
    const inputs = label.querySelectorAll('input');
    const update = () => {
      const next = clone(state.goals);
      next.variables = next.variables || [];
      let e = next.variables.find((v) => v[key] === name);
      if (!e) { e = {[key]: name}; next.variables.push(e); }
      if (inputs[0].checked) e[parameter] = defaults ? {min: Number(inputs[1].value), max: Number(inputs[2].value)} : true;
      else delete e[parameter];
      if (Object.keys(e).length === 1) next.variables = next.variables.filter((v) => v !== e);
      putGoals(next);
    };
    inputs.forEach((i) => { i.onchange = update; });
    box.append(label);
  };
  for (const l of state.scene.lights) {
    row('light', l.name, 'flux', {min: 0, max: Math.max(1000, 2 * l.flux_lm)});
    if (l.type === 'spot') { row('light', l.name, 'direction', null); row('light', l.name, 'exponent', {min: 1, max: 200}); }
  }
  const names = new Set(vars.filter((v) => v.surface).map((v) => v.surface));
  if (state.selected >= 0) names.add(state.scene.surfaces[state.selected].name);
  for (const name of names) {
    row('surface', name, 'emission', {min: 0, max: 20000});
    row('surface', name, 'reflectance', {min: 0.05, max: 0.9});
  }
}

// --- run, events, plot ----------------------------------------------------
$('run').onclick = async () => {
  try {
    await api('POST', '/api/run', JSON.stringify({start: $('start').value}));
    showError('');
  } catch (e) { showError(e.message); }
};
$('stop').onclick = () => api('POST', '/api/stop').catch((e) => showError(e.message));

function setRunning(running) {
  const changed = running !== state.running;
  state.running = running;
  if (changed) resize();
  $('run').disabled = running;
  $('stop').disabled = !running;
}

// After a finished run: its files, and "start from the last result".
function setHasResult(hasResult) {
  $('downloads').hidden = !hasResult;
  $('start').querySelector('option[value="last"]').disabled = !hasResult;
}
const START_TEXT = {scene: "the scene's design", last: 'the last result'};

const PLOT_COLOURS = ['#fff', '#f66', '#6cf', '#6d6', '#fc6', '#c9f', '#f9c', '#9fc', '#ccc'];

function drawPlot() {
  const plot = $('plot'), ctx = plot.getContext('2d'), h = state.history;
  ctx.clearRect(0, 0, plot.width, plot.height);
  if (!h.length) { $('plot-legend').innerHTML = ''; return; }
  const names = ['objective', ...Object.keys(h[0].terms)];
  const value = (e, n) => (n === 'objective' ? e.objective : e.terms[n]);
  let lo = Infinity, hi = -Infinity;
  for (const e of h) for (const n of names) { const v = value(e, n); if (isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
  if (hi - lo < 1e-12) { hi += 1; lo -= 1; }
  const pad = 6, last = Math.max(h[h.length - 1].iteration, 1);
  const X = (i) => pad + ((plot.width - 2 * pad) * i) / last, Y = (v) => plot.height - pad - ((plot.height - 2 * pad) * (v - lo)) / (hi - lo);
  names.forEach((n, k) => {
    ctx.strokeStyle = PLOT_COLOURS[k % PLOT_COLOURS.length];
    ctx.lineWidth = n === 'objective' ? 2 : 1;
    ctx.beginPath();
    h.forEach((e, j) => { const v = value(e, n); if (j === 0) ctx.moveTo(X(e.iteration), Y(v)); else ctx.lineTo(X(e.iteration), Y(v)); });
    ctx.stroke();
  });
  $('plot-legend').innerHTML = names.map((n, k) => `<span style="color:${PLOT_COLOURS[k % PLOT_COLOURS.length]}">${esc(n)} ${fmt(value(h[h.length - 1], n))}</span>`).join('');
  $('plot').dataset.iterations = String(h.length);
}

function showValues(e) {
  $('values').innerHTML = e.variables.map((v) => `<tr><td>${esc(v.target)}</td><td>${esc(v.kind)}</td><td>${v.value.map((x) => fmt(x)).join(', ')}</td></tr>`).join('');
}

// Each goal: start → end in the optimiser's model, and the value on the
// fresh solve of the final design (what radiopt_solve would say), which
// decides "met".
function showReport(report, start, warnings = []) {
  state.report = report;
  state.reports.push(report);
  const met = (ok) => (ok ? '<span class="met">met</span>' : '<span>not met</span>');
  const rows = report.constraints.map((c) => {
    const unit = c.quantity === 'illuminance' ? 'lx' : 'lm/m²';
    return `<li class="report-goal">${esc((c.surfaces || []).join(' + '))} ${esc(c.aggregate)}: ${fmt(c.initial, 4)} → <b>${fmt(c.achieved, 4)}</b> ${unit} (model ${fmt(c.model, 4)}) ${met(c.satisfied)}</li>`;
  });
  for (const g of report.grid_goals || []) {
    const unit = g.quantity === 'uniformity' ? '' : ' lx';
    rows.push(`<li class="report-goal">grid ${esc(g.grid)} ${esc(g.quantity.replace('_', ' '))}: ${fmt(g.initial, 4)} → <b>${fmt(g.achieved, 4)}</b>${unit} (model ${fmt(g.model, 4)}) ${met(g.satisfied)}</li>`);
  }
  $('report').innerHTML = `started from ${START_TEXT[start] || start}; ${report.iterations} iterations, objective ${fmt(report.objective.initial)} → ${fmt(report.objective.final)}<br>${esc(report.termination)}<ul>${rows.join('')}</ul>` +
    warnings.map((w) => `<div class="warning">warning: ${esc(w)}</div>`).join('');
}

// Shows the newest `lighting` event (the server sends it with each
// iteration, already packed: no request per iteration); one at a time, so a
// slow client skips lightings instead of queueing them.
let lightingBusy = false, pendingLighting = null;
async function showLighting(packet) {
  pendingLighting = packet;
  if (lightingBusy) return;
  lightingBusy = true;
  try {
    while (pendingLighting) {
      const p = pendingLighting;
      pendingLighting = null;
      const t0 = performance.now();
      state.lighting = unpackLighting(base64Bytes(p.packed), 'lighting event');
      if (state.lighting.leaves !== state.geometry.leaves) {  // A new round's hierarchy.
        state.geometry = await api('GET', '/api/geometry');
        buildMesh();
      }
      const t1 = performance.now();
      applyColours();
      const t2 = performance.now();
      // Shown: the frame drawn with the new colours has been produced once
      // the second animation frame after them begins.
      await new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
      if (!p.final) {
        // From the iteration's end on the server (before its lighting is
        // computed) to here; where the time goes: the server's work, the
        // event's delivery, unpacking, recolour + draw, the next frames.
        state.latencies_ms.push(Date.now() - p.wall_ms);
        state.latency_parts_ms.push({wall_ms: p.wall_ms, server_ms: p.sent_ms - p.wall_ms, event_ms: p.received_ms - p.sent_ms,
                                     unpack_ms: t1 - t0, colour_and_draw_ms: t2 - t1, frames_ms: performance.now() - t2});
      }
      state.lastShownIteration = state.lighting.iteration;
    }
  } finally {
    lightingBusy = false;
  }
  // The selection's figures follow the lighting, at most once a second
  // while a run goes on (done refreshes them at the end).
  if (state.selected >= 0 && performance.now() - sceneAskedAt > 1000) refreshScene().catch((e) => showError(e.message));
}

let sceneAskedAt = -Infinity, sceneAsked = 0;
async function refreshScene() {
  sceneAskedAt = performance.now();
  const asked = ++sceneAsked;
  const scene = await api('GET', '/api/scene');
  if (asked !== sceneAsked) return;  // A later answer is on its way.
  state.scene = scene;
  showSelection();
}

function listen() {
  const source = new EventSource('/api/events');
  source.addEventListener('status', (m) => {
    const d = JSON.parse(m.data);
    if (d.phase === 'building') { state.history = []; drawPlot(); setRunning(true); }
    const from = `from ${START_TEXT[d.start] || d.start}`;
    $('status').textContent = d.phase === 'building' ? `building the design problem ${from}…`
      : d.phase === 'checking' ? 'solving the final design afresh…'
      : `optimising ${from}${d.round > 1 ? `, round ${d.round} (a goal met in the model but not on the fresh solve, on a hierarchy refined for the design)` : ''} (${d.leaves} leaves, ${d.design_entries} design entries)`;
  });
  source.addEventListener('iteration', (m) => {
    const e = JSON.parse(m.data);
    e.received_ms = Date.now();
    setRunning(true);
    state.history.push(e);
    $('iteration').textContent = `iteration ${e.iteration}, ${e.elapsed_s.toFixed(2)} s, worst violation ${fmt(e.worst_violation)}`;
    drawPlot();
    showGoals();
    showValues(e);
  });
  source.addEventListener('lighting', (m) => {
    const p = JSON.parse(m.data);
    p.received_ms = Date.now();
    showLighting(p).catch((e) => showError(e.message));
  });
  source.addEventListener('done', (m) => {
    const d = JSON.parse(m.data);
    setRunning(false);
    if (d.error) { showError(d.error); $('status').textContent = 'failed'; return; }
    $('status').textContent = `done: ${d.outcome}, ${d.iterations} iterations from ${START_TEXT[d.start] || d.start}`;
    showReport(d.report, d.start, d.warnings || []);
    setHasResult(true);
    refreshScene().catch((e) => showError(e.message));  // The final lighting came just before.
  });
}

$('shading').onchange = (e) => { state.shading = e.target.value; applyColours(); };
$('sharp-runs').onchange = () => resize();

async function start() {
  [state.scene, state.geometry, state.lighting, state.goals] = await Promise.all(
    [api('GET', '/api/scene'), api('GET', '/api/geometry'), fetchLighting(), api('GET', '/api/goals')]);
  buildMesh();
  placeCamera();
  controls.addEventListener('change', render);
  new ResizeObserver(resize).observe(canvas);
  resize();
  applyColours();
  showGoals();
  showWeights();
  showVariables();
  setRunning(state.scene.running);
  setHasResult(state.scene.has_result);
  listen();
  $('status').textContent = `${state.geometry.leaves} leaves`;
  document.body.dataset.ready = 'true';
}

// For tests and for the curious (the browser test drives the page with it).
window.studio = {state, camera, clickPointOf, surfaceAt, showSelection};
start().catch((e) => { showError(String(e.message || e)); $('status').textContent = 'failed to load'; });
