#!/usr/bin/env bash
# The web test suite of biped-rl, one step per line:
#   1. native: the determinism reference (core/tests/golden.rs) and that wasm/src/types.d.ts is
#      what the generator writes from the serde types (biped-wasm's unit tests)
#   2. wasm-bindgen-test suite (wasm/tests/web.rs) under Node
#   3. the same suite in headless Chromium (chromedriver + wasm/webdriver.json)
#   4. cargo xtask wasm -> dist/web (package + demo)           [skipped with --no-build]
#   5. the built package (package.test.mjs): its manifest, publint and attw, the generated
#      TypeScript declarations (tsc), gzip size <= 175 KB (the ceiling) and the golden digest
#      (both fail the run), errors that are never traps, exact snapshots and policies, the linear
#      agent's weights equal to a native run's (wasm/examples/native_training.rs)
#      then the push-off (push_off.test.mjs): setPushOff against the native core
#      (fmu/examples/native_trajectory.rs) and its refusals
#   6. the example page outside wasm/www, using the package through its exports (example.test.mjs)
#   7. the demo end to end in headless Chromium (e2e.mjs; screenshots in tests/artifacts/)
#   8. the benchmark (bench.mjs): size and speed figures, ratios to native measured in the same
#      run (printed, never a failure), determinism of the shipped .wasm      [skipped with --no-bench]
#
# usage: tests/web/run.sh [--no-build] [--no-bench] [--small]
#   --no-build  test the existing dist/web
#   --no-bench  leave the benchmark to the caller (scripts/test.sh runs it once the suites it
#               runs in the background are done, so that it measures a quiet machine)
#   --small     also build the size-tuned package (dist/web-small) and benchmark it
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
build=1 bench=1 small=0
for a in "$@"; do
  case "$a" in
    --no-build) build=0 ;;
    --no-bench) bench=0 ;;
    --small) small=1 ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "unknown option $a (try --help)" >&2; exit 2 ;;
  esac
done

need() { command -v "$1" >/dev/null 2>&1 || { echo "missing $1: run scripts/setup.sh" >&2; exit 2; }; }
need cargo; need node; need wasm-bindgen-test-runner
[ -x /usr/bin/chromedriver ] || { echo "missing /usr/bin/chromedriver: run scripts/setup.sh" >&2; exit 2; }
[ -d tests/web/node_modules/playwright-core ] || { echo "missing tests/web/node_modules: run scripts/setup.sh (npm ci)" >&2; exit 2; }

export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner
results=()
step() {
  local name="$1"; shift
  local t0=$SECONDS
  echo "==> $name"
  if "$@"; then
    results+=("ok    $name ($((SECONDS - t0)) s)")
  else
    results+=("FAIL  $name ($((SECONDS - t0)) s)")
    printf '%s\n' "${results[@]}"
    exit 1
  fi
}

step "native: golden digest (core/tests/golden.rs)" cargo test -q --release -p biped-core --test golden -- --nocapture
step "native: generated TypeScript declarations are current (biped-wasm)" cargo test -q -p biped-wasm --lib
step "wasm-bindgen-test under Node" cargo test -p biped-wasm --target wasm32-unknown-unknown
step "wasm-bindgen-test in headless Chromium" env WASM_BINDGEN_USE_BROWSER=1 CHROMEDRIVER=/usr/bin/chromedriver \
  WASM_BINDGEN_TEST_WEBDRIVER_JSON="$root/wasm/webdriver.json" \
  cargo test -p biped-wasm --target wasm32-unknown-unknown
if [ "$build" = 1 ]; then
  step "cargo xtask wasm" cargo xtask wasm
fi
step "package: manifest, publint, attw, types, size, golden, errors, snapshots" node --test tests/web/package.test.mjs
step "push-off through the package (setPushOff)" node --test tests/web/push_off.test.mjs
step "example page through the package's exports" node --test tests/web/example.test.mjs
step "demo end to end (headless Chromium)" node --test tests/web/e2e.mjs
if [ "$bench" = 1 ]; then
  step "benchmark: size and speed figures, determinism (bench.mjs)" node tests/web/bench.mjs
fi
if [ "$small" = 1 ]; then
  step "cargo xtask wasm --small" cargo xtask wasm --small --no-policy --out dist/web-small
  step "benchmark of the size-tuned build" node tests/web/bench.mjs --pkg dist/web-small/pkg
fi
echo
printf '%s\n' "${results[@]}"
