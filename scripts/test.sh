#!/usr/bin/env bash
# scripts/test.sh — set up what is missing, then run every test of biped-rl:
# formatting and lints, the Rust tests, the FMUs (FMI 2.0 and 3.0; built, validated and driven by
# fmpy, libcosimpy, Rust hosts and rust-fmi; the win64 binary under wine, the aarch64 one under
# qemu-user), the Python studies, and the wasm package (Node, headless Chromium, e2e).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
export CARGO_TERM_COLOR=never
# Tests that need a built artefact (the FMU, the CLI) fail when it is missing instead of skipping.
export BIPED_REQUIRE_ARTEFACTS=1
# The test run builds its release binaries without link-time optimisation: some forty test,
# example and fuzz binaries each link biped-core, and thin LTO re-optimises it into every one of
# them, which cost the run minutes. Results do not change (no fast-math: LTO and inlining keep
# IEEE results); the shipped artefacts of `scripts/reproduce.sh` keep the release profile's LTO,
# and the wasm build keeps its own profile's `lto = true`.
export CARGO_PROFILE_RELEASE_LTO=false

START=$(date +%s)
STEP_START=$START
STEP_NAME=""
STEP_TIMES=""
# Each step's wall time is printed when the next one starts and all of them at the end, so the
# CI time budget (20 minutes on a fresh clone) can be spent where it is measured. They are also
# an artefact of the run, written even when it fails: target/ci-timings.txt (seconds, a tab, the
# step) and target/ci-timings.json. No README or doc holds CI timings.
TIMINGS_TXT="$ROOT/target/ci-timings.txt"
TIMINGS_JSON="$ROOT/target/ci-timings.json"
mkdir -p "$ROOT/target"
: >"$TIMINGS_TXT"
step_done() {
  local now
  now=$(date +%s)
  if [ -n "$STEP_NAME" ]; then
    printf '[test] %4ds  %s\n' "$((now - STEP_START))" "$STEP_NAME"
    STEP_TIMES+="$(printf '%5ds  %s' "$((now - STEP_START))" "$STEP_NAME")"$'\n'
    printf '%d\t%s\n' "$((now - STEP_START))" "$STEP_NAME" >>"$TIMINGS_TXT"
  fi
  STEP_START=$now
}
# On exit, pass or fail: the step that was running is timed too and named as the failed one.
write_timings() {
  local status=$? failed=""
  if [ "$status" -ne 0 ] && [ -n "$STEP_NAME" ]; then failed="$STEP_NAME"; step_done; fi
  python3 - "$TIMINGS_TXT" "$TIMINGS_JSON" "$status" "$(($(date +%s) - START))" "$failed" <<'PY' || true
import json, sys
txt, out, status, total, failed = sys.argv[1:]
rows = [line.rstrip("\n").split("\t", 1) for line in open(txt, encoding="utf-8") if line.strip()]
report = {"passed": status == "0", "exit_status": int(status), "failed_step": failed or None,
          "total_seconds": int(total), "steps": [{"step": name, "seconds": int(sec)} for sec, name in rows]}
with open(out, "w", encoding="utf-8") as f:
    json.dump(report, f, indent=1, ensure_ascii=False)
PY
  printf '[test] step times written to %s and %s\n' "${TIMINGS_TXT#"$ROOT"/}" "${TIMINGS_JSON#"$ROOT"/}"
}
trap write_timings EXIT
step() {
  step_done
  STEP_NAME="$*"
  printf '\n==> %s\n' "$*"
}

step "set-up"
scripts/setup.sh --for test

step "formatting and lints"
cargo fmt --all --check
# The rust-fmi importer is linted in its own step below: in one invocation with the rest, its
# dependencies' features (syn, fmi-sys, log, libc, memchr) would be unified into the rest's checks.
cargo clippy --workspace --exclude biped-wasm --exclude biped-rust-importer --all-targets --release -- -D warnings
cargo clippy -p biped-wasm --target wasm32-unknown-unknown --all-targets --release -- -D warnings

step "Rust tests (core, CLI, xtask)"
cargo test --release -p biped-core -p biped-cli -p xtask

step "FMU: package (FMI 2.0 and 3.0, every platform), Rust hosts, fmpy and libcosimpy"
cargo xtask fmu
# Each Rust FMI 3.0 host run writes its 20 s trajectory here; the platforms are compared below.
TRAJECTORIES="$ROOT/target/trajectories"
rm -rf "$TRAJECTORIES"
export BIPED_TRAJECTORY_DIR="$TRAJECTORIES"
cargo test --release -p biped-fmu
# The fmpy and libcosimpy tests (one thread) run beside the fuzzing and the cross-platform steps
# below; their result is collected after those.
FMU_PYTEST_LOG="$ROOT/target/pytest-fmu.log"
python3 -m pytest -q tests/fmu >"$FMU_PYTEST_LOG" 2>&1 &
FMU_PYTEST=$!

