"""The tests whose logic holds for both FMUs, run once per FMI version (the `fmi` fixture):
FMU states, reset, bad input (errors with a log message that change nothing), logging, and the
lifecycle (many instances, unloading, threads). test_fmu.py and test_fmu3.py hold what only one
version has."""

import math
import threading

import pytest
from ctypes import byref, c_void_p
from fmpy.fmi1 import FMICallException

from versions import H, LEARNING, assert_identical, rss_kib


# --------------------------------------------------------------------------------------------
# FMU state and reset


def test_state_get_set_serialize_deserialize_continue_identically(fmi):
    s = fmi.make("state")
    fmi.init(s, **LEARNING)
    _, t = fmi.run(s, 0.0, 3000)
    state = fmi.state(s, "getFMUState")
    blob = fmi.state(s, "serializeFMUState", state)
    a, _ = fmi.run(s, t, 3000)
    fmi.state(s, "setFMUState", state)
    b, _ = fmi.run(s, t, 3000)
    assert_identical(a, b, fmi.outputs, "set: ")
    restored = fmi.state(s, "deserializeFMUState", blob)
    fmi.state(s, "setFMUState", restored)
    c, _ = fmi.run(s, t, 3000)
    assert_identical(a, c, fmi.outputs, "deserialized: ")
    fmi.state(s, "freeFMUState", state)
    fmi.state(s, "freeFMUState", restored)
    # Another, fresh instance continues from the bytes as well.
    other = fmi.make("state2")
    st = fmi.state(other, "deserializeFMUState", blob)
    fmi.state(other, "setFMUState", st)
    fmi.state(other, "freeFMUState", st)
    d, _ = fmi.run(other, t, 3000)
    assert_identical(a, d, fmi.outputs, "other instance: ")


def test_reset_returns_to_a_fresh_start(fmi):
    s = fmi.make("reset")
    fmi.init(s, reals=[("kp", 3.6)], ints=[("controller_mode", 2)])
    fmi.run(s, 0.0, 1500)
    s.reset()
    fmi.enter_initialization(s)
    assert fmi.values(s, "real", ["kp"]) == [fmi.start["kp"]] and fmi.start["kp"] != 3.6
    assert fmi.values(s, "int", ["controller_mode"]) == [0]
    s.exitInitializationMode()
    after_reset, _ = fmi.run(s, 0.0, 1500)
    f = fmi.make("fresh")
    fmi.init(f)
    fresh, _ = fmi.run(f, 0.0, 1500)
    assert_identical(after_reset, fresh, fmi.outputs)


# --------------------------------------------------------------------------------------------
# Bad input: errors with a log message, nothing changed, no crash


def test_wrong_call_order_is_an_error_with_a_log_message(fmi, logs):
    s = fmi.make("order")
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    assert f"{fmi.fn('DoStep')} is not allowed in state Instantiated" in logs.text()
    with pytest.raises(FMICallException):
        fmi.values(s, "real", ["q1"])
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    fmi.enter_initialization(s)
    for call in fmi.REFUSED_IN_INITIALIZATION:
        with pytest.raises(FMICallException):
            call(s)
    # Outputs are computed from the current parameters in initialization mode.
    assert fmi.values(s, "real", ["q1"])[0] < 0
    s.exitInitializationMode()
    for call, why in fmi.REFUSED_IN_STEPPING:
        with pytest.raises(FMICallException):
            call(s)
        assert why in logs.text()
    fmi.step(s, 0.0, H)
    s.terminate()
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=H, communicationStepSize=H)
    assert f"{fmi.fn('DoStep')} is not allowed in state Terminated" in logs.text()
    assert fmi.values(s, "real", ["q1"])[0] != 0  # values stay readable
    other = {2: "fmi3", 3: "fmi2"}[fmi.version]
    assert other not in logs.text(), "the messages name the version's own functions"


