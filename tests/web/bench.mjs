// Size, speed and determinism of the built package (dist/web/pkg), under Node:
//  - .wasm size raw, gzip -9 and brotli (budget: gzip <= 150 KB; the test that fails on it is
//    package.test.mjs, this prints it);
//  - simulated seconds per second (the lesser of wall and process CPU time per run, best of 5)
//    of the nominal PD walk through the JS API
//    (step(1/60) per frame, as the demo does; also with drawState, and advance(1/60), which
//    returns an event array each frame) and inside wasm
//    (benchNominalWalk), as ratios to the native build measured in the same run (`cargo run
//    --release -p biped-core --example sim_speed`); targets: inner loop >= 0.9x, JS API >= 0.6x.
//    Speed is a figure, never a failure: a miss prints MISS;
//  - the determinism reference digest computed by the shipped .wasm equals the committed value
//    in core/src/sim/golden.rs, and the walk takes native's heel strikes (these fail the run).
// Prints a table, writes tests/artifacts/bench.json.
//
//   node tests/web/bench.mjs [--pkg DIR] [--native-json FILE] [--seconds S]
//     --native-json  read the native figure from a file instead of running cargo
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const args = process.argv.slice(2);
const opt = (name, dflt) => { const i = args.indexOf(name); return i >= 0 ? args[i + 1] : dflt; };
const pkg = path.resolve(opt('--pkg', path.join(root, 'dist/web/pkg')));
const SECONDS = Number(opt('--seconds', '600'));
const FRAME = 1 / 60;
const REPEAT = 5;
const TARGET_GZ = 150 * 1024;
const TARGET_INNER = 0.9;
const TARGET_JS = 0.6;

const wasmPath = path.join(pkg, 'biped_wasm_bg.wasm');
if (!fs.existsSync(wasmPath)) {
  console.error('dist/web/pkg is missing: run `cargo xtask wasm` first');
  process.exit(2);
}
const { initSync, Simulation, DrawIndex, goldenDigest, goldenExpected, benchNominalWalk, version } =
  await import(path.join(pkg, 'biped_wasm.js'));
const bytes = fs.readFileSync(wasmPath);
initSync({ module: bytes });

// ---- size ----
const gz = zlib.gzipSync(bytes, { level: 9 }).length;
const br = zlib.brotliCompressSync(bytes, { params: { [zlib.constants.BROTLI_PARAM_QUALITY]: 11 } }).length;
const js = fs.statSync(path.join(pkg, 'biped_wasm.js')).size;
const jsGz = zlib.gzipSync(fs.readFileSync(path.join(pkg, 'biped_wasm.js')), { level: 9 }).length;

// ---- determinism ----
const committed = fs.readFileSync(path.join(root, 'core/src/sim/golden.rs'), 'utf8')
  .match(/pub const GOLDEN_DIGEST: &str = "([0-9a-f]{16}-[0-9a-f]{16})";/)?.[1];
const t0 = performance.now();
const digest = goldenDigest();
const goldenMs = performance.now() - t0;

