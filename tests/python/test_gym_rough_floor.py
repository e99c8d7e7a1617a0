"""The Gymnasium env on uneven floors (issue 24): ``terrain=`` and ``BipedRoughFloor-v0``: a new
rough floor per episode from the env's seed, written as a profile the FMU reads, an episode of
``distance`` m (truncated when the hip passes it), terminated on a fall."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest


@pytest.fixture(scope="module")
def envmod(fmu):
    import biped_studies.gym_env as m

    return m


def _walk(env, seed, action=0):
    obs, info = env.reset(seed=seed)
    floor = open(env.unwrapped._floor_file).read()
    trace, heights = [obs.tolist()], [info["floor_height"]]
    while True:
        obs, r, term, trunc, info = env.step(action)
        trace.append((obs.tolist(), r))
        heights.append(info["floor_height"])
        if term or trunc:
            return floor, trace, heights, term, trunc, info


def test_a_seeded_episode_has_its_own_floor_and_walks_it_again_bit_for_bit(envmod):
    env = gym.make("BipedRoughFloor-v0")
    a = _walk(env, 11)
    _walk(env, 12)  # another episode in between
    b = _walk(env, 11)
    c = _walk(env, 13)
    assert a[0] == b[0] and a[1] == b[1], "the same seed gives the same floor and the same walk"
    assert c[0] != a[0], "another seed, another floor"
    doc = json.loads(a[0])
    assert doc["format"] == "biped-rl/floor" and len(doc["segments"]) > 8
    rises = [s["rise"] for s in doc["segments"]]
    assert max(np.abs(rises)) <= 0.003 and min(s["start"] for s in doc["segments"]) == 0.5
    env.close()


def test_pd_walks_3_mm_floors_to_the_distance_and_falls_on_15_mm_ones(envmod):
    small = envmod.BipedStepDownEnv(terrain={"h": 0.003}, distance=3.0)
    _, trace, heights, term, trunc, info = _walk(small, 4)
    assert trunc and not term and info["outcome"] == "truncated" and info["hip_x"] >= 3.0
    assert info["hip_x"] < 3.5, "truncated at the first heel strike past the distance"
    assert len(set(heights)) > 5, "floor_height follows the floor"
    small.close()
    large = envmod.BipedStepDownEnv(terrain={"h": 0.015, "segment": (0.1, 0.3)}, distance=5.0)
    falls = 0
    for seed in range(4):
        _, trace, _, term, trunc, info = _walk(large, seed)
        falls += info["fell"]
        if info["fell"]:
            assert term and not trunc and trace[-1][1] == -100.0
    assert falls >= 3, "PD alone falls on ±15 mm steps"
    large.close()


def test_flat_has_no_step_down_and_bad_terrains_are_refused(envmod):
    env = envmod.BipedStepDownEnv(terrain="flat", max_steps=30)
    env.reset(seed=1)
    for _ in range(30):
        _, _, term, trunc, info = env.step(0)
        assert info["step_down_m"] == 0.0 and info["floor_height"] == 0.0
        if term or trunc:
            break
    assert not info["fell"]
    env.close()
    for bad in ("hills", {"h": -0.01}, {"h": 0.003, "segment": (0.5, 0.2)}, {"slope": 0.6}, {"hh": 1}):
        with pytest.raises(ValueError):
            envmod.BipedStepDownEnv(terrain=bad)
    with pytest.raises(ValueError, match="distance"):
        envmod.BipedStepDownEnv(terrain="rough", distance=0.0)
    with pytest.raises(ValueError, match="floor_profile"):
        envmod.BipedStepDownEnv(terrain="rough", fmu_params={"floor_profile": "x.json"})
