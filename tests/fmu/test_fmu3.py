"""The FMI 3.0 FMU dist/BipedWalker3.fmu through fmpy's FMI 3.0 API (and raw ctypes): validity,
bit-identity with the FMI 2.0 FMU, early return at heel strikes and falls, stop_on_fall as
terminateSimulation, what only FMI 3.0 has (the call order, NULL arguments, types it has no
variables of). The tests that hold for both versions are in test_fmu_both.py. Also: every
FMI 2.0 log message conforms to FMI 2.0 §2.1.5 (a literal '#' is written '##')."""

import ctypes
import math
import re
import threading
import zipfile
from ctypes import byref, c_void_p, c_double, c_int, c_uint, c_size_t, c_char_p, c_bool, POINTER

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from biped_studies.fmu import Variables
from conftest import ROOT, fmi3_log_callback
from versions import DROP, H, LEARNING, Fmi2, Fmi3, assert_identical, drop_input, outputs

TIME_VR = 999


def getter3(s, md3):
    """get(name): the value of one variable, read with its declared type."""
    variables = Variables(md3)
    return lambda name: variables.get(s, [name])[name]


# --------------------------------------------------------------------------------------------
# The packages


def test_fmpy_validates_both_fmus(fmu_path, fmu3_path):
    assert validate_fmu(fmu_path) == []
    assert validate_fmu(fmu3_path) == []


def test_package_layout_platforms_and_committed_model_description(fmu_path, fmu3_path, unzipped3):
    two = set(zipfile.ZipFile(fmu_path).namelist())
    for f in ["binaries/linux64/BipedWalker.so", "binaries/win64/BipedWalker.dll"]:
        assert f in two, f
    three = set(zipfile.ZipFile(fmu3_path).namelist())
    for f in ["modelDescription.xml", "binaries/x86_64-linux/BipedWalker.so", "binaries/x86_64-windows/BipedWalker.dll",
              "binaries/aarch64-linux/BipedWalker.so", "resources/policy.json", "documentation/index.html"]:
        assert f in three, f
    packaged = (unzipped3 / "modelDescription.xml").read_text()
    committed = (ROOT / "modelDescription" / "BipedWalker3.xml").read_text()
    assert packaged == committed, "run `cargo xtask fmu --write-model-description`"
    # The binaries are what their folders say (ELF x86-64, PE32+ x86-64, ELF aarch64).
    z = zipfile.ZipFile(fmu3_path)
    linux, win, arm = (z.read(f"binaries/{p}") for p in
                       ["x86_64-linux/BipedWalker.so", "x86_64-windows/BipedWalker.dll", "aarch64-linux/BipedWalker.so"])
    assert linux[:4] == b"\x7fELF" and int.from_bytes(linux[18:20], "little") == 62  # EM_X86_64
    assert arm[:4] == b"\x7fELF" and int.from_bytes(arm[18:20], "little") == 183  # EM_AARCH64
    pe = int.from_bytes(win[0x3C:0x40], "little")
    assert win[:2] == b"MZ" and win[pe:pe + 4] == b"PE\0\0" and int.from_bytes(win[pe + 4:pe + 6], "little") == 0x8664


def test_same_variable_table_in_both_descriptions(md, md3):
    two = {v.name: v for v in md.modelVariables}
    three = {v.name: v for v in md3.modelVariables}
    assert set(three) == set(two) | {"time"}
    kinds = {"Real": "Float64", "Integer": "Int32", "Enumeration": "Enumeration", "Boolean": "Boolean", "String": "String"}
    for name, v in two.items():
        w = three[name]
        # FMI 3.0 carries the unit on the declared type (<Float64Type>), never on the variable.
        assert w.unit is None
        unit = w.declaredType.unit if w.declaredType else None
        assert (w.valueReference, w.causality, w.variability, kinds[v.type], unit) == \
               (v.valueReference, v.causality, v.variability, w.type, v.unit), name
        assert (w.start, w.min, w.max) == (v.start, v.min, v.max), name
    assert three["time"].causality == "independent" and three["time"].valueReference == TIME_VR
    cs = md3.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.mightReturnEarlyFromDoStep
    assert not cs.hasEventMode
    assert md3.guid != md.guid


def test_documentation_of_the_fmi3_fmu(unzipped3, md3):
    html = (unzipped3 / "documentation" / "index.html").read_text()
    for v in md3.modelVariables:
        if v.name != "time":
            assert f"<code>{v.name}</code>" in html, v.name
    for needle in ["Early return", "fmi3DoStep", "terminateSimulation", md3.guid]:
        assert needle in html


