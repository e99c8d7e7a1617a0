//! The `wasm` task: builds `dist/web/` — the npm-style package `dist/web/pkg/` (biped-wasm through
//! wasm-bindgen and binaryen's wasm-opt) and the demo page (`wasm/www/`) with a trained policy.
//!
//! Tools: the wasm-bindgen CLI at exactly the version of the `wasm-bindgen` crate pinned in the
//! root Cargo.toml, and `wasm-opt` from the npm `binaryen` package in `tests/web/node_modules`
//! (both installed by `scripts/setup.sh`; Debian's binaryen package is not used).

use crate::command;
use biped_core::sim::golden::GOLDEN_DIGEST;
use biped_core::study::experiments::{check_policy, default_policy};
use biped_core::SimConfig;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Seed of the Fig. 9 protocol whose best experiment's policy the demo ships (learned mode).
pub const POLICY_SEED: u64 = 1;
/// Cargo profile and wasm-opt level of the default (speed-tuned) build; it fits the 150 KB gzip
/// budget. With SIMD on (`.cargo/config.toml`) `-O3` is a few per cent faster than `-O2`.
const SPEED_BUILD: (&str, &str) = ("wasm-release", "-O3");
/// Cargo profile and wasm-opt level of the `--small` (size-tuned, slower) build. `-O1` gives the
/// smallest *gzipped* module: `-Oz` shrinks the raw file further but it then compresses worse.
const SMALL_BUILD: (&str, &str) = ("wasm-small", "-O1");
/// Step-down heights the shipped policy is checked against for the build report, m.
const CHECK_HEIGHTS_MM: [u32; 8] = [12, 16, 20, 24, 28, 32, 36, 40];

const USAGE: &str = "usage: cargo xtask wasm [--out DIR] [--small | --dev] [--no-opt] [--no-policy]
  --out DIR    output directory (default: dist/web)
  --small      tune for size instead of speed (opt-level \"z\" but for the physics: about 136 KB
               gzipped instead of 138 KB; slower through the JS API)
  --dev        debug build, no wasm-opt (quick to build, large and slow)
  --no-opt     skip wasm-opt
  --no-policy  do not train the demo's policy (the page then learns in-page only)";

struct Options {
    out: PathBuf,
    dev: bool,
    small: bool,
    opt: bool,
    policy: bool,
}

fn parse(args: &[String], root: &Path) -> Result<Option<Options>, String> {
    let mut o = Options { out: root.join("dist/web"), dev: false, small: false, opt: true, policy: true };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => {
                let dir = it.next().ok_or("--out needs a directory")?;
                o.out = root.join(dir);
            }
            "--dev" => {
                o.dev = true;
                o.opt = false;
            }
            "--small" => o.small = true,
            "--no-opt" => o.opt = false,
            "--no-policy" => o.policy = false,
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(None);
            }
            other => return Err(format!("unknown option `{other}`\n{USAGE}")),
        }
    }
    if o.dev && o.small {
        return Err("--dev and --small exclude each other".into());
    }
    Ok(Some(o))
}

