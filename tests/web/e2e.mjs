// End-to-end test of the demo page in Debian's headless Chromium (playwright-core, no browser
// download), served by a plain static server that knows nothing of the project (`python3 -m
// http.server`, the README's command): the page loads without console errors or network access,
// animates, a 36 mm step-down fells the PD walker and the shipped policy recovers; 500 trials
// train in the package's Web Worker while no animation frame takes longer than 50 ms, P rises,
// and the policy learned there recovers the 36 mm step-down; the page fits a phone and works
// from the keyboard. Screenshots go to tests/artifacts/.
//
//   node --test tests/web/e2e.mjs            (after `cargo xtask wasm`)
import { test, after, before } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { staticServer } from './static-server.mjs';
import { digestOf, nativeTraining, policyValues } from './native.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const dist = path.join(root, 'dist/web');
const artifacts = path.join(root, 'tests/artifacts');
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
const ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];
/** Longest allowed gap between two animation frames while the worker trains, ms. */
const MAX_FRAME_MS = 50;
/** Trials of the worker run. */
const WORKER_TRIALS = 500;
/**
 * The linear agent's run: trials (ε = 0.3 for the first 8, then 0) and seed, one whose greedy
 * policy overcomes 36 mm natively after them (see docs/wasm.md for the seeds measured).
 */
const LINEAR_TRIALS = 10;
const LINEAR_SEED = 2;
/** The rough floor: steps within ±ROUGH_H mm and slopes within ±ROUGH_S rad (floor seed ROUGH_SEED). */
const ROUGH_H = 4, ROUGH_S = 0.01, ROUGH_SEED = 2;
/** Heel strikes the PD walker takes on it (it walks 60 s, 134 steps, without a fall: docs/wasm.md). */
const ROUGH_STEPS = 30;

/** The package as Node loads it (to compute what the page should show). */
async function nodePackage() {
  const mod = await import(path.join(dist, 'pkg/biped_wasm.js'));
  mod.initSync({ module: fs.readFileSync(path.join(dist, 'pkg/biped_wasm_bg.wasm')) });
  return mod;
}

let browser, http, page;
const problems = []; // console errors, page errors, failed or non-local requests

const requests = []; // every URL the pages and their workers asked for

function watch(p, label) {
  p.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') problems.push(`${label} console.${m.type()}: ${m.text()}`); });
  p.on('pageerror', (e) => problems.push(`${label} page error: ${e.message}`));
  p.on('request', (r) => requests.push(r.url()));
  p.on('requestfailed', (r) => problems.push(`${label} request failed: ${r.url()} ${r.failure()?.errorText}`));
  p.on('response', (r) => { if (r.status() >= 400) problems.push(`${label} HTTP ${r.status()}: ${r.url()}`); });
}

async function newPage(viewport, label) {
  const context = await browser.newContext({ viewport, deviceScaleFactor: 1 });
  // No network: everything must come from the local server.
  await context.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith(http.url) || url.startsWith('data:') || url.startsWith('blob:')) return route.continue();
    problems.push(`${label} non-local request: ${url}`);
    return route.abort();
  });
  const p = await context.newPage();
  watch(p, label);
  await p.goto(http.url);
  await p.waitForFunction(() => window.bipedDemo && window.bipedDemo.ready, null, { timeout: 20000 });
  return p;
}

/** Sets a range input like a user would (input + change events). */
async function setRange(p, selector, value) {
  await p.locator(selector).evaluate((el, v) => {
    el.value = String(v);
    el.dispatchEvent(new Event('input', { bubbles: true }));
    el.dispatchEvent(new Event('change', { bubbles: true }));
  }, value);
}

async function status(p) {
  return p.locator('#status').evaluate((el) => ({ text: el.textContent, outcome: el.dataset.outcome }));
}

async function waitOutcome(p, outcome, timeout = 30000) {
  await p.waitForFunction((o) => document.getElementById('status').dataset.outcome === o, outcome, { timeout });
  return status(p);
}

/** Restarts the walk and, once it is under way, steps the floor down under it. */
async function stepDownAfterReset(p) {
  await p.click('#reset');
  await p.waitForTimeout(300);
  await p.click('#stepdown-now');
}

