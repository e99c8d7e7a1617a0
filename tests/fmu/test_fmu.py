"""The BipedWalker FMU through fmpy (and raw ctypes): validity, bit-identity with the native
core, the 36 mm step-down, FMU states, isolation of instances, error handling, memory."""

import ctypes
import math
import threading
import zipfile
from ctypes import byref, c_void_p, c_double, c_int, c_uint, c_size_t, c_char_p, POINTER

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated, fmi2DoStepStatus
from fmpy.validation import validate_fmu

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

H = 1e-3
DROP = 0.036


def outputs(md):
    return [v.name for v in md.modelVariables if v.causality == "output"]


def run(s, vr, md, t0, n, h=H, inputs=None, names=None):
    """Steps an initialised slave n times on the grid t_k = t0 + k*h (as fmpy does); returns
    {name: array} of the outputs after each step. inputs: {step index: {name: value}}."""
    names = names or outputs(md)
    kinds = {v.name: v.type for v in md.modelVariables}
    rec = {n_: [] for n_ in names}
    t = t0
    for k in range(n):
        for name, value in (inputs or {}).get(k, {}).items():
            s.setReal([vr[name]], [value])
        nxt = t0 + (k + 1) * h
        s.doStep(currentCommunicationPoint=t, communicationStepSize=nxt - t)
        t = nxt
        for name in names:
            get = {"Real": s.getReal, "Integer": s.getInteger, "Boolean": s.getBoolean}[kinds[name]]
            rec[name].append(get([vr[name]])[0])
    return {k: np.array(v, dtype=float) for k, v in rec.items()}, t


def init(s, vr, reals=(), ints=(), bools=(), strings=(), start=0.0, stop=None):
    s.setupExperiment(startTime=start, stopTime=stop)
    s.enterInitializationMode()
    for n, x in reals:
        s.setReal([vr[n]], [x])
    for n, x in ints:
        s.setInteger([vr[n]], [x])
    for n, x in bools:
        s.setBoolean([vr[n]], [x])
    for n, x in strings:
        s.setString([vr[n]], [x])
    s.exitInitializationMode()


def assert_identical(a, b, names, label=""):
    for n in names:
        x, y = np.asarray(a[n], dtype=float), np.asarray(b[n], dtype=float)
        assert x.shape == y.shape, (label, n, x.shape, y.shape)
        diff = np.flatnonzero(x != y)
        assert diff.size == 0, f"{label}{n} differs first at sample {diff[0]}: {x[diff[0]]!r} != {y[diff[0]]!r}"


def drop_input(at=2.0, height=DROP, stop=10.0):
    return np.array([(0.0, 0.0), (at, 0.0), (at, height), (stop, height)],
                    dtype=[("time", np.float64), ("step_down_height", np.float64)])


# --------------------------------------------------------------------------------------------
# The package