def test_nan_inf_and_out_of_range_values_change_nothing(fmi, logs):
    s = fmi.make("nan")
    fmi.enter_initialization(s)
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(FMICallException):
            fmi.set_refs(s, "real", [fmi.vr["kp"], fmi.vr["kd"]], [4.0, bad])
    assert "is not finite" in logs.text() and "no value was changed" in logs.text()
    assert fmi.values(s, "real", ["kp", "kd"]) == [fmi.start["kp"], fmi.start["kd"]]
    with pytest.raises(FMICallException):
        fmi.set(s, "int", [("controller_mode", 7)])
    assert "outside its range [0, 3]" in logs.text()
    with pytest.raises(FMICallException):
        fmi.set(s, "real", [("step_down_1_height", 0.6)])
    with pytest.raises(FMICallException):
        fmi.set(s, "real", [("q1", 0.1)])
    assert "`q1` is an output" in logs.text()
    s.exitInitializationMode()
    with pytest.raises(FMICallException):
        fmi.set(s, "real", [("kp", 4.0)])
    assert "`kp` is a fixed parameter" in logs.text()
    with pytest.raises(FMICallException):
        fmi.set(s, "real", [("set_point_offset", math.nan)])
    fmi.set(s, "real", [("set_point_offset", 0.1)])  # inputs can be set


def test_unknown_value_references_and_wrong_types(fmi, logs):
    s = fmi.make("vr")
    fmi.init(s)
    for call in (lambda: fmi.get_refs(s, "real", [9999]),
                 lambda: fmi.set_refs(s, "real", [fmi.vr["set_point_offset"], 9999], [0.1, 1.0]),
                 lambda: fmi.get_refs(s, "int", [9999]), lambda: fmi.get_refs(s, "bool", [100000]),
                 lambda: fmi.get_refs(s, "string", [4294967295])):
        with pytest.raises(FMICallException):
            call()
    assert "unknown value reference 9999" in logs.text()
    assert fmi.values(s, "real", ["set_point_offset"]) == [0.0]
    with pytest.raises(FMICallException):
        fmi.values(s, "real", ["fallen"])
    real = {2: "Real", 3: "Float64"}[fmi.version]
    assert f"is the Boolean variable `fallen`, not a {real} variable" in logs.text()


def test_invalid_parameter_combinations_name_the_parameter(fmi, logs):
    s = fmi.make("combo")
    fmi.enter_initialization(s)
    fmi.set(s, "real", [("leg_com", 0.45)])
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert "invalid parameter `leg_com` = 0.45" in logs.text()
    fmi.set(s, "real", [("leg_com", 0.11)])
    fmi.set(s, "bool", [("stop_on_fall", True), ("restart_after_fall", True)])
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert "`stop_on_fall` and `restart_after_fall`" in logs.text()
    fmi.set(s, "bool", [("restart_after_fall", False)])
    fmi.set(s, "string", [("policy_file", "/nonexistent/policy.json")])
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert "policy_file: cannot read `/nonexistent/policy.json`" in logs.text()
    fmi.set(s, "string", [("policy_file", "")])
    s.exitInitializationMode()  # fixed: initialisation succeeds


def test_communication_point_checks(fmi, logs):
    s = fmi.make("time")
    fmi.init(s, stop=0.01)
    for t, h in [(0.5, H), (0.0, -H), (0.0, 0.0), (0.0, math.nan), (math.inf, H)]:
        with pytest.raises(FMICallException):
            s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    assert "does not match the FMU time" in logs.text()
    assert "communicationStepSize must be finite and > 0" in logs.text()
    for k in range(10):  # hosts send t = n*h with round-off: accepted
        s.doStep(currentCommunicationPoint=(k * 0.001) * (1 + 1e-13), communicationStepSize=H)
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.01, communicationStepSize=H)
    assert "beyond the stopTime" in logs.text()


