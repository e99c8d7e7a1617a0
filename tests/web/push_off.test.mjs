// The push-off along the trailing leg in the built package (dist/web/pkg), under Node:
// `Simulation.setPushOff(impulse)` (N·s, [0, 1]) passes the impulse to the core, where it applies
// at every following heel strike until changed. A push of 0.3 N·s leaves the walk alone until the
// first heel strike and raises the stance rate just after it; the walk is the native core's bit for
// bit (fmu/examples/native_trajectory.rs, `--paper --input-push-off 0 0.3`: the package's default
// walker is the paper's); NaN, -0.1 and 1.5 throw an Error naming `push_off` and change nothing.
//
//   node --test tests/web/push_off.test.mjs     (after `cargo xtask wasm`)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import os from 'node:os';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const pkg = path.join(root, 'dist/web/pkg');
const manifest = JSON.parse(fs.readFileSync(path.join(pkg, 'package.json'), 'utf8'));
const mod = await import(path.join(pkg, manifest.exports['.'].default));
mod.initSync({ module: fs.readFileSync(path.join(pkg, 'biped_wasm_bg.wasm')) });
const { Simulation, DrawIndex } = mod;
const dts = fs.readFileSync(path.join(pkg, 'biped_wasm.d.ts'), 'utf8');

const H = 0.01;

/** Walks `sim` n frames on the grid t_k = k·H; returns the stance rate after each and the events. */
function walk(sim, n) {
  const out = new Float64Array(Simulation.drawStateLength());
  const rates = [];
  const strikes = [];
  let t = 0;
  for (let k = 0; k < n; k++) {
    const next = (k + 1) * H;
    for (const e of sim.advance(next - t)) if (e.type === 'heelStrike') strikes.push(e);
    t = next;
    sim.drawState(out);
    rates.push(out[DrawIndex.Q1d]);
  }
  return { rates, strikes };
}

/** The native core's stance rate at the same communication points (its first value is t = 0). */
function nativeRates(args) {
  const file = path.join(fs.mkdtempSync(path.join(os.tmpdir(), 'biped-push-')), 'native.json');
  const cargo = process.env.CARGO ?? 'cargo';
  execFileSync(cargo, ['run', '--release', '--quiet', '-p', 'biped-fmu', '--example', 'native_trajectory', '--',
    '--paper', '--h', String(H), ...args, '--out', file], { cwd: root, stdio: ['ignore', 'ignore', 'inherit'] });
  return JSON.parse(fs.readFileSync(file, 'utf8')).q1d.slice(1);
}

test('the declarations have setPushOff', () => {
  assert.ok(dts.includes('setPushOff(impulse: number): void'), 'd.ts declares setPushOff');
});

test('a push-off of 0.3 N.s raises the stance rate after each heel strike, as natively', () => {
  const n = 300;
  const plain = walk(new Simulation(), n);
  const sim = new Simulation();
  sim.setPushOff(0.3);
  const pushed = walk(sim, n);
  assert.ok(plain.strikes.length >= 4 && pushed.strikes.length >= 4, 'both walk on');
  const [a, b] = [plain.strikes[0], pushed.strikes[0]];
  assert.equal(b.time, a.time, 'the walk is the same until the first heel strike');
  assert.ok(b.stanceRate > a.stanceRate + 0.05,
    `the push raises the post-impact stance rate: ${b.stanceRate} vs ${a.stanceRate} rad/s`);
  for (let k = 1; k < 4; k++) {
    assert.notEqual(pushed.strikes[k].stanceRate, plain.strikes[k].stanceRate, `strike ${k + 1} differs`);
  }
  // Bit for bit the native core's walk, with and without the push.
  assert.deepEqual(pushed.rates, nativeRates(['--stop', String(n * H), '--input-push-off', '0', '0.3']));
  assert.deepEqual(plain.rates, nativeRates(['--stop', String(n * H)]));
  // A push-off of 0 is no push: the walk without one, bit for bit.
  const zero = new Simulation();
  zero.setPushOff(0);
  assert.deepEqual(walk(zero, n).rates, plain.rates);
});

test('bad push-offs throw an Error naming push_off and change nothing', () => {
  const sim = new Simulation();
  sim.setPushOff(0.3);
  sim.advance(0.5);
  const before = sim.snapshot();
  for (const bad of [NaN, -0.1, 1.5]) {
    let caught = null;
    try { sim.setPushOff(bad); } catch (e) { caught = e; }
    assert.ok(caught instanceof Error && !(caught instanceof WebAssembly.RuntimeError), `${bad}: a JS Error: ${caught}`);
    assert.equal(caught.field, 'push_off', caught.message);
    assert.match(caught.message, /push_off/);
  }
  assert.deepEqual(sim.snapshot(), before, 'the refused calls changed nothing');
  // The push of 0.3 is still in effect: the walk goes on as a restored copy's.
  const copy = Simulation.restore(before);
  const strikes = (s) => s.advance(2.0).filter((e) => e.type === 'heelStrike').map((e) => e.stanceRate);
  const [x, y] = [strikes(sim), strikes(copy)];
  assert.ok(x.length >= 2);
  assert.deepEqual(x, y);
});