def test_validate_fmu_reports_no_problems(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_package_layout_and_committed_model_description(fmu_path, unzipped):
    names = set(zipfile.ZipFile(fmu_path).namelist())
    for f in ["modelDescription.xml", "binaries/linux64/BipedWalker.so", "resources/policy.json",
              "documentation/index.html"]:
        assert f in names, f
    packaged = (unzipped / "modelDescription.xml").read_text()
    committed = (ROOT / "modelDescription" / "BipedWalker.xml").read_text()
    assert packaged == committed, "run `cargo xtask fmu --write-model-description`"


def test_documentation_is_generated_from_the_table(unzipped, md):
    html = (unzipped / "documentation" / "index.html").read_text()
    for v in md.modelVariables:
        assert f"<code>{v.name}</code>" in html, v.name
    for needle in ["How a fall is reported", "FMU state and serialization", "fmi2DoStep", md.guid]:
        assert needle in html


def test_model_description_content(md):
    cs = md.coSimulation
    assert cs.modelIdentifier == "BipedWalker"
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.canHandleVariableCommunicationStepSize
    de = md.defaultExperiment
    assert (float(de.startTime), float(de.stopTime), float(de.stepSize)) == (0.0, 20.0, 0.001)
    units = {u.name for u in md.unitDefinitions}
    assert {"m", "kg", "s", "rad", "rad/s", "N.m", "kg.m2", "m/s2", "N.m/rad", "N.m.s/rad", "J"} <= units
    cats = {c.name for c in md.logCategories}
    assert {"logStatusError", "logStatusWarning", "logEvents", "logCalls", "logAll"} <= cats
    by = {v.name: v for v in md.modelVariables}
    assert by["controller_mode"].type == "Integer" and "3 external" in by["controller_mode"].description
    assert by["kp"].unit == "N.m/rad" and by["kp"].variability == "fixed"
    assert by["set_point_offset"].causality == "input" and by["step_down_height"].causality == "input"
    assert by["fallen"].type == "Boolean" and by["fallen"].causality == "output"
    assert len(md.outputs) == len(outputs(md)) == len(md.initialUnknowns)


# --------------------------------------------------------------------------------------------
# Trajectories: equal to the native core, bit for bit


def test_simulate_fmu_walks_20_s_identical_to_native(fmu_path, md, native):
    res = simulate_fmu(fmu_path, stop_time=20.0, output_interval=H)
    assert len(res) == 20001 and res["time"][-1] == pytest.approx(20.0)
    assert not res["fallen"].any()
    assert res["step_count"][-1] > 40 and res["hip_x"][-1] > 5.0
    nat = native("--stop", 20, "--h", H)
    assert_identical({n: res[n] for n in outputs(md)}, nat, outputs(md))


def test_learned_policy_over_a_terrain_step_down_identical_to_native(fmu_path, md, native, shipped_policy):
    start = {"controller_mode": 1, "step_down_1_position": 0.75, "step_down_1_height": DROP}
    res = simulate_fmu(fmu_path, stop_time=8.0, output_interval=H, start_values=start)
    nat = native("--stop", 8, "--h", H, "--mode", 1, "--policy", shipped_policy, "--step-down", 0.75, DROP)
    assert_identical({n: res[n] for n in outputs(md)}, nat, outputs(md))


def test_input_step_down_identical_to_native(slave, vr, md, native, shipped_policy):
    s = slave("input")
    init(s, vr, ints=[("controller_mode", 1)])
    rec, _ = run(s, vr, md, 0.0, 6000, inputs={2000: {"step_down_height": DROP}})
    nat = native("--stop", 6, "--h", H, "--mode", 1, "--policy", shipped_policy, "--input-drop", 2.0, DROP)
    assert_identical(rec, {k: v[1:] for k, v in nat.items()}, outputs(md))


# --------------------------------------------------------------------------------------------
# The 36 mm step-down: PD alone falls, the shipped learned policy recovers


def test_36_mm_step_down_pd_falls_learned_policy_recovers(fmu_path):
    runs = {}
    for mode in (0, 1):
        runs[mode] = simulate_fmu(fmu_path, stop_time=10.0, output_interval=H, input=drop_input(),
                                  start_values={"controller_mode": mode})
    pd, learned = runs[0], runs[1]
    assert pd["fallen"][-1], "PD alone should fall after a 36 mm step-down"
    t_fall = pd["time"][np.argmax(pd["fallen"])]
    assert 2.0 < t_fall < 4.0, t_fall
    assert pd["last_reward"][-1] == -100.0
    assert not learned["fallen"].any(), "the shipped policy should recover from 36 mm"
    assert learned["step_count"][-1] >= 20
    after = learned["time"] > 2.0
    assert learned["phi_act"][after].max() > 0.5, "the policy acted with a set-point pulse"
    late = learned["time"] >= 8.0
    assert learned["step_count"][-1] > learned["step_count"][late][0], "still walking at the end"
    assert learned["trial_count"][-1] == 1


def test_stop_on_fall_discards_and_requests_termination(fmu_path, slave, vr, md, logs):
    res = simulate_fmu(fmu_path, stop_time=10.0, output_interval=H, input=drop_input(),
                       start_values={"stop_on_fall": True})
    assert res["fallen"][-1] and res["time"][-1] < 4.0

    s = slave("stop")
    init(s, vr, bools=[("stop_on_fall", True)])
    t = 0.0
    with pytest.raises(FMICallException) as e:
        for k in range(10000):
            if k == 2000:
                s.setReal([vr["step_down_height"]], [DROP])
            s.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            t = (k + 1) * H
    assert e.value.status == 2  # fmi2Discard
    assert s.getBooleanStatus(fmi2Terminated) is True
    t_fall = s.getRealStatus(fmi2LastSuccessfulTime)
    assert t - 1e-12 <= t_fall <= t + H, (t, t_fall)
    assert s.getBoolean([vr["fallen"]]) == [1]
    assert any("the walker fell" in m for m in logs.messages(status=2))
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=t + H, communicationStepSize=H)
    assert "fmi2DoStep is not allowed in state StepFailed" in logs.text()
    s.terminate()


