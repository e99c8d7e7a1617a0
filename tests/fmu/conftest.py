"""Fixtures for the FMU tests: the packaged FMUs (built once per session by `cargo xtask fmu`
unless dist/BipedWalker.fmu and dist/BipedWalker3.fmu are newer than every source they are made
of), the native core's trajectories (the `native_trajectory` example), and capturing FMI 2.0 and
FMI 3.0 loggers.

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
import sys
import tempfile
import zipfile
from ctypes import byref
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# The tests use the checkout's Python FMU layer (biped_studies.fmu), installed or not.
sys.path.insert(0, str(ROOT / "python"))
from biped_studies.fmu import Variables, instantiate  # noqa: E402
FMU = ROOT / "dist" / "BipedWalker.fmu"
FMU3 = ROOT / "dist" / "BipedWalker3.fmu"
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
    newest = _newest_source_mtime()
    stale = any(not f.exists() or f.stat().st_mtime < newest for f in (FMU, FMU3))
    if stale or os.environ.get("BIPED_FMU_REBUILD") == "1":
        args = ["xtask", "fmu"]
        if os.environ.get("BIPED_FMU_POLICY"):
            args += ["--policy", os.environ["BIPED_FMU_POLICY"]]
        _cargo(*args)
    assert FMU.exists() and FMU3.exists()
    return str(FMU)


@pytest.fixture(scope="session")
def fmu3_path(fmu_path):
    return str(FMU3)


def _unzip(path, prefix):
    d = tempfile.mkdtemp(prefix=prefix)
    with zipfile.ZipFile(path) as z:
        z.extractall(d)
    yield Path(d)
    shutil.rmtree(d, ignore_errors=True)


def _package_fixtures(suffix, fmu_fixture, binary):
    """The session fixtures of one package: unzipped<suffix> (its directory), md<suffix> (fmpy's
    model description), vr<suffix> ({name: value reference}), so<suffix>_path (the Linux binary)."""

    @pytest.fixture(scope="session", name=f"unzipped{suffix}")
    def unzipped(request):
        yield from _unzip(request.getfixturevalue(fmu_fixture), f"biped-fmu{suffix}-test-")

    @pytest.fixture(scope="session", name=f"md{suffix}")
    def md(request):
        from fmpy import read_model_description
        return read_model_description(request.getfixturevalue(fmu_fixture))

    @pytest.fixture(scope="session", name=f"vr{suffix}")
    def vr(request):
        return Variables(request.getfixturevalue(f"md{suffix}")).vrs()

    @pytest.fixture(scope="session", name=f"so{suffix}_path")
    def so_path(request):
        return str(request.getfixturevalue(f"unzipped{suffix}") / binary)

    return unzipped, md, vr, so_path


unzipped, md, vr, so_path = _package_fixtures("", "fmu_path", "binaries/linux64/BipedWalker.so")
unzipped3, md3, vr3, so3_path = _package_fixtures("3", "fmu3_path", "binaries/x86_64-linux/BipedWalker.so")


@pytest.fixture(scope="session")
def shipped_policy(unzipped):
    return str(unzipped / "resources" / "policy.json")


@pytest.fixture(scope="session")
def paper_start_values(fmu_path):
    """Start values that make the FMU the paper's walker (resources/paper_start_values.json:
    every numeric and Boolean parameter of the FMU's variable table at the paper's value, the
    learning rules included; the FMU starts as the recommended configuration)."""
    with zipfile.ZipFile(fmu_path) as z:
        return json.loads(z.read("resources/paper_start_values.json"))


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


def _log3(env, status, category, message):
    if _current is not None:
        _current.records.append(("", status, category.decode(), message.decode("utf-8")))


def log_message3(env, status, category, message):
    """An fmi3LogMessageCallback body that records into the running test's LogCapture."""
    _log3(env, status, category, message)


_LOGGER3 = None


def fmi3_log_callback():
    """One fmi3LogMessageCallback for the whole session (kept alive), recording into `logs`."""
    global _LOGGER3
    from fmpy.fmi3 import fmi3LogMessageCallback
    if _LOGGER3 is None:
        _LOGGER3 = fmi3LogMessageCallback(_log3)
    return _LOGGER3


def _instances(create):
    """Yields make(name, ...) -> create(name, ...), freeing every instance made at teardown."""
    made = []

    def make(*args, **kw):
        made.append(create(*args, **kw))
        return made[-1]

    yield make
    for s in made:
        try:
            s.freeInstance()
        except Exception:
            pass


@pytest.fixture
def slave3(md3, unzipped3, logs):
    """Factory: slave3(name, logging_on=False, early_return=False) -> an instantiated FMU3Slave."""

    def create(name="biped3", logging_on=False, early_return=False):
        return instantiate(md3, unzipped3, name, logging_on=logging_on, early_return=early_return,
                           log_message=log_message3)

    yield from _instances(create)


@pytest.fixture
def slave(md, unzipped, logs):
    """Factory: slave(name, logging_on=False) -> an instantiated FMU2Slave with captured logs."""

    def create(name="biped", logging_on=False):
        return instantiate(md, unzipped, name, logging_on=logging_on, callbacks=logs.callbacks())

    yield from _instances(create)


@pytest.fixture(params=[2, 3], ids=["fmi2", "fmi3"])
def fmi(request):
    """One FMI version (the tests that hold for both run once per version): a versions.Version
    whose make(name, logging_on=False) gives instances of this test."""
    from versions import Fmi2, Fmi3
    suffix = "" if request.param == 2 else "3"
    kind = Fmi2 if request.param == 2 else Fmi3
    return kind(request.getfixturevalue(f"md{suffix}"), request.getfixturevalue(f"slave{suffix}"),
                request.getfixturevalue(f"so{suffix}_path"))
