#!/usr/bin/env bash
# scripts/fuzz.sh [--seconds N] [biped-fuzz options] — builds the fuzzer (fuzz/, stable Rust) and
# runs every target for N seconds each (default 10), printing executions, refusals, acceptances
# and findings per target. Exit status 1 when a property was violated (findings are written to
# fuzz/findings/<target>/; once fixed, copy them to fuzz/regressions/<target>/).
# Options: --target NAME (repeatable), --seed S, --max-executions N; see `--help`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
cargo build --release -q -p biped-fuzz
exec "${CARGO_TARGET_DIR:-target}/release/biped-fuzz" "$@"
