// The native side of the web tests' determinism checks: a training request run natively by
// `wasm/examples/native_training.rs` (the worker's schedule, the same core), and the digest both
// sides compare: 64-bit FNV-1a (biped_core::util::hash) over the little-endian bits of a
// policy's values, in their order in memory (row after row).
import { execFileSync } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');

/**
 * Trains `request` ({ config, trials, exploreTrials?, epsilon? }, as `startTraining` takes it)
 * natively; returns { policy, digest, values, p_curve }. A debug build: the floating-point
 * results are the release build's, bit for bit (no fast-math, libm for the transcendentals).
 */
export function nativeTraining(request) {
  const cargo = process.env.CARGO ?? 'cargo';
  const out = execFileSync(cargo, ['run', '--quiet', '-p', 'biped-wasm', '--example', 'native_training'],
    { cwd: root, input: JSON.stringify(request), encoding: 'utf8', maxBuffer: 256 << 20, stdio: ['pipe', 'pipe', 'inherit'] });
  return JSON.parse(out);
}

/** The values of a policy JSON (a Q-table or linear weights), flattened in memory order. */
export function policyValues(json) {
  const values = JSON.parse(json).values.flat(Infinity);
  if (!values.every(Number.isFinite)) throw new Error('a policy value is not a finite number');
  return values;
}

/** FNV-1a 64 over the little-endian bits of `values` (f64), as 16 hex digits. */
export function digestOf(values) {
  const bytes = new Uint8Array(8 * values.length);
  const view = new DataView(bytes.buffer);
  values.forEach((v, i) => view.setFloat64(8 * i, v, true));
  const prime = 0x100000001b3n, mask = (1n << 64n) - 1n;
  let h = 0xcbf29ce484222325n;
  for (const b of bytes) h = ((h ^ BigInt(b)) * prime) & mask;
  return h.toString(16).padStart(16, '0');
}
