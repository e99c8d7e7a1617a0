"""Thin, typed access to the BipedWalker FMUs through fmpy: the one Python FMU layer the studies,
the Gymnasium environment and the FMU tests (tests/fmu) share.

* :class:`Variables` — the model description of either FMU (FMI 2.0 or 3.0) as a lookup
  name → :class:`VarInfo` (type, value reference, causality, start, range, unit), with typed
  get/set through an fmpy slave of that version; :func:`instantiate` makes such a slave.
* :class:`FmuModel` — the model description and the extracted FMU, cached per process and file
  (extracting and parsing once per worker, not once per run).
* :class:`Walker` — one FMU instance that is reused across runs (``fmi2Reset`` between them):
  parameters are set **by name** with the type from the model description, outputs are read in
  batches, and every FMI error is turned into :class:`FmuError` carrying the FMU's own log
  messages (fmpy's ``FMICallException`` only says "fmi2SetReal failed with status 3").

Nothing here knows about studies; see :mod:`biped_studies.protocols`.
"""

from __future__ import annotations

import atexit
import ctypes
import hashlib
import json
import math
import os
import shutil
import threading
import weakref
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import fmpy
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2FMUstate,
)
from fmpy.logging import addLoggerProxy

from . import files

#: Environment variable that overrides the default FMU location.
FMU_ENV = "BIPED_FMU"
FMU_NAME = "BipedWalker.fmu"

#: The FMU's message when the gains give no stable walking cycle to start from (not a bad value).
NO_GAIT_MARKERS = ("no stable walking limit cycle", "limit cycle is unstable")

STATUS_NAMES = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}


def repo_root() -> Path:
    """The biped-rl checkout this package lives in (python/biped_studies/ → ../..)."""
    return Path(__file__).resolve().parents[2]


def default_fmu_path() -> Path:
    """``$BIPED_FMU`` or ``<repo>/dist/BipedWalker.fmu`` (built by ``cargo xtask fmu``)."""
    env = os.environ.get(FMU_ENV)
    return Path(env) if env else repo_root() / "dist" / FMU_NAME


def find_fmu(path: str | os.PathLike | None = None) -> Path:
    """The FMU to use; raises FileNotFoundError with the build command when it is missing."""
    p = Path(path) if path else default_fmu_path()
    if not p.is_file():
        raise FileNotFoundError(
            f"FMU not found: {p} (build it with `cargo xtask fmu`, or pass --fmu / set ${FMU_ENV})"
        )
    return p.resolve()