def test_restart_after_fall_starts_a_new_trial(fmu_path):
    res = simulate_fmu(fmu_path, stop_time=10.0, output_interval=0.01, input=drop_input(),
                       start_values={"restart_after_fall": True})
    assert res["trial_count"][-1] == 2
    assert not res["fallen"][-1]
    assert res["trial_average_reward"][-1] < 0


# --------------------------------------------------------------------------------------------
# FMU state


def test_state_get_set_serialize_deserialize_continue_identically(slave, vr, md):
    s = slave("state")
    # Learning online: the Q-table, traces and RNG are all part of the state.
    init(s, vr, reals=[("trial_step_down", 0.02), ("epsilon", 0.5)],
         ints=[("controller_mode", 2), ("seed", 7), ("steps_before_drop", 1)],
         bools=[("restart_after_fall", True)])
    _, t = run(s, vr, md, 0.0, 3000)
    state = s.getFMUstate()
    blob = s.serializeFMUstate(state)
    a, _ = run(s, vr, md, t, 3000)

    s.setFMUstate(state)
    b, _ = run(s, vr, md, t, 3000)
    assert_identical(a, b, outputs(md), "set: ")

    # Reuse: fmi2GetFMUstate overwrites the state passed in.
    before = state.value
    assert s.fmi2GetFMUstate(s.component, byref(state)) == 0
    assert state.value == before
    assert s.serializeFMUstate(state) != blob

    restored = s.deSerializeFMUstate(blob)
    s.setFMUstate(restored)
    c, _ = run(s, vr, md, t, 3000)
    assert_identical(a, c, outputs(md), "deserialized: ")
    # Deserializing into an existing state reuses it too.
    again = s.deSerializeFMUstate(blob, state=state)
    assert again.value == before
    s.freeFMUstate(state)
    s.freeFMUstate(restored)

    # Another, fresh instance continues from the bytes as well.
    s2 = slave("state2")
    st2 = s2.deSerializeFMUstate(blob)
    s2.setFMUstate(st2)
    s2.freeFMUstate(st2)
    d, _ = run(s2, vr, md, t, 3000)
    assert_identical(a, d, outputs(md), "other instance: ")


def test_two_instances_in_one_process_do_not_interfere(slave, vr, md, native):
    a = slave("a")
    b = slave("b")
    init(a, vr)
    init(b, vr, reals=[("kp", 3.4), ("trial_step_down", 0.03)], ints=[("controller_mode", 2), ("seed", 3)],
         bools=[("restart_after_fall", True)])
    names = outputs(md)
    rec = {n: [] for n in names}
    t = 0.0
    for k in range(5000):
        nxt = (k + 1) * H
        a.doStep(currentCommunicationPoint=t, communicationStepSize=nxt - t)
        b.doStep(currentCommunicationPoint=t, communicationStepSize=nxt - t)
        if k == 1000:
            b.setReal([vr["step_down_height"]], [0.04])
        t = nxt
        for n in names:
            v = md.modelVariables[[x.name for x in md.modelVariables].index(n)]
            get = {"Real": a.getReal, "Integer": a.getInteger, "Boolean": a.getBoolean}[v.type]
            rec[n].append(get([vr[n]])[0])
    nat = native("--stop", 5, "--h", H)
    assert_identical({k: np.array(v, dtype=float) for k, v in rec.items()}, {k: v[1:] for k, v in nat.items()}, names)


