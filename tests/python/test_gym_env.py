"""The Gymnasium environments over the FMU: conventions, determinism, vectorisation, and episodes
that equal the native core's trials (the `biped trial` CLI) step for step."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from conftest import ROOT, missing, native_cli, subprocess_env


@pytest.fixture(scope="module")
def envmod(fmu):
    import biped_studies.gym_env as m

    return m


def _episode(env, seed, actions, options=None):
    """(obs, reward, terminated, truncated, info) of every step of one episode (reset first)."""
    obs, info = env.reset(seed=seed, options=options)
    trace = [(obs.tolist(), None, False, False, info)]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        trace.append((obs.tolist(), r, term, trunc, info))
        if term or trunc:
            break
    return trace


# ----- conventions -----


def test_check_env_passes_for_both_environments(envmod):
    for kwargs in ({}, {"continuous": True}, {"observation": "full"}, {"continuous": True, "observation": "full"},
                   {"step_down": "random"}):
        env = envmod.BipedStepDownEnv(**kwargs)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            check_env(env, skip_render_check=True)  # raises on any failed check
        env.close()
    env = gym.make("BipedStepDownContinuous-v0")
    space = env.action_space
    assert isinstance(space, gym.spaces.Box) and space.dtype == np.float32
    assert (space.low[0], space.high[0]) == (-1.0, 1.0)
    assert env.unwrapped.action_to_phi(np.array([-1.0], np.float32)) == 0.0
    assert env.unwrapped.action_to_phi(np.array([1.0], np.float32)) == 2.0
    assert env.unwrapped.action_to_phi(np.array([0.0], np.float32)) == 1.0
    env.close()


def test_registration_by_module_prefix_with_max_episode_steps_and_a_vector_entry_point():
    code = (
        "import gymnasium as gym\n"
        "env = gym.make('biped_studies:BipedStepDown-v0')\n"
        "print(env.spec.max_episode_steps, type(env.unwrapped).__name__, env.action_space)\n"
        "v = gym.make_vec('BipedStepDownContinuous-v0', 3, vectorization_mode='vector_entry_point')\n"
        "print(type(v).__name__, v.num_envs, v.single_action_space.dtype)\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=subprocess_env())
    assert p.returncode == 0, p.stderr
    assert p.stdout.split("\n")[:2] == ["200 BipedStepDownEnv Discrete(21)", "BipedStepDownVectorEnv 3 float32"]


def test_pd_only_episodes_follow_the_paper_protocol(envmod):
    env = envmod.BipedStepDownEnv(step_down=0.012)
    tr = _episode(env, 0, [0] * 300)
    assert len(tr) - 1 == 20 and tr[-1][2] and tr[-1][4]["outcome"] == "converged"
    assert all(t[1] == pytest.approx(5.0 - t[4]["omega_dv"], abs=1e-12) for t in tr[1:])  # 5 - 0 - ω_dv
    tr = _episode(env, 0, [0] * 300, options={"step_down": 0.036})
    assert len(tr) - 1 == 4 and tr[-1][1] == -100.0 and tr[-1][2] and tr[-1][4]["fell"]
    assert tr[3][4]["on_lower_floor"] and not tr[2][4]["on_lower_floor"]
    tr = _episode(env, 0, [0] * 300, options={"step_down": 0.0})
    assert len(tr) - 1 == 10 and tr[-1][4]["converged"]  # no drop: converged after 10 level steps
    env.close()
    short = envmod.BipedStepDownEnv(step_down=0.0, max_steps=5, converge_steps=50)
    tr = _episode(short, 0, [0] * 300)
    assert len(tr) - 1 == 5 and tr[-1][3] and not tr[-1][2] and tr[-1][4]["outcome"] == "truncated"
    short.close()


def test_info_carries_outcome_height_and_the_exact_heel_strike_time(envmod):
    env = envmod.BipedStepDownEnv(step_down="random")
    tr = _episode(env, 3, [0, 0, 0, 12, 11] + [0] * 40)
    strikes = [t for t in tr[1:] if not t[4]["fell"]]
    times = [t[4]["heel_strike_time"] for t in strikes]
    assert len(times) >= 3 and all(b > a for a, b in zip(times, times[1:]))
    if tr[-1][4]["fell"]:  # a fall ends the step at the fall time, after the last heel strike
        assert tr[-1][4]["time"] > tr[-1][4]["heel_strike_time"] == times[-1]
    # Each step ends exactly at its heel strike: the FMU time equals the strike time.
    assert all(t[4]["time"] == t[4]["heel_strike_time"] for t in strikes)
    assert {t[4]["step_down_m"] for t in tr} == {tr[0][4]["step_down_m"]}
    assert tr[0][4]["step_down_m"] in envmod.PAPER_HEIGHTS
    assert [t[4]["outcome"] for t in tr[1:-1]] == ["walking"] * (len(tr) - 2)
    env.close()


def test_bad_actions_calls_and_parameters_are_rejected(envmod):
    env = envmod.BipedStepDownEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    for bad in (21, -1, 1.5, True, "3"):
        with pytest.raises(ValueError, match="action"):
            env.step(bad)
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"height": 0.02})
    with pytest.raises(ValueError, match="step_down"):
        env.reset(options={"step_down": 0.7})
    env.close()
    cont = envmod.BipedStepDownEnv(continuous=True)
    cont.reset(seed=0)
    for bad in (np.array([1.5], np.float32), np.array([np.nan], np.float32), np.zeros(2, np.float32)):
        with pytest.raises(ValueError, match="action"):
            cont.step(bad)
    cont.close()
    with pytest.raises(ValueError, match="observation"):
        envmod.BipedStepDownEnv(observation="pixels")
    with pytest.raises(ValueError, match="step_down"):
        envmod.BipedStepDownEnv(step_down=-0.01)
    with pytest.raises(ValueError, match="controller_mode"):
        envmod.BipedStepDownEnv(fmu_params={"controller_mode": 1})
    # The ranges are the FMU's own (its model description), not retyped in Python.
    hi = env.model.var("step_action").max
    with pytest.raises(ValueError, match=rf"max_phi must be in \(0, {hi:g}\] rad"):
        envmod.BipedStepDownEnv(max_phi=hi + 0.5)
    top = env.model.var("step_down_height").max
    with pytest.raises(ValueError, match=rf"in \[0, {top:g}\] m"):
        envmod.BipedStepDownEnv(step_down=top + 0.01)


# ----- determinism and vectorisation -----


def test_same_seed_gives_the_same_episode_bit_for_bit(envmod):
    env = envmod.BipedStepDownEnv(step_down="random", observation="full")
    actions = [int(a) for a in np.random.default_rng(5).integers(0, 21, size=40)]
    a = _episode(env, 7, actions)
    _episode(env, 8, actions)  # whatever runs in between
    b = _episode(env, 7, actions)
    env2 = envmod.BipedStepDownEnv(step_down="random", observation="full")
    c = _episode(env2, 7, actions)
    assert a == b == c
    heights = {_episode(env, s, [0])[0][4]["step_down_m"] for s in range(12)}
    assert len(heights) > 1 and heights <= set(envmod.PAPER_HEIGHTS)
    env.close()
    env2.close()


def _random_actions(n_envs, n_steps, seed):
    return np.random.default_rng(seed).integers(0, 21, size=(n_steps, n_envs))


def _single_env_run(make, seed, actions):
    """What a vector env's sub-env does (next-step autoreset), replayed on one env."""
    env = make()
    obs, _ = env.reset(seed=seed)
    out, done = [], False
    for a in actions:
        if done:
            obs, info = env.reset()
            r, te, tr = 0.0, False, False
        else:
            obs, r, te, tr, info = env.step(int(a))
        done = te or tr
        out.append((obs.tolist(), r, te, tr, info["outcome"], info["heel_strike_time"]))
    env.close()
    return out