def file_sha256(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


class FmuError(RuntimeError):
    """An FMI call failed (status Error/Fatal, or Discard where it is not expected).

    ``function`` is the FMI function, ``status`` its status, ``messages`` what the FMU logged
    (status Warning or worse) during the failing call.
    """

    def __init__(self, function: str, status: int, messages: Sequence[str], detail: str = ""):
        self.function = function
        self.status = status
        self.messages = list(messages)
        text = f"{function} returned {STATUS_NAMES.get(status, status)}"
        if detail:
            text += f" ({detail})"
        if self.messages:
            text += ": " + " | ".join(self.messages)
        super().__init__(text)

    @property
    def no_gait(self) -> bool:
        """The FMU refused to initialise because the PD gains have no stable gait."""
        return any(m in msg for msg in self.messages for m in NO_GAIT_MARKERS)


#: The Python kind (what :func:`coerce` converts to) of each declared type of either version.
#: An Enumeration is its own kind, ``enum`` (an integer code), since FMI 3.0 reads it with the Int64
#: functions where an Integer parameter is Int32.
KINDS = {"Real": "real", "Float64": "real", "Integer": "int", "Int32": "int", "Int64": "int",
         "Enumeration": "enum", "Boolean": "bool", "String": "string"}

#: fmpy's accessor of each declared type, per FMI major version: ``get<suffix>`` / ``set<suffix>``
#: (an FMI 2.0 enumeration is read as Integer, an FMI 3.0 one as Int64).
ACCESSORS = {
    2: {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean", "String": "String"},
    3: {"Float64": "Float64", "Int32": "Int32", "Int64": "Int64", "Enumeration": "Int64", "Boolean": "Boolean",
        "String": "String"},
}

#: The accessor of each kind, per version, for access by value reference (no declared type at hand).
KIND_ACCESSORS = {2: {"real": "Real", "int": "Integer", "enum": "Integer", "bool": "Boolean", "string": "String"},
                  3: {"real": "Float64", "int": "Int32", "enum": "Int64", "bool": "Boolean", "string": "String"}}


@dataclass(frozen=True)
class VarInfo:
    """One variable of a model description (``start`` as fmpy read it, a string or None)."""

    name: str
    vr: int
    type: str  # the declared type: Real | Integer | Boolean | String (FMI 2.0), Float64 | Int32 | ... (3.0)
    causality: str
    variability: str
    start: Any
    min: float | None
    max: float | None
    unit: str | None
    description: str

    @property
    def kind(self) -> str:
        """``real``, ``int``, ``enum``, ``bool`` or ``string``: the same for a variable in either version."""
        try:
            return KINDS[self.type]
        except KeyError:
            raise TypeError(f"`{self.name}` has the unsupported type {self.type}") from None


def fmi_version(md: Any) -> int:
    """The FMI major version (2 or 3) of an fmpy model description; ValueError for any other."""
    version = int(str(md.fmiVersion).split(".")[0])
    if version not in ACCESSORS:
        raise ValueError(f"FMI {md.fmiVersion} is not supported (only 2.0 and 3.0)")
    return version


def _var_info(v: Any) -> VarInfo:
    return VarInfo(
        name=v.name,
        vr=v.valueReference,
        type=v.type,
        causality=v.causality,
        variability=v.variability,
        start=v.start,
        min=_float_or_none(getattr(v, "min", None)),
        max=_float_or_none(getattr(v, "max", None)),
        # FMI 3.0 carries the unit on the declared type, FMI 2.0 on the variable.
        unit=getattr(v, "unit", None) or getattr(getattr(v, "declaredType", None), "unit", None),
        description=v.description or "",
    )


class Variables(Mapping[str, VarInfo]):
    """The variables of one model description (FMI 2.0 or 3.0, as fmpy reads it), by name, in the
    description's order, and typed get/set of them through an fmpy slave of that version."""

    def __init__(self, md: Any):
        self.md = md
        self.version = fmi_version(md)
        self._by_name = {v.name: _var_info(v) for v in md.modelVariables}

    def __getitem__(self, name: str) -> VarInfo:
        try:
            return self._by_name[name]
        except KeyError:
            close = [n for n in self._by_name if n.startswith(name[:3])][:6]
            hint = f" (similar: {', '.join(close)})" if close else ""
            raise KeyError(f"the FMU has no variable `{name}`{hint}") from None

    def __iter__(self):
        return iter(self._by_name)

    def __len__(self) -> int:
        return len(self._by_name)

    def vrs(self) -> dict[str, int]:
        """{name: value reference} of every variable."""
        return {n: v.vr for n, v in self._by_name.items()}

    def kinds(self) -> dict[str, str]:
        """{name: kind} (``real``, ``int``, ``bool``, ``string``) of every variable."""
        return {n: v.kind for n, v in self._by_name.items()}

    def names(self, causality: str) -> list[str]:
        """The names of the variables of ``causality`` (``parameter``, ``input``, ``output``, ...)."""
        return [n for n, v in self._by_name.items() if v.causality == causality]

    def outputs(self) -> list[str]:
        return self.names("output")

    def starts(self, causality: str | None = None) -> dict[str, Any]:
        """The declared start values (of ``causality``, or all), converted to Python values."""
        return {n: coerce(v, v.start) for n, v in self._by_name.items()
                if v.start is not None and causality in (None, v.causality)}

    def split(self, values: Mapping[str, Any]) -> dict[str, list[tuple[str, Any]]]:
        """{kind: [(name, value converted to the kind), ...]} of ``values`` by name."""
        out: dict[str, list[tuple[str, Any]]] = {}
        for name, x in values.items():
            info = self[name]
            out.setdefault(info.kind, []).append((name, coerce(info, x)))
        return out

    def accessor(self, name: str) -> str:
        """fmpy's accessor suffix of the variable ``name`` (``Real``, ``Float64``, ``Int64``, ...)."""
        info = self[name]
        try:
            return ACCESSORS[self.version][info.type]
        except KeyError:
            raise TypeError(f"`{name}` has the type {info.type}, which FMI {self.version}.0 has no accessor for") from None

    def getter(self, slave: Any, kind: str):
        """The slave's getter of ``kind`` (by value references: ``getter(s, "real")([vr, ...])``)."""
        return getattr(slave, "get" + KIND_ACCESSORS[self.version][kind])

    def setter(self, slave: Any, kind: str):
        """The slave's setter of ``kind`` (``setter(s, "real")([vr, ...], [x, ...])``)."""
        return getattr(slave, "set" + KIND_ACCESSORS[self.version][kind])

    def groups(self, names: Iterable[str]) -> dict[str, tuple[list[str], list[int]]]:
        """``names`` grouped by accessor: {suffix: (names, value references)}, one call each."""
        out: dict[str, tuple[list[str], list[int]]] = {}
        for n in names:
            g = out.setdefault(self.accessor(n), ([], []))
            g[0].append(n)
            g[1].append(self[n].vr)
        return out

    @staticmethod
    def read_groups(slave: Any, groups: Mapping[str, tuple[list[str], list[int]]]) -> dict[str, Any]:
        """The values of :meth:`groups`' variables, one fmpy call per accessor."""
        out: dict[str, Any] = {}
        for suffix, (names, vrs) in groups.items():
            vals = getattr(slave, "get" + suffix)(vrs)
            if suffix == "Boolean":
                vals = [bool(x) for x in vals]
            elif suffix == "String":
                vals = [x.decode() if isinstance(x, bytes) else x for x in vals]
            out.update(zip(names, vals))
        return out

    def get(self, slave: Any, names: Iterable[str]) -> dict[str, Any]:
        """{name: value} of ``names``, read through ``slave`` with one call per type."""
        return self.read_groups(slave, self.groups(names))

    def set(self, slave: Any, values: Mapping[str, Any]) -> None:
        """Sets {name: value} through ``slave``, one call per variable (so that an error names it);
        values are passed as given (convert them with :func:`coerce` first where needed)."""
        for name, x in values.items():
            getattr(slave, "set" + self.accessor(name))([self[name].vr], [x])


def instantiate(md: Any, unzipdir: str | os.PathLike, instance_name: str, *, logging_on: bool = False,
                callbacks: Any = None, log_message: Any = None, early_return: bool = False) -> Any:
    """An instantiated fmpy slave (``FMU2Slave`` or ``FMU3Slave``, by the description's version) of
    the FMU extracted to ``unzipdir``. FMI 2.0 takes ``callbacks`` (an fmi2CallbackFunctions, its
    logger included); FMI 3.0 takes ``log_message`` and ``early_return``. Raises fmpy's
    FMICallException when the FMU refuses, ValueError for an option the version does not have."""
    version = fmi_version(md)
    where = dict(guid=md.guid, unzipDirectory=str(unzipdir), modelIdentifier=md.coSimulation.modelIdentifier,
                 instanceName=instance_name)
    if version == 2:
        if log_message is not None or early_return:
            raise ValueError("FMI 2.0 has no log_message callback nor early return (pass callbacks)")
        slave = FMU2Slave(**where)
        slave.instantiate(visible=False, callbacks=callbacks, loggingOn=logging_on)
        return slave
    if callbacks is not None:
        raise ValueError("FMI 3.0 takes log_message, not FMI 2.0 callbacks")
    from fmpy.fmi3 import FMU3Slave

    slave = FMU3Slave(**where)
    slave.instantiate(visible=False, loggingOn=logging_on, earlyReturnAllowed=early_return, logMessage=log_message)
    return slave


#: The configurations a :class:`Walker` can start from (see :meth:`FmuModel.start_values`).
CONFIGURATIONS = ("paper", "recommended")


class FmuModel:
    """Model description + extracted directory of one FMU file (one per process and file)."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path).resolve()
        self.sha256 = file_sha256(self.path)
        self.md = read_model_description(str(self.path))
        if self.md.coSimulation is None:
            raise ValueError(f"{self.path} has no Co-Simulation interface")
        self.guid = self.md.guid
        self.model_identifier = self.md.coSimulation.modelIdentifier
        self.can_get_set_state = bool(getattr(self.md.coSimulation, "canGetAndSetFMUstate", False))
        self.variables = Variables(self.md)
        self.version = self.variables.version
        #: Item names by value of each Enumeration variable, from its declared type (the core's
        #: names, e.g. ``trial_end``: 0 "none", 1 "fell", 2 "converged", 3 "truncated").
        self.enumerations: dict[str, dict[int, str]] = {
            v.name: {int(item.value): item.name for item in v.declaredType.items}
            for v in self.md.modelVariables if v.type == "Enumeration"
        }
        self.unzipdir = extract(str(self.path))
        atexit.register(shutil.rmtree, self.unzipdir, True)

    def var(self, name: str) -> VarInfo:
        """The variable ``name``; KeyError naming similar ones when there is none."""
        return self.variables[name]

    def item_names(self, name: str) -> dict[int, str]:
        """The item names by value of the Enumeration variable `name` (KeyError if it is none)."""
        try:
            return self.enumerations[name]
        except KeyError:
            raise KeyError(f"the FMU variable `{name}` is not an Enumeration") from None

    def has(self, name: str) -> bool:
        return name in self.variables

    def parameters(self) -> dict[str, VarInfo]:
        return {n: v for n, v in self.variables.items() if v.causality == "parameter"}

    def defaults(self) -> dict[str, Any]:
        """Start values of the parameters, typed."""
        return self.variables.starts("parameter")

    def start_values(self, configuration: str = "paper") -> dict[str, Any]:
        """Parameter values that make the FMU start as ``configuration``, typed: ``"paper"``, the
        paper's walker (``resources/paper_start_values.json``; the paper's studies and the
        Gymnasium task use it), or ``"recommended"``, the FMU's own start values (the recommended
        variant of biped-rl's learning study, whose policy the FMU ships)."""
        if configuration == "recommended":
            return {}
        if configuration != "paper":
            raise ValueError(f"configuration must be one of {CONFIGURATIONS}, got {configuration!r}")
        path = Path(self.unzipdir) / "resources" / "paper_start_values.json"
        try:
            values = json.loads(files.read_text(path))
        except (OSError, ValueError) as e:
            raise ValueError(f"{self.path} has no readable resources/paper_start_values.json: {e}") from None
        return {n: coerce(self.var(n), x) for n, x in values.items()}


def _float_or_none(x: Any) -> float | None:
    if x is None:
        return None
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def coerce(info: VarInfo, value: Any) -> Any:
    """Converts ``value`` to the Python type of the variable's kind; raises ValueError/TypeError."""
    kind = info.kind
    if kind == "real":
        if isinstance(value, bool):
            raise TypeError(f"`{info.name}` is {info.type}, got the boolean {value!r}")
        return float(value)
    if kind in ("int", "enum"):
        if isinstance(value, bool):
            raise TypeError(f"`{info.name}` is {info.type}, got the boolean {value!r}")
        if isinstance(value, str):
            value = float(value)
        f = float(value)
        if not math.isfinite(f) or f != int(f):
            raise ValueError(f"`{info.name}` is {info.type}, got {value!r}")
        return int(f)
    if kind == "bool":
        if isinstance(value, str):
            low = value.strip().lower()
            if low in ("true", "1", "yes", "on"):
                return True
            if low in ("false", "0", "no", "off"):
                return False
            raise ValueError(f"`{info.name}` is Boolean, got {value!r}")
        if isinstance(value, (int, float)) and value in (0, 1):
            return bool(value)
        raise TypeError(f"`{info.name}` is Boolean, got {value!r}")
    return "" if value is None else str(value)


_models: dict[tuple[str, int, int], FmuModel] = {}
_models_lock = threading.Lock()


def load_model(path: str | os.PathLike) -> FmuModel:
    """The cached :class:`FmuModel` of a file (re-read when the file changes)."""
    p = Path(path).resolve()
    st = p.stat()
    key = (str(p), st.st_mtime_ns, st.st_size)
    with _models_lock:
        m = _models.get(key)
        if m is None:
            m = FmuModel(p)
            _models[key] = m
        return m


# fmpy's native logger proxy (``addLoggerProxy``, needed to format the C varargs) keeps ONE
# Python callback per process: the last one registered receives the messages of every instance.
# So every Walker registers the same module-level callback, which dispatches on the instance
# name (unique per process) to the Walker that owns it.
_walkers_by_name: "weakref.WeakValueDictionary[str, Walker]" = weakref.WeakValueDictionary()


def _dispatch_log(env, instance_name, status, category, message):  # noqa: ANN001 - ctypes signature
    try:
        name = instance_name.decode("utf-8", "replace") if isinstance(instance_name, bytes) else str(instance_name)
        w = _walkers_by_name.get(name)
        if w is not None:
            w._logger(env, instance_name, status, category, message)
    except Exception:  # pragma: no cover - never let an exception cross the C boundary
        pass


_LOG_FN = fmi2CallbackLoggerTYPE(_dispatch_log)  # lives as long as the process


class Walker:
    """One instance of the FMU, driven step by step.

    ``start(params)`` (re)initialises it: ``fmi2Reset`` when it already ran, then
    ``fmi2SetupExperiment``, ``fmi2EnterInitializationMode``, the start values of its
    ``configuration`` (the paper's walker unless told ``"recommended"``) and then ``params`` by
    name, ``fmi2ExitInitializationMode``. ``step(h)`` advances by ``h`` seconds. A failed call
    leaves the instance unusable until the next ``start`` (which then re-instantiates it).
    """

    _counter = 0

    def __init__(self, model: FmuModel | str | os.PathLike, instance_name: str | None = None,
                 configuration: str = "paper"):
        self.model = model if isinstance(model, FmuModel) else load_model(model)
        if self.model.version != 2:
            raise ValueError(f"{self.model.path} is an FMI {self.model.version}.0 FMU; Walker drives the FMI 2.0 one")
        # Every start() sets these first, then its own parameters.
        self.configuration = configuration
        self.base_params = self.model.start_values(configuration)
        Walker._counter += 1
        # Unique per process: log messages are routed by instance name (see _dispatch_log).
        self.instance_name = f"{instance_name or 'biped'}_{os.getpid()}_{Walker._counter}"
        _walkers_by_name[self.instance_name] = self
        self._messages: list[tuple[int, str]] = []
        self._mark = 0
        self._slave: FMU2Slave | None = None
        self._needs_reset = False
        self._broken = False
        self._states: dict[str, tuple[Any, float]] = {}  # slot -> (fmi2FMUstate, time)
        self._event_log: list[str] | None = None  # messages of the logEvents category, when enabled
        self.time = 0.0
        self.runs = 0  # how many times start() initialised the FMU (instrumentation)

    # ----- lifecycle -----

    def _logger(self, env, instance_name, status, category, message):  # noqa: ANN001 - ctypes signature
        try:
            text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        except Exception:  # pragma: no cover - never let an exception cross the C boundary
            text = "<undecodable message>"
        if self._event_log is not None and category in (b"logEvents", "logEvents"):
            self._event_log.append(text)
            if len(self._event_log) > 1000:
                del self._event_log[:500]
        if status >= 1:
            self._messages.append((int(status), text))
            if len(self._messages) > 200:
                del self._messages[:100]
                self._mark = max(0, self._mark - 100)

    def _instantiate(self) -> None:
        cb = fmi2CallbackFunctions()
        cb.logger = _LOG_FN
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        addLoggerProxy(ctypes.byref(cb))
        self._callbacks = cb
        slave = self._call("fmi2Instantiate",
                           lambda: instantiate(self.model.md, self.model.unzipdir, self.instance_name, callbacks=cb))
        self._slave = slave
        if self._event_log is not None:
            self._call("fmi2SetDebugLogging", lambda: slave.setDebugLogging(True, ["logEvents"]))
        self._needs_reset = False
        self._broken = False
        self._states = {}

    def close(self) -> None:
        """Frees the instance (and its saved state)."""
        s = self._slave
        self._slave = None
        if s is None:
            return
        for st, _ in self._states.values():
            try:
                s.freeFMUstate(st)
            except Exception:
                pass
        self._states = {}
        try:
            s.freeInstance()
        except Exception:
            pass

    def __enter__(self) -> "Walker":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    # ----- calls -----

    def _new_messages(self) -> list[str]:
        msgs = [f"[{STATUS_NAMES.get(s, s)}] {t}" for s, t in self._messages[self._mark :]]
        self._mark = len(self._messages)
        return msgs

    def failed(self, function: str, status: int, detail: str = "") -> FmuError:
        """The error for an FMI call made outside :meth:`_call` (a raw C call) that returned
        ``status``: carries the FMU's messages since the call began; the instance is then
        re-instantiated by the next ``start``."""
        self._broken = True
        return FmuError(function, int(status), self._new_messages(), detail)

    def _call(self, function: str, thunk, detail: str = ""):
        self._mark = len(self._messages)
        try:
            return thunk()
        except FMICallException as e:
            self._broken = True
            raise FmuError(function, int(getattr(e, "status", 3)), self._new_messages(), detail) from None

    @property
    def slave(self) -> FMU2Slave:
        if self._slave is None:
            raise RuntimeError("the FMU instance is not started")
        return self._slave

    def start(self, params: Mapping[str, Any] | None = None, start_time: float = 0.0) -> None:
        """(Re)initialises the FMU with ``params`` (by name); raises FmuError / KeyError / ValueError."""
        if self._slave is None or self._broken:
            self.close()
            self._instantiate()
        elif self._needs_reset:
            self._call("fmi2Reset", self.slave.reset)
        self._needs_reset = True
        typed = self.typed_params({**self.base_params, **(params or {})})
        s = self.slave
        self._call("fmi2SetupExperiment", lambda: s.setupExperiment(tolerance=None, startTime=start_time))
        self._call("fmi2EnterInitializationMode", s.enterInitializationMode)
        self.set(typed)
        self._call("fmi2ExitInitializationMode", s.exitInitializationMode)
        self.time = start_time
        self.runs += 1

    def typed_params(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """Checks names and causality and converts values (before any FMI call)."""
        out: dict[str, Any] = {}
        for name, value in params.items():
            info = self.model.var(name)
            if info.causality not in ("parameter", "input"):
                raise ValueError(f"`{name}` is an {info.causality}, not a parameter or input")
            try:
                out[name] = coerce(info, value)
            except (TypeError, ValueError) as e:
                raise ValueError(f"bad value for `{name}`: {e}") from None
        return out

    def set(self, values: Mapping[str, Any]) -> None:
        """Sets variables by name, one FMI call per type (values already typed or coercible).

        Each value is set in its own call so that an error names the variable and value.
        """
        s, variables = self.slave, self.model.variables
        for name, value in values.items():
            one = {name: coerce(variables[name], value)}
            function = "fmi2Set" + variables.accessor(name)
            self._call(function, lambda: variables.set(s, one), f"{name} = {one[name]!r}")

    def enable_event_log(self) -> None:
        """Asks the FMU for its event messages (heel strikes, falls, trials: category logEvents)."""
        if self._event_log is None:
            self._event_log = []
            if self._slave is not None:
                s = self._slave
                self._call("fmi2SetDebugLogging", lambda: s.setDebugLogging(True, ["logEvents"]))

    def pop_events(self) -> list[str]:
        """The event messages logged since the last call."""
        if not self._event_log:
            return []
        out = list(self._event_log)
        self._event_log.clear()
        return out

    def set_real(self, vr: int, value: float) -> None:
        """Fast path for an input in the stepping loop (no name lookup)."""
        s = self.slave
        self._call("fmi2SetReal", lambda: s.setReal([vr], [value]))

    def step(self, h: float) -> None:
        """One communication step of ``h`` s from the current time."""
        s = self.slave
        t = self.time
        self._call("fmi2DoStep", lambda: s.doStep(currentCommunicationPoint=t, communicationStepSize=h), f"t = {t}, h = {h}")
        self.time = t + h

    def reader(self, names: Iterable[str]) -> "Reader":
        return Reader(self, list(names))

    def get(self, names: Iterable[str]) -> dict[str, Any]:
        return self.reader(names).read()

    # ----- FMU states (named slots, buffers reused) -----

    def save(self, slot: str = "default") -> None:
        """Saves the current FMU state in ``slot`` (an existing slot's buffer is overwritten in place)."""
        s = self.slave
        entry = self._states.get(slot)
        if entry is None:
            st = self._call("fmi2GetFMUstate", s.getFMUstate)
        else:
            st = entry[0]
            self._call("fmi2GetFMUstate", lambda: s.fmi2GetFMUstate(s.component, ctypes.byref(st)))
        self._states[slot] = (st, self.time)

    def restore(self, slot: str = "default") -> None:
        """Goes back to the state saved in ``slot``."""
        entry = self._states.get(slot)
        if entry is None:
            raise RuntimeError(f"no saved FMU state in slot {slot!r}")
        s = self.slave
        st, t = entry
        self._call("fmi2SetFMUstate", lambda: s.setFMUstate(st))
        self.time = t

    def has_state(self, slot: str = "default") -> bool:
        return slot in self._states

    def serialize(self) -> bytes:
        s = self.slave
        st = self._call("fmi2GetFMUstate", s.getFMUstate)
        try:
            return self._call("fmi2SerializeFMUstate", lambda: s.serializeFMUstate(st))
        finally:
            s.freeFMUstate(st)


class Reader:
    """Reads a fixed set of variables with one FMI call per type."""

    def __init__(self, walker: Walker, names: list[str]):
        self.walker = walker
        self.names = names
        self._groups = walker.model.variables.groups(names)

    def read(self) -> dict[str, Any]:
        return Variables.read_groups(self.walker.slave, self._groups)


# ----- per-process instance cache (used by the dask workers) -----

_local = threading.local()


def cached_walker(path: str | os.PathLike) -> Walker:
    """One reusable :class:`Walker` per thread and FMU file (workers run one run at a time)."""
    model = load_model(path)
    cache: dict[str, Walker] = getattr(_local, "walkers", None) or {}
    _local.walkers = cache
    key = f"{model.path}:{model.sha256}"
    w = cache.get(key)
    if w is None:
        w = Walker(model)
        cache[key] = w
    return w


__all__ = [
    "CONFIGURATIONS",
    "FMU_ENV",
    "FmuError",
    "FmuModel",
    "KINDS",
    "Reader",
    "VarInfo",
    "Variables",
    "Walker",
    "cached_walker",
    "coerce",
    "default_fmu_path",
    "file_sha256",
    "find_fmu",
    "fmi2FMUstate",
    "fmi_version",
    "instantiate",
    "load_model",
    "repo_root",
]
