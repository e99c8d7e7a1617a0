//! Issue 23, natively (the FMU's instance in-process, both FMI versions share it): a
//! `policy_file` that names a device, a FIFO, a directory, a file over the limit or a relative
//! path out of resources/ is refused at once by `fmi2ExitInitializationMode` with a message that
//! names the path and the reason; the instance stays in Initialization Mode and, given a valid
//! policy next, walks bit for bit as a fresh instance.
#![cfg(unix)]

use biped_core::util::files::FileKind;
use biped_fmu::instance::Instance;
use biped_fmu::variables::by_name;
use fmi_sys::fmi2::fmi2CallbackFunctions;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn callbacks() -> fmi2CallbackFunctions {
    biped_fmu_host::callbacks(None)
}

fn vr(name: &str) -> u32 {
    by_name(name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("biped-fmu-bounds-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A valid policy for the FMU's default (recommended) configuration.
fn write_policy(dir: &Path) -> PathBuf {
    let config = biped_core::sim::presets::recommended_config();
    let (ns, na) = (config.learning.n_states(), config.learning.n_actions);
    let values = (0..ns * na).map(|i| if i % na == 2 { 1.0 } else { 0.0 }).collect();
    let q = biped_core::control::sarsa::QTable::from_values(ns, na, values).unwrap();
    let path = dir.join("policy.json");
    std::fs::write(&path, q.to_json().unwrap()).unwrap();
    path
}

/// Resident memory of this process, KiB.
fn rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

fn initializing(resources: Option<&str>) -> Instance {
    let mut i = Instance::new("bounds", callbacks(), false, resources);
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.set_integer(&[vr("controller_mode")], &[1]).unwrap();
    i
}

fn set_policy(i: &mut Instance, path: &str) {
    i.set_string(&[vr("policy_file")], &[Ok(path.to_string())]).unwrap();
}

/// q1, q2 and the step count after `n` steps of 1 ms.
fn walk(i: &mut Instance, n: u32) -> Vec<u64> {
    let (q, steps) = ([vr("q1"), vr("q2")], [vr("step_count")]);
    let (mut x, mut k) = ([0.0; 2], [0]);
    let mut out = Vec::new();
    for s in 0..n {
        i.do_step(f64::from(s) * 1e-3, 1e-3).unwrap();
        i.get_real(&q, &mut x).unwrap();
        i.get_integer(&steps, &mut k).unwrap();
        out.extend([x[0].to_bits(), x[1].to_bits(), k[0] as u64]);
    }
    out
}

#[test]
fn bad_policy_files_are_refused_at_once_and_the_instance_works_after() {
    let dir = scratch();
    let resources = dir.join("resources");
    std::fs::create_dir_all(&resources).unwrap();
    let zero = dir.join("zero.json");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let fifo = dir.join("pipe.json");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let sparse = dir.join("sparse.json");
    std::fs::File::create(&sparse).unwrap().set_len(FileKind::Policy.limit() + 1).unwrap();
    let limit = FileKind::Policy.limit().to_string();
    let cases: [(String, &[&str]); 5] = [
        (zero.display().to_string(), &["zero.json", "a character device"]),
        (fifo.display().to_string(), &["pipe.json", "a FIFO"]),
        (sparse.display().to_string(), &["sparse.json", "16777217 bytes", &limit]),
        (dir.display().to_string(), &["is a directory"]),
        ("../zero.json".to_string(), &["../zero.json", "may not leave"]),
    ];
    let uri = format!("file://{}", resources.display());
    let mut i = initializing(Some(&uri));
    let rss_before = rss_kib();
    for (path, needles) in &cases {
        set_policy(&mut i, path);
        let t0 = Instant::now();
        let e = i.exit_initialization_mode().unwrap_err();
        assert!(t0.elapsed() < Duration::from_secs(1), "{path}: refused after {:?}", t0.elapsed());
        assert!(e.message.contains("policy_file"), "{path}: {}", e.message);
        for n in *needles {
            assert!(e.message.contains(n), "{path}: `{n}` not in {}", e.message);
        }
        // Still initializing: a parameter can be set.
        i.set_real(&[vr("kp")], &[i.values().config.pd.kp]).unwrap();
    }
    let grown = rss_kib().saturating_sub(rss_before);
    assert!(grown < FileKind::Policy.limit() / 1024 + 8 * 1024, "resident memory grew by {grown} KiB");
    let policy = write_policy(&dir);
    set_policy(&mut i, &policy.display().to_string());
    i.exit_initialization_mode().unwrap();
    let got = walk(&mut i, 1500);
    let mut fresh = initializing(Some(&uri));
    set_policy(&mut fresh, &policy.display().to_string());
    fresh.exit_initialization_mode().unwrap();
    assert!(got == walk(&mut fresh, 1500), "the walk after the refusals differs from a fresh instance's");
    let _ = std::fs::remove_dir_all(&dir);
}