def test_a_vector_envs_sub_env_k_equals_a_single_env_seeded_the_same(envmod):
    n, steps, seed = 4, 60, 11
    acts = _random_actions(n, steps, 2)
    runs = {}
    for mode in ("vector_entry_point", "sync", "async"):
        kwargs = {"step_down": "random"}
        if mode == "async":
            kwargs = {"step_down": "random", "vector_kwargs": {"context": "spawn"}}
        v = gym.make_vec("BipedStepDown-v0", n, vectorization_mode=mode, **kwargs)
        obs, _ = v.reset(seed=seed)
        per_env = [[] for _ in range(n)]
        for a in acts:
            obs, r, te, tr, info = v.step(a)
            for k in range(n):
                per_env[k].append((obs[k].tolist(), float(r[k]), bool(te[k]), bool(tr[k]), str(info["outcome"][k]),
                                   float(info["heel_strike_time"][k])))
        v.close()
        runs[mode] = per_env
    assert runs["sync"] == runs["vector_entry_point"] == runs["async"]
    episodes_ended = sum(t[2] or t[3] for k in range(n) for t in runs["sync"][k])
    assert episodes_ended >= n, "the comparison must cover autoresets"
    for k in range(n):
        single = _single_env_run(lambda: gym.make("BipedStepDown-v0", step_down="random"), seed + k, acts[:, k])
        assert single == runs["vector_entry_point"][k], f"sub-env {k}"


# ----- episodes equal the native core's trials -----


def _cli():
    cli = native_cli()
    if cli is None:
        missing("the `biped` CLI is missing: build it with `cargo build --release -p biped-cli` (or set $BIPED_CLI)")
    return cli


