//! Bounded reads of the files the project takes from its users: policies and Q-tables, parameter
//! files, study files. A device, a FIFO, a directory or a huge file gets a clear error before
//! anything is read, never a hang or a host that runs out of memory.
//!
//! The rules, in order:
//! 1. the path, links followed, must name a regular file (not a directory, FIFO, socket or
//!    device);
//! 2. its size by the metadata must be at most the limit of its kind ([`FileKind::limit`]);
//! 3. the file is opened without blocking (a FIFO put in its place between the two looks does not
//!    hang the open), checked again through the open handle, and read to at most the limit plus
//!    one byte, so a file that reports a wrong size (as `/proc` files report 0) still cannot
//!    make the read unbounded.
//!
//! Nothing is parsed here: a caller parses the bytes it got and changes its state only after
//! that succeeds.

use std::fmt;
use std::fs::{File, Metadata};
use std::io::Read;
use std::path::{Path, PathBuf};

/// One mebibyte, bytes.
const MIB: u64 = 1024 * 1024;

/// The kinds of file the project reads, each with its size limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A policy or Q-table (JSON): the largest table of the study (800 states × 9 actions, with
    /// visit counts) is about 200 KB, so 16 MiB leaves room for any plausible table.
    Policy,
    /// A parameter file (`--params`, TOML or JSON): a few kilobytes at most.
    Params,
    /// A study file of the Python studies (TOML or JSON).
    Study,
    /// A floor profile (`biped-rl/floor` JSON): at most
    /// [`crate::util::spec::MAX_FLOOR_PROFILE_BYTES`], the size its parser accepts.
    FloorProfile,
}

impl FileKind {
    /// The largest file of this kind that is read, bytes (16 MiB for every kind; a floor
    /// profile's is its parser's limit).
    pub const fn limit(self) -> u64 {
        match self {
            Self::Policy | Self::Params | Self::Study => 16 * MIB,
            Self::FloorProfile => crate::util::spec::MAX_FLOOR_PROFILE_BYTES as u64,
        }
    }

    /// What the file is, for messages.
    pub const fn noun(self) -> &'static str {
        match self {
            Self::Policy => "policy file",
            Self::Params => "parameter file",
            Self::Study => "study file",
            Self::FloorProfile => "floor profile",
        }
    }
}

/// Why a file was not read.
#[derive(Debug)]
pub enum FileError {
    /// The path names something that is not a regular file (links followed).
    NotRegular {
        /// The path as given.
        path: PathBuf,
        /// What it is: "a directory", "a FIFO", "a character device", ...
        what: &'static str,
    },
    /// The file is larger than its kind's limit.
    TooLarge {
        /// The path as given.
        path: PathBuf,
        /// Its size, bytes: by the metadata, or, for a file that reports less than it holds,
        /// at least this many (the read stopped at limit + 1).
        size: u64,
        /// Whether `size` is a lower bound (the read stopped) rather than the metadata's size.
        at_least: bool,
        /// The limit, bytes.
        limit: u64,
    },
    /// The file could not be opened or read.
    Io {
        /// The path as given.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file is not UTF-8 text ([`read_text`]).
    NotText {
        /// The path as given.
        path: PathBuf,
    },
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotRegular { path, what } => {
                write!(f, "`{}` is {what}, not a regular file", path.display())
            }
            Self::TooLarge { path, size, at_least, limit } => write!(
                f,
                "`{}` is {}{} bytes, more than the limit of {limit} bytes ({} MiB)",
                path.display(),
                if *at_least { "at least " } else { "" },
                size,
                limit / MIB
            ),
            Self::Io { path, source } => write!(f, "cannot read `{}`: {source}", path.display()),
            Self::NotText { path } => write!(f, "`{}` is not UTF-8 text", path.display()),
        }
    }
}

impl std::error::Error for FileError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// What a file's metadata says it is, when it is not a regular file.
fn not_regular(meta: &Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    if t.is_dir() {
        return Some("a directory");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if t.is_socket() {
            return Some("a socket");
        }
        if t.is_char_device() {
            return Some("a character device");
        }
        if t.is_block_device() {
            return Some("a block device");
        }
    }
    Some("not a regular file")
}

/// Opens without blocking where the platform allows it: a FIFO with no writer opens at once
/// (and is then refused by its handle's metadata) instead of waiting for a writer.
fn open(path: &Path) -> std::io::Result<File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY);
    }
    options.open(path)
}

