"""The two FMUs, BipedWalker.fmu (FMI 2.0) and BipedWalker3.fmu (FMI 3.0), behind one small
interface, so that a test whose logic holds for both is written once and runs for each version
(the `fmi` fixture of conftest.py). Also the helpers every FMU test uses. The model description
lookup, typed access and instantiation are biped_studies.fmu's (conftest.py puts the checkout's
copy on the path)."""

import ctypes
from ctypes import byref, c_bool, c_char_p, c_double, c_int, c_size_t, c_uint, c_void_p

import numpy as np
from biped_studies.fmu import Variables, instantiate

H = 1e-3
DROP = 0.036
# Learning online over trial step-downs: the Q-table, traces and RNG are all part of an FMU state.
LEARNING = dict(reals=[("trial_step_down", 0.02), ("epsilon", 0.5)],
                ints=[("controller_mode", 2), ("seed", 7), ("steps_before_drop", 1)],
                bools=[("restart_after_fall", True)])


def typed(md, values):
    """Splits {name: value} by the variables' declared types: (reals, ints, bools) as lists of
    (name, value) pairs for Version.init, each value converted to its type."""
    kinds = Variables(md).split(values)
    return kinds.get("real", []), kinds.get("int", []) + kinds.get("enum", []), kinds.get("bool", [])


def outputs(md):
    return Variables(md).outputs()


def assert_identical(a, b, names, label=""):
    for n in names:
        x, y = np.asarray(a[n], dtype=float), np.asarray(b[n], dtype=float)
        assert x.shape == y.shape, (label, n, x.shape, y.shape)
        diff = np.flatnonzero(x != y)
        assert diff.size == 0, f"{label}{n} differs first at sample {diff[0]}: {x[diff[0]]!r} != {y[diff[0]]!r}"


def drop_input(at=2.0, height=DROP, stop=10.0):
    return np.array([(0.0, 0.0), (at, 0.0), (at, height), (stop, height)],
                    dtype=[("time", np.float64), ("step_down_height", np.float64)])


def rss_kib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


