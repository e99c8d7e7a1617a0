"""Issue 23 through fmpy, in both FMI versions: a `policy_file` naming /dev/zero through a
`.json` link, a FIFO with no writer, a sparse file one byte over the 16 MiB limit, a directory,
or a relative path out of resources/ makes exitInitializationMode fail within 1 s with a message
naming the path and the reason; resident memory stays below the limit plus a small margin; the
instance stays in Initialization Mode, and a valid policy set next walks bit for bit as a fresh
instance does."""

import os
import time

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from versions import rss_kib

LIMIT = 16 * 1024 * 1024


def bad_files(tmp_path):
    zero = tmp_path / "zero.json"
    zero.symlink_to("/dev/zero")
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    sparse = tmp_path / "sparse.json"
    with open(sparse, "wb") as f:
        f.truncate(LIMIT + 1)
    folder = tmp_path / "folder.json"
    folder.mkdir()
    return [(str(zero), ["a character device"]), (str(fifo), ["a FIFO"]),
            (str(sparse), [f"{LIMIT + 1} bytes", f"limit of {LIMIT} bytes"]), (str(folder), ["a directory"]),
            ("../../zero.json", ["may not leave", "resources/"])]


def test_bad_policy_files_are_refused_at_once_and_change_nothing(fmi, logs, tmp_path, shipped_policy):
    s = fmi.make("bounded")
    fmi.enter_initialization(s)
    fmi.set(s, "int", [("controller_mode", 1)])
    rss_before = rss_kib()
    for path, needles in bad_files(tmp_path):
        logs.clear()
        fmi.set(s, "string", [("policy_file", path)])
        t0 = time.monotonic()
        with pytest.raises(FMICallException):
            s.exitInitializationMode()
        took = time.monotonic() - t0
        text = logs.text()
        assert took < 1.0, (path, took)
        assert "policy_file" in text and f"`{path}`" in text, (path, text)
        for n in needles:
            assert n in text, (path, n, text)
        # Still initializing: a parameter can be set, and the file name is what was given.
        fmi.set(s, "real", [("kp", fmi.start["kp"])])
        assert fmi.values(s, "string", ["policy_file"])[0] in (path, path.encode())
    grown = rss_kib() - rss_before
    assert grown < LIMIT // 1024 + 8 * 1024, f"resident memory grew by {grown} KiB"
    fmi.set(s, "string", [("policy_file", shipped_policy)])
    s.exitInitializationMode()
    got, _ = fmi.run(s, 0.0, 300)
    fresh = fmi.make("fresh")
    fmi.init(fresh, ints=[("controller_mode", 1)], strings=[("policy_file", shipped_policy)])
    want, _ = fmi.run(fresh, 0.0, 300)
    for n in fmi.outputs:
        assert np.array_equal(got[n], want[n]), n
