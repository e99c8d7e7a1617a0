"""Bad inputs of issue 15 through both FMUs (fmpy and raw ctypes): a policy file that exists but is
malformed or of the wrong shape, a serialize buffer that is too small (not NULL), a negative or
NaN step_down_height, a non-UTF-8 string, and a resource location the FMU cannot use. Each is
refused with a message naming the field, changes nothing (the walk that follows is bit-identical
to one that never saw the bad input), and the next valid call works."""

import ctypes
import json
import math
from ctypes import byref, c_void_p, c_double, c_int, c_int64, c_uint, c_size_t, c_char_p, c_bool

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import ROOT, fmi3_log_callback
from test_fmu import raw  # noqa: F401 (the ctypes fixture)
from versions import H, Fmi2, outputs


def write_variants(tmp_path, shipped_policy):
    """{label: (path, text the error must contain)}: files that exist but are not a usable policy."""
    good = json.loads(open(shipped_policy).read())
    rows = good["values"]
    variants = {
        "not JSON": ("{ this is not json", "JSON error: key must be a string"),
        "empty": ("", "EOF while parsing"),
        "another format": (json.dumps({**good, "format": "biped-rl/simulation"}), "wrong format tag"),
        "a future version": (json.dumps({**good, "version": 99}), "version 99 (supported: 1)"),
        "too few states": (json.dumps({**good, "n_states": good["n_states"] - 1, "values": rows[:-1]}), "the learning parameters need"),
        "rows do not match n_actions": (json.dumps({**good, "values": [r[:-1] for r in rows]}), "row 0 has 20 entries, expected 21"),
        "a null value": (json.dumps({**good, "values": [[None] + r[1:] for r in rows]}), "non-finite Q value NaN at state 0, action 0"),
        "an unknown key": (json.dumps({**good, "extra": 1}), "unknown field `extra`"),
        "values of the wrong type": (json.dumps({**good, "values": "lots"}), "expected a sequence"),
    }
    out = {}
    for i, (label, (text, needle)) in enumerate(variants.items()):
        p = tmp_path / f"bad{i}.json"
        p.write_text(text)
        out[label] = (str(p), needle)
    return out


def refuse_each_bad_policy_file(s, logs, variants, set_policy_file, still_initializing, names_call=""):
    """Each file of `variants` (from `write_variants`), set by `set_policy_file`, makes
    exitInitializationMode fail with a message naming policy_file, the path, what is wrong and
    `names_call`; `still_initializing(path)` then checks the instance is still in Initialization Mode."""
    for label, (path, needle) in variants.items():
        logs.clear()
        set_policy_file(path)
        with pytest.raises(FMICallException):
            s.exitInitializationMode()
        text = logs.text()
        assert f"policy_file `{path}`" in text and needle in text and names_call in text, (label, text)
        still_initializing(path)


# --------------------------------------------------------------------------------------------
# FMI 2.0


def test_malformed_or_wrong_shape_policy_file_is_refused_by_name(slave, vr, md, logs, tmp_path, shipped_policy):
    s = slave("policy")
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setInteger([vr["controller_mode"]], [1])
    kp = s.getReal([vr["kp"]])[0]

    def still_initializing(path):
        # A parameter can be set (to its start value), and the file name is what was given.
        s.setReal([vr["kp"]], [kp])
        assert s.getString([vr["policy_file"]]) == [path.encode()]

    refuse_each_bad_policy_file(
        s,
        logs,
        write_variants(tmp_path, shipped_policy),
        set_policy_file=lambda path: s.setString([vr["policy_file"]], [path]),
        still_initializing=still_initializing,
    )
    s.setString([vr["policy_file"]], [shipped_policy])
    s.exitInitializationMode()
    got, _ = Fmi2(md).run(s, 0.0, 300)
    ref = slave("reference")
    Fmi2(md).init(ref, ints=[("controller_mode", 1)], strings=[("policy_file", shipped_policy)])
    want, _ = Fmi2(md).run(ref, 0.0, 300)
    for n in outputs(md):
        assert np.array_equal(got[n], want[n]), n


