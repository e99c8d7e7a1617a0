//! The `fmu` task: builds `biped-fmu` (release) and packages `dist/BipedWalker.fmu`.
//!
//! ```text
//! cargo xtask fmu [--out PATH] [--policy Q_TABLE.json] [--policy-seed N]
//! cargo xtask fmu --write-model-description
//! ```

use std::path::{Path, PathBuf};
use std::process::Command;

const MODEL_IDENTIFIER: &str = "BipedWalker";
/// Base seed of the Fig. 9 protocol whose best policy is shipped.
const DEFAULT_POLICY_SEED: u64 = 1;

/// THE place that decides which policy is shipped in `resources/policy.json` (Q-table JSON).
fn shipped_policy_json(seed: u64) -> Result<String, String> {
    let q = biped_core::experiments::default_policy(seed).map_err(|e| format!("training the default policy: {e}"))?;
    q.to_json().map_err(|e| format!("writing the default policy: {e}"))
}

/// The recommended variant's policy (`resources/policy_recommended.json`) and the configuration
/// it needs (`resources/recommended.json`, a `SimConfig`), chosen by the scenario and all-heights
/// checks (`biped_core::study::shipped_policy`).
pub(crate) fn write_recommended(res_dir: &Path, seed: u64) -> Result<(), String> {
    let t0 = std::time::Instant::now();
    let v = biped_core::study::shipped_variant();
    let shipped = biped_core::study::shipped_policy(&v, seed)
        .map_err(|e| format!("training the recommended policy: {e}"))?
        .ok_or_else(|| {
            format!(
                "no experiment of `{}` (seed {seed}) walks the scenario and overcomes 1–40 mm: nothing fit to ship",
                v.name
            )
        })?;
    let q = shipped.q.to_json().map_err(|e| format!("writing the recommended policy: {e}"))?;
    let config = serde_json::to_string_pretty(&v.config).map_err(|e| e.to_string())?;
    std::fs::write(res_dir.join("policy_recommended.json"), q).map_err(|e| format!("cannot write: {e}"))?;
    std::fs::write(res_dir.join("recommended.json"), config + "\n").map_err(|e| format!("cannot write: {e}"))?;
    println!(
        "policy_recommended: `{}`, experiment {} of seed {seed}, one of {} of 20 that walk the scenario and overcome 1–40 mm; largest pulse after step-downs PD alone overcomes {:.1} rad ({:.1} s)",
        v.name,
        shipped.experiment + 1,
        shipped.keeping,
        shipped.pulse_after_absorbed,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

struct Options {
    out: Option<PathBuf>,
    policy: Option<PathBuf>,
    policy_seed: u64,
    write_model_description: bool,
}

fn parse(args: &[String]) -> Result<Options, String> {
    let mut o = Options { out: None, policy: None, policy_seed: DEFAULT_POLICY_SEED, write_model_description: false };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| it.next().cloned().ok_or_else(|| format!("{name} needs a value"));
        match a.as_str() {
            "--out" => o.out = Some(PathBuf::from(value("--out")?)),
            "--policy" => o.policy = Some(PathBuf::from(value("--policy")?)),
            "--policy-seed" => {
                o.policy_seed = value("--policy-seed")?.parse().map_err(|e| format!("--policy-seed: {e}"))?;
            }
            "--write-model-description" => o.write_model_description = true,
            "-h" | "--help" => {
                println!(
                    "usage: cargo xtask fmu [--out PATH] [--policy Q_TABLE.json] [--policy-seed N]\n       \
                     cargo xtask fmu --write-model-description\n\n  \
                     Builds biped-fmu (release) and writes dist/{MODEL_IDENTIFIER}.fmu with modelDescription.xml,\n  \
                     binaries/<platform>/{MODEL_IDENTIFIER}.<ext>, resources/policy.json (the default policy,\n  \
                     trained by biped_core::experiments::default_policy(seed), unless --policy is given)\n  \
                     and documentation/index.html.\n  \
                     --write-model-description regenerates modelDescription/{MODEL_IDENTIFIER}.xml only."
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown option `{other}` (try --help)")),
        }
    }
    Ok(o)
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."))
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    c.current_dir(workspace_root());
    c
}

fn exec(cmd: &mut Command, what: &str) -> Result<(), String> {
    let status = cmd.status().map_err(|e| format!("cannot run {what}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

/// The target directory cargo uses (honours CARGO_TARGET_DIR and `build.target-dir`).
fn target_dir() -> Result<PathBuf, String> {
    if let Some(d) = std::env::var_os("CARGO_TARGET_DIR") {
        let d = PathBuf::from(d);
        return Ok(if d.is_absolute() { d } else { workspace_root().join(d) });
    }
    let out = cargo()
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .output()
        .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!("cargo metadata failed: {}", String::from_utf8_lossy(&out.stderr)));
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("cargo metadata output is not JSON: {e}"))?;
    v["target_directory"].as_str().map(PathBuf::from).ok_or_else(|| "cargo metadata has no target_directory".into())
}

/// (platform folder, file name of the built library, extension of the FMU binary).
fn platform() -> Result<(&'static str, &'static str, &'static str), String> {
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        Ok(("linux64", "libbiped_fmu.so", "so"))
    } else if cfg!(all(target_os = "macos", target_arch = "x86_64")) {
        Ok(("darwin64", "libbiped_fmu.dylib", "dylib"))
    } else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
        Ok(("win64", "biped_fmu.dll", "dll"))
    } else {
        Err("FMI 2.0 defines binaries only for linux64, darwin64 and win64 (x86_64)".into())
    }
}

fn exe(name: &str) -> String {
    if cfg!(windows) {
        format!("{name}.exe")
    } else {
        name.to_string()
    }
}

fn write_model_description() -> Result<(), String> {
    let path = workspace_root().join("modelDescription").join(format!("{MODEL_IDENTIFIER}.xml"));
    exec(
        cargo()
            .args(["run", "--release", "--quiet", "-p", "biped-fmu", "--bin", "biped-fmu-files", "--"])
            .arg("--model-description")
            .arg(&path),
        "biped-fmu-files",
    )?;
    println!("wrote {}", path.display());
    Ok(())
}

/// Runs the task with its command-line arguments.
pub fn run(args: &[String]) -> Result<(), String> {
    let o = parse(args)?;
    if o.write_model_description {
        return write_model_description();
    }
    let root = workspace_root();
    let (plat, lib_name, ext) = platform()?;
    exec(
        cargo().args(["build", "--release", "-p", "biped-fmu", "--lib", "--bin", "biped-fmu-files"]),
        "cargo build -p biped-fmu",
    )?;
    let release = target_dir()?.join("release");
    let lib = release.join(lib_name);
    if !lib.is_file() {
        return Err(format!("the built FMU library {} does not exist", lib.display()));
    }

    let stage = target_dir()?.join("fmu-stage").join(MODEL_IDENTIFIER);
    if stage.exists() {
        std::fs::remove_dir_all(&stage).map_err(|e| format!("cannot clean {}: {e}", stage.display()))?;
    }
    let bin_dir = stage.join("binaries").join(plat);
    let res_dir = stage.join("resources");
    for d in [&bin_dir, &res_dir] {
        std::fs::create_dir_all(d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
    }
    exec(
        Command::new(release.join(exe("biped-fmu-files")))
            .arg("--model-description")
            .arg(stage.join("modelDescription.xml"))
            .arg("--documentation")
            .arg(stage.join("documentation").join("index.html")),
        "biped-fmu-files",
    )?;
    std::fs::copy(&lib, bin_dir.join(format!("{MODEL_IDENTIFIER}.{ext}")))
        .map_err(|e| format!("cannot copy {}: {e}", lib.display()))?;

    let policy = match &o.policy {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
            biped_core::sarsa::QTable::from_json(&text)
                .map_err(|e| format!("{} is not a Q-table: {e}", p.display()))?;
            println!("policy: {}", p.display());
            text
        }
        None => {
            let t0 = std::time::Instant::now();
            let text = shipped_policy_json(o.policy_seed)?;
            println!(
                "policy: biped_core::experiments::default_policy({}) ({:.1} s)",
                o.policy_seed,
                t0.elapsed().as_secs_f64()
            );
            text
        }
    };
    std::fs::write(res_dir.join("policy.json"), policy).map_err(|e| format!("cannot write policy.json: {e}"))?;
    write_recommended(&res_dir, o.policy_seed)?;

    let committed = root.join("modelDescription").join(format!("{MODEL_IDENTIFIER}.xml"));
    let generated = std::fs::read_to_string(stage.join("modelDescription.xml")).unwrap_or_default();
    if std::fs::read_to_string(&committed).ok().as_deref() != Some(generated.as_str()) {
        eprintln!(
            "warning: {} differs from the generated model description; run `cargo xtask fmu --write-model-description`",
            committed.display()
        );
    }

    let out = o.out.unwrap_or_else(|| root.join("dist").join(format!("{MODEL_IDENTIFIER}.fmu")));
    let out = if out.is_absolute() { out } else { std::env::current_dir().map_err(|e| e.to_string())?.join(out) };
    if let Some(d) = out.parent() {
        std::fs::create_dir_all(d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
    }
    if out.exists() {
        std::fs::remove_file(&out).map_err(|e| format!("cannot replace {}: {e}", out.display()))?;
    }
    exec(
        Command::new("zip").current_dir(&stage).args(["-q", "-r", "-X"]).arg(&out).args([
            "modelDescription.xml",
            "binaries",
            "resources",
            "documentation",
        ]),
        "zip (install it, e.g. via scripts/setup.sh)",
    )?;
    let size = std::fs::metadata(&out).map_err(|e| e.to_string())?.len();
    println!("{} ({:.1} KiB)", out.display(), size as f64 / 1024.0);
    Ok(())
}