# --------------------------------------------------------------------------------------------
# Trajectories: FMI 3.0 equals FMI 2.0, bit for bit


def test_simulate_fmu_walks_20_s_and_fmi3_equals_fmi2_bit_for_bit(fmu_path, fmu3_path, md):
    two = simulate_fmu(fmu_path, stop_time=20.0, output_interval=H)
    three = simulate_fmu(fmu3_path, stop_time=20.0, output_interval=H)
    assert len(three) == 20001 and three["time"][-1] == pytest.approx(20.0)
    assert not three["fallen"].any() and three["step_count"][-1] > 40 and three["hip_x"][-1] > 5.0
    assert_identical(three, two, ["time"] + outputs(md))


def test_learned_policy_over_a_step_down_input_fmi3_equals_fmi2(fmu_path, fmu3_path, md):
    start = {"controller_mode": 1}
    two = simulate_fmu(fmu_path, stop_time=10.0, output_interval=H, start_values=start, input=drop_input())
    three = simulate_fmu(fmu3_path, stop_time=10.0, output_interval=H, start_values=start, input=drop_input())
    assert three["heel_strike_count"][-1] > 15 and not three["fallen"][-1]
    assert_identical(three, two, outputs(md))


def test_linear_agent_learning_fmi3_equals_fmi2(fmu_path, fmu3_path, md):
    start = {"controller_mode": 2, "agent_kind": 1, "trial_step_down": 0.036, "seed": 2,
             "restart_after_fall": True, "steps_before_drop": 1, "explore_trials": 6, "trial_max_steps": 60}
    two = simulate_fmu(fmu_path, stop_time=30.0, output_interval=0.01, start_values=start)
    three = simulate_fmu(fmu3_path, stop_time=30.0, output_interval=0.01, start_values=start)
    assert three["trial_count"][-1] > 3
    assert_identical(three, two, outputs(md))


# --------------------------------------------------------------------------------------------
# Early return at heel strikes


def test_early_return_stops_at_every_heel_strike(slave3, md3, fmu3_path):
    h = 0.05
    s = slave3("early", early_return=True)
    Fmi3(md3).init(s)
    get = getter3(s, md3)
    t, grid, strikes = 0.0, [], []
    while t < 6.0 - 1e-12:
        nxt = round(math.floor(t / h + 1e-9) * h + h, 12)
        _, terminate, early, reached = s.doStep(currentCommunicationPoint=t, communicationStepSize=nxt - t)
        assert not terminate
        if early:
            assert t < reached < nxt
            # The step ended exactly at the heel strike it reports.
            assert get("last_heel_strike_time") == reached
            strikes.append((reached, get("heel_strike_count"), get("omega_dv")))
        else:
            assert reached == nxt
            grid.append((nxt, get("q1"), get("hip_x")))
        t = reached
    assert len(strikes) >= 12
    assert [c for _, c, _ in strikes] == list(range(1, len(strikes) + 1)), "one return per heel strike"

    # Without early return: the same heel strikes (times, ω_dv) and, at the grid points, the same bits.
    plain = slave3("plain")
    Fmi3(md3).init(plain)
    getp = getter3(plain, md3)
    seen, plain_grid, t = [], [], 0.0
    for k in range(int(round(6.0 / h))):
        nxt = round((k + 1) * h, 12)
        plain.doStep(currentCommunicationPoint=t, communicationStepSize=nxt - t)
        t = nxt
        plain_grid.append((nxt, getp("q1"), getp("hip_x")))
        c = getp("heel_strike_count")
        seen.append((getp("last_heel_strike_time"), c))
    first_seen = {}
    for ts, c in seen:
        first_seen.setdefault(c, ts)
    matched = [(ts, first_seen[c]) for ts, c, _ in strikes if c in first_seen]
    assert len(matched) >= len(strikes) - 1 and all(a == b for a, b in matched), matched
    assert grid == plain_grid, "early return must not change the walk"

    # fmpy's own loop with early return: it records at every heel strike.
    res = simulate_fmu(fmu3_path, stop_time=3.0, output_interval=h, early_return_allowed=True)
    hs = res["last_heel_strike_time"]
    assert set(hs[hs > 0]) <= set(res["time"]), "every heel strike is a sample time"


