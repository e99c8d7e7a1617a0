"""The FMI 2.0 FMU through fmpy (and raw ctypes): validity, bit-identity with the native core,
the 36 mm step-down, stop_on_fall, isolation of instances, what only FMI 2.0 has (state reuse,
status functions, the call order with fmi2SetupExperiment, NULL arguments). The tests that hold
for both versions are in test_fmu_both.py."""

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

from conftest import ROOT
from versions import DROP, H, LEARNING, Fmi2, assert_identical, drop_input, outputs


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
    assert by["controller_mode"].type == "Enumeration" and by["controller_mode"].declaredType.name == "ControllerMode"
    assert by["kp"].unit == "N.m/rad" and by["kp"].variability == "fixed"
    assert by["set_point_offset"].causality == "input" and by["step_down_height"].causality == "input"
    assert by["fallen"].type == "Boolean" and by["fallen"].causality == "output"
    assert len(md.outputs) == len(outputs(md)) == len(md.initialUnknowns)


def test_the_coded_values_are_enumerations_named_by_the_core(md, md3):
    """controller_mode, tie_break, trial_end, contact_rule and the failure outputs carry the core's names as
    Enumeration items (the core's codes as their values), the same in both descriptions, and
    the Python layer reads its names from there."""
    from biped_studies.fmu import FmuModel
    from biped_studies.protocols import trial_ends

    expected = {
        "controller_mode": ("ControllerMode", ["pd", "learned", "learning", "external"], 0),
        "tie_break": ("TieBreak", ["random", "lowest_index", "unvisited_zero"], 0),
        "trial_end": ("TrialEnd", ["none", "fell", "converged", "truncated"], 0),
        "failure_kind": ("FailureKind", ["none", "fell_forward", "fell_backward", "flight", "tripped"], 0),
        "failure_cause": ("FailureCause", ["none", "stance_angle_limit", "step_time_limit", "stance_rate_zero",
                                           "negative_contact_force", "impact_pulls", "impact_reverses",
                                           "trailing_foot_stuck", "scuffing", "tripped_on_face"], 0),
        "agent_kind": ("AgentKind", ["table", "linear"], 0),
        "contact_rule": ("ContactRule", ["footholds", "faces"], 0),
    }
    for description in (md, md3):
        by = {v.name: v for v in description.modelVariables}
        assert {n for n, v in by.items() if v.type == "Enumeration"} == set(expected)
        for name, (type_name, items, first) in expected.items():
            v = by[name]
            assert v.declaredType.name == type_name, name
            assert [(i.name, int(i.value)) for i in v.declaredType.items] == \
                   [(n, first + k) for k, n in enumerate(items)], name
            assert all(i.description for i in v.declaredType.items), name
            assert (int(v.min), int(v.max)) == (first, first + len(items) - 1), name
    model = FmuModel(ROOT / "dist" / "BipedWalker.fmu")
    assert trial_ends(model) == {1: "fell", 2: "converged", 3: "truncated"}
    assert model.item_names("failure_cause")[4] == "negative_contact_force"
    assert model.var("controller_mode").type == "Enumeration"
    assert model.variables.accessor("controller_mode") == "Integer"  # FMI 2.0 reads it with fmi2GetInteger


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
    Fmi2(md).init(s, ints=[("controller_mode", 1)])
    rec, _ = Fmi2(md).run(s, 0.0, 6000, inputs={2000: {"step_down_height": DROP}})
    nat = native("--stop", 6, "--h", H, "--mode", 1, "--policy", shipped_policy, "--input-drop", 2.0, DROP)
    assert_identical(rec, {k: v[1:] for k, v in nat.items()}, outputs(md))


#: The linear agent learning the paper's 36 mm step-down (Fig. 8's task): trials restart after a
#: fall, the drop at the 2nd landing, greedy after 6 trials, 60 steps at most per trial.
LINEAR_LEARNING = {"controller_mode": 2, "agent_kind": 1, "trial_step_down": 0.036, "seed": 2,
                   "restart_after_fall": True, "steps_before_drop": 1, "explore_trials": 6, "trial_max_steps": 60}


