#!/usr/bin/env bash
# scripts/setup.sh — install what biped-rl needs on a fresh Debian 12 machine (Rust via rustup,
# Python 3.11, Node 20 already present). Idempotent: every component is checked first and
# installed only when missing, so a second run takes a few seconds.
#
# Usage: scripts/setup.sh [--for main|test] [--verify]
#   --for main  what the main job (scripts/reproduce.sh) needs: the CLI, the FMUs for every
#               platform (libclang for the FMI bindings, the win64 and aarch64 Rust targets and
#               cross linkers) and the web package (wasm32 target, wasm-bindgen CLI, binaryen's
#               wasm-opt from npm).
#   --for test  (default) also what only the tests need: rustfmt and clippy, Chromium and its
#               driver, wine and qemu-user with the wine prefix, the npm test tools and the
#               Python packages of python/requirements.txt.
#   --verify    also run the headless-Chromium smoke test (test set-up only; it runs anyway after
#               chromium or the npm packages were installed by this run).
#
# Only the package registries are used (apt, crates.io, PyPI, npm); nothing downloads a
# prebuilt binary or a browser build of its own.
set -euo pipefail

# Pinned wasm-bindgen CLI. MUST match the `wasm-bindgen` crate version in Cargo.toml
# (workspace.dependencies); the CLI rejects .wasm files made by another crate version. It is
# built from scripts/wasm-bindgen-cli (its Cargo.lock holds every dependency's version).
WASM_BINDGEN_VERSION="0.2.130"

# The main job: bindgen for the FMI headers, the FMU zip, and the cross linkers of the win64 and
# aarch64 FMU binaries (`cargo xtask fmu` builds every platform).
APT_MAIN=(libclang-dev clang zip unzip pkg-config gcc-mingw-w64-x86-64 gcc-aarch64-linux-gnu libc6-dev-arm64-cross)
# Tests only: the browser tests, the emulators that run the win64 and aarch64 binaries, and a
# virtual display (Xvfb) on which the Gym env's "human" render mode opens its window.
APT_TEST=(chromium chromium-driver wine64 qemu-user xvfb)
RUST_TARGETS=(wasm32-unknown-unknown x86_64-pc-windows-gnu aarch64-unknown-linux-gnu)
RUST_COMPONENTS_TEST=(rustfmt clippy)
PY_IMPORTS=(fmpy libcosimpy distributed gymnasium pytest pyarrow matplotlib)
CHROMIUM=/usr/bin/chromium

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WEB_DIR="$ROOT/tests/web"
PY_REQ="$ROOT/python/requirements.txt"

VERIFY=0
PURPOSE=test
while [ "$#" -gt 0 ]; do
  case "$1" in
    --verify) VERIFY=1 ;;
    --for)
      [ "$#" -ge 2 ] || { echo "setup.sh: --for needs main or test" >&2; exit 2; }
      PURPOSE="$2"; shift ;;
    --for=*) PURPOSE="${1#--for=}" ;;
    -h|--help) sed -n '2,19p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "setup.sh: unknown argument: $1" >&2; exit 2 ;;
  esac
  shift
done
case "$PURPOSE" in
  main) APT_PACKAGES=("${APT_MAIN[@]}"); RUST_COMPONENTS=() ;;
  test) APT_PACKAGES=("${APT_MAIN[@]}" "${APT_TEST[@]}"); RUST_COMPONENTS=("${RUST_COMPONENTS_TEST[@]}") ;;
  *) echo "setup.sh: --for takes main or test, not '$PURPOSE'" >&2; exit 2 ;;
esac
[ "$VERIFY" -eq 0 ] || [ "$PURPOSE" = test ] || { echo "setup.sh: --verify needs the test set-up (Chromium)" >&2; exit 2; }

START_NS=$(date +%s%N)
INSTALLED=()          # components installed/changed by this run
BROWSER_CHANGED=0     # run the browser smoke test when chromium or npm deps changed