def test_stop_on_fall_requests_termination(slave3, vr3, md3, fmu3_path, logs):
    res = simulate_fmu(fmu3_path, stop_time=10.0, output_interval=H, input=drop_input(),
                       start_values={"stop_on_fall": True})
    assert res["fallen"][-1] and res["time"][-1] < 4.0

    for early in (False, True):
        s = slave3(f"stop{early}", early_return=early)
        Fmi3(md3).init(s, bools=[("stop_on_fall", True)])
        t, h = 0.0, 0.01
        for k in range(1000):
            if k == 200:
                s.setFloat64([vr3["step_down_height"]], [DROP])
            _, terminate, was_early, reached = s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            if terminate:
                break
            t = reached
        assert terminate and s.getBoolean([vr3["fallen"]]) == [True]
        if early:
            assert was_early and t < reached < t + h  # ended at the fall
        else:
            assert not was_early and reached == pytest.approx(t + h)
        with pytest.raises(FMICallException):
            s.doStep(currentCommunicationPoint=reached, communicationStepSize=h)
        assert "fmi3DoStep is not allowed in state StepMode after terminateSimulation" in logs.text()
        s.terminate()


# --------------------------------------------------------------------------------------------
# FMU state


def test_fmi3_states_walk_as_fmi2_and_refuse_fmi2_bytes(slave3, slave, md3, md):
    """The FMI 3.0 FMU in learning mode walks as the FMI 2.0 one does (with the same settings
    and steps), and an FMI 2.0 state is not an FMI 3.0 state (another interface)."""
    three, two = Fmi3(md3), Fmi2(md)
    s = slave3("state")
    three.init(s, **LEARNING)
    _, t = three.run(s, 0.0, 3000)
    a, _ = three.run(s, t, 3000)
    o = slave("state-fmi2")
    two.init(o, **LEARNING)
    two.run(o, 0.0, 3000)
    e, _ = two.run(o, t, 3000)
    assert_identical(a, e, outputs(md), "FMI 2.0: ")
    blob2 = o.serializeFMUstate(o.getFMUstate())
    with pytest.raises(FMICallException):
        s.deserializeFMUState(blob2)


# --------------------------------------------------------------------------------------------
# Bad input that only FMI 3.0 has (NULL arguments, types without variables, time)


INSTANTIATE_ARGS = [c_char_p, c_char_p, c_char_p, c_bool, c_bool, c_bool, c_bool, c_void_p, c_size_t, c_void_p,
                    c_void_p, c_void_p]


def test_types_without_variables_and_time(slave3, md3, logs):
    """Types this FMU has no variables of refuse every reference and accept an empty batch;
    `time` reads but cannot be set."""
    three = Fmi3(md3)
    s = slave3("types")
    three.init(s)
    vr3 = three.vr
    for call in (lambda: s.getFloat32([vr3["q1"]]), lambda: s.getInt64([vr3["step_count"]]),
                 lambda: s.setUInt8([vr3["passive"]], [1]), lambda: s.setFloat64([TIME_VR], [1.0])):
        with pytest.raises(FMICallException):
            call()
    assert "is the Float64 variable `q1`, not a Float32 variable" in logs.text()
    assert "`time` is the independent variable" in logs.text()
    assert s.getFloat32([]) == [] and s.getInt64([]) == []
    assert s.getFloat64([TIME_VR]) == [0.0]


@pytest.fixture
def raw3(so3_path, md3, logs):
    """The FMI 3.0 C functions via ctypes, plus a component (not yet initialised)."""
    lib = ctypes.CDLL(so3_path)
    lib.fmi3InstantiateCoSimulation.restype = c_void_p
    lib.fmi3InstantiateCoSimulation.argtypes = INSTANTIATE_ARGS
    lib.fmi3DoStep.argtypes = [c_void_p, c_double, c_double, c_bool, c_void_p, c_void_p, c_void_p, c_void_p]
    lib.fmi3EnterInitializationMode.argtypes = [c_void_p, c_bool, c_double, c_double, c_bool, c_double]
    lib.fmi3FreeInstance.argtypes = [c_void_p]
    lib.fmi3FreeInstance.restype = None
    lib.fmi3SetTime.argtypes = [c_void_p, c_double]
    cb = ctypes.cast(fmi3_log_callback(), c_void_p)
    res = (str(ROOT / "dist") + "/").encode()
    comp = lib.fmi3InstantiateCoSimulation(b"raw", md3.guid.encode(), res, False, False, False, False, None, 0,
                                           None, cb, None)
    assert comp
    comp = c_void_p(comp)
    yield lib, comp, cb
    lib.fmi3FreeInstance(comp)


def _step(lib, c, t, h):
    flags = [c_bool(), c_bool(), c_bool()]
    last = c_double()
    status = lib.fmi3DoStep(c, t, h, True, byref(flags[0]), byref(flags[1]), byref(flags[2]), byref(last))
    return status, last.value


