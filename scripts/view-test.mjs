#!/usr/bin/env node
// Drives a triseme viewer page in headless Chromium over the DevTools protocol, as a person
// would: waits for it to be ready, clicks the Play/Pause button twice (reading the clock after
// each click and again 400 ms later), pauses it, drags across the face, and prints one JSON
// object with what it saw, e.g. for a page with audio (which waits for a click to play):
//   {"ready":true,"error":null,"duration":3,"hasAudio":true,
//    "initial":{"playing":false,"time":0},
//    "clicks":[{"playing":true,"time":0.09,"later":0.49},{"playing":false,"time":0.6,"later":0.6}],
//    "dragChangedScreenshot":true,"afterDragTime":0.6}
// Exits with 1 when the page reports an error or is not ready within the deadline, and with 2 on
// a usage or browser error. The Rust test `headless::clicks_and_drags_drive_the_page` checks
// the report.
//
// Usage: node --experimental-websocket scripts/view-test.mjs PAGE.html [--chromium PATH]
// (Node 22 and later have WebSocket without the flag.) Chromium is $TRISEME_CHROMIUM, else
// `chromium` on PATH. No network: the page is a file:// URL and Chromium runs with the
// background-networking switches off. Uses Node's standard library only.

import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const DEADLINE_MS = 60_000;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function usage(message) {
  console.error(message);
  console.error('usage: node --experimental-websocket scripts/view-test.mjs PAGE.html [--chromium PATH]');
  process.exit(2);
}

const args = process.argv.slice(2);
let page = null;
let chromium = process.env.TRISEME_CHROMIUM || 'chromium';
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--chromium') chromium = args[++i];
  else if (page === null) page = args[i];
  else usage(`unexpected argument ${args[i]}`);
}
if (!page) usage('no page given');
if (!existsSync(page)) usage(`${page}: no such file`);
if (typeof WebSocket === 'undefined') usage('this Node has no WebSocket: run it with --experimental-websocket');

const profile = mkdtempSync(join(tmpdir(), 'triseme-view-test-'));
const browser = spawn(
  chromium,
  [
    '--headless',
    '--no-sandbox',
    '--disable-gpu',
    '--disable-quic',
    '--no-first-run',
    '--disable-background-networking',
    '--disable-component-update',
    '--disable-sync',
    '--use-gl=angle',
    '--use-angle=swiftshader',
    '--enable-unsafe-swiftshader',
    '--hide-scrollbars',
    '--mute-audio',
    '--window-size=640,480',
    '--remote-debugging-port=0',
    `--user-data-dir=${profile}`,
    'about:blank',
  ],
  { stdio: ['ignore', 'ignore', 'pipe'] },
);
let browserLog = '';
browser.stderr.on('data', (d) => (browserLog += d));
browser.on('error', (e) => {
  console.error(`cannot start ${chromium}: ${e.message}`);
  process.exit(2);
});

function cleanup() {
  browser.kill('SIGKILL');
  try {
    rmSync(profile, { recursive: true, force: true });
  } catch {
    // The profile folder is in the temporary directory; a leftover is harmless.
  }
}

async function devtoolsUrl() {
  const file = join(profile, 'DevToolsActivePort');
  const start = Date.now();
  while (Date.now() - start < DEADLINE_MS) {
    if (existsSync(file)) {
      const [port, path] = readFileSync(file, 'utf8').split('\n');
      if (port && path) return `ws://127.0.0.1:${port}${path}`;
    }
    await sleep(50);
  }
  throw new Error(`chromium did not open its DevTools port:\n${browserLog}`);
}

