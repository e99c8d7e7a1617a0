"""Issue 23 for the Python studies: study files (and every file biped_studies reads from a user)
go through biped_studies.files, which refuses a device, a FIFO, a directory or a file over the
limit at once, naming the path and the reason, and never reads more than the limit."""

import os
import random
import resource
import socket
import time

import pytest

from biped_studies import files
from biped_studies.study import load_study_file


def _fifo(p):
    os.mkfifo(p)


def _sparse_over_the_limit(p):
    with open(p, "wb") as f:
        f.truncate(files.LIMIT + 1)


BAD_STUDY_FILES = {
    "zero.json": (lambda p: p.symlink_to("/dev/zero"), "a character device"),
    "pipe.toml": (_fifo, "a FIFO"),
    "sparse.json": (_sparse_over_the_limit, f"{files.LIMIT + 1} bytes, more than the limit of {files.LIMIT} bytes"),
    "folder.json": (lambda p: p.mkdir(), "a directory"),
}


def test_bad_study_files_are_refused_at_once(tmp_path):
    peak_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    for name, (make, needle) in BAD_STUDY_FILES.items():
        path = tmp_path / name
        make(path)
        t0 = time.monotonic()
        with pytest.raises(ValueError) as e:
            load_study_file(path)
        assert time.monotonic() - t0 < 1.0, path
        assert str(path) in str(e.value) and needle in str(e.value), str(e.value)
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - peak_before
    assert grown < files.LIMIT // 1024 + 8 * 1024, f"peak resident memory grew by {grown} KiB"


def test_random_sizes_and_kinds_never_read_more_than_the_limit(tmp_path):
    """A fuzz-style run over the helper: random limits and sizes (sparse files), and every kind of
    path; a read returns the whole file exactly when it is regular and within the limit."""
    rng = random.Random(23)
    specials = ["/dev/zero", "/dev/urandom", "/dev/null", "/proc/self/maps", "/proc/self/status"]
    for i in range(200):
        limit = 1 << rng.randrange(0, 23)
        size = rng.choice([limit, limit + 1, max(limit - 1, 0), rng.randrange(0, limit + 1),
                           limit + 1 + (rng.getrandbits(64) >> rng.randrange(24, 64))])
        kind = rng.choice(["regular", "link", "dir", "fifo", "socket", "special", "dangling"])
        path = tmp_path / f"f{i}.json"
        sock = None
        if kind in ("regular", "link"):
            target = path if kind == "regular" else tmp_path / f"t{i}.bin"
            with open(target, "wb") as f:
                f.truncate(size)
            if kind == "link":
                path.symlink_to(target)
        elif kind == "dir":
            path.mkdir()
        elif kind == "fifo":
            os.mkfifo(path)
        elif kind == "socket":
            sock = socket.socket(socket.AF_UNIX)
            sock.bind(str(path))
        elif kind == "special":
            special = rng.choice(specials)
            path.symlink_to(special)
        else:
            path.symlink_to(tmp_path / "nothing-here")
        t0 = time.monotonic()
        try:
            data, err = files.read_bytes(path, limit), None
        except files.FileRefused as e:
            data, err = None, str(e)
        assert time.monotonic() - t0 < 1.0, (kind, limit)
        if data is not None:
            assert len(data) <= limit, (kind, limit)
            assert kind in ("regular", "link") and len(data) == size or kind == "special" and special.startswith("/proc"), kind
        else:
            assert str(path) in err, err
            assert not (kind in ("regular", "link") and size <= limit), (kind, size, limit, err)
        if sock is not None:
            sock.close()