/** The shipped policy, in learned mode, overcomes a step-down of the current height. */
async function shippedPolicyRecovers(p) {
  await p.check('#mode-learned');
  await p.selectOption('#policy-source', 'shipped');
  await stepDownAfterReset(p);
  const s = await waitOutcome(p, 'recovered');
  assert.match(s.text, /^Recovered: φ_act = \d\.\d rad pulse after the drop/);
}

before(async () => {
  assert.ok(fs.existsSync(path.join(dist, 'index.html')), 'dist/web is missing: run `cargo xtask wasm` first');
  fs.mkdirSync(artifacts, { recursive: true });
  http = await staticServer(dist);
  browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: ARGS });
  page = await newPage({ width: 1280, height: 860 }, 'desktop');
});

after(async () => {
  await browser?.close();
  http?.close();
});

test('the page loads the package and the policy from the local server only', async () => {
  assert.ok(requests.some((u) => u.endsWith('/pkg/biped_wasm_bg.wasm')), 'the wasm module was fetched');
  const shipped = await page.evaluate(() => window.bipedDemo.hasShippedPolicy);
  assert.equal(shipped, fs.existsSync(path.join(dist, 'policy.json')));
  assert.match((await status(page)).text, /Walking on the nominal gait/);
});

test('the canvas animates: pixels change between frames', async () => {
  const canvas = page.locator('#walker');
  const a = await canvas.screenshot();
  await page.waitForTimeout(400);
  const b = await canvas.screenshot();
  assert.notDeepEqual(a, b, 'two frames 0.4 s apart differ');
  const t = await page.evaluate(() => window.bipedDemo.time);
  assert.ok(t > 0.2, `simulated time advances (t = ${t} s)`);
  // Not a blank canvas: many distinct colours are drawn.
  const colours = await canvas.evaluate((c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const set = new Set();
    for (let i = 0; i < d.length; i += 4 * 97) set.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    return set.size;
  });
  assert.ok(colours > 10, `the walker and floor are drawn (${colours} colours sampled)`);
});

test('a clip of the walk records as a non-empty WebM and downloads', async () => {
  await page.click('#record');
  await page.waitForTimeout(2000);
  await page.click('#record'); // stop
  await page.waitForSelector('#clip:not([hidden])', { timeout: 10000 });
  const clip = await page.evaluate(() => window.bipedDemo.clip());
  assert.equal(clip.type, 'video/webm');
  assert.ok(clip.size > 1000, `the clip has data (${clip.size} bytes)`);
  assert.deepEqual(clip.head, [0x1a, 0x45, 0xdf, 0xa3], 'a WebM (EBML) file');
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#clip')]);
  const saved = path.join(artifacts, 'e2e-clip.webm');
  await download.saveAs(saved);
  assert.equal(fs.statSync(saved).size, clip.size, 'the downloaded file is the clip');
  assert.equal(await page.getAttribute('#record', 'aria-pressed'), 'false');
});

test('PD alone falls after a 36 mm step-down', async () => {
  await page.selectOption('#speed', '4');
  await page.check('#mode-pd');
  await setRange(page, '#drop', 36);
  await stepDownAfterReset(page);
  const s = await waitOutcome(page, 'fell');
  // The kind's text is the core's FailureKind description (vocabulary()), capitalised.
  assert.match(s.text, /^Fell (forward|backward|in flight \(the stance foot would lift off\)) \d+\.\d\d s after a 36 mm step-down$/);
  const detail = await page.locator('#detail').textContent();
  assert.match(detail, /PD alone/);
  await page.locator('.stage').screenshot({ path: path.join(artifacts, 'e2e-pd-fall.png') });
});

test('the learned policy recovers from the same 36 mm step-down', async () => {
  const shipped = await page.evaluate(() => window.bipedDemo.hasShippedPolicy);
  assert.ok(shipped, 'the demo ships a trained policy (build without --no-policy)');
  await shippedPolicyRecovers(page);
  await page.locator('.stage').screenshot({ path: path.join(artifacts, 'e2e-learned-recovery.png') });
});