step "FMU: rust-fmi (fmi 0.8 from crates.io) imports both packaged FMUs (tests/rust-importer)"
# A second, independent Rust host: its own unzip, schema and loader; the compatibility package's
# reference result bit for bit. Its crates (zip, url, chrono, ...) build at opt-level 0.
cargo clippy -p biped-rust-importer --all-targets --release -- -D warnings
cargo test --release -p biped-rust-importer

step "fuzzing: committed findings replayed, then every target for 3 s (scripts/fuzz.sh)"
scripts/fuzz.sh --seconds 3

step "FMU on win64 (wine) and aarch64 (qemu-user): golden digest, Rust hosts, 20 s bit for bit"
# The core without its rayon feature: the same build the FMU links, compiled once per target.
cargo test --release --target x86_64-pc-windows-gnu -p biped-core --no-default-features --test golden
# The host suites (the FMU's unit tests are platform-free logic, run natively above).
cargo test --release --target x86_64-pc-windows-gnu -p biped-fmu --test host --test host3 --test concurrency
cargo test --release --target aarch64-unknown-linux-gnu -p biped-core --no-default-features --test golden
cargo test --release --target aarch64-unknown-linux-gnu -p biped-fmu --test host3
for platform in x86_64-windows aarch64-linux; do
  cmp "$TRAJECTORIES/x86_64-linux.bin" "$TRAJECTORIES/$platform.bin" ||
    { echo "[test] the 20 s trajectory through the $platform binary differs from x86_64-linux" >&2; exit 1; }
done
echo "20 s trajectories through the x86_64-linux, x86_64-windows and aarch64-linux binaries: identical bits"
unset BIPED_TRAJECTORY_DIR

step "FMU: fmpy and libcosimpy (pytest, run beside the two steps above)"
if wait "$FMU_PYTEST"; then
  tail -n 3 "$FMU_PYTEST_LOG"
else
  cat "$FMU_PYTEST_LOG"
  echo "[test] the FMU pytest suite (tests/fmu) failed" >&2
  exit 1
fi

step "Python studies and Gymnasium environment (run beside the examples and the wasm steps)"
python3 -m pip install --disable-pip-version-check --root-user-action=ignore -q --no-deps -e python
# One thread and no cargo: it runs beside the next two steps; its result is collected after them.
PYTHON_PYTEST_LOG="$ROOT/target/pytest-python.log"
python3 -m pytest -q tests/python >"$PYTHON_PYTEST_LOG" 2>&1 &
PYTHON_PYTEST=$!

step "examples on tiny sizes"
python3 examples/fmu_step_down_study.py --heights 12 36 --stop 4
python3 examples/train_sarsa_gym.py --episodes 3 --explore-episodes 2
python3 -m biped_studies bench --kind gym --steps 2000
cargo run --release -q -p biped-fmu --example bench_do_step -- --stop 1 --repeat 1
# Endurance shortened (full size: no arguments): fails on lost memory, a fall, a miscounted heel
# strike, energy drift beyond 10 rtol, or a non-finite Q-table.
cargo run --release -q -p biped-fmu --example endurance -- --cycles 2000 --seconds 20000 --trials 2000 --check

step "wasm package and demo: Node, headless Chromium, build, end-to-end, size"
tests/web/run.sh --no-bench

step "README quick starts: every fenced block of README.md run (scripts/readme_blocks.py)"
# Now that the FMUs (dist/), the web package (dist/web/pkg) and the Python package exist: the
# fmpy and Gymnasium blocks with python3, the CLI block with bash -e, the page in headless Chromium.
python3 scripts/readme_blocks.py README.md

step "Python studies and Gymnasium environment (pytest, run beside the two steps above)"
if wait "$PYTHON_PYTEST"; then
  tail -n 3 "$PYTHON_PYTEST_LOG"
else
  cat "$PYTHON_PYTEST_LOG"
  echo "[test] the Python studies suite (tests/python) failed" >&2
  exit 1
fi

step "wasm benchmark: size, speed ratios to native, determinism (tests/web/bench.mjs)"
# After the background suites, so that native and wasm are timed on a quiet machine. The speed
# ratios are figures; the golden digest and the heel strikes fail the run.
node tests/web/bench.mjs

step_done
printf '\n[test] wall time per step:\n%s' "$STEP_TIMES"
printf '\n[test] all passed in %ds\n' "$(( $(date +%s) - START ))"
