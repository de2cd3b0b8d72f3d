// What the studio's browser test and its latency bench share: a
// radiopt_studio server on a free loopback port, and Debian's headless
// Chromium (SwiftShader WebGL) driven by puppeteer-core, which downloads
// nothing.
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export const CHROMIUM = '/usr/bin/chromium';

// Starts `binary` with `args` plus an ephemeral loopback port; resolves once
// its first stdout line gives the URL. `log()` is its stderr so far;
// `exited` resolves with {code, signal}.
export async function startStudio(binary, args = []) {
  const server = spawn(binary, ['--port=0', '--host=127.0.0.1', ...args], {stdio: ['ignore', 'pipe', 'pipe']});
  let log = '';
  server.stderr.on('data', (d) => { log += d; });
  const exited = new Promise((resolve) => server.on('exit', (code, signal) => resolve({code, signal})));
  const url = await new Promise((resolve, reject) => {
    let out = '';
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/serving (http:\/\/\S+)/);
      if (m) resolve(m[1]);
    });
    exited.then(({code}) => reject(new Error(`radiopt_studio exited (${code}) before serving:\n${log}`)));
    setTimeout(() => reject(new Error(`radiopt_studio did not print its URL in 60 s:\n${log}`)), 60000);
  });
  return {server, url, exited, log: () => log};
}

// Resolves with puppeteer's module, or null (with `why`) where it or
// Chromium is missing.
export async function findBrowserDriver() {
  let puppeteer;
  try {
    puppeteer = (await import('puppeteer-core')).default;
  } catch (e) {
    return {puppeteer: null, why: `puppeteer-core is not installed (run npm ci in web/): ${e.message}`};
  }
  if (!existsSync(CHROMIUM)) return {puppeteer: null, why: `${CHROMIUM} is missing (Debian package chromium)`};
  return {puppeteer, why: ''};
}

// Headless Chromium with its own profile folder (removed by `close`), a
// 1280 × 800 window. Throws where Chromium cannot start.
export async function launchChromium(puppeteer) {
  const userDataDir = mkdtempSync(join(tmpdir(), 'studio-chromium-'));
  try {
    const browser = await puppeteer.launch({
      executablePath: CHROMIUM,
      userDataDir,
      headless: true,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
             '--disable-background-networking', '--disable-component-update', '--disable-sync',
             '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--window-size=1280,800'],
      defaultViewport: {width: 1280, height: 800},
    });
    const close = async () => {
      await browser.close().catch(() => {});
      rmSync(userDataDir, {recursive: true, force: true});
    };
    return {browser, close};
  } catch (e) {
    rmSync(userDataDir, {recursive: true, force: true});
    throw e;
  }
}

// Stops the server as Ctrl-C would; resolves with its exit, or null if it
// did not exit within `ms` (then it is killed).
export async function stopStudio(studio, ms = 15000) {
  studio.server.kill('SIGINT');
  const end = await Promise.race([studio.exited, new Promise((r) => setTimeout(() => r(null), ms))]);
  if (!end) studio.server.kill('SIGKILL');
  return end;
}

export function quantile(values, q) {
  const s = [...values].sort((x, y) => x - y);
  return s.length ? s[Math.min(s.length - 1, Math.floor(q * s.length))] : NaN;
}