/// Runs the task with its command-line arguments.
pub fn run(args: &[String]) -> Result<(), String> {
    let started = Instant::now();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let (root, target_dir) = command::workspace_dirs(&cargo)?;
    let Some(opts) = parse(args, &root)? else { return Ok(()) };

    let version = pinned_wasm_bindgen(&root)?;
    check_wasm_bindgen(&version)?;
    let wasm_opt = root.join("tests/web/node_modules/.bin/wasm-opt");
    if opts.opt && !wasm_opt.exists() {
        return Err(format!(
            "{} not found: install the npm tools with `npm ci --prefix tests/web` (or run scripts/setup.sh); \
             Debian's binaryen is not used",
            wasm_opt.display()
        ));
    }

    // 1. The wasm module.
    let (profile, opt_level) = if opts.dev {
        ("dev", "")
    } else if opts.small {
        SMALL_BUILD
    } else {
        SPEED_BUILD
    };
    println!("[1/5] cargo build -p biped-wasm --target wasm32-unknown-unknown --profile {profile}");
    command::run(
        Command::new(&cargo)
            .current_dir(&root)
            .args(["build", "-p", "biped-wasm", "--target", "wasm32-unknown-unknown"])
            .args(["--profile", profile]),
        "cargo build",
    )?;
    let dir = if opts.dev { "debug" } else { profile };
    let wasm = target_dir.join("wasm32-unknown-unknown").join(dir).join("biped_wasm.wasm");
    if !wasm.exists() {
        return Err(format!("the build did not produce {}", wasm.display()));
    }

    // 2. JS bindings and TypeScript declarations.
    let pkg = opts.out.join("pkg");
    if pkg.exists() {
        fs::remove_dir_all(&pkg).map_err(|e| format!("cannot clear {}: {e}", pkg.display()))?;
    }
    println!("[2/5] wasm-bindgen {version} --target web -> {}", rel(&root, &pkg));
    let mut bindgen = Command::new("wasm-bindgen");
    bindgen.args(["--target", "web", "--out-name", "biped_wasm", "--out-dir"]).arg(&pkg).arg(&wasm);
    if !opts.dev {
        bindgen.args(["--remove-name-section", "--remove-producers-section"]);
    }
    command::run(&mut bindgen, "wasm-bindgen")?;
    let bg = pkg.join("biped_wasm_bg.wasm");
    let raw_size = file_size(&bg)?;

    // 3. Size optimisation.
    if opts.opt {
        println!("[3/5] wasm-opt {opt_level} ({raw_size} bytes before)");
        let tmp = pkg.join("biped_wasm_bg.opt.wasm");
        let mut cmd = Command::new(&wasm_opt);
        cmd.arg(opt_level).args(["--strip-debug", "--strip-producers"]).arg(&bg).arg("-o").arg(&tmp);
        command::run(&mut cmd, "wasm-opt")?;
        fs::rename(&tmp, &bg).map_err(|e| format!("cannot replace {}: {e}", bg.display()))?;
    } else {
        println!("[3/5] wasm-opt skipped");
    }
    // The package's own modules (the worker entry and its types) next to the generated glue.
    copy_dir(&root.join("wasm/package"), &pkg)?;
    write_package_json(&root, &pkg)?;
    copy_file(&root.join("wasm/README.md"), &pkg.join("README.md"))?;

    // 4. The demo page.
    println!("[4/5] demo page wasm/www -> {}", rel(&root, &opts.out));
    copy_dir(&root.join("wasm/www"), &opts.out)?;

    // 5. The trained policies of the demo's learned mode: the paper's walker (`policy.json`) and
    // the recommended variant (`recommended.json`, `policy_recommended.json`), its default.
    let policy_path = opts.out.join("policy.json");
    let mut report = serde_json::json!({
        "package": "biped-wasm",
        "version": env!("CARGO_PKG_VERSION"),
        "profile": profile,
        "wasm_opt": if opts.opt { opt_level } else { "none" },
        "wasm_bytes": file_size(&bg)?,
        "golden_digest": GOLDEN_DIGEST,
    });
    if opts.policy {
        println!("[5/5] default policy (Fig. 9 protocol, seed {POLICY_SEED}: 20 x 150 trials, best experiment)");
        let t = Instant::now();
        let q = default_policy(POLICY_SEED).map_err(|e| format!("default_policy: {e}"))?;
        let heights: Vec<f64> = CHECK_HEIGHTS_MM.iter().map(|mm| f64::from(*mm) * 1e-3).collect();
        let check =
            check_policy(&SimConfig::default(), Some(&q), &heights).map_err(|e| format!("check_policy: {e}"))?;
        let survived: Vec<u32> =
            CHECK_HEIGHTS_MM.iter().zip(&check.survived).filter(|(_, s)| **s).map(|(mm, _)| *mm).collect();
        let json = q.to_json().map_err(|e| format!("policy JSON: {e}"))?;
        fs::write(&policy_path, json).map_err(|e| format!("cannot write {}: {e}", policy_path.display()))?;
        println!("      {:.1} s; greedy policy overcomes {survived:?} mm", t.elapsed().as_secs_f64());
        report["policy"] =
            serde_json::json!({ "seed": POLICY_SEED, "survives_mm": survived, "checked_mm": CHECK_HEIGHTS_MM });
        // The page's default walker: the recommended variant (its configuration and policy).
        crate::fmu::write_recommended(&opts.out, POLICY_SEED)?;
    } else {
        println!("[5/5] policy skipped (the demo learns in-page)");
        for name in ["policy.json", "policy_recommended.json", "recommended.json"] {
            let path = opts.out.join(name);
            if path.exists() {
                fs::remove_file(&path).map_err(|e| format!("cannot remove {}: {e}", path.display()))?;
            }
        }
    }
    let build_json = opts.out.join("build.json");
    let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    fs::write(&build_json, text + "\n").map_err(|e| format!("cannot write {}: {e}", build_json.display()))?;

    let size = file_size(&bg)?;
    println!(
        "done in {:.1} s: {} ({size} bytes{}), demo in {}\n  serve: python3 -m http.server -d {} 8000 --bind 127.0.0.1",
        started.elapsed().as_secs_f64(),
        rel(&root, &bg),
        gzip_size(&bg).map(|g| format!(", {g} gzipped")).unwrap_or_default(),
        rel(&root, &opts.out),
        rel(&root, &opts.out),
    );
    Ok(())
}