def test_garbage_and_truncated_state_bytes_are_rejected(fmi, logs):
    s = fmi.make("garbage")
    fmi.init(s)
    fmi.run(s, 0.0, 100)
    q1 = fmi.values(s, "real", ["q1"])
    st = fmi.state(s, "getFMUState")
    blob = fmi.state(s, "serializeFMUState", st)
    for bad in (b"garbage" * 100, blob[: len(blob) // 2], blob[:-1], blob + b"\0",
                blob[:40] + bytes([blob[40] ^ 0xFF]) + blob[41:], fmi.EMPTY_STATE):
        with pytest.raises(FMICallException):
            fmi.state(s, "deserializeFMUState", bad)
    text = logs.text()
    assert "bad magic bytes" in text and "checksum mismatch" in text and fmi.fn("DeserializeFMUState") in text
    with pytest.raises(FMICallException):
        fmi.state(s, "setFMUState", c_void_p(12345))
    assert "is not an FMU state of this instance" in logs.text()
    assert fmi.values(s, "real", ["q1"]) == q1  # nothing changed
    fmi.state(s, "freeFMUState", st)
    with pytest.raises(FMICallException):
        fmi.state(s, "setFMUState", st)  # freed


# --------------------------------------------------------------------------------------------
# Logging


def test_debug_logging_categories(fmi, logs):
    s = fmi.make("log", logging_on=True)
    s.setDebugLogging(True, ["logEvents"])  # this call itself is still logged under logCalls
    logs.clear()
    fmi.init(s)
    fmi.run(s, 0.0, 1000, names=["q1"])
    cats = {c for (_, _, c, _) in logs.records}
    assert "logEvents" in cats and "logCalls" not in cats
    assert any("heel strike 1 (step length" in m for m in logs.messages())
    logs.clear()
    s.setDebugLogging(False, [])
    fmi.run(s, 1.0, 500, names=["q1"])
    assert logs.records == []
    with pytest.raises(FMICallException):
        fmi.get_refs(s, "real", [9999])
    assert [c for (_, _, c, _) in logs.records] == ["logStatusError"]  # errors still reported
    s.setDebugLogging(True, [])
    logs.clear()
    s.doStep(currentCommunicationPoint=1.5, communicationStepSize=H)
    call = fmi.fn("DoStep") + "(currentCommunicationPoint=1.5"
    assert any(c == "logCalls" and call in m for (_, _, c, m) in logs.records)


# --------------------------------------------------------------------------------------------
# Lifecycle: many instances, memory, unloading, threads


def test_1000_instantiate_free_cycles_keep_memory_flat(fmi):
    lib = fmi.library()

    def cycle():
        c = fmi.raw_new(lib, b"cycle")
        assert c.value
        out = []
        fmi.raw_walk(lib, c, 3.0, 5, out)
        assert all(x[1] == 0 for x in out[:3]) and all(status == 0 for status, _ in out[3:]), out
        st = c_void_p()
        assert fmi.c(lib, "GetFMUState")(c, byref(st)) == 0  # left for FreeInstance to free
        fmi.c(lib, "FreeInstance")(c)

    for _ in range(50):
        cycle()
    before = rss_kib()
    for _ in range(1000):
        cycle()
    after = rss_kib()
    print(f"VmRSS before {before} KiB, after 1000 cycles {after} KiB")
    assert after - before < 1024, (before, after)


def test_load_and_unload_the_library_many_times(fmi, logs, request):
    unzipped = request.getfixturevalue("unzipped" if fmi.version == 2 else "unzipped3")
    values = []
    for i in range(20):
        s = fmi.fresh(unzipped, f"load{i}", logs)
        fmi.enter_initialization(s)
        s.exitInitializationMode()
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
        values.append(fmi.values(s, "real", ["q1"])[0])
        s.terminate()
        s.freeInstance()  # also unloads the shared library
    # Every fresh load computes the same first step: no state survives an unload.
    assert len(values) == 20 and len(set(values)) == 1 and math.isfinite(values[0])


def test_instances_in_several_threads(fmi):
    lib = fmi.library()

    def walk(kp, out):
        # No assert here: in a thread it would not fail the test. Statuses go into `out`.
        c = fmi.raw_new(lib, b"thread")
        out.append(("instantiate", bool(c.value)))
        fmi.raw_walk(lib, c, kp, 3000, out)
        fmi.c(lib, "FreeInstance")(c)

    kps = [3.0, 3.2, 3.0, 3.2]
    serial = []
    for kp in kps:
        out = []
        walk(kp, out)
        serial.append(out)
    outs = [[] for _ in kps]
    threads = [threading.Thread(target=walk, args=(kp, o)) for kp, o in zip(kps, outs)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for run in serial:
        assert run[0] == ("instantiate", True) and all(x[1] == 0 for x in run[1:4]), run[:4]
        assert len(run) == 3004 and all(status == 0 for status, _ in run[4:])
    assert outs == serial
    assert serial[0] == serial[2] and serial[0] != serial[1]
