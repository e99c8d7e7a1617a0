// The example page outside wasm/www (examples/web/index.html) uses the package the way another
// site would: the package is packed (`npm pack`) and installed into a scratch site next to the
// page, which imports `biped-wasm` and `biped-wasm/worker` by name. Checks: the page's import map
// is what Node resolves through the package's "exports"; served by `python3 -m http.server`,
// the page runs a trial in headless Chromium without console errors, the same trial as Node
// computes through the exports, and five more in the worker.
//
//   node --test tests/web/example.test.mjs     (after `cargo xtask wasm`)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { staticServer } from './static-server.mjs';
import { openWatchedPage } from './watched-page.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const pkg = path.join(root, 'dist/web/pkg');
let site, http, browser;

before(() => {
  assert.ok(fs.existsSync(path.join(pkg, 'package.json')), 'dist/web/pkg is missing: run `cargo xtask wasm` first');
  site = fs.mkdtempSync(path.join(os.tmpdir(), 'biped-wasm-site-'));
  fs.copyFileSync(path.join(root, 'examples/web/index.html'), path.join(site, 'index.html'));
  // The packed tarball holds exactly the manifest's "files": what a user of the package gets.
  const tarball = execFileSync('npm', ['pack', pkg, '--pack-destination', site, '--silent'], { encoding: 'utf8' }).trim();
  fs.writeFileSync(path.join(site, 'package.json'), JSON.stringify({ name: 'example-site', private: true, type: 'module' }));
  execFileSync('npm', ['install', '--no-audit', '--no-fund', '--ignore-scripts', '--offline', path.join(site, tarball)],
    { cwd: site, stdio: 'pipe' });
});

after(async () => {
  await browser?.close();
  http?.close();
  if (site) fs.rmSync(site, { recursive: true, force: true });
});

function importMap() {
  const html = fs.readFileSync(path.join(site, 'index.html'), 'utf8');
  return JSON.parse(html.match(/<script type="importmap">([\s\S]*?)<\/script>/)[1]).imports;
}

/** Runs `code` as an ES module inside the site, so that bare imports resolve from its node_modules. */
function nodeInSite(code) {
  const file = path.join(site, `check-${process.pid}.mjs`);
  fs.writeFileSync(file, code);
  try {
    return JSON.parse(execFileSync(process.execPath, [file], { cwd: site, encoding: 'utf8' }));
  } finally {
    fs.rmSync(file);
  }
}

test('the import map of the page is the resolution of the package exports', () => {
  const resolved = nodeInSite(`console.log(JSON.stringify({
    main: import.meta.resolve('biped-wasm'), worker: import.meta.resolve('biped-wasm/worker') }));`);
  const map = importMap();
  const inSite = (rel) => pathToFileURL(path.join(site, rel)).href;
  assert.equal(resolved.main, inSite(map['biped-wasm']));
  assert.equal(resolved.worker, inSite(map['biped-wasm/worker']));
});

test('the page runs a trial and five in the worker: the trial Node computes through the exports', async () => {
  const expected = nodeInSite(`
    import fs from 'node:fs';
    import { initSync, Simulation } from 'biped-wasm';
    initSync({ module: fs.readFileSync(new URL(import.meta.resolve('biped-wasm/biped_wasm_bg.wasm'))) });
    console.log(JSON.stringify(new Simulation({ trial_drops: [0.036], seed: 7 }).trainTrials(1)[0]));`);
  http = await staticServer(site);
  const watched = await openWatchedPage();
  browser = watched.browser;
  const { page, problems } = watched;
  await page.goto(http.url);
  await page.waitForFunction(() => document.body.dataset.status, null, { timeout: 60000 });
  const data = await page.evaluate(() => ({ ...document.body.dataset }));
  assert.equal(data.status, 'done', await page.locator('body').textContent());
  assert.deepEqual(JSON.parse(data.trial), expected, 'the browser trial is the Node trial, bit for bit');
  assert.equal(JSON.parse(data.worker).length, 5);
  assert.match(await page.locator('#trial').textContent(), /^trial 0: 36 mm, \d+ steps, P = -?\d+\.\d\d/);
  assert.deepEqual(problems, []);
});
