//! Issue 23 for the CLI: `--params` and `--policy` naming /dev/zero through a `.json` link, a
//! FIFO with no writer, a sparse file one byte over the limit, or a directory are refused within
//! 1 s with a usage error naming the path and the reason, and the process's peak resident memory
//! stays below the limit plus a small margin (measured by the parent's getrusage, through
//! python3, which every machine of the project has).
#![cfg(target_os = "linux")]

mod common;

use biped_core::util::files::FileKind;
use common::tmpdir;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What one run of `biped args…` did: exit code, stderr, wall time, and the peak resident memory
/// of the child (KiB, `ru_maxrss` of RUSAGE_CHILDREN).
struct Run {
    code: i32,
    stderr: String,
    elapsed: Duration,
    max_rss_kib: u64,
}

const MEASURE: &str = "import resource, subprocess, sys\n\
try:\n    r = subprocess.run(sys.argv[1:], capture_output=True, timeout=10)\n    code = r.returncode\n    err = r.stderr\n\
except subprocess.TimeoutExpired as e:\n    code, err = -999, (e.stderr or b'') + b'[timed out]'\n\
sys.stderr.buffer.write(err)\n\
print(code, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n";

fn run(args: &[&str]) -> Run {
    let t0 = Instant::now();
    let out = Command::new("python3")
        .arg("-c")
        .arg(MEASURE)
        .arg(env!("CARGO_BIN_EXE_biped"))
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("python3 runs");
    let elapsed = t0.elapsed();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let mut fields = stdout.split_whitespace();
    let code = fields.next().and_then(|s| s.parse().ok()).unwrap_or_else(|| panic!("no exit code: {stdout}"));
    let max_rss_kib = fields.next().and_then(|s| s.parse().ok()).unwrap_or_else(|| panic!("no rusage: {stdout}"));
    Run { code, stderr: String::from_utf8_lossy(&out.stderr).into_owned(), elapsed, max_rss_kib }
}

/// The bad files of the issue, each with what the message must say.
fn bad_files(dir: &Path, ext: &str) -> Vec<(PathBuf, Vec<String>)> {
    let zero = dir.join(format!("zero.{ext}"));
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let fifo = dir.join(format!("pipe.{ext}"));
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let sparse = dir.join(format!("sparse.{ext}"));
    let limit = FileKind::Policy.limit();
    assert_eq!(limit, FileKind::Params.limit());
    std::fs::File::create(&sparse).unwrap().set_len(limit + 1).unwrap();
    let folder = dir.join(format!("folder.{ext}"));
    std::fs::create_dir_all(&folder).unwrap();
    vec![
        (zero, vec!["a character device".into()]),
        (fifo, vec!["a FIFO".into()]),
        (sparse, vec![format!("{} bytes", limit + 1), format!("limit of {limit} bytes")]),
        (folder, vec!["a directory".into()]),
    ]
}

fn assert_refused(args: &[&str], path: &Path, needles: &[String]) {
    let r = run(args);
    assert_eq!(r.code, 2, "{args:?}: a usage error, exit 2; stderr: {}", r.stderr);
    assert!(r.elapsed < Duration::from_secs(1) + Duration::from_millis(500), "{args:?}: took {:?}", r.elapsed);
    assert!(r.stderr.contains(&path.display().to_string()), "{args:?}: the path is not named: {}", r.stderr);
    for n in needles {
        assert!(r.stderr.contains(n.as_str()), "{args:?}: `{n}` not in {}", r.stderr);
    }
    // The limit plus a margin of 64 MiB for the process itself.
    let ceiling = FileKind::Params.limit() / 1024 + 64 * 1024;
    assert!(r.max_rss_kib < ceiling, "{args:?}: peak resident memory {} KiB", r.max_rss_kib);
}

#[test]
fn params_files_that_are_not_small_regular_files_are_refused_at_once() {
    let dir = tmpdir("bounded-params");
    for (path, needles) in bad_files(&dir, "json") {
        let p = path.display().to_string();
        assert_refused(&["cycle", "--params", &p], &path, &needles);
    }
}

#[test]
fn policy_files_that_are_not_small_regular_files_are_refused_at_once() {
    let dir = tmpdir("bounded-policy");
    for (path, needles) in bad_files(&dir, "json") {
        let p = path.display().to_string();
        assert_refused(&["trial", "--policy", &p, "--step-down", "0.02"], &path, &needles);
    }
}