// ---- speed ----
// CPU time of this process, s: getrusage, exact to the microsecond (the native example reads
// its own through clock_gettime). It leaves out other processes' time slices on a loaded
// machine; V8's helper threads are idle once the code is optimised (and would only make wasm
// look slower). Not /proc/thread-self/schedstat: it advances at scheduler ticks, up to 4 ms,
// a third of a 600 s sample, and a best of 5 then picks the luckiest reading.
function processCpu() {
  const { user, system } = process.cpuUsage();
  return (user + system) * 1e-6;
}
function timed(f) {
  const w0 = performance.now(), c0 = processCpu();
  const strikes = f();
  return { wall: (performance.now() - w0) / 1000, cpu: processCpu() - c0, strikes };
}
// One frame through the JS API as the demo runs it: `step` (no event array unless an event
// happened), or `advance`, which returns every frame's events as an array.
const frameCalls = {
  step: (sim) => (sim.step(FRAME) > 0 ? sim.lastEvents().length : 0),
  advance: (sim) => sim.advance(FRAME).length,
};
function jsLoop(draw, call = frameCalls.step, seconds = SECONDS) {
  const sim = new Simulation();
  const out = new Float64Array(Simulation.drawStateLength());
  for (let i = 0; i < 60; i++) call(sim); // warm-up (1 s)
  const frames = Math.round(seconds / FRAME);
  const r = timed(() => {
    let strikes = 0;
    for (let i = 0; i < frames; i++) {
      strikes += call(sim);
      if (draw) sim.drawState(out);
    }
    return strikes;
  });
  sim.drawState(out);
  if (out[DrawIndex.Fallen] !== 0) throw new Error('the nominal walk fell');
  sim.free();
  return r;
}
function wasmLoop(seconds = SECONDS) {
  const sim = new Simulation();
  benchNominalWalk(sim, 1, FRAME);
  const r = timed(() => benchNominalWalk(sim, seconds, FRAME));
  sim.free();
  return r;
}
const useCpu = Number.isFinite(processCpu());
// Each of wall and process CPU time bounds the walking thread's own CPU time from above: wall
// time on a quiet machine, CPU time while other processes run, unless V8's helper threads (a
// tier-up compile, a concurrent GC) are busy. A run costs the lesser of the two.
const cost = (r) => (useCpu ? Math.min(r.wall, r.cpu) : r.wall);
const best = (f) => { let b = null; for (let i = 0; i < REPEAT; i++) { const r = f(); if (!b || cost(r) < cost(b)) b = r; } return b; };