test('the default walker is the recommended variant; the paper\'s walker and its policy are one choice away', async () => {
  assert.equal(await page.evaluate(() => window.bipedDemo.walker), 'recommended');
  const shipped = JSON.parse(fs.readFileSync(path.join(dist, 'recommended.json'), 'utf8'));
  const shown = await page.evaluate(() => window.bipedDemo.config);
  assert.deepEqual(shown.walker, shipped.walker);
  assert.deepEqual(shown.learning, shipped.learning);
  assert.equal(Number(await page.inputValue('#kp')), shipped.pd.kp);
  await page.selectOption('#walker-choice', 'paper');
  const paper = await page.evaluate(() => window.bipedDemo.config);
  assert.equal(paper.walker.hip_mass, 2.75);
  assert.equal(paper.learning.duration_bins, 1);
  assert.equal(Number(await page.inputValue('#kp')), paper.pd.kp);
  await shippedPolicyRecovers(page);
  await page.selectOption('#walker-choice', 'recommended');
  assert.equal((await page.evaluate(() => window.bipedDemo.config)).walker.hip_mass, shipped.walker.hip_mass);
});

test('a step-down planned ahead of the walker lands there', async () => {
  await page.check('#mode-pd');
  await page.click('#reset');
  await setRange(page, '#drop', 10);
  await setRange(page, '#ahead', 0.6);
  await page.click('#stepdown');
  assert.match((await status(page)).text, /planned at x = /);
  // 10 mm is within the PD tolerance: it walks on.
  const s = await waitOutcome(page, 'recovered');
  assert.match(s.text, /Recovered with PD alone: 10 mm/);
  await setRange(page, '#drop', 36);
});

test(`${WORKER_TRIALS} trials train in the worker: no frame over ${MAX_FRAME_MS} ms, P rises`, async () => {
  // On the paper's walker, whose learning starts where PD alone falls (Fig. 8: P ≈ −18); the
  // recommended walker finds a rescuing pulse within a few trials.
  await page.selectOption('#walker-choice', 'paper');
  await page.check('#mode-pd');
  await page.selectOption('#speed', '1');
  await setRange(page, '#drop', 36);
  await page.locator('#trials').fill(String(WORKER_TRIALS));
  // Animation frame timestamps, from before the start to the end of the run.
  await page.evaluate(() => {
    window.frameTimes = [];
    window.recordFrames = true;
    const tick = (t) => { window.frameTimes.push(t); if (window.recordFrames) requestAnimationFrame(tick); };
    requestAnimationFrame(tick);
  });
  await page.waitForTimeout(300);
  await page.click('#learn');
  assert.equal(await page.evaluate(() => window.bipedDemo.mode), 'learning');
  const t0 = await page.evaluate(() => window.bipedDemo.time);
  await page.waitForFunction((n) => !window.bipedDemo.learning && window.bipedDemo.pCurve().length === n,
    WORKER_TRIALS, { timeout: 240000 });
  const frames = await page.evaluate(() => { window.recordFrames = false; return window.frameTimes; });
  assert.ok((await page.evaluate(() => window.bipedDemo.time)) > t0, 'the walk went on during learning');
  assert.ok(requests.some((u) => u.endsWith('/pkg/worker.js')), 'the worker entry was loaded');
  const gaps = frames.slice(1).map((t, i) => t - frames[i]);
  const worst = Math.max(...gaps);
  const seconds = (frames.at(-1) - frames[0]) / 1000;
  console.log(`# ${WORKER_TRIALS} trials in the worker: ${frames.length} frames in ${seconds.toFixed(1)} s, ` +
    `longest frame ${worst.toFixed(1)} ms, ${gaps.filter((g) => g > 20).length} frames over 20 ms`);
  assert.ok(frames.length > 30, `frames kept coming (${frames.length})`);
  assert.ok(worst <= MAX_FRAME_MS, `longest animation frame ${worst.toFixed(1)} ms <= ${MAX_FRAME_MS} ms`);
  const p = await page.evaluate(() => window.bipedDemo.pCurve());
  const mean = (a) => a.reduce((s, v) => s + v, 0) / a.length;
  const first = mean(p.slice(0, 20)), last = mean(p.slice(-20));
  console.log(`# P first 20 trials ${first.toFixed(2)}, last 20 ${last.toFixed(2)}`);
  assert.ok(last > first + 5, `P rises: first 20 mean ${first.toFixed(2)}, last 20 mean ${last.toFixed(2)}`);
  assert.match(await page.locator('#p-summary').textContent(), new RegExp(`trial ${WORKER_TRIALS}/${WORKER_TRIALS}`));
  await page.screenshot({ path: path.join(artifacts, 'e2e-learning.png'), fullPage: true });
});

