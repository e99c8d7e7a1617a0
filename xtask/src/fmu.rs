//! The `fmu` task: builds `biped-fmu` (release) for every platform and packages the FMI 2.0
//! FMU `dist/BipedWalker.fmu` and the FMI 3.0 FMU `dist/BipedWalker3.fmu`.
//!
//! ```text
//! cargo xtask fmu [--platforms x86_64-linux,x86_64-windows,aarch64-linux] [--out PATH] [--out3 PATH]
//!                 [--policy Q_TABLE.json] [--policy-seed N]
//! cargo xtask fmu --write-model-description
//! ```

use crate::command;
use std::path::{Path, PathBuf};
use std::process::Command;

const MODEL_IDENTIFIER: &str = "BipedWalker";
/// Base seed of the Fig. 9 protocol whose best policy is shipped.
const DEFAULT_POLICY_SEED: u64 = 1;

/// The policy of the paper's walker (`resources/policy_paper.json`, Q-table JSON): the default
/// policy of the Fig. 9 protocol.
fn paper_policy_json(seed: u64) -> Result<String, String> {
    let q = biped_core::study::experiments::default_policy(seed)
        .map_err(|e| format!("training the paper's policy: {e}"))?;
    q.to_json().map_err(|e| format!("writing the paper's policy: {e}"))
}

/// The recommended variant's policy (Q-table JSON): THE place that decides which policy ships as
/// the FMU's default (`resources/policy.json`) and the demo's, chosen by the scenario and
/// all-heights checks and the pulse bound (`biped_core::study::shipped_policy`).
pub(crate) fn recommended_policy(seed: u64) -> Result<String, String> {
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
    if !shipped.pulses.pulses_only_where_forced() {
        return Err(format!(
            "the recommended policy of `{}` (seed {seed}) pulses {:.1} rad after a step-down PD alone overcomes where no pulse is needed: nothing fit to ship",
            v.name, shipped.pulses.largest_avoidable
        ));
    }
    let q = shipped.q.to_json().map_err(|e| format!("writing the recommended policy: {e}"))?;
    println!(
        "recommended policy: `{}`, experiment {} of seed {seed}, one of {} of 20 that walk the scenario and overcome 1–40 mm ({} of them pulse only where every policy over their state must); largest pulse after step-downs PD alone overcomes {:.1} rad, only after {} mm where every policy over its state must ({:.1} s)",
        v.name,
        shipped.experiment + 1,
        shipped.keeping,
        shipped.forced_only,
        shipped.pulses.largest,
        shipped.bound.unavoidable_heights().iter().map(|h| format!("{:.0}", h * 1e3)).collect::<Vec<_>>().join(", "),
        t0.elapsed().as_secs_f64()
    );
    Ok(q)
}

fn write(dir: &Path, name: &str, text: &str) -> Result<(), String> {
    std::fs::write(dir.join(name), text).map_err(|e| format!("cannot write {name}: {e}"))
}

/// The demo's recommended walker: `policy_recommended.json` and `recommended.json` in `dir`.
/// The demo trains on the shipped variant's own protocol (chained drops), so its configuration
/// is the variant's, not the FMU's start values.
pub(crate) fn write_recommended(dir: &Path, seed: u64) -> Result<(), String> {
    write(dir, "policy_recommended.json", &recommended_policy(seed)?)?;
    write(dir, "recommended.json", &config_json(&biped_core::study::shipped_variant().config)?)
}

fn config_json(config: &biped_core::SimConfig) -> Result<String, String> {
    Ok(serde_json::to_string_pretty(config).map_err(|e| e.to_string())? + "\n")
}

/// A platform an FMU binary is built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Platform {
    /// FMI 3.0 platform tuple (also the name used by `--platforms`).
    fmi3: &'static str,
    /// FMI 2.0 platform folder, if FMI 2.0 defines one.
    fmi2: Option<&'static str>,
    /// Rust target triple.
    triple: &'static str,
    /// File name of the built library.
    lib: &'static str,
    /// Extension of the FMU binary.
    ext: &'static str,
    /// The C cross toolchain (linker, and compiler for fmi-sys's logger.c) and its Debian package.
    linker: &'static str,
    linker_package: &'static str,
}