class Version:
    """What differs between the versions, as the shared tests need it. `make(name, logging_on)`
    gives an instantiated fmpy slave whose log messages the test's LogCapture records."""

    def __init__(self, md, make=None, so_path=None):
        self.md, self.make, self.so_path = md, make, so_path
        self.variables = Variables(md)
        self.vr = self.variables.vrs()
        # The declared start values (the recommended configuration), as Python values.
        self.start = self.variables.starts()
        self.types = self.variables.kinds()
        self.outputs = self.variables.outputs()

    def fn(self, name):
        """The C name of a function, e.g. fn("DoStep") is fmi2DoStep or fmi3DoStep."""
        return self.PREFIX + self.NAMES.get(name, name)

    def values(self, s, kind, names):
        if kind == "int" and any(self.types[n] == "enum" for n in names):
            # An Enumeration among Int32s (FMI 3.0 reads it with fmi3GetInt64): one call each.
            return [self.get_refs(s, self.types[n], [self.vr[n]])[0] for n in names]
        return self.get_refs(s, kind, [self.vr[n] for n in names])

    def get_refs(self, s, kind, vrs):
        """Values of kind real, int, bool or string by value reference."""
        return self.variables.getter(s, kind)(vrs)

    def set_refs(self, s, kind, vrs, xs):
        return self.variables.setter(s, kind)(vrs, xs)

    def set(self, s, kind, pairs):
        """Sets (name, value) pairs, one call each."""
        for name, x in pairs:
            self.set_refs(s, self.types.get(name, kind), [self.vr[name]], [x])

    def init(self, s, reals=(), ints=(), bools=(), strings=(), start=0.0, stop=None):
        self.enter_initialization(s, start, stop)
        for kind, pairs in (("real", reals), ("int", ints), ("bool", bools), ("string", strings)):
            self.set(s, kind, pairs)
        s.exitInitializationMode()

    def run(self, s, t0, n, h=H, inputs=None, names=None):
        """Steps n times on the grid t_k = t0 + k*h (as fmpy does); returns ({name: array} of the
        values after each step, the end time). inputs: {step index: {name: real value}}."""
        names = names or self.outputs
        rec = {n_: [] for n_ in names}
        t = t0
        for k in range(n):
            self.set(s, "real", (inputs or {}).get(k, {}).items())
            nxt = t0 + (k + 1) * h
            self.step(s, t, nxt - t)
            t = nxt
            for name in names:
                rec[name].append(self.values(s, self.types[name], [name])[0])
        return {k: np.array(v, dtype=float) for k, v in rec.items()}, t

    def fresh(self, unzipped, name, logs):
        """A slave that loads the library itself (freeInstance unloads it)."""
        return instantiate(self.md, unzipped, name, **self.logging(logs))

    def state(self, s, op, *args, **kw):
        """An FMU-state function by its FMI 3.0 spelling (getFMUState, deserializeFMUState, ...)."""
        return getattr(s, self.STATE_NAMES.get(op, op))(*args, **kw)

    # Raw ctypes access for the lifecycle tests (no fmpy in between).

    def c(self, lib, name):
        """The C function `name` (without prefix) of `lib`, as declared by `declare`."""
        return getattr(lib, self.fn(name))

    def library(self):
        lib = ctypes.CDLL(self.so_path)
        self.declare(lib)
        return lib

    def raw_walk(self, lib, c, kp, steps, out):
        """Initialises the raw instance `c` with kp and walks `steps` steps of H; appends every
        status (and q1 after each step) to `out` (no assert: it may run in a thread)."""
        out.append(("init", self.raw_enter_initialization(lib, c)))
        out.append(("kp", self.raw_set_real(lib, c, self.vr["kp"], kp)))
        out.append(("exit", self.c(lib, "ExitInitializationMode")(c)))
        q1, v = (c_uint * 1)(self.vr["q1"]), (c_double * 1)()
        for k in range(steps):
            status = self.raw_step(lib, c, k * H, H)
            self.raw_get_real(lib, c, q1, v)
            out.append((status, v[0]))


class Fmi2(Version):
    version = 2
    PREFIX = "fmi2"
    NAMES = {"GetFMUState": "GetFMUstate", "DeserializeFMUState": "DeSerializeFMUstate", "GetFloat64": "GetReal",
             "SetFloat64": "SetReal", "GetInt32": "GetInteger"}
    STATE_NAMES = {"getFMUState": "getFMUstate", "setFMUState": "setFMUstate", "freeFMUState": "freeFMUstate",
                   "serializeFMUState": "serializeFMUstate", "deserializeFMUState": "deSerializeFMUstate"}
    # Bytes no state can be: fmpy passes b"" as a zero-length array.
    EMPTY_STATE = b""
    # Calls refused in initialization mode, and in stepping (with what the log says why).
    REFUSED_IN_INITIALIZATION = (lambda s: s.enterInitializationMode(), lambda s: s.setupExperiment(startTime=0.0))
    REFUSED_IN_STEPPING = ((lambda s: s.cancelStep(), "never a step in progress"),)

    def enter_initialization(self, s, start=0.0, stop=None):
        s.setupExperiment(startTime=start, stopTime=stop)
        s.enterInitializationMode()

    def step(self, s, t, h):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def declare(self, lib):
        lib.fmi2Instantiate.restype = c_void_p
        lib.fmi2Instantiate.argtypes = [c_char_p, c_int, c_char_p, c_char_p, c_void_p, c_int, c_int]
        lib.fmi2DoStep.argtypes = [c_void_p, c_double, c_double, c_int]
        lib.fmi2SetupExperiment.argtypes = [c_void_p, c_int, c_double, c_double, c_int, c_double]
        lib.fmi2FreeInstance.argtypes = [c_void_p]
        lib.fmi2FreeInstance.restype = None

    def raw_new(self, lib, name):
        from fmpy.fmi2 import fmi2CallbackFunctions
        self._callbacks = fmi2CallbackFunctions()  # no logger at all: allowed, nothing is logged
        return c_void_p(lib.fmi2Instantiate(name, 1, self.md.guid.encode(), None,
                                            ctypes.addressof(self._callbacks), 0, 0))

    def raw_enter_initialization(self, lib, c):
        status = lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
        return status or lib.fmi2EnterInitializationMode(c)

    def raw_step(self, lib, c, t, h):
        return lib.fmi2DoStep(c, t, h, 1)

    def raw_set_real(self, lib, c, vr, x):
        return lib.fmi2SetReal(c, (c_uint * 1)(vr), 1, (c_double * 1)(x))

    def raw_get_real(self, lib, c, vrs, out):
        return lib.fmi2GetReal(c, vrs, len(vrs), out)

    def logging(self, logs):
        """How an instance of this version logs into `logs` (instantiate's keyword arguments)."""
        return {"callbacks": logs.callbacks()}