def test_null_arguments_via_ctypes(raw3, md3, vr3, logs):
    lib, c, cb = raw3
    token = md3.guid.encode()
    null = None
    new = lib.fmi3InstantiateCoSimulation
    assert not new(null, token, null, False, False, False, False, null, 0, null, cb, null)
    assert not new(b"x", b"{nope}", null, False, False, False, False, null, 0, null, cb, null)
    assert not new(b"x", null, null, False, False, False, False, null, 0, null, cb, null)
    assert not new(b"x", token, null, False, False, True, False, null, 0, null, cb, null)  # eventModeUsed
    assert not new(b"x", token, null, False, False, False, False, (c_uint * 1)(200), 1, null, cb, null)
    lib.fmi3InstantiateModelExchange.restype = c_void_p
    lib.fmi3InstantiateModelExchange.argtypes = [c_char_p, c_char_p, c_char_p, c_bool, c_bool, c_void_p, c_void_p]
    assert not lib.fmi3InstantiateModelExchange(b"x", token, null, False, False, null, cb)
    assert new(b"nolog", token, null, False, False, False, False, null, 0, null, null, null)  # no logger: fine
    text = logs.text()
    assert "instanceName must be a non-empty" in text and "does not match this binary's token" in text
    assert "no Event Mode" in text and "Co-Simulation only" in text and "intermediate update" in text
    # A NULL instance, or an FMI 2.0-style pointer that is no FMI 3.0 instance: fmi3Error, no crash.
    assert _step(lib, null, 0.0, H)[0] == 3
    assert lib.fmi3GetFloat64(null, null, 0, null, 0) == 3
    lib.fmi3FreeInstance(null)

    assert lib.fmi3EnterInitializationMode(c, False, 0.0, 0.0, False, 0.0) == 0
    assert lib.fmi3ExitInitializationMode(c) == 0
    one = (c_uint * 1)(vr3["q1"])
    val = (c_double * 1)()
    assert lib.fmi3GetFloat64(c, null, 1, val, 1) == 3
    assert lib.fmi3GetFloat64(c, one, 1, null, 1) == 3
    assert lib.fmi3GetFloat64(c, one, 1, val, 2) == 3
    assert "nValues = 2 but nValueReferences = 1" in logs.text()
    assert lib.fmi3GetFloat64(c, null, 0, null, 0) == 0
    assert lib.fmi3SetFloat64(c, null, 0, null, 0) == 0
    assert "is NULL but its length is 1" in logs.text()
    sv = (c_uint * 1)(vr3["policy_file"])
    assert lib.fmi3SetString(c, sv, 1, (c_char_p * 1)(None), 1) == 3
    assert lib.fmi3GetFMUState(c, null) == 3
    st = c_void_p()
    assert lib.fmi3GetFMUState(c, byref(st)) == 0 and st.value
    assert lib.fmi3SerializedFMUStateSize(c, st, null) == 3
    assert lib.fmi3SerializeFMUState(c, st, null, c_size_t(100)) == 3
    assert lib.fmi3DeserializeFMUState(c, null, c_size_t(10), byref(c_void_p())) == 3
    assert lib.fmi3DeserializeFMUState(c, b"x" * 10, c_size_t(10), null) == 3
    assert lib.fmi3FreeFMUState(c, null) == 3
    assert lib.fmi3FreeFMUState(c, byref(st)) == 0 and not st.value
    assert lib.fmi3SetDebugLogging(c, True, 1, (c_char_p * 1)(None)) == 3
    assert lib.fmi3SetDebugLogging(c, True, 1, (c_char_p * 1)(b"nope")) == 3
    assert "unknown log category `nope`" in logs.text()
    assert lib.fmi3SetDebugLogging(c, True, 5, null) == 3
    # fmi3DoStep with a NULL out-pointer
    b = c_bool()
    assert lib.fmi3DoStep(c, 0.0, H, True, null, byref(b), byref(b), byref(c_double())) == 3
    assert "`eventHandlingNeeded` is NULL" in logs.text()
    status, last = _step(lib, c, 0.0, H)
    assert status == 0 and last == H
    assert lib.fmi3SetTime(c, 1.0) == 3
    assert "Model Exchange is not supported" in logs.text()
    assert lib.fmi3GetClock(c, one, 1, null) == 3
    assert _step(lib, c, H, H)[0] == 0  # still usable after all that
    assert "fmi2" not in logs.text()


# --------------------------------------------------------------------------------------------
# Lifecycle: many instances, memory, unloading, threads


# --------------------------------------------------------------------------------------------
# FMI 2.0 §2.1.5: every log message conforms ('#' only as '##' or in a #<type><vr># reference)