/// Every platform the FMUs ship (`--platforms` picks some).
const PLATFORMS: [Platform; 3] = [
    Platform {
        fmi3: "x86_64-linux",
        fmi2: Some("linux64"),
        triple: "x86_64-unknown-linux-gnu",
        lib: "libbiped_fmu.so",
        ext: "so",
        linker: "cc",
        linker_package: "gcc",
    },
    Platform {
        fmi3: "x86_64-windows",
        fmi2: Some("win64"),
        triple: "x86_64-pc-windows-gnu",
        lib: "biped_fmu.dll",
        ext: "dll",
        linker: "x86_64-w64-mingw32-gcc",
        linker_package: "gcc-mingw-w64-x86-64",
    },
    Platform {
        fmi3: "aarch64-linux",
        fmi2: None,
        triple: "aarch64-unknown-linux-gnu",
        lib: "libbiped_fmu.so",
        ext: "so",
        linker: "aarch64-linux-gnu-gcc",
        linker_package: "gcc-aarch64-linux-gnu",
    },
];

fn parse_platforms(list: &str) -> Result<Vec<Platform>, String> {
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        let p = PLATFORMS.iter().find(|p| p.fmi3 == name || p.fmi2 == Some(name)).ok_or_else(|| {
            let known: Vec<&str> = PLATFORMS.iter().map(|p| p.fmi3).collect();
            format!("--platforms: unknown platform `{name}` (known: {})", known.join(", "))
        })?;
        if !out.contains(p) {
            out.push(*p);
        }
    }
    if out.is_empty() {
        return Err("--platforms needs at least one platform".into());
    }
    Ok(out)
}

/// What is missing to build for `p` (a Rust target, a linker), or nothing.
fn missing_toolchain(p: &Platform) -> Vec<String> {
    let mut missing = Vec::new();
    if p.triple != host_triple() {
        let installed = Command::new("rustup")
            .args(["target", "list", "--installed"])
            .output()
            .map(|o| String::from_utf8_lossy(&o.stdout).lines().any(|l| l.trim() == p.triple))
            .unwrap_or(false);
        if !installed {
            missing.push(format!("the Rust target {} (rustup target add {})", p.triple, p.triple));
        }
        let linker = Command::new(p.linker).arg("--version").output().map(|o| o.status.success()).unwrap_or(false);
        if !linker {
            missing.push(format!("the linker {} (Debian package {})", p.linker, p.linker_package));
        }
    }
    missing
}

fn host_triple() -> &'static str {
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        "x86_64-unknown-linux-gnu"
    } else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
        "aarch64-unknown-linux-gnu"
    } else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
        "x86_64-pc-windows-gnu"
    } else {
        "unsupported host"
    }
}

struct Options {
    platforms: Vec<Platform>,
    out3: Option<PathBuf>,
    out: Option<PathBuf>,
    policy: Option<PathBuf>,
    policy_seed: u64,
    write_model_description: bool,
}

