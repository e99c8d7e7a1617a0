//! A fuzz-style test of the bounded reads (`biped_core::util::files`): files of random sizes
//! around random limits (sparse, so a size of many GiB costs nothing), and paths of every kind
//! (regular files, links to them, directories, FIFOs without a writer, sockets, devices, /proc
//! files that report size 0, dangling links). Every read ends within 1 s; it returns the whole
//! file exactly when the path names a regular file within the limit, never more than the limit;
//! every refusal names the path; and the process's peak resident memory stays within the largest
//! limit tried plus a margin.
#![cfg(target_os = "linux")]

use biped_core::util::files::{read_bytes_limited, FileError};
use rand::{Rng, RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Peak resident memory of this process, KiB (VmHWM).
fn peak_rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// A sparse regular file of this many bytes.
    Regular(u64),
    /// A link to a regular file of this many bytes.
    LinkToRegular(u64),
    Directory,
    Fifo,
    Socket,
    /// An existing device or /proc file, by path.
    Special(&'static str),
    DanglingLink,
}

const SPECIALS: [&str; 5] = ["/dev/zero", "/dev/urandom", "/dev/null", "/proc/self/maps", "/proc/self/status"];

fn make(dir: &Path, i: usize, kind: Kind) -> (PathBuf, Option<std::os::unix::net::UnixListener>) {
    let path = dir.join(format!("f{i}.json"));
    let mut keep = None;
    match kind {
        Kind::Regular(n) => std::fs::File::create(&path).unwrap().set_len(n).unwrap(),
        Kind::LinkToRegular(n) => {
            let target = dir.join(format!("t{i}.bin"));
            std::fs::File::create(&target).unwrap().set_len(n).unwrap();
            std::os::unix::fs::symlink(&target, &path).unwrap();
        }
        Kind::Directory => std::fs::create_dir(&path).unwrap(),
        Kind::Fifo => assert!(std::process::Command::new("mkfifo").arg(&path).status().unwrap().success()),
        Kind::Socket => keep = Some(std::os::unix::net::UnixListener::bind(&path).unwrap()),
        Kind::Special(p) => std::os::unix::fs::symlink(p, &path).unwrap(),
        Kind::DanglingLink => std::os::unix::fs::symlink(dir.join("nothing-here"), &path).unwrap(),
    }
    (path, keep)
}

#[test]
fn random_sizes_and_kinds_never_read_more_than_the_limit() {
    let dir = std::env::temp_dir().join(format!("biped-bounded-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(23);
    let start_peak = peak_rss_kib();
    let mut largest_limit = 0u64;
    let mut seen = [0u32; 7];
    for i in 0..300 {
        // Limits from 1 byte to 4 MiB; sizes near the limit, far below, far above (to 1 TiB).
        let limit = 1u64 << rng.random_range(0..23);
        largest_limit = largest_limit.max(limit);
        let size = match rng.random_range(0..5) {
            0 => limit,
            1 => limit + 1,
            2 => limit.saturating_sub(1),
            3 => rng.random_range(0..=limit),
            _ => limit + 1 + (rng.next_u64() >> rng.random_range(24..64)),
        };
        let kind = match rng.random_range(0..7) {
            0 => Kind::Regular(size),
            1 => Kind::LinkToRegular(size),
            2 => Kind::Directory,
            3 => Kind::Fifo,
            4 => Kind::Socket,
            5 => Kind::Special(SPECIALS[rng.random_range(0..SPECIALS.len())]),
            _ => Kind::DanglingLink,
        };
        seen[match kind {
            Kind::Regular(_) => 0,
            Kind::LinkToRegular(_) => 1,
            Kind::Directory => 2,
            Kind::Fifo => 3,
            Kind::Socket => 4,
            Kind::Special(_) => 5,
            Kind::DanglingLink => 6,
        }] += 1;
        let (path, _socket) = make(&dir, i, kind);
        let t0 = Instant::now();
        let got = read_bytes_limited(&path, limit);
        let took = t0.elapsed();
        assert!(took < Duration::from_secs(1), "{kind:?} (limit {limit}): {took:?}");
        match (kind, &got) {
            (Kind::Regular(n) | Kind::LinkToRegular(n), Ok(bytes)) => {
                assert!(n <= limit && bytes.len() as u64 == n && bytes.iter().all(|b| *b == 0), "{kind:?} {limit}")
            }
            (Kind::Regular(n) | Kind::LinkToRegular(n), Err(FileError::TooLarge { size, at_least: false, .. })) => {
                assert!(n > limit && *size == n, "{kind:?} {limit}")
            }
            // /proc files report size 0: read to the limit, or refused past it.
            (Kind::Special(p), Ok(bytes)) if p.starts_with("/proc") => assert!(bytes.len() as u64 <= limit),
            (Kind::Special(p), Err(FileError::TooLarge { size, at_least: true, .. })) if p.starts_with("/proc") => {
                assert_eq!(*size, limit + 1)
            }
            (Kind::Special(p), Err(FileError::NotRegular { .. })) if p.starts_with("/dev") => {}
            (Kind::Directory | Kind::Fifo | Kind::Socket, Err(FileError::NotRegular { .. })) => {}
            (Kind::DanglingLink, Err(FileError::Io { .. })) => {}
            (kind, got) => panic!("{kind:?} with limit {limit}: unexpected {:?}", got.as_ref().map(Vec::len)),
        }
        if let Err(e) = &got {
            assert!(e.to_string().contains(&format!("f{i}.json")), "the message names the path: {e}");
        }
        let _ = std::fs::remove_file(&path);
        let _ = std::fs::remove_dir(&path);
    }
    assert!(seen.iter().all(|n| *n > 10), "every kind was tried: {seen:?}");
    let grown = peak_rss_kib().saturating_sub(start_peak);
    assert!(grown < largest_limit / 1024 + 16 * 1024, "peak resident memory grew by {grown} KiB");
    let _ = std::fs::remove_dir_all(&dir);
}