_HASH_OK = re.compile(r"##|#[ribs]\d+#")


def _conforms(message):
    return "#" not in _HASH_OK.sub("", message)


def test_every_fmi2_log_message_conforms(slave, vr, md, logs):
    assert not _conforms("heel strike #1") and _conforms("heel strike ##1") and _conforms("see #r12#")
    # Every category on, then a walk with heel strikes, a step-down, trials, a fall with
    # stop_on_fall, and every kind of error the suite provokes elsewhere.
    s = slave("every#message", logging_on=True)
    s.setDebugLogging(True, [])
    Fmi2(md).init(s, reals=[("trial_step_down", 0.03)], ints=[("controller_mode", 2), ("steps_before_drop", 2)],
         bools=[("stop_on_fall", True)], strings=[("policy_file", "")])
    t = 0.0
    try:
        for k in range(20000):
            if k == 1000:
                s.setReal([vr["step_down_height"]], [0.045])
            s.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            t += H
    except FMICallException:
        pass
    for call in (lambda: s.getReal([9999]), lambda: s.setReal([vr["kp"]], [math.nan]),
                 lambda: s.doStep(currentCommunicationPoint=t, communicationStepSize=H),
                 lambda: s.deSerializeFMUstate(b"#garbage#" * 10), lambda: s.setString([vr["policy_file"]], ["a#b"]),
                 lambda: s.cancelStep(), lambda: s.getIntegerStatus(0)):
        with pytest.raises(FMICallException):
            call()
    s.terminate()
    # A named instance with '#' and an illegal call in each state.
    p = slave("#2")
    with pytest.raises(FMICallException):
        p.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    p.setupExperiment(startTime=0.0)
    p.enterInitializationMode()
    p.setString([vr["policy_file"]], ["/nonexistent/#1.json"])
    with pytest.raises(FMICallException):
        p.exitInitializationMode()
    messages = logs.messages()
    cats = {c for (_, _, c, _) in logs.records}
    assert {"logEvents", "logCalls", "logStatusError", "logStatusDiscard"} <= cats, cats
    assert any("heel strike" in m for m in messages) and any("the walker fell" in m for m in messages)
    assert len(messages) > 1000
    bad = [m for m in messages if not _conforms(m)]
    assert bad == [], bad[:5]
    assert any("##1.json" in m for m in messages), "a literal '#' from a parameter is written '##'"


# --------------------------------------------------------------------------------------------
# The compatibility package (dist/compatibility) and the icons


def test_both_fmus_reproduce_the_reference_result_bit_for_bit(fmu_path, fmu3_path):
    from fmpy.util import read_csv
    compat = ROOT / "dist" / "compatibility"
    ref = read_csv(str(compat / "BipedWalker_ref.csv"))
    inputs = read_csv(str(compat / "BipedWalker_in.csv"))
    opt = dict(line.split(", ") for line in (compat / "BipedWalker_ref.opt").read_text().splitlines())
    assert float(opt["RelTol"]) == 1e-9 and list(inputs.dtype.names) == ["time", "step_down_height"]
    assert inputs["step_down_height"].max() > 0, "the input is a step-down"
    names = [n for n in ref.dtype.names if n != "time"]
    assert len(names) == 29 and len(ref) == 1001
    for path in (fmu_path, fmu3_path):
        res = simulate_fmu(path, start_time=float(opt["StartTime"]), stop_time=float(opt["StopTime"]),
                           output_interval=float(opt["StepSize"]), input=inputs, output=names)
        assert_identical({n: res[n] for n in ["time"] + names}, {n: ref[n] for n in ["time"] + names},
                         ["time"] + names, f"{path}: ")
    assert ref["heel_strike_count"][-1] > 20 and not ref["fallen"].any(), "walks on after the step-down"
    drop = inputs["step_down_height"].max()
    assert abs(ref["stance_foot_y"][-1] + drop) < 1e-12, "walked down the step and stands on the lowered floor"
    hosts = (compat / "hosts.md").read_text()
    for host in ["fmpy", "libcosimpy", "rust-fmi", "wine", "qemu-user", "remoting"]:
        assert host in hosts.lower(), host


def test_icons_and_documentation_in_both_fmus(fmu_path, fmu3_path):
    for path, icon in ((fmu_path, "model.png"), (fmu3_path, "terminalsAndIcons/icon.png")):
        z = zipfile.ZipFile(path)
        png = z.read(icon)
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        assert (int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")) == (128, 128)
        assert b"<html" in z.read("documentation/index.html")
