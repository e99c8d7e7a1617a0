// Loads one HTML block of README.md (written to FILE by scripts/readme_blocks.py) as a page of
// its own site, beside `node_modules/biped-wasm` (the package `cargo xtask wasm` built in
// dist/web/pkg), served by `python3 -m http.server` and opened in headless Chromium.
// Fails on a page error, a console error or warning, a failed request, or when the page's
// <output> elements still hold no text (or only "…") after 30 s; prints their text.
//
//   node scripts/readme_page.mjs FILE.html
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
// The browser tests' own server and watched page (tests/web; playwright-core from its node_modules).
import { staticServer } from '../tests/web/static-server.mjs';
import { openWatchedPage } from '../tests/web/watched-page.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const WAIT_MS = 30000;

const [file] = process.argv.slice(2);
if (!file) {
  console.error('usage: node scripts/readme_page.mjs FILE.html');
  process.exit(2);
}
const pkg = path.join(root, 'dist/web/pkg');
if (!fs.existsSync(path.join(pkg, 'package.json'))) {
  console.error('dist/web/pkg is missing: run `cargo xtask wasm` first');
  process.exit(1);
}

const site = fs.mkdtempSync(path.join(os.tmpdir(), 'readme-page-'));
let http, browser;
try {
  fs.copyFileSync(file, path.join(site, 'index.html'));
  fs.mkdirSync(path.join(site, 'node_modules'));
  fs.symlinkSync(pkg, path.join(site, 'node_modules/biped-wasm'), 'dir');
  http = await staticServer(site);
  const watched = await openWatchedPage();
  browser = watched.browser;
  const { page, problems } = watched;
  await page.goto(http.url);
  const outputs = () => page.$$eval('output', (all) => all.map((o) => o.textContent.trim()));
  const filled = (texts) => texts.length > 0 && texts.every((t) => t !== '' && t !== '…');
  const deadline = Date.now() + WAIT_MS;
  let texts = await outputs();
  while (!filled(texts) && problems.length === 0 && Date.now() < deadline) {
    await new Promise((r) => setTimeout(r, 100));
    texts = await outputs();
  }
  for (const t of texts) console.log(t);
  if (problems.length > 0) throw new Error(problems.join('\n'));
  if (!filled(texts)) throw new Error(`the page's <output> elements hold no result after ${WAIT_MS / 1000} s`);
} catch (err) {
  console.error(err.message ?? err);
  process.exitCode = 1;
} finally {
  await browser?.close();
  http?.close();
  fs.rmSync(site, { recursive: true, force: true });
}