def test_reset_returns_to_a_fresh_start(slave, vr, md):
    s = slave("reset")
    init(s, vr, reals=[("kp", 3.6)], ints=[("controller_mode", 2)])
    run(s, vr, md, 0.0, 1500)
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    assert s.getReal([vr["kp"]]) == [3.0]
    assert s.getInteger([vr["controller_mode"]]) == [0]
    s.exitInitializationMode()
    after_reset, _ = run(s, vr, md, 0.0, 1500)
    f = slave("fresh")
    init(f, vr)
    fresh, _ = run(f, vr, md, 0.0, 1500)
    assert_identical(after_reset, fresh, outputs(md))


def test_variable_communication_steps_and_start_time(slave, vr, md):
    s = slave("steps")
    init(s, vr, start=5.0, stop=7.0)
    t = 5.0
    for h in [1e-3, 5e-3, 0.02, 1e-4, 0.3, 0.6739, 1.0]:
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    assert t == pytest.approx(7.0)
    assert s.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(7.0)
    assert s.getInteger([vr["step_count"]])[0] >= 4
    assert s.getBoolean([vr["fallen"]]) == [0]


# --------------------------------------------------------------------------------------------
# Bad input: errors with a log message, nothing changed, no crash


def test_wrong_call_order_is_an_error_with_a_log_message(slave, vr, logs):
    s = slave("order")
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    assert "fmi2DoStep is not allowed in state Instantiated" in logs.text()
    with pytest.raises(FMICallException):
        s.getReal([vr["q1"]])
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.setupExperiment(startTime=0.0)
    # Outputs are computed from the current parameters in initialization mode.
    assert s.getReal([vr["q1"]])[0] < 0
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    with pytest.raises(FMICallException):
        s.cancelStep()
    assert "never a step in progress" in logs.text()
    s.terminate()
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=H, communicationStepSize=H)
    assert "fmi2DoStep is not allowed in state Terminated" in logs.text()
    assert s.getReal([vr["q1"]])[0] != 0  # values stay readable


def test_nan_inf_and_out_of_range_values_change_nothing(slave, vr, logs):
    s = slave("nan")
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(FMICallException):
            s.setReal([vr["kp"], vr["kd"]], [4.0, bad])
    assert "is not finite" in logs.text() and "no value was changed" in logs.text()
    assert s.getReal([vr["kp"], vr["kd"]]) == [3.0, 0.3]
    with pytest.raises(FMICallException):
        s.setInteger([vr["controller_mode"]], [7])
    assert "outside its range [0, 3]" in logs.text()
    with pytest.raises(FMICallException):
        s.setReal([vr["step_down_1_height"]], [0.6])
    with pytest.raises(FMICallException):
        s.setReal([vr["q1"]], [0.1])
    assert "`q1` is an output" in logs.text()
    s.exitInitializationMode()
    with pytest.raises(FMICallException):
        s.setReal([vr["kp"]], [4.0])
    assert "`kp` is a fixed parameter" in logs.text()
    with pytest.raises(FMICallException):
        s.setReal([vr["set_point_offset"]], [math.nan])
    s.setReal([vr["set_point_offset"]], [0.1])  # inputs can be set


def test_unknown_value_references_and_wrong_types(slave, vr, logs):
    s = slave("vr")
    init(s, vr)
    for call in (lambda: s.getReal([9999]), lambda: s.setReal([vr["set_point_offset"], 9999], [0.1, 1.0]),
                 lambda: s.getInteger([9999]), lambda: s.getBoolean([100000]), lambda: s.getString([4294967295])):
        with pytest.raises(FMICallException):
            call()
    assert "unknown value reference 9999" in logs.text()
    assert s.getReal([vr["set_point_offset"]]) == [0.0]
    with pytest.raises(FMICallException):
        s.getReal([vr["fallen"]])
    assert "is the Boolean variable `fallen`, not a Real variable" in logs.text()


