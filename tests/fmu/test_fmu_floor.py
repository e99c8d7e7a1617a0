"""Issue 24 through fmpy, in both FMI versions: the floor of segments. The FMU walks a rough floor
read from a `biped-rl/floor` profile (`floor_profile`) and a signed floor step through the input
`floor_step`, bit for bit as the native core does (fmu/examples/native_trajectory.rs); its outputs
`floor_height` and `floor_slope` follow the floor. A bad profile (unsorted, overlapping, NaN, a
slope beyond ±0.5 rad, too many segments, too large) is refused by the fmiSetString that names it,
at once, with a message naming the field, and the instance is unchanged: the profile set before
still walks as a fresh instance does."""

import json
import random
import time

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from versions import H, assert_identical

LIMIT = 16 * 1024 * 1024
MAX_SEGMENTS = 100_000


def profile(segments):
    return json.dumps({"format": "biped-rl/floor", "version": 1,
                       "segments": [{"start": s, "rise": r, "slope": g} for s, r, g in segments]})


def rough(seed, h=0.003, s=0.004, start=0.6, length=6.0):
    """Steps uniform in ±h every 0.2–0.6 m and slopes in ±s (rad), as the core's generator draws
    them (here with Python's RNG: the FMU and the native core read the same file)."""
    rng, x, out = random.Random(seed), start, []
    while x < start + length:
        out.append((round(x, 6), rng.uniform(-h, h), rng.uniform(-s, s)))
        x += rng.uniform(0.2, 0.6)
    return out


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_a_rough_floor_from_a_profile_walks_as_the_native_core(fmi, native, tmp_path):
    path = write(tmp_path, "rough.json", profile(rough(5)))
    s = fmi.make("rough")
    fmi.init(s, strings=[("floor_profile", path)])
    n = 8000
    got, _ = fmi.run(s, 0.0, n)
    nat = native("--stop", n * H, "--h", H, "--floor", path)
    assert_identical(got, {k: v[1:] for k, v in nat.items()}, fmi.outputs)
    assert not got["fallen"].any() and got["step_count"][-1] > 14, "PD walks this floor"
    heights = np.unique(got["floor_height"])
    assert heights.size > 100, "the floor height under the hip changes along the slopes and steps"
    assert np.ptp(got["floor_height"]) > 0.002 and np.ptp(got["floor_slope"]) > 0.002
    # The stance foot stands on the floor the profile describes at every landing.
    assert np.abs(got["stance_foot_y"]).max() > 0.002


@pytest.mark.parametrize("rise,walks", [(0.004, True), (0.012, False)])
def test_a_signed_floor_step_through_the_input(fmi, native, rise, walks):
    s = fmi.make("step")
    fmi.init(s)
    n = 6000
    got, _ = fmi.run(s, 0.0, n, inputs={2000: {"floor_step": rise}})
    nat = native("--stop", n * H, "--h", H, "--input-floor-step", 2.0, rise)
    assert_identical(got, {k: v[1:] for k, v in nat.items()}, fmi.outputs)
    assert got["fallen"].any() != walks, f"a {rise * 1000:.0f} mm step-up is {'' if walks else 'not '}walked"
    # floor_height follows: 0 until the step has landed, then the risen floor under the hip.
    assert got["floor_height"][:2000].max() == 0.0
    if walks:
        assert got["floor_height"][-1] == pytest.approx(rise, abs=1e-15)
        assert got["stance_foot_y"][-1] == pytest.approx(rise, abs=1e-12)
        assert got["step_count"][-1] > got["step_count"][2000] + 5


def bad_profiles(tmp_path):
    """(name, file, what the message names)."""
    good = rough(1, length=2.0)
    unsorted = list(good)
    unsorted[2], unsorted[3] = unsorted[3], unsorted[2]
    overlap = list(good)
    overlap[4] = (overlap[3][0], *overlap[4][1:])
    nan = profile(good).replace(json.dumps(good[1][1]), "NaN", 1)
    steep = list(good)
    steep[2] = (steep[2][0], steep[2][1], 0.6)
    many = [(0.5 + 1e-3 * i, 0.0, 0.0) for i in range(MAX_SEGMENTS + 1)]
    million = [(0.5 + 1e-3 * i, 0.0, 0.0) for i in range(1_000_000)]
    sparse = tmp_path / "sparse.json"
    with open(sparse, "wb") as f:
        f.truncate(LIMIT + 1)
    return [
        ("unsorted", write(tmp_path, "unsorted.json", profile(unsorted)), ["segments[3].start", "sorted"]),
        ("overlapping", write(tmp_path, "overlap.json", profile(overlap)), ["segments[4].start", "overlaps"]),
        ("NaN", write(tmp_path, "nan.json", nan), ["segments[1].rise"]),
        ("slope 0.6", write(tmp_path, "steep.json", profile(steep)), ["segments[2].slope", "(−0.5, 0.5)"]),
        ("100,001 segments", write(tmp_path, "many.json", profile(many)), [f"more than {MAX_SEGMENTS} segments"]),
        ("10^6 segments", write(tmp_path, "million.json", profile(million)), [f"limit of {LIMIT} bytes"]),
        ("16 MiB + 1", str(sparse), [f"{LIMIT + 1} bytes", f"limit of {LIMIT} bytes"]),
        ("not a floor", write(tmp_path, "policy.json", json.dumps({"format": "biped-rl/q-table", "version": 1})),
         ["biped-rl/floor"]),
    ]


def test_bad_profiles_are_refused_at_once_naming_the_field_and_change_nothing(fmi, logs, tmp_path, native):
    valid = write(tmp_path, "valid.json", profile(rough(5)))
    s = fmi.make("bad-floor", logging_on=True)
    fmi.enter_initialization(s)
    fmi.set(s, "string", [("floor_profile", valid)])
    for label, path, needles in bad_profiles(tmp_path):
        logs.clear()
        t0 = time.monotonic()
        with pytest.raises(FMICallException):
            fmi.set(s, "string", [("floor_profile", path)])
        took = time.monotonic() - t0
        text = logs.text()
        assert took < 1.0, (label, took)
        assert "floor_profile" in text and "no value was changed" in text, (label, text)
        for n in needles:
            assert n in text, (label, n, text)
        # Unchanged: the name is the valid profile's, and a parameter can still be set.
        assert fmi.values(s, "string", ["floor_profile"])[0] in (valid, valid.encode())
        fmi.set(s, "real", [("kp", fmi.start["kp"])])
    s.exitInitializationMode()
    got, _ = fmi.run(s, 0.0, 3000)
    nat = native("--stop", 8000 * H, "--h", H, "--floor", valid)
    assert_identical(got, {k: v[1:3001] for k, v in nat.items()}, fmi.outputs)


def test_a_profile_cannot_be_set_after_initialisation_and_travels_in_fmu_states(fmi, tmp_path):
    path = write(tmp_path, "rough.json", profile(rough(5)))
    s = fmi.make("floor-state")
    fmi.init(s, strings=[("floor_profile", path)])
    with pytest.raises(FMICallException):
        fmi.set(s, "string", [("floor_profile", "")])
    fmi.run(s, 0.0, 1000)
    state = fmi.state(s, "getFMUState")
    a, t = fmi.run(s, 1000 * H, 3000)
    fmi.state(s, "setFMUState", state)
    b, _ = fmi.run(s, 1000 * H, 3000)
    assert_identical(a, b, fmi.outputs)
    assert np.ptp(a["floor_height"]) > 0.002, "the restored instance still walks the profile's floor"
