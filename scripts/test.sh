#!/usr/bin/env bash
# scripts/test.sh — set up what is missing, then run every test of biped-rl:
# formatting and lints, the Rust tests, the FMU (built, validated and driven by fmpy, libcosimpy
# and a Rust host), the Python studies, and the wasm package (Node, headless Chromium, e2e).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
export CARGO_TERM_COLOR=never
# Tests that need a built artefact (the FMU, the CLI) fail when it is missing instead of skipping.
export BIPED_REQUIRE_ARTEFACTS=1

step() { printf '\n==> %s\n' "$*"; }
START=$(date +%s)

step "set-up"
scripts/setup.sh

step "formatting and lints"
cargo fmt --all --check
cargo clippy --workspace --exclude biped-wasm --all-targets --release -- -D warnings
cargo clippy -p biped-wasm --target wasm32-unknown-unknown --all-targets --release -- -D warnings

step "Rust tests (core, CLI, xtask)"
cargo test --release -p biped-core -p biped-cli -p xtask

step "FMU: package, Rust host, fmpy and libcosimpy"
cargo xtask fmu
cargo test --release -p biped-fmu
python3 -m pytest -q tests/fmu

step "Python studies and Gymnasium environment"
python3 -m pip install --disable-pip-version-check --root-user-action=ignore -q --no-deps -e python
python3 -m pytest -q tests/python

step "examples on tiny sizes"
python3 examples/fmu_step_down_study.py --heights 12 36 --stop 4
python3 examples/train_sarsa_gym.py --episodes 3 --explore-episodes 2
python3 -m biped_studies bench --kind gym --steps 2000
cargo run --release -q -p biped-fmu --example bench_do_step -- --stop 1 --repeat 1

step "wasm package and demo: Node, headless Chromium, build, end-to-end, size and speed"
tests/web/run.sh

printf '\n[test] all passed in %ds\n' "$(( $(date +%s) - START ))"