def test_invalid_parameter_combinations_name_the_parameter(slave, vr, logs):
    s = slave("combo")
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([vr["leg_com"]], [0.45])
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert "invalid parameter `leg_com` = 0.45" in logs.text()
    s.setReal([vr["leg_com"]], [0.11])
    s.setBoolean([vr["stop_on_fall"], vr["restart_after_fall"]], [True, True])
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert "`stop_on_fall` and `restart_after_fall`" in logs.text()
    s.setBoolean([vr["restart_after_fall"]], [False])
    s.setString([vr["policy_file"]], ["/nonexistent/policy.json"])
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert "cannot read policy_file `/nonexistent/policy.json`" in logs.text()
    s.setString([vr["policy_file"]], [""])
    s.exitInitializationMode()  # fixed: initialisation succeeds


def test_communication_point_checks(slave, vr, logs):
    s = slave("time")
    init(s, vr, stop=0.01)
    for t, h in [(0.5, H), (0.0, -H), (0.0, 0.0), (0.0, math.nan), (math.inf, H)]:
        with pytest.raises(FMICallException):
            s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    assert "does not match the FMU time" in logs.text()
    assert "communicationStepSize must be finite and > 0" in logs.text()
    t = 0.0
    for k in range(10):  # hosts send t = n*h with round-off: accepted
        s.doStep(currentCommunicationPoint=(k * 0.001) * (1 + 1e-13), communicationStepSize=H)
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.01, communicationStepSize=H)
    assert "beyond the stopTime" in logs.text()