def _native_trial(step_down, policy=None, seed=1):
    cmd = [str(_cli()), "--json", "trial", "--step-down", repr(step_down), "--seed", str(seed)]
    if policy:
        cmd += ["--policy", str(policy)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def _feedback_policy(tmp_path):
    """The paper's hand rule φ = round(clip(1.25 (ω − 0.1), 0, 2)) as a Q-table with one best
    action per state (no ties: the greedy choice needs no random tie-break)."""
    ns, na = 40, 21
    centres = -2.0 + (np.arange(ns) + 0.5) * 0.1
    best = [int(round(min(max(1.25 * (c - 0.1), 0.0), 2.0) / 0.1)) for c in centres]
    q = {"format": "biped-rl/q-table", "version": 1, "n_states": ns, "n_actions": na,
         "values": [[1.0 if a == best[s] else 0.0 for a in range(na)] for s in range(ns)]}
    path = tmp_path / "feedback.json"
    path.write_text(json.dumps(q))
    return path, np.array(q["values"])


def _greedy_action(q, omega, trigger=0.1):
    """The core's greedy controller: acts only when ω_dv > 0.1; state = the ω_dv interval."""
    if omega <= trigger:
        return 0
    s = min(max(int(math.floor((omega + 2.0) / 0.1)), 0), q.shape[0] - 1)
    return int(np.argmax(q[s]))


def _env_trial(env, seed, step_down, q=None):
    obs, info = env.reset(seed=seed, options={"step_down": step_down})
    rewards, omegas, times, actions = [], [], [], []
    first = True
    while True:
        a = 0 if (q is None or first) else _greedy_action(q, float(obs[0]))
        first = False
        obs, r, term, trunc, info = env.step(a)
        rewards.append(r)
        actions.append(a)
        omegas.append(None if info["fell"] else info["omega_dv"])
        times.append(info["time"])
        if term or trunc:
            return rewards, omegas, times, actions, info["outcome"]


def test_episode_outcomes_equal_the_native_cores_trials(envmod, tmp_path):
    """Reward sequence, fall and convergence of env episodes equal `biped trial` (the core's
    offline trial with the PD controller or a greedy policy), bit for bit, at every paper height."""
    policy, q = _feedback_policy(tmp_path)
    env = envmod.BipedStepDownEnv(step_down="random")
    outcomes = {}
    for seed, h in enumerate(envmod.PAPER_HEIGHTS):
        for name, qq in (("pd", None), ("feedback", q)):
            native = _native_trial(h, policy if qq is not None else None, seed=seed)
            rewards, omegas, times, actions, outcome = _env_trial(env, seed, h, qq)
            rec = native["records"]
            assert outcome == native["end"], (h, name)
            assert rewards == [r["reward"] for r in rec], (h, name)  # exact floats
            assert omegas == [r["omega_dv"] for r in rec], (h, name)
            assert times == [r["time"] for r in rec], (h, name)
            assert [round(a * 0.1, 12) for a in actions[1:]] == [round(r["phi_act"], 12) for r in rec[:-1]], (h, name)
            assert float(np.mean(rewards)) == pytest.approx(native["average_reward"], abs=1e-12)
            outcomes[(name, h)] = outcome
    env.close()
    # The paper's facts, seen through the env: PD alone survives 12 mm only; the rule rescues more.
    assert outcomes[("pd", 0.012)] == "converged"
    assert all(outcomes[("pd", h)] == "fell" for h in envmod.PAPER_HEIGHTS if h > 0.012)
    assert outcomes[("feedback", 0.036)] == "converged"


def test_episodes_after_a_core_restart_match_restored_ones_to_rounding(envmod):
    """Without a seed, reset() continues with the trial the core started itself (no state
    copy); it differs from a restored start only in the last bits (absolute time)."""
    acts = [0, 0, 0, 12, 11] + [0] * 30
    env = envmod.BipedStepDownEnv(step_down=0.036)
    first = _episode(env, 0, acts)
    cont = _episode(env, None, acts)
    assert len(first) == len(cont) and first[-1][4]["outcome"] == cont[-1][4]["outcome"] == "converged"
    for a, b in zip(first[1:], cont[1:]):
        assert b[1] == pytest.approx(a[1], abs=1e-9) and b[0] == pytest.approx(a[0], abs=1e-9)
    env.close()


def test_continuous_actions_map_onto_the_same_pulses(envmod):
    disc = envmod.BipedStepDownEnv(step_down=0.036)
    cont = envmod.BipedStepDownEnv(step_down=0.036, continuous=True)
    pulses = [0, 0, 0, 12, 11] + [0] * 30
    td = _episode(disc, 0, pulses)
    tc = _episode(cont, 0, [np.array([a / 10.0 - 1.0], np.float32) for a in pulses])
    assert len(td) == len(tc) and tc[-1][4]["outcome"] == "converged"
    assert [t[1] for t in tc[1:]] == pytest.approx([t[1] for t in td[1:]], abs=1e-6)  # float32 actions
    disc.close()
    cont.close()


# ----- the example -----


def test_example_sarsa_on_the_vector_env_reaches_a_positive_p_on_36mm(fmu):
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "train_sarsa_gym.py"), "--json"],
                       capture_output=True, text=True, timeout=600, env=subprocess_env())
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout.strip().splitlines()[-1])
    ps = res["P"]
    assert ps[0] < 0, "PD alone falls at 36 mm: the first episodes must be negative"
    assert res["first_positive_episode"] is not None, ps
    assert res["greedy_P"] > 0 and res["greedy_outcome"] == "converged", res