def test_negative_or_nan_step_down_height_is_refused_and_changes_nothing(slave, vr, md, logs):
    s = slave("height")
    Fmi2(md).init(s)
    Fmi2(md).run(s, 0.0, 200)
    for bad in (-0.01, -1e-300, math.nan, math.inf, -math.inf, 0.51):
        logs.clear()
        with pytest.raises(FMICallException):
            s.setReal([vr["step_down_height"]], [bad])
        text = logs.text()
        assert "`step_down_height`" in text and "no value was changed" in text, (bad, text)
        # A batch with a good value first changes nothing either.
        with pytest.raises(FMICallException):
            s.setReal([vr["set_point_offset"], vr["step_down_height"]], [0.1, bad])
        assert s.getReal([vr["step_down_height"], vr["set_point_offset"]]) == [0.0, 0.0]
    got, t = Fmi2(md).run(s, 0.2, 300)
    ref = slave("reference")
    Fmi2(md).init(ref)
    Fmi2(md).run(ref, 0.0, 200)
    want, _ = Fmi2(md).run(ref, 0.2, 300)
    for n in outputs(md):
        assert np.array_equal(got[n], want[n]), n
    s.setReal([vr["step_down_height"]], [0.036])  # the next valid call works
    s.doStep(currentCommunicationPoint=t, communicationStepSize=H)


def _ctypes_state(lib, c):
    lib.fmi2SerializeFMUstate.argtypes = [c_void_p, c_void_p, c_void_p, c_size_t]
    lib.fmi2SerializedFMUstateSize.argtypes = [c_void_p, c_void_p, c_void_p]
    lib.fmi2DeSerializeFMUstate.argtypes = [c_void_p, c_void_p, c_size_t, c_void_p]
    st = c_void_p()
    assert lib.fmi2GetFMUstate(c, byref(st)) == 0 and st.value
    size = c_size_t()
    assert lib.fmi2SerializedFMUstateSize(c, st, byref(size)) == 0
    return st, size.value


def test_serialize_into_a_too_small_buffer_is_refused(raw, logs):
    lib, c, _ = raw
    assert lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
    assert lib.fmi2EnterInitializationMode(c) == 0
    assert lib.fmi2ExitInitializationMode(c) == 0
    assert lib.fmi2DoStep(c, 0.0, H, 1) == 0
    st, size = _ctypes_state(lib, c)
    for short in (1, size // 2, size - 1):
        buf = (ctypes.c_ubyte * size)(*([0xAB] * size))
        assert lib.fmi2SerializeFMUstate(c, st, buf, short) == 3
        assert bytes(buf) == b"\xab" * size, "nothing was written"
        assert f"size {short} is smaller than fmi2SerializedFMUstateSize = {size}" in logs.text()
    buf = (ctypes.c_ubyte * size)()
    assert lib.fmi2SerializeFMUstate(c, st, buf, size) == 0
    again = c_void_p()
    assert lib.fmi2DeSerializeFMUstate(c, buf, size, byref(again)) == 0 and again.value
    assert lib.fmi2SetFMUstate(c, again) == 0
    assert lib.fmi2DoStep(c, H, H, 1) == 0


def test_non_utf8_strings_are_refused_by_name(raw, vr, logs):
    lib, c, _ = raw
    lib.fmi2GetString.argtypes = [c_void_p, c_void_p, c_size_t, c_void_p]
    sv = (c_uint * 1)(vr["policy_file"])

    def policy_file():
        out = (c_char_p * 1)()
        assert lib.fmi2GetString(c, sv, 1, out) == 0
        return out[0]

    assert lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
    assert lib.fmi2EnterInitializationMode(c) == 0  # values are readable from here on
    assert lib.fmi2SetString(c, sv, 1, (c_char_p * 1)(b"kept.json")) == 0
    for bad in (b"\xff\xfe", b"policy\xc3.json", b"\xed\xa0\x80"):  # invalid byte, cut sequence, surrogate
        logs.clear()
        assert lib.fmi2SetString(c, sv, 1, (c_char_p * 1)(bad)) == 3
        assert "value for `policy_file` is not valid UTF-8" in logs.text()
        two = (c_uint * 2)(vr["policy_file"], vr["policy_file"])
        assert lib.fmi2SetString(c, two, 2, (c_char_p * 2)(b"new.json", bad)) == 3
        assert policy_file() == b"kept.json"
    assert lib.fmi2SetString(c, sv, 1, (c_char_p * 1)("caf\u00e9.json".encode())) == 0
    assert policy_file() == "caf\u00e9.json".encode()


@pytest.mark.parametrize("location", [b"http://example.invalid/resources/", b"file://otherhost/resources",
                                      b"resources", b"file:///bad%zz", b"\xff\xfe"])
def test_a_resource_location_that_is_not_a_local_file_uri(raw, md, vr, logs, shipped_policy, location):
    lib, _, cb = raw
    c = c_void_p(lib.fmi2Instantiate(b"uri", 1, md.guid.encode(), location, ctypes.addressof(cb), 0, 0))
    assert c.value, "the FMU needs its resources only for the shipped policy: instantiation succeeds"
    try:
        assert "fmuResourceLocation" in logs.text() and "ignored" in logs.text(), logs.text()
        assert lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
        assert lib.fmi2EnterInitializationMode(c) == 0
        mode = (c_uint * 1)(vr["controller_mode"])
        lib.fmi2SetInteger.argtypes = [c_void_p, c_void_p, c_size_t, c_void_p]
        assert lib.fmi2SetInteger(c, mode, 1, (c_int * 1)(1)) == 0
        logs.clear()
        assert lib.fmi2ExitInitializationMode(c) == 3  # the shipped policy is out of reach: named
        assert "fmuResourceLocation" in logs.text() and "policy_file" in logs.text()
        sv = (c_uint * 1)(vr["policy_file"])
        assert lib.fmi2SetString(c, sv, 1, (c_char_p * 1)(shipped_policy.encode())) == 0
        assert lib.fmi2ExitInitializationMode(c) == 0  # an absolute policy_file needs no resources
        assert lib.fmi2DoStep(c, 0.0, H, 1) == 0
    finally:
        lib.fmi2FreeInstance(c)


# --------------------------------------------------------------------------------------------
# FMI 3.0


def test_fmi3_malformed_or_wrong_shape_policy_file_is_refused_by_name(slave3, vr3, logs, tmp_path, shipped_policy):
    s = slave3("policy3")
    s.enterInitializationMode(startTime=0.0)
    s.setInt64([vr3["controller_mode"]], [1])  # an Enumeration: FMI 3.0 sets it with fmi3SetInt64
    refuse_each_bad_policy_file(
        s,
        logs,
        write_variants(tmp_path, shipped_policy),
        set_policy_file=lambda path: s.setString([vr3["policy_file"]], [path]),
        still_initializing=lambda _path: s.setFloat64([vr3["kp"]], [3.0]),
        names_call="fmi3ExitInitializationMode",
    )
    s.setString([vr3["policy_file"]], [shipped_policy])
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)


