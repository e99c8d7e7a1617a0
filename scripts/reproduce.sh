#!/usr/bin/env bash
# scripts/reproduce.sh — the main job: set up what is missing, reproduce every figure and claim of
# the paper into out/ (REPORT.md, summary.json, SVG figures, CSV/JSON data) with the sections beyond
# it (out/terrain/, out/beyond/), and build the FMU
# (dist/BipedWalker.fmu, dist/BipedWalker3.fmu) and the web package and demo (dist/web/).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
OUT="${1:-out}"
# Only what this job needs: no browser, emulator or Python test packages (those: --for test).
scripts/setup.sh --for main
# Beyond the paper: uneven-floor ceilings (docs/terrain.md) first, so that the report quotes them
# in its section "Uneven floors (beyond the paper)"; then the paper itself; then the table against
# tile coding (docs/beyond.md), a report of its own with its figures; at their default sizes.
cargo run --release -p biped-cli -- terrain --out "$OUT/terrain"
cargo run --release -p biped-cli -- reproduce --out "$OUT" --terrain "$OUT/terrain/terrain.json"
cargo run --release -p biped-cli -- beyond --out "$OUT/beyond"
cargo xtask fmu
cargo xtask wasm
printf '\n[reproduce] report: %s/REPORT.md (beyond it: terrain/, beyond/)  FMUs: dist/BipedWalker.fmu (FMI 2.0), dist/BipedWalker3.fmu (FMI 3.0)  demo: dist/web/index.html\n' "$OUT"