/// The exact version pinned as `wasm-bindgen = "=X.Y.Z"` in the root Cargo.toml.
fn pinned_wasm_bindgen(root: &Path) -> Result<String, String> {
    let text = fs::read_to_string(root.join("Cargo.toml")).map_err(|e| format!("cannot read Cargo.toml: {e}"))?;
    text.lines()
        .filter_map(|l| l.trim().strip_prefix("wasm-bindgen = \"="))
        .find_map(|rest| rest.split('"').next().map(str::to_string))
        .ok_or_else(|| "the root Cargo.toml must pin `wasm-bindgen = \"=X.Y.Z\"` in [workspace.dependencies]".into())
}

fn check_wasm_bindgen(version: &str) -> Result<(), String> {
    let install = format!(
        "install it with `cargo install wasm-bindgen-cli --version ={version} --no-default-features` \
         (or run scripts/setup.sh)"
    );
    let out = Command::new("wasm-bindgen")
        .arg("--version")
        .output()
        .map_err(|_| format!("the wasm-bindgen CLI is not on PATH: {install}"))?;
    let found = String::from_utf8_lossy(&out.stdout).trim().to_string();
    if found != format!("wasm-bindgen {version}") {
        return Err(format!(
            "`wasm-bindgen --version` says `{found}`, but the wasm-bindgen crate is pinned to {version} and the two \
             must match: {install}"
        ));
    }
    Ok(())
}

/// `pkg/package.json` from the manifest `wasm/package/package.json` (kept in source, so that the
/// order of the export conditions is the one written: `types` first, `default` last), with the
/// workspace version.
fn write_package_json(root: &Path, pkg: &Path) -> Result<(), String> {
    const PLACEHOLDER: &str = "\"version\": \"0.0.0-workspace\"";
    let source = root.join("wasm/package/package.json");
    let text = fs::read_to_string(&source).map_err(|e| format!("cannot read {}: {e}", rel(root, &source)))?;
    if !text.contains(PLACEHOLDER) {
        return Err(format!("{} must hold {PLACEHOLDER} (the workspace version goes there)", rel(root, &source)));
    }
    let text = text.replace(PLACEHOLDER, &format!("\"version\": \"{}\"", env!("CARGO_PKG_VERSION")));
    let path = pkg.join("package.json");
    fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", rel(root, &path)))
}

fn file_size(p: &Path) -> Result<u64, String> {
    fs::metadata(p).map(|m| m.len()).map_err(|e| format!("cannot stat {}: {e}", p.display()))
}

/// Gzip -9 size through the system `gzip`, if there is one (informational).
fn gzip_size(p: &Path) -> Option<u64> {
    let out = Command::new("gzip").arg("-9c").arg(p).output().ok()?;
    out.status.success().then_some(out.stdout.len() as u64)
}

fn copy_file(from: &Path, to: &Path) -> Result<(), String> {
    fs::copy(from, to).map(|_| ()).map_err(|e| format!("cannot copy {} to {}: {e}", from.display(), to.display()))
}

/// Copies the files of `from` (recursively) into `to`.
fn copy_dir(from: &Path, to: &Path) -> Result<(), String> {
    fs::create_dir_all(to).map_err(|e| format!("cannot create {}: {e}", to.display()))?;
    let entries = fs::read_dir(from).map_err(|e| format!("cannot read {}: {e}", from.display()))?;
    for entry in entries {
        let entry = entry.map_err(|e| e.to_string())?;
        let path = entry.path();
        let dest = to.join(entry.file_name());
        if path.is_dir() {
            copy_dir(&path, &dest)?;
        } else {
            copy_file(&path, &dest)?;
        }
    }
    Ok(())
}

fn rel(root: &Path, p: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}