def test_garbage_and_truncated_state_bytes_are_rejected(slave, vr, md, logs):
    s = slave("garbage")
    init(s, vr)
    run(s, vr, md, 0.0, 100)
    q1 = s.getReal([vr["q1"]])
    st = s.getFMUstate()
    blob = s.serializeFMUstate(st)
    for bad in (b"garbage" * 100, blob[: len(blob) // 2], blob[:-1], blob + b"\0",
                blob[:40] + bytes([blob[40] ^ 0xFF]) + blob[41:], b""):
        with pytest.raises(FMICallException):
            s.deSerializeFMUstate(bad)
    text = logs.text()
    assert "bad magic bytes" in text and "checksum mismatch" in text
    with pytest.raises(FMICallException):
        s.setFMUstate(c_void_p(12345))
    assert "is not an FMU state of this instance" in logs.text()
    assert s.getReal([vr["q1"]]) == q1  # nothing changed
    s.freeFMUstate(st)
    with pytest.raises(FMICallException):
        s.setFMUstate(st)  # freed


@pytest.fixture
def raw(so_path, md, logs):
    """The FMU's C functions via ctypes, plus an initialised component."""
    lib = ctypes.CDLL(so_path)
    lib.fmi2Instantiate.restype = c_void_p
    lib.fmi2Instantiate.argtypes = [c_char_p, c_int, c_char_p, c_char_p, c_void_p, c_int, c_int]
    for f in ["fmi2DoStep", "fmi2GetReal", "fmi2SetReal", "fmi2SetString", "fmi2GetFMUstate",
              "fmi2SerializedFMUstateSize", "fmi2DeSerializeFMUstate", "fmi2SetDebugLogging",
              "fmi2GetRealStatus", "fmi2GetBooleanStatus", "fmi2GetIntegerStatus", "fmi2CancelStep",
              "fmi2SetTime", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
              "fmi2ExitInitializationMode", "fmi2GetStatus", "fmi2SerializeFMUstate", "fmi2FreeFMUstate"]:
        getattr(lib, f).restype = c_int
    lib.fmi2DoStep.argtypes = [c_void_p, c_double, c_double, c_int]
    lib.fmi2SetupExperiment.argtypes = [c_void_p, c_int, c_double, c_double, c_int, c_double]
    lib.fmi2FreeInstance.argtypes = [c_void_p]
    lib.fmi2FreeInstance.restype = None
    cb = logs.callbacks()
    res = (ROOT / "dist").as_uri().encode()
    comp = lib.fmi2Instantiate(b"raw", 1, md.guid.encode(), res, ctypes.addressof(cb), 0, 0)
    assert comp
    comp = c_void_p(comp)
    yield lib, comp, cb
    lib.fmi2FreeInstance(comp)


def test_null_arguments_via_ctypes(raw, md, vr, logs):
    lib, c, cb = raw
    guid = md.guid.encode()
    null = None
    # fmi2Instantiate: NULL callbacks, NULL name, wrong GUID, Model Exchange: NULL, logged when possible.
    assert not lib.fmi2Instantiate(b"x", 1, guid, null, null, 0, 0)
    assert not lib.fmi2Instantiate(null, 1, guid, null, ctypes.addressof(cb), 0, 0)
    assert not lib.fmi2Instantiate(b"x", 1, b"{nope}", null, ctypes.addressof(cb), 0, 0)
    assert not lib.fmi2Instantiate(b"x", 0, guid, null, ctypes.addressof(cb), 0, 0)
    text = logs.text()
    assert "instanceName must be a non-empty" in text and "does not match this binary's GUID" in text
    assert "Co-Simulation only" in text
    # A NULL component: fmi2Error, no crash.
    assert lib.fmi2DoStep(null, 0.0, H, 1) == 3
    assert lib.fmi2GetReal(null, null, 0, null) == 3
    lib.fmi2FreeInstance(null)

    assert lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
    assert lib.fmi2EnterInitializationMode(c) == 0
    assert lib.fmi2ExitInitializationMode(c) == 0
    one = (c_uint * 1)(vr["q1"])
    val = (c_double * 1)()
    assert lib.fmi2GetReal(c, null, 1, val) == 3
    assert lib.fmi2GetReal(c, one, 1, null) == 3
    assert lib.fmi2GetReal(c, null, 0, null) == 0  # empty request
    assert lib.fmi2SetReal(c, null, 0, null) == 0
    assert "`vr` is NULL but its length is 1" in logs.text() and "`value` is NULL" in logs.text()
    sv = (c_uint * 1)(vr["policy_file"])
    assert lib.fmi2SetString(c, sv, 1, (c_char_p * 1)(None)) == 3
    assert lib.fmi2GetFMUstate(c, null) == 3
    st = c_void_p()
    assert lib.fmi2GetFMUstate(c, byref(st)) == 0 and st.value
    assert lib.fmi2SerializedFMUstateSize(c, st, null) == 3
    assert lib.fmi2SerializeFMUstate(c, st, null, 100) == 3
    assert lib.fmi2DeSerializeFMUstate(c, null, 10, byref(c_void_p())) == 3
    assert lib.fmi2DeSerializeFMUstate(c, b"x" * 10, 10, null) == 3
    assert lib.fmi2FreeFMUstate(c, null) == 3
    assert lib.fmi2FreeFMUstate(c, byref(st)) == 0 and not st.value
    assert lib.fmi2SetDebugLogging(c, 1, 1, (c_char_p * 1)(None)) == 3
    assert lib.fmi2SetDebugLogging(c, 1, 1, (c_char_p * 1)(b"nope")) == 3
    assert "unknown log category `nope`" in logs.text()
    assert lib.fmi2SetDebugLogging(c, 1, 5, null) == 3
    # Status functions
    assert lib.fmi2DoStep(c, 0.0, H, 1) == 0
    assert lib.fmi2GetRealStatus(c, fmi2LastSuccessfulTime, null) == 3
    t = c_double()
    assert lib.fmi2GetRealStatus(c, fmi2LastSuccessfulTime, byref(t)) == 0 and t.value == H
    b = c_int(7)
    assert lib.fmi2GetBooleanStatus(c, fmi2Terminated, byref(b)) == 0 and b.value == 0
    assert lib.fmi2GetIntegerStatus(c, 0, byref(c_int())) == 2  # fmi2Discard
    assert lib.fmi2GetStatus(c, fmi2DoStepStatus, byref(c_int())) == 2
    assert lib.fmi2CancelStep(c) == 3
    lib.fmi2SetTime.argtypes = [c_void_p, c_double]
    assert lib.fmi2SetTime(c, 1.0) == 3
    assert "Model Exchange is not supported" in logs.text()
    assert lib.fmi2DoStep(c, H, H, 1) == 0  # still usable after all that


def test_debug_logging_categories(slave, vr, md, logs):
    s = slave("log", logging_on=True)
    s.setDebugLogging(True, ["logEvents"])  # this call itself is still logged under logCalls
    logs.clear()
    init(s, vr)
    run(s, vr, md, 0.0, 1000, names=["q1"])
    cats = {c for (_, _, c, _) in logs.records}
    assert "logEvents" in cats and "logCalls" not in cats
    assert any("heel strike 1 (step length" in m for m in logs.messages())
    logs.clear()
    s.setDebugLogging(False, [])
    run(s, vr, md, 1.0, 500, names=["q1"])
    assert logs.records == []
    with pytest.raises(FMICallException):
        s.getReal([9999])
    assert [c for (_, _, c, _) in logs.records] == ["logStatusError"]  # errors still reported
    s.setDebugLogging(True, [])
    logs.clear()
    s.doStep(currentCommunicationPoint=1.5, communicationStepSize=H)
    assert any(c == "logCalls" and "fmi2DoStep(currentCommunicationPoint=1.5" in m
               for (_, _, c, m) in logs.records)


# --------------------------------------------------------------------------------------------
# Lifecycle: many instances, memory, unloading, threads


def _rss_kib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def test_1000_instantiate_free_cycles_keep_memory_flat(raw, md):
    lib, _, _ = raw
    from fmpy.fmi2 import fmi2CallbackFunctions
    cb = fmi2CallbackFunctions()  # no logger at all: allowed, nothing is logged
    guid = md.guid.encode()

    def cycle():
        c = c_void_p(lib.fmi2Instantiate(b"cycle", 1, guid, None, ctypes.addressof(cb), 0, 0))
        assert c.value
        assert lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
        assert lib.fmi2EnterInitializationMode(c) == 0
        assert lib.fmi2ExitInitializationMode(c) == 0
        for k in range(5):
            assert lib.fmi2DoStep(c, k * H, H, 1) == 0
        st = c_void_p()
        assert lib.fmi2GetFMUstate(c, byref(st)) == 0  # left for fmi2FreeInstance to free
        lib.fmi2FreeInstance(c)

    for _ in range(50):
        cycle()
    before = _rss_kib()
    for _ in range(1000):
        cycle()
    after = _rss_kib()
    print(f"VmRSS before {before} KiB, after 1000 cycles {after} KiB")
    assert after - before < 1024, (before, after)


def test_load_and_unload_the_library_many_times(md, unzipped, logs):
    from fmpy.fmi2 import FMU2Slave
    vr_q1 = next(v.valueReference for v in md.modelVariables if v.name == "q1")
    values = []
    for i in range(20):
        s = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped), modelIdentifier="BipedWalker",
                      instanceName=f"load{i}")
        s.instantiate(callbacks=logs.callbacks())
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
        values.append(s.getReal([vr_q1])[0])
        s.terminate()
        s.freeInstance()  # also unloads the shared library
    # Every fresh load computes the same first step: no state survives an unload.
    assert len(values) == 20 and len(set(values)) == 1 and math.isfinite(values[0])