fn parse(args: &[String]) -> Result<Options, String> {
    let mut o = Options {
        platforms: PLATFORMS.to_vec(),
        out3: None,
        out: None,
        policy: None,
        policy_seed: DEFAULT_POLICY_SEED,
        write_model_description: false,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| it.next().cloned().ok_or_else(|| format!("{name} needs a value"));
        match a.as_str() {
            "--out" => o.out = Some(PathBuf::from(value("--out")?)),
            "--out3" => o.out3 = Some(PathBuf::from(value("--out3")?)),
            "--platforms" => o.platforms = parse_platforms(&value("--platforms")?)?,
            "--policy" => o.policy = Some(PathBuf::from(value("--policy")?)),
            "--policy-seed" => {
                o.policy_seed = value("--policy-seed")?.parse().map_err(|e| format!("--policy-seed: {e}"))?;
            }
            "--write-model-description" => o.write_model_description = true,
            "-h" | "--help" => {
                println!(
                    "usage: cargo xtask fmu [--platforms LIST] [--out PATH] [--out3 PATH] [--policy Q_TABLE.json] [--policy-seed N]\n       \
                     cargo xtask fmu --write-model-description\n\n  \
                     Builds biped-fmu (release) for each platform and writes the FMI 2.0 FMU dist/{MODEL_IDENTIFIER}.fmu\n  \
                     (binaries/linux64, binaries/win64) and the FMI 3.0 FMU dist/{MODEL_IDENTIFIER}3.fmu (binaries/x86_64-linux,\n  \
                     binaries/x86_64-windows, binaries/aarch64-linux), each with its modelDescription.xml, resources/policy.json\n  \
                     (the default policy, trained by biped_core::study::experiments::default_policy(seed), unless --policy is given)\n  \
                     and documentation/index.html.\n  \
                     --platforms: a comma-separated subset of x86_64-linux, x86_64-windows, aarch64-linux (default: all);\n  \
                     a platform whose cross toolchain is missing is an error (scripts/setup.sh installs them).\n  \
                     --write-model-description regenerates modelDescription/{MODEL_IDENTIFIER}.xml and {MODEL_IDENTIFIER}3.xml only."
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

/// The target directory cargo uses (honours CARGO_TARGET_DIR and `build.target-dir`).
fn target_dir() -> Result<PathBuf, String> {
    if let Some(d) = std::env::var_os("CARGO_TARGET_DIR") {
        let d = PathBuf::from(d);
        return Ok(if d.is_absolute() { d } else { workspace_root().join(d) });
    }
    let (_, target) = command::workspace_dirs(cargo().get_program())?;
    Ok(target)
}

fn exe(name: &str) -> String {
    if cfg!(windows) {
        format!("{name}.exe")
    } else {
        name.to_string()
    }
}

fn write_model_description() -> Result<(), String> {
    let dir = workspace_root().join("modelDescription");
    let (two, three) = (dir.join(format!("{MODEL_IDENTIFIER}.xml")), dir.join(format!("{MODEL_IDENTIFIER}3.xml")));
    command::run(
        cargo()
            .args(["run", "--release", "--quiet", "-p", "biped-fmu", "--bin", "biped-fmu-files", "--"])
            .arg("--model-description")
            .arg(&two)
            .arg("--model-description3")
            .arg(&three),
        "biped-fmu-files",
    )?;
    println!("wrote {} and {}", two.display(), three.display());
    Ok(())
}

/// Builds the FMU library for every platform (all toolchains are checked first) and returns
/// the path of each built library.
fn build_libraries(platforms: &[Platform]) -> Result<Vec<(Platform, PathBuf)>, String> {
    let missing: Vec<String> = platforms
        .iter()
        .flat_map(|p| missing_toolchain(p).into_iter().map(move |m| format!("{}: {m}", p.fmi3)))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "cannot build every requested platform; missing:\n  {}\ninstall them with scripts/setup.sh, or choose fewer with --platforms",
            missing.join("\n  ")
        ));
    }
    let target = target_dir()?;
    let mut out = Vec::new();
    for p in platforms {
        let native = p.triple == host_triple();
        let mut cmd = cargo();
        cmd.args(["build", "--release", "-p", "biped-fmu", "--lib"]);
        if !native {
            cmd.args(["--target", p.triple]);
        }
        command::run(&mut cmd, &format!("cargo build -p biped-fmu for {}", p.triple))?;
        let dir = if native { target.join("release") } else { target.join(p.triple).join("release") };
        let lib = dir.join(p.lib);
        if !lib.is_file() {
            return Err(format!("the built FMU library {} does not exist", lib.display()));
        }
        out.push((*p, lib));
    }
    Ok(out)
}

/// The compatibility package beside the FMUs (see [`crate::compat`]): the reference result is
/// the native core's, written by the `native_trajectory` example.
fn write_compatibility(dir: &Path) -> Result<(), String> {
    let json = target_dir()?.join("compat-native.json");
    command::run(
        cargo()
            .args(["run", "--release", "--quiet", "-p", "biped-fmu", "--example", "native_trajectory", "--"])
            .args(crate::compat::native_args())
            .arg("--out")
            .arg(&json),
        "the native_trajectory example",
    )?;
    let text = std::fs::read_to_string(&json).map_err(|e| format!("cannot read {}: {e}", json.display()))?;
    let hosts = include_str!("../../fmu/compat/hosts.md");
    let rtol = biped_core::SimConfig::default().options.rtol;
    crate::compat::write_package(dir, &text, hosts, rtol)?;
    println!("{} (reference result, settings, input, hosts tested)", dir.display());
    Ok(())
}

/// Zips a staged FMU directory into `out` (replacing it).
fn zip_fmu(stage: &Path, out: &Path, entries: &[&str]) -> Result<(), String> {
    if let Some(d) = out.parent() {
        std::fs::create_dir_all(d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
    }
    if out.exists() {
        std::fs::remove_file(out).map_err(|e| format!("cannot replace {}: {e}", out.display()))?;
    }
    command::run(
        Command::new("zip").current_dir(stage).args(["-q", "-r", "-X"]).arg(out).args(entries),
        "zip (install it, e.g. via scripts/setup.sh)",
    )?;
    let size = std::fs::metadata(out).map_err(|e| e.to_string())?.len();
    println!("{} ({:.1} KiB)", out.display(), size as f64 / 1024.0);
    Ok(())
}

fn copy_dir(from: &Path, to: &Path) -> Result<(), String> {
    std::fs::create_dir_all(to).map_err(|e| format!("cannot create {}: {e}", to.display()))?;
    for entry in std::fs::read_dir(from).map_err(|e| format!("cannot read {}: {e}", from.display()))? {
        let entry = entry.map_err(|e| e.to_string())?;
        std::fs::copy(entry.path(), to.join(entry.file_name()))
            .map_err(|e| format!("cannot copy {}: {e}", entry.path().display()))?;
    }
    Ok(())
}

fn absolute(p: PathBuf) -> Result<PathBuf, String> {
    Ok(if p.is_absolute() { p } else { std::env::current_dir().map_err(|e| e.to_string())?.join(p) })
}

/// Runs the task with its command-line arguments.
pub fn run(args: &[String]) -> Result<(), String> {
    let o = parse(args)?;
    if o.write_model_description {
        return write_model_description();
    }
    let root = workspace_root();
    let libs = build_libraries(&o.platforms)?;
    command::run(
        cargo().args(["build", "--release", "-p", "biped-fmu", "--bin", "biped-fmu-files"]),
        "cargo build biped-fmu-files",
    )?;
    let release = target_dir()?.join("release");

    let stages = target_dir()?.join("fmu-stage");
    let stage = stages.join(MODEL_IDENTIFIER);
    let stage3 = stages.join(format!("{MODEL_IDENTIFIER}3"));
    for s in [&stage, &stage3] {
        if s.exists() {
            std::fs::remove_dir_all(s).map_err(|e| format!("cannot clean {}: {e}", s.display()))?;
        }
    }
    let res_dir = stage.join("resources");
    std::fs::create_dir_all(&res_dir).map_err(|e| format!("cannot create {}: {e}", res_dir.display()))?;
    command::run(
        Command::new(release.join(exe("biped-fmu-files")))
            .arg("--model-description")
            .arg(stage.join("modelDescription.xml"))
            .arg("--documentation")
            .arg(stage.join("documentation").join("index.html"))
            .arg("--model-description3")
            .arg(stage3.join("modelDescription.xml"))
            .arg("--documentation3")
            .arg(stage3.join("documentation").join("index.html"))
            .arg("--paper-start-values")
            .arg(res_dir.join("paper_start_values.json")),
        "biped-fmu-files",
    )?;
    for (p, lib) in &libs {
        let mut dests = vec![stage3.join("binaries").join(p.fmi3)];
        if let Some(two) = p.fmi2 {
            dests.push(stage.join("binaries").join(two));
        }
        for d in dests {
            std::fs::create_dir_all(&d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
            std::fs::copy(lib, d.join(format!("{MODEL_IDENTIFIER}.{}", p.ext)))
                .map_err(|e| format!("cannot copy {}: {e}", lib.display()))?;
        }
    }
    if !libs.iter().any(|(p, _)| p.fmi2.is_some()) {
        return Err("no platform of the FMI 2.0 FMU chosen (FMI 2.0 has x86_64-linux and x86_64-windows)".into());
    }

    // The FMU starts as the recommended variant (`recommended.json`) with its policy; the paper's
    // walker is `paper.json` with `policy_paper.json`.
    let policy = match &o.policy {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
            biped_core::control::sarsa::QTable::from_json(&text)
                .map_err(|e| format!("{} is not a Q-table: {e}", p.display()))?;
            println!("policy: {}", p.display());
            text
        }
        None => recommended_policy(o.policy_seed)?,
    };
    let t0 = std::time::Instant::now();
    let paper_policy = paper_policy_json(o.policy_seed)?;
    println!(
        "paper's policy: biped_core::study::experiments::default_policy({}) ({:.1} s)",
        o.policy_seed,
        t0.elapsed().as_secs_f64()
    );
    write(&res_dir, "policy.json", &policy)?;
    write(&res_dir, "recommended.json", &config_json(&biped_core::sim::presets::recommended_config())?)?;
    write(&res_dir, "policy_paper.json", &paper_policy)?;
    write(&res_dir, "paper.json", &config_json(&biped_core::SimConfig::default())?)?;

    copy_dir(&res_dir, &stage3.join("resources"))?;
    let icon = crate::compat::icon_png()?;
    let icon3 = stage3.join("terminalsAndIcons");
    std::fs::create_dir_all(&icon3).map_err(|e| format!("cannot create {}: {e}", icon3.display()))?;
    for p in [stage.join("model.png"), icon3.join("icon.png")] {
        std::fs::write(&p, &icon).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
    }

    for (name, dir) in [(MODEL_IDENTIFIER.to_string(), &stage), (format!("{MODEL_IDENTIFIER}3"), &stage3)] {
        let committed = root.join("modelDescription").join(format!("{name}.xml"));
        let generated = std::fs::read_to_string(dir.join("modelDescription.xml")).unwrap_or_default();
        if std::fs::read_to_string(&committed).ok().as_deref() != Some(generated.as_str()) {
            eprintln!(
                "warning: {} differs from the generated model description; run `cargo xtask fmu --write-model-description`",
                committed.display()
            );
        }
    }

    let entries = ["modelDescription.xml", "binaries", "resources", "documentation"];
    let out = absolute(o.out.unwrap_or_else(|| root.join("dist").join(format!("{MODEL_IDENTIFIER}.fmu"))))?;
    zip_fmu(&stage, &out, &[&entries[..], &["model.png"]].concat())?;
    let out3 = absolute(o.out3.unwrap_or_else(|| root.join("dist").join(format!("{MODEL_IDENTIFIER}3.fmu"))))?;
    zip_fmu(&stage3, &out3, &[&entries[..], &["terminalsAndIcons"]].concat())?;
    write_compatibility(&out.parent().map_or_else(|| root.join("dist"), Path::to_path_buf).join("compatibility"))?;
    let names: Vec<&str> = libs.iter().map(|(p, _)| p.fmi3).collect();
    println!("platforms: {}", names.join(", "));
    Ok(())
}
