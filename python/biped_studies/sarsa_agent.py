"""Tabular Sarsa(λ) over the Gymnasium env (the paper's agent, §III), in Python: one Q-table
shared by the sub-envs of a vector env, a trace matrix per sub-env, and a greedy run. Used by
``examples/train_sarsa_gym.py`` and by ``biped-studies baselines``.

The agent: state = the interval of ω_dv among the boundaries {−2.0, −1.9, …, 2.0} (40 intervals,
values outside go to the end intervals), actions φ_act = 0.1·a, a ∈ 0..20; α = 0.5, γ = 0.9,
λ = 0.5, replacing traces, Max-Boltzmann exploration (ε = 0.3, T = 10), greedy ties broken at
random. It acts only when ω_dv > 0.1 rad/s (else action 0, no update); the pending transition's
reward is the one of the step right after its action, the failure's −100 closes it, as in
biped-core's learning controller.
"""

from __future__ import annotations

import time

import numpy as np


class SharedSarsaLambda:
    """Sarsa(λ) with one Q-table and one trace matrix per sub-env."""

    def __init__(self, n_envs, n_states=40, n_actions=21, alpha=0.5, gamma=0.9, lam=0.5, epsilon=0.3,
                 temperature=10.0, state_min=-2.0, state_max=2.0, seed=1):
        self.q = np.zeros((n_states, n_actions))
        self.e = np.zeros((n_envs, n_states, n_actions))
        self.alpha, self.gamma, self.lam = alpha, gamma, lam
        self.epsilon, self.temperature = epsilon, temperature
        self.state_min, self.n_states = state_min, n_states
        self.step_width = (state_max - state_min) / n_states
        self.rng = np.random.default_rng(seed)
        self.pending: list[tuple[int, int] | None] = [None] * n_envs

    def state_of(self, omega_dv: float) -> int:
        i = int(np.floor((omega_dv - self.state_min) / self.step_width))
        return min(max(i, 0), self.n_states - 1)

    def select(self, s: int) -> int:
        row = self.q[s]
        if self.rng.random() < self.epsilon:  # Boltzmann selection
            w = np.exp((row - row.max()) / self.temperature)
            return int(self.rng.choice(len(row), p=w / w.sum()))
        best = np.flatnonzero(row == row.max())  # greedy, random tie-break
        return int(self.rng.choice(best))

    def begin_episode(self, k: int) -> None:
        self.e[k] = 0.0
        self.pending[k] = None

    def _update(self, k: int, delta: float) -> None:
        s, a = self.pending[k]
        e = self.e[k]
        e *= self.gamma * self.lam
        e[s, a] = 1.0  # replacing trace
        self.q += self.alpha * delta * e

    def act(self, k: int, s: int, reward_of_pending: float | None) -> int:
        """Chooses a' in s for sub-env k; closes its pending (s, a) with the Sarsa(λ) update."""
        a2 = self.select(s)
        if self.pending[k] is not None:
            s1, a1 = self.pending[k]
            self._update(k, reward_of_pending + self.gamma * self.q[s, a2] - self.q[s1, a1])
        self.pending[k] = (s, a2)
        return a2

    def end(self, k: int, reward: float) -> None:
        """Terminal transition of sub-env k (no bootstrap)."""
        if self.pending[k] is not None:
            s1, a1 = self.pending[k]
            self._update(k, reward - self.q[s1, a1])
            self.pending[k] = None


def train(envs, agent: SharedSarsaLambda, episodes: int, explore_episodes: int, seed: int, trigger: float = 0.1,
          action_of=None):
    """Runs until `episodes` episodes finished; returns their results in the order they finished.
    ``action_of(a)`` maps the agent's action index onto the env's action (default: the index,
    for the discrete envs)."""
    n = envs.num_envs
    obs, _ = envs.reset(seed=seed)
    rewards = [[] for _ in range(n)]
    pending_reward: list[float | None] = [None] * n
    resetting = np.zeros(n, dtype=bool)  # next-step autoreset: this step only resets the sub-env
    results = []
    t0 = time.perf_counter()
    while len(results) < episodes:
        agent.epsilon = 0.3 if len(results) < explore_episodes else 0.0
        actions = np.zeros(n, dtype=np.int64)
        for k in range(n):
            omega = float(obs[k, 0])
            if not resetting[k] and omega > trigger:
                actions[k] = agent.act(k, agent.state_of(omega), pending_reward[k])
                pending_reward[k] = None
        obs, r, term, trunc, info = envs.step(actions if action_of is None else np.stack([action_of(a) for a in actions]))
        for k in range(n):
            if resetting[k]:
                agent.begin_episode(k)
                continue
            rewards[k].append(float(r[k]))
            if agent.pending[k] is not None and pending_reward[k] is None:
                pending_reward[k] = float(r[k])
            if term[k] or trunc[k]:
                agent.end(k, float(r[k]) if info["fell"][k] else pending_reward[k])
                results.append({"P": float(np.mean(rewards[k])), "steps": len(rewards[k]),
                                "outcome": str(info["outcome"][k]), "env": k,
                                "seconds": time.perf_counter() - t0})
                rewards[k] = []
                pending_reward[k] = None
        resetting = term | trunc
    return results


def greedy_episode(env, agent: SharedSarsaLambda, seed: int, trigger: float = 0.1) -> dict:
    agent.epsilon = 0.0
    obs, _ = env.reset(seed=seed)
    rewards = []
    while True:
        omega = float(obs[0])
        a = int(np.argmax(agent.q[agent.state_of(omega)])) if omega > trigger else 0
        obs, r, term, trunc, info = env.step(a)
        rewards.append(r)
        if term or trunc:
            return {"P": float(np.mean(rewards)), "steps": len(rewards), "outcome": info["outcome"]}