/// The bytes of the file at `path` (links followed), if it is a regular file of at most
/// `kind`'s limit.
pub fn read_bytes(path: &Path, kind: FileKind) -> Result<Vec<u8>, FileError> {
    read_bytes_limited(path, kind.limit())
}

/// [`read_bytes`] with an explicit limit, bytes.
pub fn read_bytes_limited(path: &Path, limit: u64) -> Result<Vec<u8>, FileError> {
    let io = |source| FileError::Io { path: path.to_path_buf(), source };
    let check = |meta: &Metadata| -> Result<(), FileError> {
        if let Some(what) = not_regular(meta) {
            return Err(FileError::NotRegular { path: path.to_path_buf(), what });
        }
        if meta.len() > limit {
            return Err(FileError::TooLarge { path: path.to_path_buf(), size: meta.len(), at_least: false, limit });
        }
        Ok(())
    };
    check(&std::fs::metadata(path).map_err(io)?)?;
    let file = open(path).map_err(io)?;
    // Again through the handle: the path may have been replaced between the two looks.
    let meta = file.metadata().map_err(io)?;
    check(&meta)?;
    // Capacity from the metadata (bounded by the limit), the read itself bounded too.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(FileError::TooLarge { path: path.to_path_buf(), size: bytes.len() as u64, at_least: true, limit });
    }
    Ok(bytes)
}

/// The file at `path` as UTF-8 text, read as [`read_bytes`] reads it.
pub fn read_text(path: &Path, kind: FileKind) -> Result<String, FileError> {
    String::from_utf8(read_bytes(path, kind)?).map_err(|_| FileError::NotText { path: path.to_path_buf() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("biped-files-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_small_regular_file_is_read_whole() {
        let dir = scratch("small");
        let p = dir.join("a.json");
        std::fs::write(&p, b"{\"x\": 1}").unwrap();
        assert_eq!(read_text(&p, FileKind::Policy).unwrap(), "{\"x\": 1}");
        assert_eq!(read_bytes_limited(&p, 8).unwrap().len(), 8);
    }

    #[test]
    fn a_file_over_the_limit_is_refused_by_its_size() {
        let dir = scratch("large");
        let p = dir.join("a.json");
        std::fs::write(&p, b"123456789").unwrap();
        let e = read_bytes_limited(&p, 8).unwrap_err();
        assert!(matches!(e, FileError::TooLarge { size: 9, at_least: false, limit: 8, .. }), "{e}");
        assert!(e.to_string().contains("a.json") && e.to_string().contains("limit of 8 bytes"), "{e}");
    }

    #[test]
    fn a_directory_is_refused_by_what_it_is() {
        let dir = scratch("dir");
        let e = read_bytes(&dir, FileKind::Params).unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
    }

    #[test]
    fn a_missing_file_is_an_io_error_naming_the_path() {
        let p = scratch("missing").join("nothing.json");
        let e = read_bytes(&p, FileKind::Params).unwrap_err();
        assert!(matches!(e, FileError::Io { .. }) && e.to_string().contains("nothing.json"), "{e}");
    }

    #[test]
    fn bytes_that_are_not_utf8_are_not_text() {
        let dir = scratch("bin");
        let p = dir.join("a.json");
        std::fs::File::create(&p).unwrap().write_all(&[0xff, 0xfe, 0x00]).unwrap();
        assert!(matches!(read_text(&p, FileKind::Policy), Err(FileError::NotText { .. })));
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_fifos_are_refused_at_once_even_through_a_link() {
        let dir = scratch("unix");
        let link = dir.join("zero.json");
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        let e = read_bytes(&link, FileKind::Policy).unwrap_err();
        assert!(e.to_string().contains("a character device") && e.to_string().contains("zero.json"), "{e}");
        let fifo = dir.join("pipe.json");
        let status = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(status.success());
        let e = read_bytes(&fifo, FileKind::Policy).unwrap_err();
        assert!(e.to_string().contains("FIFO"), "{e}");
    }

    /// A file that reports size 0 but holds more (as /proc files do) is still read to the limit
    /// plus one byte only.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_file_that_reports_size_zero_is_read_to_the_limit_only() {
        let p = Path::new("/proc/self/maps");
        assert_eq!(std::fs::metadata(p).unwrap().len(), 0);
        let e = read_bytes_limited(p, 16).unwrap_err();
        assert!(matches!(e, FileError::TooLarge { size: 17, at_least: true, limit: 16, .. }), "{e}");
    }
}