log() { printf '[setup] %-13s %s\n' "$1:" "$2"; }
die() { printf '[setup] ERROR: %s\n' "$*" >&2; exit 1; }

SUDO=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || die "not root and sudo is missing"
  SUDO=(sudo)
fi

cd "$ROOT"   # so rustup honours a rust-toolchain.toml, should the repo get one

# ---------------------------------------------------------------- 1. apt
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  log apt "ok (${APT_PACKAGES[*]})"
else
  log apt "installing ${missing[*]}"
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  INSTALLED+=(apt)
  case " ${missing[*]} " in *" chromium "*) BROWSER_CHANGED=1 ;; esac
  log apt "installed ${missing[*]}"
fi
[ "$PURPOSE" = main ] || [ -x "$CHROMIUM" ] || die "$CHROMIUM not found after installing chromium"

# ---------------------------------------------------------------- 2. rustup
if ! command -v rustup >/dev/null 2>&1 && [ -f "$HOME/.cargo/env" ]; then
  # shellcheck disable=SC1091
  . "$HOME/.cargo/env"
fi
command -v rustup >/dev/null 2>&1 || die "rustup not found (this machine kind ships Rust via rustup)"
installed_targets="$(rustup target list --installed)"
installed_components="$(rustup component list --installed)"
rust_added=()
for t in "${RUST_TARGETS[@]}"; do
  grep -qx "$t" <<<"$installed_targets" || { rustup target add "$t" >/dev/null 2>&1; rust_added+=("$t"); }
done
for c in ${RUST_COMPONENTS[@]+"${RUST_COMPONENTS[@]}"}; do
  grep -q "^$c-" <<<"$installed_components" || { rustup component add "$c" >/dev/null 2>&1; rust_added+=("$c"); }
done
if [ "${#rust_added[@]}" -eq 0 ]; then
  wanted="${RUST_TARGETS[*]}${RUST_COMPONENTS[*]+ ${RUST_COMPONENTS[*]}}"
  log rustup "ok ($(rustc --version | cut -d' ' -f2); $wanted)"
else
  INSTALLED+=(rustup)
  log rustup "added ${rust_added[*]}"
fi

# ---------------------------------------------------------------- 3. wasm-bindgen-cli
grep -qx "wasm-bindgen-cli = { version = \"=$WASM_BINDGEN_VERSION\", default-features = false }" \
  "$ROOT/scripts/wasm-bindgen-cli/Cargo.toml" || die "scripts/wasm-bindgen-cli/Cargo.toml does not pin wasm-bindgen-cli =$WASM_BINDGEN_VERSION"
wb_version() { command -v wasm-bindgen >/dev/null 2>&1 && wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true; }
have="$(wb_version)"
if [ "$have" = "$WASM_BINDGEN_VERSION" ]; then
  log wasm-bindgen "ok ($WASM_BINDGEN_VERSION)"
else
  log wasm-bindgen "have '${have:-none}', installing $WASM_BINDGEN_VERSION (cargo build, ~3-4 min)"
  # The CLI crate's own Cargo.lock pins a webpki-roots release crates.io no longer serves, so
  # `cargo install wasm-bindgen-cli --locked` cannot resolve; scripts/wasm-bindgen-cli builds the
  # same binaries from crates.io with a committed lock instead (no TLS: the CLI talks only to a
  # local WebDriver). --force: it replaces binaries of another version or install.
  wb_log="$(mktemp)"
  cargo install --locked --force --path "$ROOT/scripts/wasm-bindgen-cli" >"$wb_log" 2>&1 ||
    { tail -30 "$wb_log" >&2; rm -f "$wb_log"; die "cargo install --locked --path scripts/wasm-bindgen-cli failed"; }
  rm -f "$wb_log"
  have="$(wb_version)"
  [ "$have" = "$WASM_BINDGEN_VERSION" ] || die "wasm-bindgen on PATH is '$have' ($(command -v wasm-bindgen)), want $WASM_BINDGEN_VERSION"
  INSTALLED+=(wasm-bindgen)
  log wasm-bindgen "installed $WASM_BINDGEN_VERSION"