def test_fmi3_negative_or_nan_step_down_height_is_refused_and_changes_nothing(slave3, vr3, logs):
    s, ref = slave3("height3"), slave3("reference3")
    for x in (s, ref):
        x.enterInitializationMode(startTime=0.0)
        x.exitInitializationMode()
    for bad in (-0.01, math.nan, -math.inf, 0.51):
        logs.clear()
        with pytest.raises(FMICallException):
            s.setFloat64([vr3["set_point_offset"], vr3["step_down_height"]], [0.1, bad])
        assert "`step_down_height`" in logs.text() and "no value was changed" in logs.text()
    assert s.getFloat64([vr3["step_down_height"], vr3["set_point_offset"]]) == [0.0, 0.0]
    names = ["q1", "q2", "q1d", "q2d", "hip_x", "energy"]
    for k in range(300):
        got = []
        for x in (s, ref):
            x.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
            got.append(x.getFloat64([vr3[n] for n in names]))
        assert got[0] == got[1], k
    s.setFloat64([vr3["step_down_height"]], [0.036])


INSTANTIATE3 = [c_char_p, c_char_p, c_char_p, c_bool, c_bool, c_bool, c_bool, c_void_p, c_size_t, c_void_p,
                c_void_p, c_void_p]


@pytest.fixture
def lib3(so3_path):
    lib = ctypes.CDLL(so3_path)
    lib.fmi3InstantiateCoSimulation.restype = c_void_p
    lib.fmi3InstantiateCoSimulation.argtypes = INSTANTIATE3
    lib.fmi3EnterInitializationMode.argtypes = [c_void_p, c_bool, c_double, c_double, c_bool, c_double]
    lib.fmi3DoStep.argtypes = [c_void_p, c_double, c_double, c_bool, c_void_p, c_void_p, c_void_p, c_void_p]
    lib.fmi3FreeInstance.argtypes = [c_void_p]
    lib.fmi3FreeInstance.restype = None
    lib.fmi3SetString.argtypes = [c_void_p, c_void_p, c_size_t, c_void_p, c_size_t]
    lib.fmi3GetString.argtypes = [c_void_p, c_void_p, c_size_t, c_void_p, c_size_t]
    lib.fmi3SetInt32.argtypes = [c_void_p, c_void_p, c_size_t, c_void_p, c_size_t]
    lib.fmi3GetFMUState.argtypes = [c_void_p, c_void_p]
    lib.fmi3SetFMUState.argtypes = [c_void_p, c_void_p]
    lib.fmi3SerializedFMUStateSize.argtypes = [c_void_p, c_void_p, c_void_p]
    lib.fmi3SerializeFMUState.argtypes = [c_void_p, c_void_p, c_void_p, c_size_t]
    lib.fmi3DeserializeFMUState.argtypes = [c_void_p, c_void_p, c_size_t, c_void_p]
    return lib