class Cdp {
  constructor(ws) {
    this.ws = ws;
    this.next = 1;
    this.pending = new Map();
    ws.addEventListener('message', (event) => {
      const msg = JSON.parse(event.data);
      const waiter = msg.id && this.pending.get(msg.id);
      if (!waiter) return;
      this.pending.delete(msg.id);
      if (msg.error) waiter.reject(new Error(`${waiter.method}: ${msg.error.message}`));
      else waiter.resolve(msg.result);
    });
  }
  send(method, params = {}, sessionId = undefined) {
    const id = this.next++;
    this.ws.send(JSON.stringify({ id, method, params, sessionId }));
    return new Promise((resolve, reject) => this.pending.set(id, { resolve, reject, method }));
  }
}

async function main() {
  const ws = new WebSocket(await devtoolsUrl());
  await new Promise((resolve, reject) => {
    ws.addEventListener('open', resolve, { once: true });
    ws.addEventListener('error', () => reject(new Error('cannot connect to chromium')), { once: true });
  });
  const cdp = new Cdp(ws);
  const url = pathToFileURL(resolve(page)).href;
  const { targetId } = await cdp.send('Target.createTarget', { url: 'about:blank' });
  const { sessionId } = await cdp.send('Target.attachToTarget', { targetId, flatten: true });
  const send = (method, params) => cdp.send(method, params, sessionId);
  const evaluate = async (expression) => {
    const { result, exceptionDetails } = await send('Runtime.evaluate', { expression, returnByValue: true });
    if (exceptionDetails) throw new Error(`${expression}: ${exceptionDetails.text}`);
    return result.value;
  };
  await send('Page.enable');
  await send('Page.navigate', { url });

  const start = Date.now();
  let state;
  for (;;) {
    state = await evaluate('({ ready: window.trisemeReady === true, error: window.trisemeError || null })').catch(
      () => ({ ready: false, error: null }),
    );
    if (state.ready || state.error || Date.now() - start > DEADLINE_MS) break;
    await sleep(50);
  }
  const report = { ready: state.ready, error: state.error };
  if (!state.ready || state.error) return report;
  report.duration = await evaluate('window.triseme.duration');
  report.hasAudio = await evaluate('window.triseme.hasAudio');

  const centre = async (id) =>
    evaluate(`(() => { const r = document.getElementById('${id}').getBoundingClientRect();
      return { x: r.x + r.width / 2, y: r.y + r.height / 2 }; })()`);
  const mouse = (type, at, extra = {}) =>
    send('Input.dispatchMouseEvent', { type, x: at.x, y: at.y, button: 'left', clickCount: 1, ...extra });
  const click = async (id) => {
    const at = await centre(id);
    await mouse('mousePressed', at);
    await mouse('mouseReleased', at);
  };
  const clock = () => evaluate('({ playing: window.triseme.playing, time: window.trisemeTime })');

  // Two clicks on the Play/Pause button, each followed by two readings of the clock 400 ms
  // apart: a playing clock moves, a paused one holds.
  report.initial = await clock();
  report.clicks = [];
  for (let i = 0; i < 2; i++) {
    await click('play');
    await sleep(100);
    const first = await clock();
    await sleep(400);
    report.clicks.push({ ...first, later: (await clock()).time });
  }
  if (report.clicks[1].playing) await click('play');

  // Turn the face by dragging across the view: the picture changes while the clock holds.
  const shot = async () => Buffer.from((await send('Page.captureScreenshot', { format: 'png' })).data, 'base64');
  const before = await shot();
  const view = await centre('view');
  await mouse('mousePressed', view);
  await mouse('mouseMoved', { x: view.x + 120, y: view.y + 10 }, { buttons: 1 });
  await mouse('mouseReleased', { x: view.x + 120, y: view.y + 10 });
  await sleep(200);
  const after = await shot();
  report.dragChangedScreenshot = !before.equals(after);
  report.afterDragTime = (await clock()).time;
  return report;
}

let code = 0;
try {
  const report = await main();
  console.log(JSON.stringify(report));
  if (!report.ready || report.error) code = 1;
} catch (e) {
  console.error(e.message);
  code = 2;
} finally {
  cleanup();
}
process.exit(code);