fi

# ---------------------------------------------------------------- 4. npm (tests/web)
# One lock file for both purposes: `cargo xtask wasm` runs binaryen's wasm-opt from it; the
# other packages (playwright-core, publint, @arethetypeswrong/cli) are small and test-only.
npm_state() {
  # prints "ok" when every devDependency in package.json is installed at its pinned version
  node -e '
    const fs = require("fs"), path = require("path"), dir = process.argv[1];
    const deps = require(path.join(dir, "package.json")).devDependencies || {};
    for (const [name, want] of Object.entries(deps)) {
      try {
        const got = JSON.parse(fs.readFileSync(path.join(dir, "node_modules", name, "package.json"))).version;
        if (got !== want) { console.log(name + "@" + got + "!=" + want); process.exit(0); }
      } catch (e) { console.log(name + " missing"); process.exit(0); }
    }
    console.log("ok");' "$WEB_DIR"
}
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || die "node/npm not found"
[ -f "$WEB_DIR/package.json" ] || die "$WEB_DIR/package.json missing"
state="$(npm_state)"
if [ "$state" = "ok" ] && [ -x "$WEB_DIR/node_modules/.bin/wasm-opt" ]; then
  npm_msg="ok"
else
  log npm "$state; installing"
  if [ -f "$WEB_DIR/package-lock.json" ]; then
    (cd "$WEB_DIR" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  else
    (cd "$WEB_DIR" && npm install --no-audit --no-fund --loglevel=error >/dev/null)
  fi
  [ "$(npm_state)" = "ok" ] || die "npm install did not produce the pinned versions"
  INSTALLED+=(npm); BROWSER_CHANGED=1
  npm_msg="installed"
fi
wasm_opt_v="$("$WEB_DIR/node_modules/.bin/wasm-opt" --version)" || die "tests/web/node_modules/.bin/wasm-opt --version failed"
log npm "$npm_msg (playwright-core, publint, @arethetypeswrong/cli, binaryen: $wasm_opt_v)"

if [ "$PURPOSE" = test ]; then
# ---------------------------------------------------------------- 5. Python
py_check() {
  # exit 0 when every module imports and every pin in requirements.txt is the installed version
  python3 - "$PY_REQ" "${PY_IMPORTS[@]}" <<'EOF'
import importlib, importlib.metadata as md, re, sys
req, mods = sys.argv[1], sys.argv[2:]
bad = []
for m in mods:
    try:
        importlib.import_module(m)
    except Exception as e:
        bad.append(f"import {m}: {e.__class__.__name__}")
try:
    from libcosimpy._internal import libcosimc
    libcosimc()  # loads the bundled libcosimc.so
except Exception as e:
    bad.append(f"libcosimc.so: {e}")
for line in open(req):
    line = line.split("#", 1)[0].strip()
    m = re.match(r"^([A-Za-z0-9_.-]+)(\[[^\]]*\])?==([^\s;]+)", line)
    if not m:
        continue
    try:
        got = md.version(m.group(1))
    except md.PackageNotFoundError:
        got = None
    if got != m.group(3):
        bad.append(f"{m.group(1)} {got}!={m.group(3)}")
if bad:
    print("; ".join(bad))
    sys.exit(1)
EOF
}
command -v python3 >/dev/null 2>&1 || die "python3 not found"
[ -f "$PY_REQ" ] || die "$PY_REQ missing"
if py_out="$(py_check 2>&1)"; then
  log python "ok ($(python3 -c 'import platform; print(platform.python_version())'); ${PY_IMPORTS[*]})"
else
  log python "${py_out:0:200}; installing"
  python3 -m pip install --disable-pip-version-check --root-user-action=ignore -q -r "$PY_REQ"
  py_out="$(py_check 2>&1)" || die "python check still fails after pip install: $py_out"
  INSTALLED+=(python)
  log python "installed $(grep -cE '^[A-Za-z].*==' "$PY_REQ") pinned requirements"
fi

# ---------------------------------------------------------------- 6. wine prefix (win64 tests)
# scripts/wine-run.sh runs the win64 test binaries in a private prefix. Wine 8 lacks
# bcryptprimitives.dll (Rust's std imports ProcessPrng from it), so a test-only shim built with
# mingw goes into the prefix; real Windows 10+ has the DLL, and no FMU ships the shim.
WINEPREFIX_DIR="${BIPED_WINEPREFIX:-$ROOT/target/wine-prefix}"
SHIM_SRC="$ROOT/scripts/wine/bcryptprimitives.c"
SHIM="$WINEPREFIX_DIR/drive_c/windows/system32/bcryptprimitives.dll"
if [ -f "$SHIM" ] && [ "$SHIM" -nt "$SHIM_SRC" ]; then
  log wine "ok ($WINEPREFIX_DIR, bcryptprimitives shim)"
else
  log wine "creating the prefix $WINEPREFIX_DIR and the bcryptprimitives shim"
  mkdir -p "$WINEPREFIX_DIR"
  WINEPREFIX="$WINEPREFIX_DIR" WINEDEBUG=-all /usr/lib/wine/wine64 wineboot --init >/dev/null 2>&1 ||
    die "wineboot --init failed for $WINEPREFIX_DIR"
  WINEPREFIX="$WINEPREFIX_DIR" /usr/lib/wine/wineserver -w 2>/dev/null || true
  x86_64-w64-mingw32-gcc -O2 -shared -o "$SHIM" "$SHIM_SRC" -ladvapi32 || die "building the bcryptprimitives shim failed"
  INSTALLED+=(wine)
  log wine "created"
fi
fi  # test-only: Python packages and the wine prefix

# ---------------------------------------------------------------- browser smoke test
if [ "$PURPOSE" = main ]; then
  log browser "not needed by the main job"
elif [ "$VERIFY" -eq 1 ] || [ "$BROWSER_CHANGED" -eq 1 ]; then
  smoke_dir="$(mktemp -d)"
  trap 'rm -rf "$smoke_dir"' EXIT
  cat >"$smoke_dir/smoke.cjs" <<'EOF'
const { chromium } = require(process.argv[2] + "/node_modules/playwright-core");
(async () => {
  const browser = await chromium.launch({ executablePath: process.argv[3], headless: true,
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"] });
  const page = await browser.newPage();
  await page.setContent("<script>document.title = typeof WebAssembly.instantiate</script>");
  console.log("Chromium " + browser.version() + ", WebAssembly: " + await page.title());
  await browser.close();
})().catch((e) => { console.error(e); process.exit(1); });
EOF
  smoke="$(timeout 60 node "$smoke_dir/smoke.cjs" "$WEB_DIR" "$CHROMIUM" 2>&1)" || die "headless Chromium smoke test failed: $smoke"
  log browser "ok ($smoke)"
else
  log browser "skipped (nothing changed; run with --verify to launch headless Chromium)"
fi

elapsed_ms=$(( ($(date +%s%N) - START_NS) / 1000000 ))
if [ "${#INSTALLED[@]}" -eq 0 ]; then
  changed="nothing installed"
else
  changed="installed: ${INSTALLED[*]}"
fi
if [ "$PURPOSE" = main ]; then parts="apt, rustup, wasm-bindgen $WASM_BINDGEN_VERSION, npm"; else parts="apt, rustup, wasm-bindgen $WASM_BINDGEN_VERSION, npm, python, wine"; fi
printf '[setup] done in %d.%03ds (for %s): %s all OK (%s)\n' \
  $((elapsed_ms / 1000)) $((elapsed_ms % 1000)) "$PURPOSE" "$parts" "$changed"
