// Tests of the built npm-style package (dist/web/pkg), under Node: the manifest and its
// conventions (publint, @arethetypeswrong/cli), the TypeScript declarations (checked by tsc), the
// size budget and the golden digest of the shipped module (deterministic: they fail the run),
// that every bad input throws a JS Error (never a WebAssembly trap) after which the instance
// still works, and exact snapshots and policies.
//
//   node --test tests/web/package.test.mjs     (after `cargo xtask wasm`)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import zlib from 'node:zlib';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { digestOf, nativeTraining, policyValues } from './native.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const bin = (name) => path.join(here, 'node_modules/.bin', name);
const pkg = path.join(root, 'dist/web/pkg');
const manifest = JSON.parse(fs.readFileSync(path.join(pkg, 'package.json'), 'utf8'));
const dts = fs.readFileSync(path.join(pkg, 'biped_wasm.d.ts'), 'utf8');
const mod = await import(path.join(pkg, manifest.exports['.'].default));
const wasmBytes = fs.readFileSync(path.join(pkg, 'biped_wasm_bg.wasm'));
mod.initSync({ module: wasmBytes });
const { Simulation, DrawIndex, benchNominalWalk } = mod;

/**
 * Ceiling of the shipped module, gzip -9 bytes: a guard against growth nobody decided, not the
 * size target. Issue 13's target is 150 KB, and it is not met: the linear Sarsa(λ) agent and the
 * floor of segments (issues 24, 25) took the module from 141.7 KB to 171.0 KB, offering the agent
 * kind in the package to 173.4 KB, and the package's floor API with the seeded rough-floor
 * generator to 177.8 KB (2026-12-22, docs/wasm.md). The ceiling was 175 KB until those two
 * features were offered in the demo; it was raised to 180 KB with them, deliberately and once.
 * The push-off (181.9 KB) did not raise it: the parameter table's doc lines left the module
 * instead (biped-core's `param-docs` feature, off for the web: 179.5 KB). Bringing the size back (for example, the linear agent or the generator behind a cargo feature
 * of biped-core) is open work.
 */
const MAX_GZIP = 180 * 1024;

test(`the shipped .wasm is at most ${MAX_GZIP / 1024} KB gzipped`, () => {
  const gz = zlib.gzipSync(wasmBytes, { level: 9 }).length;
  console.log(`# .wasm ${wasmBytes.length} B raw, ${(gz / 1024).toFixed(1)} KB gzip -9`);
  assert.ok(gz <= MAX_GZIP, `gzip -9 size ${gz} B (${(gz / 1024).toFixed(1)} KB) exceeds ${MAX_GZIP} B`);
});

test('the shipped .wasm computes the golden digest committed natively', () => {
  const committed = fs.readFileSync(path.join(root, 'core/src/sim/golden.rs'), 'utf8')
    .match(/pub const GOLDEN_DIGEST: &str = "([0-9a-f]{16}-[0-9a-f]{16})";/)?.[1];
  assert.ok(committed, 'core/src/sim/golden.rs holds GOLDEN_DIGEST');
  assert.equal(mod.goldenDigest(), committed);
  assert.equal(mod.goldenExpected(), committed);
});