def test_instances_in_several_threads(raw, md, vr):
    lib, _, _ = raw
    from fmpy.fmi2 import fmi2CallbackFunctions
    cb = fmi2CallbackFunctions()
    guid = md.guid.encode()
    q1 = (c_uint * 1)(vr["q1"])

    def walk(kp, out):
        # No assert here: in a thread it would not fail the test. Statuses go into `out`.
        c = c_void_p(lib.fmi2Instantiate(b"thread", 1, guid, None, ctypes.addressof(cb), 0, 0))
        out.append(("instantiate", bool(c.value)))
        out.append(("setup", lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)))
        out.append(("init", lib.fmi2EnterInitializationMode(c)))
        out.append(("kp", lib.fmi2SetReal(c, (c_uint * 1)(vr["kp"]), 1, (c_double * 1)(kp))))
        out.append(("exit", lib.fmi2ExitInitializationMode(c)))
        v = (c_double * 1)()
        for k in range(3000):
            status = lib.fmi2DoStep(c, k * H, H, 1)
            lib.fmi2GetReal(c, q1, 1, v)
            out.append((status, v[0]))
        lib.fmi2FreeInstance(c)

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
        assert run[0] == ("instantiate", True) and all(x[1] == 0 for x in run[1:5]), run[:5]
        assert len(run) == 3005 and all(status == 0 for status, _ in run[5:])
    assert outs == serial
    assert serial[0] == serial[2] and serial[0] != serial[1]
