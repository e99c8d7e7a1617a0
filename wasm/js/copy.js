// Copies f64 values out of the wasm memory into a caller's Float64Array without allocating
// (a cached view, re-made only when the memory grows and detaches it). Part of the biped-wasm package.
let view = null;

/** Returns the count copied, -1 if `out` is not a Float64Array, -2 if it is too short. */
export function copyF64(memory, ptr, len, out) {
  if (!(out instanceof Float64Array)) return -1;
  if (out.length < len) return -2;
  // Growing the memory detaches the old buffer, and a view of a detached buffer has length 0:
  // cheaper to test than reading `memory.buffer` on every call.
  if (view === null || view.length === 0) view = new Float64Array(memory.buffer);
  const base = ptr >>> 3;
  for (let i = 0; i < len; i++) out[i] = view[base + i];
  return len;
}