test('the policy learned in the worker recovers from a 36 mm step-down', async () => {
  await page.check('#mode-learned');
  await page.selectOption('#policy-source', 'page');
  await page.selectOption('#speed', '4');
  await setRange(page, '#drop', 36);
  await page.click('#reset');
  await page.waitForTimeout(300);
  await page.click('#stepdown-now');
  const s = await waitOutcome(page, 'recovered');
  assert.match(s.text, /^Recovered: φ_act = \d\.\d rad pulse after the drop/);
  assert.match(await page.locator('#mode-note').textContent(), /learned in this page/);
  await page.selectOption('#walker-choice', 'recommended');
});

test('a worker run can be stopped', async () => {
  await page.locator('#trials').fill(String(WORKER_TRIALS));
  // Start, then press Stop as soon as the first trial arrives: from inside the page, since a
  // whole run takes about a second, less than a few round trips of the test driver.
  await page.evaluate(() => new Promise((resolve) => {
    document.getElementById('learn').click();
    const poll = () => {
      if (window.bipedDemo.pCurve().length === 0) { setTimeout(poll, 0); return; }
      document.getElementById('learn-stop').click();
      resolve();
    };
    poll();
  }));
  await page.waitForFunction(() => !window.bipedDemo.learning, null, { timeout: 30000 });
  const n = (await page.evaluate(() => window.bipedDemo.pCurve())).length;
  assert.ok(n >= 1 && n < WORKER_TRIALS, `stopped after ${n} of ${WORKER_TRIALS} trials`);
  assert.match(await page.locator('#p-summary').textContent(), new RegExp(`trial ${n}/${WORKER_TRIALS}`));
  assert.equal(await page.locator('#learn').isDisabled(), false, 'Learn is enabled again');
});

