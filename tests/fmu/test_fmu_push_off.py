"""The push-off along the trailing leg through fmpy, in both FMI versions: the input `push_off`
(N·s, [0, 1]) reaches the core's `Simulation::set_push_off` at the next doStep and applies at every
heel strike until changed. On the paper's walker (resources/paper_start_values.json, the walker of
docs/terrain.md's push-off measurements): a walk with push-offs is bit for bit the native core's
(fmu/examples/native_trajectory.rs, `--paper --input-push-off`); a 7 mm step-up through
`floor_step`, above PD's step-up tolerance (6.25 mm), is walked with a push-off of 0.35 N·s and not
without one. NaN, -0.1 and 1.5 are refused by fmi2SetReal/fmi3SetFloat64 with an error naming
`push_off`, and the instance walks on as one that never saw them."""

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from versions import H, assert_identical, typed

ERROR = 3  # fmi2Error and fmi3Error


def paper_init(fmi, s, paper_start_values, push):
    """Initialises `s` as the paper's walker with the input push_off = `push` N·s."""
    reals, ints, bools = typed(fmi.md, paper_start_values)
    fmi.init(s, reals=reals + [("push_off", push)], ints=ints, bools=bools)


def test_a_walk_with_push_offs_is_the_native_cores(fmi, native, paper_start_values):
    s = fmi.make("push")
    paper_init(fmi, s, paper_start_values, 0.3)
    n = 6000
    got, _ = fmi.run(s, 0.0, n, inputs={3000: {"push_off": 0.1}})
    nat = native("--paper", "--stop", n * H, "--h", H, "--input-push-off", 0.0, 0.3, "--input-push-off", 3.0, 0.1)
    assert_identical(got, {k: v[1:] for k, v in nat.items()}, fmi.outputs)
    assert not got["fallen"].any() and got["step_count"][-1] > 8, "the walker walks with these push-offs"
    # The push-off changes the gait: the same walk without it differs from the first heel strike on.
    plain = native("--paper", "--stop", n * H, "--h", H)
    first = int(np.flatnonzero(got["heel_strike_count"] > 0)[0])
    assert np.all(got["q1d"][:first] == plain["q1d"][1:first + 1]), "nothing changes before the first strike"
    assert got["q1d"][first] != plain["q1d"][first + 1], "the first heel strike carries the push"
    assert got["step_count"][-1] != plain["step_count"][-1] or got["hip_x"][-1] != plain["hip_x"][-1]


@pytest.mark.parametrize("push,walks", [(0.35, True), (0.0, False)])
def test_a_7_mm_step_up_is_walked_with_a_push_off_and_not_without(fmi, native, paper_start_values, push, walks):
    rise = 0.007
    s = fmi.make("step-up")
    paper_init(fmi, s, paper_start_values, push)
    n = 8000
    got, _ = fmi.run(s, 0.0, n, inputs={2000: {"floor_step": rise}})
    nat = native("--paper", "--stop", n * H, "--h", H, "--input-push-off", 0.0, push, "--input-floor-step", 2.0, rise)
    assert_identical(got, {k: v[1:] for k, v in nat.items()}, fmi.outputs)
    assert got["fallen"].any() != walks, f"push-off {push} N.s: the 7 mm step-up is {'' if walks else 'not '}walked"
    if walks:
        assert got["floor_height"][-1] == pytest.approx(rise, abs=1e-15)
        assert got["stance_foot_y"][-1] == pytest.approx(rise, abs=1e-12)
        assert got["step_count"][-1] > got["step_count"][2000] + 5


def test_bad_push_offs_are_refused_naming_the_variable_and_change_nothing(fmi, logs, paper_start_values):
    s = fmi.make("bad-push", logging_on=True)
    ref = fmi.make("reference")
    for x in (s, ref):
        paper_init(fmi, x, paper_start_values, 0.3)
        fmi.run(x, 0.0, 500)
    for bad in (math.nan, -0.1, 1.5):
        logs.clear()
        with pytest.raises(FMICallException) as e:
            fmi.set(s, "real", [("push_off", bad)])
        assert e.value.status == ERROR, (bad, e.value)
        text = logs.text()
        assert "`push_off`" in text and "no value was changed" in text, (bad, text)
        # A batch with a good value first changes nothing either.
        with pytest.raises(FMICallException):
            fmi.set_refs(s, "real", [fmi.vr["set_point_offset"], fmi.vr["push_off"]], [0.1, bad])
        assert fmi.values(s, "real", ["push_off", "set_point_offset"]) == [0.3, 0.0]
    # The refused instance walks on as the reference does, push-off 0.3 still in effect.
    a, t = fmi.run(s, 500 * H, 2500)
    b, _ = fmi.run(ref, 500 * H, 2500)
    assert_identical(a, b, fmi.outputs)
    assert a["heel_strike_count"][-1] > a["heel_strike_count"][0] + 3
    fmi.set(s, "real", [("push_off", 1.0)])  # the next valid call works, its bound included
    fmi.step(s, t, H)