def _new3(lib, md3, resource_path, name=b"raw3"):
    cb = ctypes.cast(fmi3_log_callback(), c_void_p)
    c = lib.fmi3InstantiateCoSimulation(name, md3.guid.encode(), resource_path, False, False, False, False, None, 0,
                                        None, cb, None)
    assert c
    return c_void_p(c)


def _step3(lib, c, t, h):
    b = [c_bool(), c_bool(), c_bool()]
    return lib.fmi3DoStep(c, t, h, True, byref(b[0]), byref(b[1]), byref(b[2]), byref(c_double()))


def test_fmi3_serialize_into_a_too_small_buffer_is_refused(lib3, md3, logs):
    c = _new3(lib3, md3, (str(ROOT / "dist") + "/").encode())
    try:
        assert lib3.fmi3EnterInitializationMode(c, False, 0.0, 0.0, False, 0.0) == 0
        assert lib3.fmi3ExitInitializationMode(c) == 0
        assert _step3(lib3, c, 0.0, H) == 0
        st = c_void_p()
        assert lib3.fmi3GetFMUState(c, byref(st)) == 0
        size = c_size_t()
        assert lib3.fmi3SerializedFMUStateSize(c, st, byref(size)) == 0
        n = size.value
        for short in (1, n - 1):
            buf = (ctypes.c_ubyte * n)(*([0xAB] * n))
            assert lib3.fmi3SerializeFMUState(c, st, buf, short) == 3
            assert bytes(buf) == b"\xab" * n
            assert f"fmi3SerializeFMUState: size {short} is smaller than" in logs.text()
        buf = (ctypes.c_ubyte * n)()
        assert lib3.fmi3SerializeFMUState(c, st, buf, n) == 0
        again = c_void_p()
        assert lib3.fmi3DeserializeFMUState(c, buf, n, byref(again)) == 0
        assert lib3.fmi3SetFMUState(c, again) == 0
        assert _step3(lib3, c, H, H) == 0
    finally:
        lib3.fmi3FreeInstance(c)


def test_fmi3_non_utf8_strings_are_refused_by_name(lib3, md3, vr3, logs):
    c = _new3(lib3, md3, None)
    try:
        sv = (c_uint * 1)(vr3["policy_file"])
        assert lib3.fmi3EnterInitializationMode(c, False, 0.0, 0.0, False, 0.0) == 0
        assert lib3.fmi3SetString(c, sv, 1, (c_char_p * 1)(b"kept.json"), 1) == 0
        for bad in (b"\xff", b"x\xc3", b"\xed\xa0\x80"):
            logs.clear()
            assert lib3.fmi3SetString(c, sv, 1, (c_char_p * 1)(bad), 1) == 3
            assert "value for `policy_file` is not valid UTF-8" in logs.text()
        out = (c_char_p * 1)()
        assert lib3.fmi3GetString(c, sv, 1, out, 1) == 0 and out[0] == b"kept.json"
    finally:
        lib3.fmi3FreeInstance(c)


@pytest.mark.parametrize("resource_path", [b"http://example.invalid/resources/", b"/nonexistent/resources/",
                                           b"\xff\xfe"])
def test_fmi3_a_resource_path_the_fmu_cannot_use(lib3, md3, vr3, logs, shipped_policy, resource_path):
    c = _new3(lib3, md3, resource_path)
    try:
        assert "resourcePath" in logs.text()
        assert lib3.fmi3EnterInitializationMode(c, False, 0.0, 0.0, False, 0.0) == 0
        assert lib3.fmi3SetInt64(c, (c_uint * 1)(vr3["controller_mode"]), 1, (c_int64 * 1)(1), 1) == 0
        logs.clear()
        assert lib3.fmi3ExitInitializationMode(c) == 3
        assert "resourcePath" in logs.text() and "policy_file" in logs.text()
        sv = (c_uint * 1)(vr3["policy_file"])
        assert lib3.fmi3SetString(c, sv, 1, (c_char_p * 1)(shipped_policy.encode()), 1) == 0
        assert lib3.fmi3ExitInitializationMode(c) == 0
        assert _step3(lib3, c, 0.0, H) == 0
    finally:
        lib3.fmi3FreeInstance(c)