test(`the linear agent learns the 36 mm step-down in the worker in ${LINEAR_TRIALS} trials, with the native weights`, async () => {
  await page.selectOption('#walker-choice', 'recommended');
  await page.check('#mode-pd');
  await setRange(page, '#drop', 36);
  await page.selectOption('#agent-kind', 'linear');
  assert.match(await page.locator('#agent-note').textContent(), /^Linear Sarsa\(lambda\) over tile-coded features.*tilings\.$/);
  await page.locator('#seed').fill(String(LINEAR_SEED));
  await page.locator('#trials').fill(String(LINEAR_TRIALS));
  await page.click('#learn');
  await page.waitForFunction((n) => !window.bipedDemo.learning && window.bipedDemo.pCurve().length === n,
    LINEAR_TRIALS, { timeout: 60000 });
  const { request, weights, kind } = await page.evaluate(() =>
    ({ request: window.bipedDemo.request, weights: window.bipedDemo.pagePolicy, kind: window.bipedDemo.pageKind }));
  assert.equal(kind, 'linear');
  assert.equal(request.config.learning.agent_kind, 'linear');
  assert.equal(request.config.seed, LINEAR_SEED);
  assert.match(weights, /^\{"format":"biped-rl\/linear-weights"/);
  // The worker's weights are the native run's of the same request, bit for bit.
  const native = nativeTraining(request);
  assert.equal(digestOf(policyValues(native.policy)), native.digest);
  assert.equal(digestOf(policyValues(weights)), native.digest, 'Chromium worker weights = native weights');
  assert.deepEqual(await page.evaluate(() => window.bipedDemo.pCurve()), native.p_curve);
  // The greedy policy learned there saves the displayed walker from the drop.
  await page.check('#mode-learned');
  await page.selectOption('#policy-source', 'page');
  assert.equal(await page.evaluate(() => window.bipedDemo.agentKind), 'linear', 'the display runs the linear agent');
  await page.selectOption('#speed', '4');
  await stepDownAfterReset(page);
  const s = await waitOutcome(page, 'recovered');
  assert.match(s.text, /^Recovered: φ_act = \d\.\d rad pulse after the drop/);
  assert.match(await page.locator('#mode-note').textContent(), /learned in this page \(linear agent\)/);
  await page.locator('.stage').screenshot({ path: path.join(artifacts, 'e2e-linear-recovery.png') });
  // The shipped policy is a Q-table: choosing it gives the display the table agent back.
  await page.selectOption('#policy-source', 'shipped');
  assert.equal(await page.evaluate(() => window.bipedDemo.agentKind), 'table');
  await page.selectOption('#agent-kind', 'table');
});

/** The recommended walker under PD alone at 4× speed, on the floor choice `floor`. */
async function pdOnFloor(p, floor) {
  await p.selectOption('#walker-choice', 'recommended');
  await p.check('#mode-pd');
  await p.selectOption('#speed', '4');
  await p.selectOption('#floor-kind', floor);
}

test('step-ups: PD walks up 6 mm and stalls backward at 10 mm', async () => {
  await pdOnFloor(page, 'up');
  assert.equal(await page.locator('#stepdown').textContent(), 'Step up there');
  // Planned 0.6 m ahead: the page schedules it at the heel strike before, so the swing foot is
  // still above the raised floor (a step-up scheduled late in a swing, below the sole, is never
  // landed on: the core detects no heel strike, and the walker falls even at 3 mm).
  const stepUpAhead = async (mmHigh) => {
    await setRange(page, '#drop', mmHigh);
    await setRange(page, '#ahead', 0.6);
    await page.click('#reset');
    await page.click('#stepdown');
  };
  await stepUpAhead(6);
  let s = await waitOutcome(page, 'recovered');
  assert.match(s.text, /^Recovered with PD alone: 6 mm is within its tolerance/);
  await stepUpAhead(10);
  s = await waitOutcome(page, 'fell');
  assert.match(s.text, /^Fell backward \d+\.\d\d s after a 10 mm step-up$/);
  await page.locator('.stage').screenshot({ path: path.join(artifacts, 'e2e-step-up-stall.png') });
  await setRange(page, '#drop', 36);
  await setRange(page, '#ahead', 0.5);
  await page.selectOption('#floor-kind', 'down');
});

test('a rough floor is drawn from the core\'s segments, walked, and trained on in the worker', async () => {
  await pdOnFloor(page, 'rough');
  assert.equal(await page.locator('#rough-controls').isVisible(), true);
  await setRange(page, '#rough-h', ROUGH_H);
  await setRange(page, '#rough-s', ROUGH_S);
  await page.locator('#floor-seed').fill(String(ROUGH_SEED));
  await page.locator('#floor-seed').dispatchEvent('change');
  // The page's floor is the core's for the seed, as Node computes it through the package.
  const { roughFloor } = await nodePackage();
  const expected = roughFloor(0.5, 300, ROUGH_H / 1000, 0.2, 0.6, ROUGH_S, ROUGH_SEED);
  assert.ok(expected.length > 400, `${expected.length} segments`);
  assert.deepEqual(await page.evaluate(() => window.bipedDemo.config.floor), expected);
  await page.waitForFunction((n) => window.bipedDemo.floorDrawn === n, expected.length, { timeout: 5000 });
  await page.waitForFunction((n) => window.bipedDemo.roughSteps >= n, ROUGH_STEPS, { timeout: 90000 });
  const s = await status(page);
  assert.equal(s.outcome, 'walking', s.text);
  assert.match(s.text, /^Walking the rough floor: \d+ steps, x = \d+\.\d\d m$/);
  // Drawn as it is: the top of the floor's outline (its stroke colour) is not one row across the canvas.
  const rows = await page.locator('#walker').evaluate((c) => {
    const { width, height } = c;
    // Read a copy (the page's own context is not made for repeated readbacks).
    const copy = document.createElement('canvas');
    Object.assign(copy, { width, height });
    const ctx = copy.getContext('2d', { willReadFrequently: true });
    ctx.drawImage(c, 0, 0);
    const d = ctx.getImageData(0, 0, width, height).data;
    const near = (i) => Math.abs(d[i] - 0x5f) + Math.abs(d[i + 1] - 0x6b) + Math.abs(d[i + 2] - 0x7a) < 24;
    const tops = new Set();
    for (let x = 2; x < width - 2; x += 3) {
      for (let y = Math.floor(height * 0.5); y < height; y++) if (near(4 * (y * width + x))) { tops.add(y); break; }
    }
    return [...tops].sort((a, b) => a - b);
  });
  assert.ok(rows.length >= 3, `the floor outline lies on rows ${rows.join(', ')}`);
  await page.locator('.stage').screenshot({ path: path.join(artifacts, 'e2e-rough-floor.png') });
  // The worker trains online on this floor.
  await page.locator('#trials').fill('5');
  await page.click('#learn');
  await page.waitForFunction(() => !window.bipedDemo.learning && window.bipedDemo.pCurve().length === 5, null, { timeout: 120000 });
  const request = await page.evaluate(() => window.bipedDemo.request);
  assert.equal(request.online, true);
  assert.deepEqual(request.config.floor, expected);
  // Online training on the rough floor in the Chromium worker is the native run's, bit for bit.
  const native = nativeTraining(request);
  const policy = await page.evaluate(() => window.bipedDemo.pagePolicy);
  assert.equal(digestOf(policyValues(policy)), native.digest, 'Chromium worker policy = native policy');
  assert.deepEqual(await page.evaluate(() => window.bipedDemo.pCurve()), native.p_curve);
  assert.match(await page.locator('#p-summary').textContent(), /trial 5\/5/);
  await page.check('#mode-pd');
  await page.selectOption('#floor-kind', 'down');
  assert.deepEqual(await page.evaluate(() => window.bipedDemo.config.floor), []);
});

test('keyboard: space toggles play/pause, controls are labelled and reachable', async () => {
  await page.locator('body').click({ position: { x: 5, y: 5 } });
  const before = await page.locator('#play').textContent();
  await page.keyboard.press('Space');
  assert.notEqual(await page.locator('#play').textContent(), before);
  const tPaused = await page.evaluate(() => window.bipedDemo.time);
  await page.waitForTimeout(250);
  assert.equal(await page.evaluate(() => window.bipedDemo.time), tPaused, 'paused: time stands still');
  await page.keyboard.press('Space');
  assert.equal(await page.locator('#play').textContent(), before);
  const unlabelled = await page.evaluate(() => [...document.querySelectorAll('input, select, button')]
    .filter((el) => !(el.labels && el.labels.length) && !el.getAttribute('aria-label') && !el.textContent.trim())
    .map((el) => el.id));
  assert.deepEqual(unlabelled, []);
  // Tab from the top reaches the first control, the play button.
  await page.evaluate(() => document.activeElement && document.activeElement.blur());
  await page.keyboard.press('Tab');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'play');
});

test('phone-sized viewport: no horizontal scrolling, canvas fills the width', async () => {
  const phone = await newPage({ width: 390, height: 844 }, 'phone');
  await phone.waitForTimeout(500);
  const m = await phone.evaluate(() => ({
    scroll: document.documentElement.scrollWidth, inner: window.innerWidth,
    canvas: document.getElementById('walker').getBoundingClientRect().width,
  }));
  assert.ok(m.scroll <= m.inner, `no horizontal overflow (${m.scroll} > ${m.inner})`);
  assert.ok(m.canvas > 300, `canvas is ${m.canvas}px wide`);
  await phone.screenshot({ path: path.join(artifacts, 'e2e-phone.png'), fullPage: true });
  await phone.context().close();
});

test('no console errors, page errors or network requests anywhere in the run', async () => {
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: path.join(artifacts, 'e2e-desktop.png'), fullPage: true });
  assert.deepEqual(problems, []);
});
