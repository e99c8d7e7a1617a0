"""The Gymnasium environments over the FMU."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from conftest import ROOT, subprocess_env
from biped_studies.fmu import Walker


@pytest.fixture(scope="module")
def envmod(fmu):
    import biped_studies.gym_env as m

    return m


def _episode(env, seed, actions, options=None):
    obs, info = env.reset(seed=seed, options=options)
    trace = [(obs.tolist(), None, info)]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        trace.append((obs.tolist(), r, info, term, trunc))
        if term or trunc:
            break
    return trace


def test_registered_and_check_env_passes_for_both_variants(envmod):
    assert envmod.ENV_ID in gym.registry and envmod.ENV_ID_CONTINUOUS in gym.registry
    for kwargs in ({}, {"observation": "full"}, {"continuous": True}, {"continuous": True, "observation": "full"},
                   {"step_down": "random"}):
        env = envmod.BipedStepDownEnv(**kwargs)
        with warnings.catch_warnings(record=True):
            warnings.simplefilter("always")
            check_env(env)  # raises on any failed check (warnings are allowed)
        env.close()
    env = gym.make("BipedStepDown-v0")
    assert env.action_space == gym.spaces.Discrete(21) and env.observation_space.shape == (1,)
    env.close()
    env = gym.make("BipedStepDownContinuous-v0")
    assert isinstance(env.action_space, gym.spaces.Box) and env.action_space.low[0] == 0.0
    assert env.action_space.high[0] == 2.0
    env.close()


def test_same_seed_gives_the_same_episode(envmod):
    env = envmod.BipedStepDownEnv(step_down="random", observation="full")
    rng = np.random.default_rng(5)
    actions = [int(a) for a in rng.integers(0, 21, size=40)]
    a = _episode(env, 7, actions)
    b = _episode(env, 7, actions)
    env2 = envmod.BipedStepDownEnv(step_down="random", observation="full")
    c = _episode(env2, 7, actions)
    assert a == b == c
    heights = {_episode(env, s, [0])[0][2]["step_down_m"] for s in range(12)}
    assert len(heights) > 1 and heights <= set(envmod.PAPER_HEIGHTS)
    env.close()
    env2.close()


def test_snapshot_and_reinit_resets_give_identical_episodes(envmod):
    acts = [0, 0, 0, 12, 11, 3, 0, 5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    e1 = envmod.BipedStepDownEnv(reset_mode="snapshot")
    e2 = envmod.BipedStepDownEnv(reset_mode="reinit")
    for _ in range(2):  # the second episode starts from the restored / re-initialised FMU
        assert _episode(e1, 3, acts) == _episode(e2, 3, acts)
    e1.close()
    e2.close()


def test_pd_only_episodes_follow_the_paper_protocol(envmod):
    env = envmod.BipedStepDownEnv(step_down=0.012)
    tr = _episode(env, 0, [0] * 300)
    assert len(tr) - 1 == 20 and tr[-1][3] and not tr[-1][2]["fell"] and tr[-1][2]["converged"]
    assert all(t[1] == pytest.approx(5.0 - t[2]["omega_dv"]) for t in tr[1:])  # reward 5 - 0 - ω_dv
    tr = _episode(env, 0, [0] * 300, options={"step_down": 0.036})
    assert len(tr) - 1 == 4 and tr[-1][1] == -100.0 and tr[-1][3] and tr[-1][2]["fell"]
    assert tr[3][2]["on_lower_floor"] and not tr[2][2]["on_lower_floor"]
    tr = _episode(env, 0, [0] * 300, options={"step_down": 0.0})
    assert len(tr) - 1 == 10 and tr[-1][2]["converged"]  # no drop: converged after 10 level steps
    short = envmod.BipedStepDownEnv(step_down=0.0, max_steps=5, converge_steps=50)
    tr = _episode(short, 0, [0] * 300)
    assert len(tr) - 1 == 5 and tr[-1][4] and not tr[-1][3]  # truncated at the step cap
    env.close()
    short.close()


def test_reward_pays_for_the_previous_action(envmod):
    env = envmod.BipedStepDownEnv(step_down=0.036)
    tr = _episode(env, 0, [0, 0, 0, 12, 11] + [0] * 30)
    for a, t in zip([0, 0, 0, 12, 11], tr[1:]):
        assert t[1] == pytest.approx(5.0 - 0.1 * a - t[2]["omega_dv"])
        assert t[2]["phi_act"] == pytest.approx(0.1 * a)
    assert not tr[-1][2]["fell"] and tr[-1][2]["converged"]  # this pulse pair rescues 36 mm
    cont = envmod.BipedStepDownEnv(step_down=0.036, continuous=True)
    tc = _episode(cont, 0, [np.array([x], dtype=np.float32) for x in (0, 0, 0, 1.2, 1.1)] + [np.zeros(1, np.float32)] * 30)
    assert [t[0][0] for t in tc] == pytest.approx([t[0][0] for t in tr], abs=1e-6)  # float32 actions
    env.close()
    cont.close()


def test_env_reproduces_the_fmus_own_greedy_controller(envmod, fmu, tmp_path):
    """A Q-table policy run by the FMU (controller_mode 1) and the same policy run through the
    env's external set-point pulses give the same ω_dv at every heel strike."""
    ns, na = 40, 21
    centres = -2.0 + (np.arange(ns) + 0.5) * 0.1
    acts = [int(round(min(max(1.25 * (c - 0.1), 0.0), 2.0) / 0.1)) for c in centres]
    q = {"format": "biped-rl/q-table", "version": 1, "n_states": ns, "n_actions": na,
         "values": [[1.0 if a == acts[s] else 0.0 for a in range(na)] for s in range(ns)]}
    (tmp_path / "q.json").write_text(json.dumps(q))
    for h in (0.020, 0.036, 0.040):
        w = Walker(fmu)
        w.start({"controller_mode": 1, "policy_file": str(tmp_path / "q.json"), "trial_step_down": h,
                 "steps_before_drop": 2})
        rd = w.reader(["step_count", "omega_dv", "fallen"])
        fmu_omegas, last = [], 0
        while len(fmu_omegas) < 12:
            w.step(0.01)
            o = rd.read()
            assert not o["fallen"]
            if o["step_count"] > last:
                last = o["step_count"]
                fmu_omegas.append(o["omega_dv"])
        w.close()
        env = envmod.BipedStepDownEnv(step_down=h)
        obs, _ = env.reset(seed=0)
        env_omegas = []
        for _ in range(12):
            om = float(obs[0])
            a = acts[min(max(int(np.floor((om + 2.0) / 0.1)), 0), ns - 1)] if om > 0.1 else 0
            obs, r, term, trunc, info = env.step(a)
            assert not info["fell"]
            env_omegas.append(info["omega_dv"])
            if term or trunc:
                break
        n = len(env_omegas)
        assert n >= 10
        assert env_omegas == pytest.approx(fmu_omegas[:n], abs=1e-5), h
        env.close()


def test_bad_actions_and_calls_are_rejected(envmod):
    env = envmod.BipedStepDownEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(21)
    with pytest.raises(ValueError):
        envmod.BipedStepDownEnv(observation="pixels")
    env.close()


def test_example_sarsa_reaches_a_positive_p_on_36mm(fmu):
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "train_sarsa_gym.py"), "--episodes", "20", "--seed",
                        "1", "--json"], capture_output=True, text=True, timeout=900, env=subprocess_env())
    assert p.returncode == 0, p.stderr
    ps = json.loads(p.stdout.strip().splitlines()[-1])["P"]
    assert len(ps) == 20
    assert ps[0] < 0, "PD alone falls at 36 mm: the first episode must be negative"
    assert all(x > 0 for x in ps[15:]), f"greedy episodes after exploration must be positive: {ps}"
