#!/usr/bin/env bash
# scripts/wine-run.sh PROGRAM.exe [ARGS...] — cargo's runner for x86_64-pc-windows-gnu (see
# .cargo/config.toml): runs a Windows test binary under Debian's wine64 in a private prefix.
# Wine 8 lacks bcryptprimitives.dll (ProcessPrng, imported by Rust's std; real Windows 10+
# has it), so scripts/setup.sh puts a test-only shim DLL into the prefix.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export WINEPREFIX="${BIPED_WINEPREFIX:-$ROOT/target/wine-prefix}"
export WINEDEBUG="${WINEDEBUG:--all}"
WINE="$(command -v wine64 || echo /usr/lib/wine/wine64)"
[ -x "$WINE" ] || { echo "wine-run.sh: wine64 not found (scripts/setup.sh installs it)" >&2; exit 127; }
[ -f "$WINEPREFIX/drive_c/windows/system32/bcryptprimitives.dll" ] ||
  { echo "wine-run.sh: $WINEPREFIX lacks the bcryptprimitives shim; run scripts/setup.sh" >&2; exit 127; }
exec "$WINE" "$@"
