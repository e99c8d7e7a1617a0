"""The Python Sarsa(λ) agents over the Gymnasium env (issue 25): the linear tile-coding agent
shares the table's code, is the table when it has one tiling of the table's bins, and trains on
the vector env."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import biped_studies  # noqa: F401  (registers the envs)
from biped_studies.sarsa_agent import SharedLinearSarsaLambda, SharedSarsaLambda, greedy_episode, train


def _drive(agent, n_envs: int, n: int, seed: int) -> list[int]:
    """A random environment over ω_dv in [−2, 2) (no upper edge), deterministic in `seed`."""
    env = np.random.default_rng(seed)
    actions = []
    for _ in range(n):
        k = int(env.integers(n_envs))
        if env.random() < 0.05:
            agent.end(k, float(env.normal()))
            agent.begin_episode(k)
            continue
        omega = float(env.uniform(-2.0, 1.99))
        reward = None if agent.pending[k] is None else float(env.uniform(-0.5, 1.5))
        actions.append(agent.act(k, agent.state_of(omega), reward))
    return actions


def test_one_tiling_of_the_bins_is_the_table_bit_for_bit():
    table = SharedSarsaLambda(3, seed=5, epsilon=0.4, temperature=0.5)
    linear = SharedLinearSarsaLambda(3, tilings=1, width=0.1, lo=-2.0, hi=2.0, seed=5, epsilon=0.4,
                                     temperature=0.5)
    assert linear.w.shape == (41, 21)  # 40 bins and the tile past hi
    a_t = _drive(table, 3, 3000, 9)
    a_l = _drive(linear, 3, 3000, 9)
    assert a_t == a_l
    assert np.array_equal(table.q, linear.w[:40]) and not linear.w[40].any()
    assert np.count_nonzero(table.q) > 100, "the drive must learn something"


def test_tilings_are_offset_and_cover_the_range():
    agent = SharedLinearSarsaLambda(1, tilings=4, width=0.6)
    for omega in (-5.0, -2.0, -0.31, 0.0, 0.29, 1.999, 2.0, 7.0):
        s = agent.state_of(omega)
        assert len(s) == 4 and len(set(s.tolist())) == 4
        assert all(j * agent.tiles <= i < (j + 1) * agent.tiles for j, i in enumerate(s)), (omega, s)
    # Nearby states share some tiles, not all; far ones none.
    near = set(agent.state_of(0.0).tolist()) & set(agent.state_of(0.3).tolist())
    assert 0 < len(near) < 4
    assert not set(agent.state_of(-1.5).tolist()) & set(agent.state_of(1.5).tolist())
    # The step size keeps a full update at α δ: Q moves by α δ after one update from zero.
    agent.epsilon = 0.0
    s = agent.state_of(0.1)
    a = agent.act(0, s, None)
    agent.end(0, 2.0)
    assert math.isclose(agent.values(s)[a], 0.5 * 2.0, rel_tol=1e-12)
    with pytest.raises(ValueError):
        SharedLinearSarsaLambda(1, tilings=0)


def test_the_linear_agent_trains_on_the_vector_env(fmu):
    def run():
        envs = gym.make_vec("BipedStepDown-v0", 4, vectorization_mode="vector_entry_point", fmu_path=str(fmu))
        agent = SharedLinearSarsaLambda(4, seed=2)
        results = train(envs, agent, 16, 12, seed=2)
        envs.close()
        return agent, results

    agent, results = run()
    assert len(results) == 16
    assert all(math.isfinite(r["P"]) and r["steps"] >= 1 for r in results)
    assert {r["outcome"] for r in results} <= {"fell", "converged", "truncated"}
    assert np.count_nonzero(agent.w) > 0
    # Same seed, same episodes: the agent and the env are deterministic.
    _, again = run()
    assert [r["P"] for r in again] == [r["P"] for r in results]
    env = gym.make("BipedStepDown-v0", fmu_path=str(fmu))
    g = greedy_episode(env, agent, seed=2)
    env.close()
    assert g["outcome"] in ("fell", "converged", "truncated") and math.isfinite(g["P"])
