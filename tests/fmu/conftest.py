"""Fixtures for the FMU tests: the packaged FMU (built once per session by `cargo xtask fmu`
unless dist/BipedWalker.fmu is newer than every source it is made of), the native core's
trajectories (the `native_trajectory` example), and a capturing FMI logger.

Environment:
  BIPED_FMU_REBUILD=1   always run `cargo xtask fmu` first
  BIPED_FMU_POLICY=F    package with this Q-table instead of training the default policy
                        (faster while iterating; the tests of the shipped policy then test F)
  CARGO_TARGET_DIR      honoured (the packaging task and the example use it)
"""

import json
import os
import shutil
import subprocess
import tempfile
import zipfile
from ctypes import byref
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FMU = ROOT / "dist" / "BipedWalker.fmu"
SOURCES = [ROOT / "fmu", ROOT / "core" / "src", ROOT / "core" / "Cargo.toml", ROOT / "xtask",
           ROOT / "Cargo.toml", ROOT / "Cargo.lock"]


def _newest_source_mtime():
    newest = 0.0
    for s in SOURCES:
        paths = [s] if s.is_file() else [p for p in s.rglob("*") if p.is_file()]
        for p in paths:
            newest = max(newest, p.stat().st_mtime)
    return newest


def _cargo(*args, **kw):
    cargo = os.environ.get("CARGO", "cargo")
    return subprocess.run([cargo, *args], cwd=ROOT, check=True, **kw)


def _target_dir():
    if os.environ.get("CARGO_TARGET_DIR"):
        return Path(os.environ["CARGO_TARGET_DIR"])
    out = _cargo("metadata", "--format-version", "1", "--no-deps", capture_output=True).stdout
    return Path(json.loads(out)["target_directory"])


@pytest.fixture(scope="session")
def fmu_path():
    stale = not FMU.exists() or FMU.stat().st_mtime < _newest_source_mtime()
    if stale or os.environ.get("BIPED_FMU_REBUILD") == "1":
        args = ["xtask", "fmu"]
        if os.environ.get("BIPED_FMU_POLICY"):
            args += ["--policy", os.environ["BIPED_FMU_POLICY"]]
        _cargo(*args)
    assert FMU.exists()
    return str(FMU)


@pytest.fixture(scope="session")
def unzipped(fmu_path):
    d = tempfile.mkdtemp(prefix="biped-fmu-test-")
    with zipfile.ZipFile(fmu_path) as z:
        z.extractall(d)
    yield Path(d)
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def md(fmu_path):
    from fmpy import read_model_description
    return read_model_description(fmu_path)


@pytest.fixture(scope="session")
def vr(md):
    return {v.name: v.valueReference for v in md.modelVariables}


@pytest.fixture(scope="session")
def so_path(unzipped):
    return str(unzipped / "binaries" / "linux64" / "BipedWalker.so")


@pytest.fixture(scope="session")
def shipped_policy(unzipped):
    return str(unzipped / "resources" / "policy.json")


@pytest.fixture(scope="session")
def native(fmu_path):
    """native(*args) -> dict of numpy arrays from the native core (see fmu/examples/native_trajectory.rs)."""
    import numpy as np
    _cargo("build", "--release", "--quiet", "-p", "biped-fmu", "--example", "native_trajectory")
    exe = _target_dir() / "release" / "examples" / "native_trajectory"
    cache = {}

    def run(*args):
        key = tuple(str(a) for a in args)
        if key not in cache:
            with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
                out = f.name
            try:
                subprocess.run([str(exe), *key, "--out", out], check=True)
                with open(out) as f:
                    cache[key] = {k: np.array(v) for k, v in json.load(f).items()}
            finally:
                os.unlink(out)
        return cache[key]

    return run


# fmpy's native varargs proxy (fmpy.logging.addLoggerProxy) keeps ONE global Python logger
# (`s_logger` in fmpy's logging.so) for every instance in the process: each addLoggerProxy call
# replaces it, and if that Python callback is garbage-collected, the next FMU log message crashes
# the interpreter. So there is exactly one logger here, alive for the whole session, and it
# forwards to the LogCapture of the running test.
_current = None


def _dispatch(env, instance, status, category, message):
    if _current is not None:
        _current.records.append((instance.decode(), status, category.decode(), message.decode("utf-8")))


_LOGGER = None
_KEEP = []


class LogCapture:
    """Records the FMU log messages (instance, status, category, message) of one test."""

    def __init__(self):
        global _current
        self.records = []
        _current = self

    def messages(self, status=None):
        return [m for (_, s, _, m) in self.records if status is None or s == status]

    def text(self):
        return "\n".join(f"[{s}] {c}: {m}" for (_, s, c, m) in self.records)

    def clear(self):
        self.records.clear()

    def callbacks(self):
        """fmi2CallbackFunctions whose logger (behind fmpy's varargs proxy) records here."""
        global _LOGGER
        import fmpy
        from fmpy.fmi2 import (fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                               fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE)
        from fmpy.logging import addLoggerProxy
        if _LOGGER is None:
            _LOGGER = fmi2CallbackLoggerTYPE(_dispatch)
        cb = fmi2CallbackFunctions()
        cb.logger = _LOGGER
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        addLoggerProxy(byref(cb))
        _KEEP.append(cb)  # FMUs keep their callbacks: keep every struct alive for the session
        return cb


@pytest.fixture
def logs():
    return LogCapture()


@pytest.fixture
def slave(md, unzipped, logs):
    """Factory: slave(name, logging_on=False) -> an instantiated FMU2Slave with captured logs."""
    from fmpy.fmi2 import FMU2Slave
    made = []

    def make(name="biped", logging_on=False):
        s = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        s.instantiate(visible=False, callbacks=logs.callbacks(), loggingOn=logging_on)
        made.append(s)
        return s

    yield make
    for s in made:
        try:
            s.freeInstance()
        except Exception:
            pass