def trial_ends(res):
    """The trial_end code of every trial the run finished, in order."""
    count, end = res["trial_count"], res["trial_end"]
    return [int(end[i]) for i in range(1, len(count)) if count[i] != count[i - 1]]


def test_linear_agent_learns_36_mm_identical_to_native(fmu_path, md, native):
    """Issue 25: agent_kind 1 (linear Sarsa(lambda) over tile-coded omega_dv and step duration)
    learns the paper's 36 mm step-down through fmpy, equal to the native core bit for bit.

    Seed 2 is one of six measured (docs/fmu.md): seeds 1-3 converge in every greedy trial, 4-6
    walk on to the step cap without settling, and 5 and 6 fall in some greedy trials."""
    res = simulate_fmu(fmu_path, stop_time=120.0, output_interval=0.01, start_values=LINEAR_LEARNING)
    nat = native("--stop", 120, "--h", 0.01, "--mode", 2, "--linear", "--seed", 2, "--trial-step-down", 0.036,
                 "--restart-after-fall", "--steps-before-drop", 1, "--explore-trials", 6, "--max-steps", 60)
    assert_identical({n: res[n] for n in outputs(md)}, nat, outputs(md))
    ends = trial_ends(res)
    fell, converged = 1, 2
    assert len(ends) >= 12 and ends[0] == fell  # the first trial falls, as PD alone does
    assert all(e == converged for e in ends[6:]), ends  # every greedy trial comes back to the cycle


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
    Fmi2(md).init(s, bools=[("stop_on_fall", True)])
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


def test_get_and_deserialize_reuse_the_state_passed_in(slave, md):
    """FMI 2.0's fmi2GetFMUstate and fmi2DeSerializeFMUstate overwrite a state passed in (the
    shared state tests are in test_fmu_both.py)."""
    two = Fmi2(md)
    s = slave("reuse")
    two.init(s, **LEARNING)
    _, t = two.run(s, 0.0, 1000)
    state = s.getFMUstate()
    blob = s.serializeFMUstate(state)
    a, _ = two.run(s, t, 1000)
    before = state.value
    assert s.fmi2GetFMUstate(s.component, byref(state)) == 0
    assert state.value == before
    assert s.serializeFMUstate(state) != blob
    again = s.deSerializeFMUstate(blob, state=state)
    assert again.value == before and s.serializeFMUstate(again) == blob
    s.setFMUstate(again)
    b, _ = two.run(s, t, 1000)
    assert_identical(a, b, outputs(md), "reused: ")
    s.freeFMUstate(state)


def test_two_instances_in_one_process_do_not_interfere(slave, vr, md, native):
    a = slave("a")
    b = slave("b")
    Fmi2(md).init(a)
    Fmi2(md).init(b, reals=[("kp", 3.4), ("trial_step_down", 0.03)], ints=[("controller_mode", 2), ("seed", 3)],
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
            get = {"Real": a.getReal, "Integer": a.getInteger, "Enumeration": a.getInteger, "Boolean": a.getBoolean}[v.type]
            rec[n].append(get([vr[n]])[0])
    nat = native("--stop", 5, "--h", H)
    assert_identical({k: np.array(v, dtype=float) for k, v in rec.items()}, {k: v[1:] for k, v in nat.items()}, names)


def test_variable_communication_steps_and_start_time(slave, vr, md):
    s = slave("steps")
    Fmi2(md).init(s, start=5.0, stop=7.0)
    t = 5.0
    for h in [1e-3, 5e-3, 0.02, 1e-4, 0.3, 0.6739, 1.0]:
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    assert t == pytest.approx(7.0)
    assert s.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(7.0)
    assert s.getInteger([vr["step_count"]])[0] >= 4
    assert s.getBoolean([vr["fallen"]]) == [0]


# --------------------------------------------------------------------------------------------
# Bad input: NULL arguments and the status functions (FMI 2.0)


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


# --------------------------------------------------------------------------------------------
# Lifecycle: many instances, memory, unloading, threads