function native() {
  const file = opt('--native-json');
  if (file) return JSON.parse(fs.readFileSync(file, 'utf8'));
  const cargo = process.env.CARGO ?? 'cargo';
  const out = execFileSync(cargo, ['run', '--quiet', '--release', '-p', 'biped-core', '--example', 'sim_speed', '--',
    '--seconds', String(SECONDS), '--repeat', String(REPEAT)], { cwd: root, encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'] });
  return JSON.parse(out.trim().split('\n').pop());
}

// Warm up: V8 runs wasm in its baseline tier first and optimises hot functions in the background,
// and compiles the JS loops as they run; measure only the optimised code. The warm-up runs the
// measured functions themselves (1.5 s of short runs): warmed through other code, the first
// measured loop now and then ran at 0.5x of its speed through all of its five runs.
{
  const w0 = performance.now();
  while (performance.now() - w0 < 1500) {
    jsLoop(false, frameCalls.step, 20);
    jsLoop(true, frameCalls.step, 20);
    jsLoop(false, frameCalls.advance, 20);
    wasmLoop(20);
  }
}
// Interleave native and wasm so that both see the same machine load: native before, between
// and after the wasm loops, each its best of 5, and the best of the three counts (as the best
// of 5 does for each wasm loop). Speed is still only a figure: on a machine whose load comes and
// goes, a ratio can land on either side of its target.
const natives = [native()];
const viaJs = best(() => jsLoop(false));
const viaJsDraw = best(() => jsLoop(true));
natives.push(native());
const viaAdvance = best(() => jsLoop(false, frameCalls.advance));
const inWasm = best(wasmLoop);
natives.push(native());
const natRate = (n) => (useCpu && n.sim_per_cpu ? n.sim_per_s : n.sim_per_wall);
const nat = natives.reduce((a, b) => (natRate(b) > natRate(a) ? b : a));
const nativeSpread = natives.map((n) => natRate(n).toFixed(0)).join(', ');
const clock = useCpu && nat.sim_per_cpu ? 'the lesser of wall and process CPU time' : 'wall time';
const rate = (r) => SECONDS / (useCpu && nat.sim_per_cpu ? cost(r) : r.wall);
const ratioJs = rate(viaJs) / natRate(nat);
const ratioJsDraw = rate(viaJsDraw) / natRate(nat);
const ratioWasm = rate(inWasm) / natRate(nat);
const ratioAdvance = rate(viaAdvance) / natRate(nat);

// ---- report ----
const kb = (n) => `${(n / 1024).toFixed(1)} KB`;
const checks = [
  { name: 'golden digest (wasm) == committed', ok: digest === committed && digest === goldenExpected(), hard: true,
    value: `${digest} vs ${committed}` },
  { name: 'same heel strikes as native (inner loop, step, advance)',
    ok: [inWasm, viaJs, viaAdvance].every((r) => r.strikes === nat.heel_strikes), hard: true,
    value: `${inWasm.strikes}, ${viaJs.strikes}, ${viaAdvance.strikes} / ${nat.heel_strikes}` },
  { name: `.wasm gzip -9 <= ${kb(TARGET_GZ)} (fails in package.test.mjs)`, ok: gz <= TARGET_GZ, hard: false, value: kb(gz) },
  { name: `speed, inner loop >= ${TARGET_INNER}x native`, ok: ratioWasm >= TARGET_INNER, hard: false, value: `${ratioWasm.toFixed(2)}x` },
  { name: `speed, JS API >= ${TARGET_JS}x native`, ok: ratioJs >= TARGET_JS, hard: false, value: `${ratioJs.toFixed(2)}x` },
];
console.log(`biped-wasm ${version()} (${path.relative(root, wasmPath)})`);
console.log(`  size     .wasm ${bytes.length} B raw, ${kb(gz)} gzip -9, ${kb(br)} brotli; glue .js ${kb(js)} (${kb(jsGz)} gzip)`);
console.log(`  speed    nominal PD walk, ${SECONDS} s simulated in ${FRAME.toFixed(4)} s frames, best of ${REPEAT}, ${clock}:`);
const row = (label, r, note) => console.log(`           ${label.padEnd(16)} ${r.toFixed(0).padStart(6)} sim s per s${note}`);
row('native', natRate(nat), `  (best of ${nativeSpread})`);
row('wasm, JS API', rate(viaJs), `  (${ratioJs.toFixed(2)}x native; step(1/60) per frame, as the demo)`);
row('wasm, JS + draw', rate(viaJsDraw), `  (${ratioJsDraw.toFixed(2)}x native; step + drawState per frame)`);
row('wasm, advance', rate(viaAdvance), `  (${ratioAdvance.toFixed(2)}x native; advance(1/60), an event array per frame)`);
row('wasm, inner loop', rate(inWasm), `  (${ratioWasm.toFixed(2)}x native; the same Rust loop inside wasm)`);
console.log(`  golden   ${digest} in ${goldenMs.toFixed(0)} ms (committed ${committed})`);
let failed = false;
for (const c of checks) {
  const tag = c.ok ? (c.hard ? 'PASS' : 'MET ') : (c.hard ? 'FAIL' : 'MISS');
  if (!c.ok && c.hard) failed = true;
  console.log(`  ${tag}  ${c.name}: ${c.value}`);
}
fs.mkdirSync(path.join(root, 'tests/artifacts'), { recursive: true });
fs.writeFileSync(path.join(root, 'tests/artifacts/bench.json'), JSON.stringify({
  wasm_bytes: bytes.length, wasm_gzip: gz, wasm_brotli: br, js_bytes: js, js_gzip: jsGz,
  seconds: SECONDS, frame: FRAME, clock, native: nat, natives, wasm_js: { sim_per_s: rate(viaJs), ratio: ratioJs },
  wasm_js_draw: { sim_per_s: rate(viaJsDraw), ratio: ratioJsDraw },
  wasm_advance: { sim_per_s: rate(viaAdvance), ratio: ratioAdvance },
  wasm_inner: { sim_per_s: rate(inWasm), ratio: ratioWasm }, golden: { digest, committed, ms: goldenMs },
  checks,
}, null, 2) + '\n');
process.exit(failed ? 1 : 0);