test('the linear agent trained in the shipped .wasm has the native weights, bit for bit', () => {
  // The recommended walker learning the paper's 36 mm drop with the function-approximation agent,
  // on the worker's schedule (ε = 0.3 for 8 trials, then 0); the native side runs the same
  // request through wasm/examples/native_training.rs.
  const recommended = JSON.parse(fs.readFileSync(path.join(root, 'dist/web/recommended.json'), 'utf8'));
  const config = { ...recommended, seed: 2, trial_drops: [0.036], learning: { ...recommended.learning, agent_kind: 'linear' } };
  const request = { config, trials: 10, exploreTrials: 8, epsilon: 0.3 };
  const native = nativeTraining(request);
  assert.equal(digestOf(policyValues(native.policy)), native.digest, 'the JS digest of the native JSON is the core\'s digest');
  const sim = new Simulation(config);
  for (let done = 0; done < request.trials; done++) {
    sim.setEpsilon(done < request.exploreTrials ? request.epsilon : 0);
    sim.trainTrials(1);
  }
  const weights = sim.policy();
  assert.match(weights, /^\{"format":"biped-rl\/linear-weights","version":1,/);
  const values = policyValues(weights);
  assert.equal(values.length, native.values);
  assert.ok(values.filter((w) => w !== 0).length > 10, 'something was learned');
  console.log(`# linear weights after ${request.trials} trials: ${values.length} values, digest ${native.digest} natively`);
  assert.equal(digestOf(values), native.digest);
  assert.deepEqual(Array.from(sim.pCurve()), native.p_curve);
  sim.free();
});

test('package.json: an ES module with exports (types first), files and sideEffects, whose files exist', () => {
  assert.equal(manifest.name, 'biped-wasm');
  assert.match(manifest.version, /^\d+\.\d+\.\d+/);
  assert.equal(manifest.type, 'module');
  for (const [entry, target] of Object.entries(manifest.exports)) {
    if (typeof target === 'string') { assert.ok(fs.existsSync(path.join(pkg, target)), `${entry}: ${target} exists`); continue; }
    assert.deepEqual([Object.keys(target)[0], Object.keys(target).at(-1)], ['types', 'default'], `${entry}: types first, default last`);
    for (const f of Object.values(target)) assert.ok(fs.existsSync(path.join(pkg, f)), `${entry}: ${f} exists`);
  }
  assert.ok(manifest.exports['./worker'], 'the worker entry is exported');
  for (const f of manifest.files) assert.ok(fs.existsSync(path.join(pkg, f)), `files: ${f} exists`);
  assert.deepEqual(manifest.sideEffects, ['./worker.js']);
});

function run(cmd, args, cwd) {
  try {
    return execFileSync(cmd, args, { cwd, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
  } catch (e) {
    return assert.fail(`${path.basename(cmd)} ${args.join(' ')} failed:\n${e.stdout ?? ''}${e.stderr ?? ''}${e.stdout === undefined ? e : ''}`);
  }
}

test('publint and @arethetypeswrong/cli report no problems', () => {
  const lint = run(bin('publint'), ['--strict', '.'], pkg);
  assert.match(lint, /All good!/, lint);
  // ESM only (wasm-bindgen's `--target web` glue): CommonJS `require` and node10 are out of scope.
  // attw exits non-zero on any problem of the resolutions it checks (run() then fails).
  const attw = run(bin('attw'), ['--pack', '.', '--profile', 'esm-only'], pkg);
  assert.match(attw, /"biped-wasm\/worker"/, 'attw checked the worker entry');
});

test('the declarations type-check, and a typed program using the package and its worker compiles', () => {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'biped-wasm-ts-'));
  try {
    fs.mkdirSync(path.join(dir, 'node_modules'));
    fs.symlinkSync(pkg, path.join(dir, 'node_modules/biped-wasm'), 'dir');
    fs.copyFileSync(path.join(here, 'fixtures/uses-types.mts'), path.join(dir, 'uses-types.mts'));
    run(bin('tsc'), ['--noEmit', '--strict', '--module', 'nodenext', '--moduleResolution', 'nodenext',
      '--target', 'es2022', '--lib', 'es2022,dom,esnext.disposable', '--skipLibCheck', 'false', 'uses-types.mts'], dir);
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});

test('TypeScript declarations cover the API and the configuration', () => {
  for (const s of ['export class Simulation', 'constructor(config?: SimConfigInput', 'advance(dt: number): SimEvent[]',
    'step(dt: number): number', 'lastEvents(): SimEvent[]',
    'drawState(out: Float64Array): number', 'trainTrials(n: number): TrialSummary[]', 'pCurve(): Float64Array',
    'policy(): string', 'loadPolicy(json: string): void', 'snapshot(): Uint8Array',
    'static restore(bytes: Uint8Array', 'export enum DrawIndex', 'SimConfigInput',
    'export type SimEvent', 'setMode(mode: ControllerMode): void', 'scheduleStepDown(height: number): void']) {
    assert.ok(dts.includes(s), `d.ts declares \`${s}\``);
  }
  // Every field of the default configuration is declared.
  const keys = (o, out = new Set()) => {
    for (const [k, v] of Object.entries(o)) {
      out.add(k);
      if (v && typeof v === 'object' && !Array.isArray(v)) keys(v, out);
    }
    return out;
  };
  for (const k of keys(Simulation.defaultConfig())) assert.match(dts, new RegExp(`\\b${k}\\??:`), `d.ts declares ${k}`);
});

function throwsError(f, field) {
  let caught = null;
  try { f(); } catch (e) { caught = e; }
  assert.ok(caught, 'it throws');
  assert.ok(!(caught instanceof WebAssembly.RuntimeError), `a JS error, not a wasm trap: ${caught}`);
  assert.ok(caught instanceof Error, `an Error: ${caught}`);
  if (field) assert.equal(caught.field, field, caught.message);
  return caught;
}

test('bad configurations throw Errors naming the field', () => {
  assert.match(throwsError(() => new Simulation({ bogus: 1 }), 'bogus').message, /unknown field `bogus`/);
  assert.match(throwsError(() => new Simulation({ pd: { kp: -1 } }), 'kp').message, /kp/);
  assert.match(throwsError(() => new Simulation({ pd: { kp: '3' } }), 'pd.kp').message, /^config\.pd\.kp: /);
  throwsError(() => new Simulation({ pd: { kd: NaN } }), 'pd.kd');
  throwsError(() => new Simulation({ walker: { leg_length: Infinity } }), 'walker.leg_length');
  throwsError(() => new Simulation({ terrain: [{ position: 1 }] }), 'terrain[0]');
  throwsError(() => new Simulation({ mode: 'fly' }), 'mode');
  throwsError(() => new Simulation({ seed: 2 ** 60 }), 'seed');
  throwsError(() => new Simulation({ seed: 10n }), 'config');
  throwsError(() => new Simulation(42), 'config');
  // Missing and undefined fields take the defaults.
  const sim = new Simulation({ pd: { kp: 3.2, kd: undefined } });
  assert.equal(sim.config().pd.kp, 3.2);
  assert.equal(sim.config().pd.kd, 0.3);
});

test('bad calls throw Errors and leave the simulation usable', () => {
  const sim = new Simulation();
  throwsError(() => sim.advance(NaN), 'dt');
  throwsError(() => sim.advance('soon'), 'dt');
  throwsError(() => sim.advance(-0.1), 'dt');
  throwsError(() => sim.advance(1e6), 'dt');
  throwsError(() => sim.drawState(new Float64Array(3)), 'out');
  throwsError(() => sim.trainTrials(-1), 'n');
  throwsError(() => sim.trainTrials(0.5), 'n');
  throwsError(() => sim.scheduleStepDown(0.9), 'step_down_height');
  throwsError(() => sim.setMode('fly'), 'mode');
  throwsError(() => sim.setEpsilon(-1), 'epsilon');
  throwsError(() => sim.loadPolicy('{"format":"biped-rl/q-table"}'));
  throwsError(() => Simulation.restore(new Uint8Array([1, 2, 3])));
  throwsError(() => sim.reconfigure({ pd: { kp: 0 } }));
  // Wrong JS types are caught too (by the glue or by Rust), never as a trap.
  throwsError(() => sim.setMode(5), 'mode');
  throwsError(() => sim.loadPolicy(null), 'json');
  throwsError(() => sim.reconfigure('fast'), 'config');
  throwsError(() => sim.reconfigure({ get pd() { throw new Error('getter'); } }), 'config');
  throwsError(() => sim.drawState(new Array(64).fill(0)), 'out');
  throwsError(() => sim.drawState(null), 'out');
  throwsError(() => sim.floorSegments({ length: 6 }), 'out');
  throwsError(() => Simulation.restore('abc'), 'bytes');
  throwsError(() => Simulation.restore(7), 'bytes');
  // Non-finite numbers are refused by name, never clamped (issue 15's list).
  const before = sim.snapshot();
  throwsError(() => sim.setEpsilon(NaN), 'epsilon');
  throwsError(() => sim.setExternalOffset(NaN), 'external_offset');
  throwsError(() => sim.reconfigure({ pd: { kp: NaN } }), 'pd.kp');
  throwsError(() => sim.reconfigure({ learning: { sarsa: { gamma: NaN } } }), 'learning.sarsa.gamma');
  throwsError(() => sim.durationBin(NaN), 'duration');
  throwsError(() => benchNominalWalk(sim, NaN, 1 / 60), 'seconds');
  throwsError(() => benchNominalWalk(sim, 1, 0), 'frame');
  throwsError(() => benchNominalWalk(sim, 1, -Infinity), 'frame');
  assert.deepEqual(sim.snapshot(), before, 'the refused calls changed nothing');
  const out = new Float64Array(Simulation.drawStateLength());
  const events = sim.advance(1.0);
  assert.ok(events.some((e) => e.type === 'heelStrike'));
  assert.equal(sim.drawState(out), DrawIndex.Length);
  assert.ok(Math.abs(out[DrawIndex.Time] - 1.0) < 1e-12);
  assert.equal(sim.config().pd.kp, 3, 'the failed reconfigure left the configuration alone');
});

test('a freed simulation refuses every call with an Error, not a trap', () => {
  const sim = new Simulation();
  sim.free();
  throwsError(() => sim.advance(0.1));
  throwsError(() => sim.config());
  throwsError(() => sim.snapshot());
  throwsError(() => benchNominalWalk(sim, 1, 1 / 60));
  // Other instances are unaffected.
  const other = new Simulation();
  assert.ok(other.advance(0.5).length > 0);
});

test('events, trials and configs are plain JSON-serialisable data', () => {
  const sim = new Simulation({ terrain: [{ position: 0.5, height: 0.036 }] });
  const events = [];
  for (let i = 0; i < 240; i++) events.push(...sim.advance(1 / 60));
  const fall = events.find((e) => e.type === 'fall');
  assert.ok(fall, 'falls after the 36 mm step-down');
  assert.ok(['fell_forward', 'fell_backward', 'flight'].includes(fall.kind));
  assert.deepEqual(JSON.parse(JSON.stringify(events)), events);
  const trainer = new Simulation({ trial_drops: [0.036] });
  const trials = trainer.trainTrials(3);
  assert.equal(trials.length, 3);
  assert.deepEqual(JSON.parse(JSON.stringify(trials)), trials);
  assert.deepEqual(Array.from(trainer.pCurve()), trials.map((t) => t.average_reward));
  assert.equal(typeof trainer.policy(), 'string');
  assert.deepEqual(JSON.parse(JSON.stringify(sim.config())), sim.config());
});

test('step(dt) advances as advance(dt) does and keeps the events for lastEvents()', () => {
  const terrain = [{ position: 0.5, height: 0.036 }];
  const [viaStep, viaAdvance] = [new Simulation({ terrain }), new Simulation({ terrain })];
  assert.deepEqual(viaStep.lastEvents(), [], 'no events before the first step');
  const [fromStep, fromAdvance] = [[], []];
  for (let i = 0; i < 240; i++) {
    const n = viaStep.step(1 / 60);
    const events = viaStep.lastEvents();
    assert.equal(n, events.length, `frame ${i}: the count is the number of events`);
    fromStep.push(...events);
    fromAdvance.push(...viaAdvance.advance(1 / 60));
    assert.deepEqual(viaAdvance.lastEvents(), fromAdvance.slice(fromAdvance.length - viaAdvance.lastEvents().length));
  }
  assert.ok(fromStep.some((e) => e.type === 'heelStrike') && fromStep.some((e) => e.type === 'fall'));
  assert.deepEqual(fromStep, fromAdvance);
  const [a, b] = [new Float64Array(Simulation.drawStateLength()), new Float64Array(Simulation.drawStateLength())];
  viaStep.drawState(a);
  viaAdvance.drawState(b);
  assert.deepEqual(a, b, 'the same state, bit for bit');
  // A refused step changes nothing and names its argument.
  const before = viaStep.snapshot();
  throwsError(() => viaStep.step(NaN), 'dt');
  throwsError(() => viaStep.step(-1), 'dt');
  throwsError(() => viaStep.step(1e6), 'dt');
  assert.deepEqual(viaStep.snapshot(), before);
  assert.deepEqual(viaStep.lastEvents(), [], 'a refused step leaves no events behind');
});

test('drawState and floorSegments read the live memory after it grows', () => {
  const sim = new Simulation({ terrain: [{ position: 0.5, height: 0.01 }] });
  const out = new Float64Array(Simulation.drawStateLength());
  sim.step(0.5);
  sim.drawState(out);
  assert.equal(out[DrawIndex.Time], sim.time);
  // A 1000-action by 2000-state Q-table and its traces: about 32 MB more wasm memory, which
  // detaches the buffer the copy's cached view was made on.
  const big = new Simulation({ learning: { state_min: 0, state_max: 2, state_step: 0.001, n_actions: 1000, action_step: 0.003 } });
  sim.step(0.25);
  assert.equal(sim.drawState(out), DrawIndex.Length);
  assert.equal(out[DrawIndex.Time], sim.time);
  assert.ok(out.every(Number.isFinite), 'every entry read from the grown memory');
  const floor = new Float64Array(3);
  assert.equal(sim.floorSegments(floor), 1);
  assert.deepEqual(Array.from(floor), [0.5, -0.01, 0]);
  big.free();
});

test('snapshot bytes restore a simulation that continues identically', () => {
  const a = new Simulation({ mode: 'learning', trial_drops: [0.02], restart_after_fall: true });
  a.trainTrials(2);
  a.advance(2.3);
  const bytes = a.snapshot();
  assert.ok(bytes instanceof Uint8Array && bytes.length > 100);
  const b = Simulation.restore(bytes);
  const [oa, ob] = [new Float64Array(Simulation.drawStateLength()), new Float64Array(Simulation.drawStateLength())];
  assert.deepEqual(a.advance(3), b.advance(3));
  a.drawState(oa);
  b.drawState(ob);
  assert.deepEqual(oa, ob);
  assert.equal(a.policy(), b.policy());
});