class Fmi3(Version):
    version = 3
    PREFIX = "fmi3"
    NAMES = {}
    STATE_NAMES = {}
    # fmpy's FMI 3.0 API cannot pass a zero-length array; one zero byte is no state either.
    EMPTY_STATE = b"\0"
    REFUSED_IN_INITIALIZATION = (lambda s: s.enterInitializationMode(startTime=0.0),)
    REFUSED_IN_STEPPING = ((lambda s: s.enterStepMode(), "fmi3ExitInitializationMode enters Step Mode"),
                           (lambda s: s.enterEventMode(), "no Event Mode"),
                           (lambda s: s.updateDiscreteStates(), "no Event Mode"))

    def __init__(self, md, make=None, so_path=None):
        super().__init__(md, make, so_path)
        self.outputs = [n for n in self.outputs if n != "time"]

    def enter_initialization(self, s, start=0.0, stop=None):
        s.enterInitializationMode(startTime=start, stopTime=stop)

    def step(self, s, t, h):
        _, terminate, early, reached = s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        assert not terminate and not early and reached == t + h

    def declare(self, lib):
        lib.fmi3InstantiateCoSimulation.restype = c_void_p
        lib.fmi3InstantiateCoSimulation.argtypes = [c_char_p, c_char_p, c_char_p, c_bool, c_bool, c_bool, c_bool,
                                                    c_void_p, c_size_t, c_void_p, c_void_p, c_void_p]
        lib.fmi3DoStep.argtypes = [c_void_p, c_double, c_double, c_bool, c_void_p, c_void_p, c_void_p, c_void_p]
        lib.fmi3EnterInitializationMode.argtypes = [c_void_p, c_bool, c_double, c_double, c_bool, c_double]
        lib.fmi3FreeInstance.argtypes = [c_void_p]
        lib.fmi3FreeInstance.restype = None

    def raw_new(self, lib, name, early_return=False):
        return c_void_p(lib.fmi3InstantiateCoSimulation(name, self.md.guid.encode(), None, False, False, False,
                                                        early_return, None, 0, None, None, None))

    def raw_enter_initialization(self, lib, c):
        return lib.fmi3EnterInitializationMode(c, False, 0.0, 0.0, False, 0.0)

    def raw_step(self, lib, c, t, h):
        flags, last = [c_bool(), c_bool(), c_bool()], c_double()
        return lib.fmi3DoStep(c, t, h, True, byref(flags[0]), byref(flags[1]), byref(flags[2]), byref(last))

    def raw_set_real(self, lib, c, vr, x):
        return lib.fmi3SetFloat64(c, (c_uint * 1)(vr), 1, (c_double * 1)(x), 1)

    def raw_get_real(self, lib, c, vrs, out):
        return lib.fmi3GetFloat64(c, vrs, len(vrs), out, len(out))

    def logging(self, logs):
        from conftest import log_message3
        return {"log_message": log_message3}
