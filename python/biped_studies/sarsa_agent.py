"""Sarsa(λ) over the Gymnasium env in Python: the paper's tabular agent (§III) and biped-core's
linear tile-coding agent, each with one set of values shared by the sub-envs of a vector env, a
trace matrix per sub-env, and a greedy run. Used by ``examples/train_sarsa_gym.py`` and by
``biped-studies baselines``.

The agent: state = the interval of ω_dv among the boundaries {−2.0, −1.9, …, 2.0} (40 intervals,
values outside go to the end intervals), actions φ_act = 0.1·a, a ∈ 0..20; α = 0.5, γ = 0.9,
λ = 0.5, replacing traces, Max-Boltzmann exploration (ε = 0.3, T = 10), greedy ties broken at
random. It acts only when ω_dv > 0.1 rad/s (else action 0, no update); the pending transition's
reward is the one of the step right after its action, the failure's −100 closes it, as in
biped-core's learning controller.

The linear agent (:class:`SharedLinearSarsaLambda`, the core's ``agent_kind = "linear"``):
``Q(s, a) = Σ_{i ∈ F(s)} w[i, a]`` over the indices ``F(s)`` of ``tilings`` offset tilings of ω_dv
(tile ``width`` rad/s, tiling j shifted by j·width/tilings), step size α/tilings, replacing traces
on the active (index, action) pairs; everything else as the table's.
"""

from __future__ import annotations

import time

import numpy as np


class _SharedSarsaLambda:
    """Sarsa(λ) over rows of action values (``self.weights``), one trace matrix per sub-env; a
    state is whatever indexes the rows it sums (one row for the table, one per tiling for the
    linear agent), the step size ``alpha / rows per state``."""

    def __init__(self, n_envs, n_rows, n_actions, rows_per_state, alpha, gamma, lam, epsilon, temperature, seed):
        self.weights = np.zeros((n_rows, n_actions))
        self.e = np.zeros((n_envs, n_rows, n_actions))
        self.alpha, self.gamma, self.lam = alpha, gamma, lam
        self.step_size = alpha / rows_per_state
        self.epsilon, self.temperature = epsilon, temperature
        self.rng = np.random.default_rng(seed)
        self.pending: list[tuple[object, int] | None] = [None] * n_envs

    def values(self, s) -> np.ndarray:
        """Q(s, ·)."""
        raise NotImplementedError

    def select(self, s) -> int:
        row = self.values(s)
        if self.rng.random() < self.epsilon:  # Boltzmann selection
            w = np.exp((row - row.max()) / self.temperature)
            return int(self.rng.choice(len(row), p=w / w.sum()))
        best = np.flatnonzero(row == row.max())  # greedy, random tie-break
        return int(self.rng.choice(best))

    def greedy(self, s) -> int:
        """The greedy action in s (ties: the lowest action), no draw."""
        return int(np.argmax(self.values(s)))

    def begin_episode(self, k: int) -> None:
        self.e[k] = 0.0
        self.pending[k] = None

    def _update(self, k: int, delta: float) -> None:
        s, a = self.pending[k]
        e = self.e[k]
        e *= self.gamma * self.lam
        e[s, a] = 1.0  # replacing trace(s) of the pending pair
        self.weights += self.step_size * delta * e

    def act(self, k: int, s, reward_of_pending: float | None) -> int:
        """Chooses a' in s for sub-env k; closes its pending (s, a) with the Sarsa(λ) update."""
        a2 = self.select(s)
        if self.pending[k] is not None:
            s1, a1 = self.pending[k]
            self._update(k, reward_of_pending + self.gamma * self.values(s)[a2] - self.values(s1)[a1])
        self.pending[k] = (s, a2)
        return a2

    def end(self, k: int, reward: float) -> None:
        """Terminal transition of sub-env k (no bootstrap)."""
        if self.pending[k] is not None:
            s1, a1 = self.pending[k]
            self._update(k, reward - self.values(s1)[a1])
            self.pending[k] = None


class SharedSarsaLambda(_SharedSarsaLambda):
    """Tabular Sarsa(λ) with one Q-table (``q``, states × actions) and one trace matrix per sub-env."""

    def __init__(self, n_envs, n_states=40, n_actions=21, alpha=0.5, gamma=0.9, lam=0.5, epsilon=0.3,
                 temperature=10.0, state_min=-2.0, state_max=2.0, seed=1):
        super().__init__(n_envs, n_states, n_actions, 1, alpha, gamma, lam, epsilon, temperature, seed)
        self.state_min, self.n_states = state_min, n_states
        self.step_width = (state_max - state_min) / n_states

    @property
    def q(self) -> np.ndarray:
        return self.weights

    def state_of(self, omega_dv: float) -> int:
        i = int(np.floor((omega_dv - self.state_min) / self.step_width))
        return min(max(i, 0), self.n_states - 1)

    def values(self, s: int) -> np.ndarray:
        return self.weights[s]


class SharedLinearSarsaLambda(_SharedSarsaLambda):
    """Linear Sarsa(λ) over ``tilings`` offset tilings of ω_dv on [lo, hi] (tiles of ``width``
    rad/s; values outside go to the end tiles): the weights ``w`` (indices × actions) and one
    trace matrix per sub-env; a state is its array of active indices, one per tiling."""

    def __init__(self, n_envs, n_actions=21, tilings=8, width=0.6, lo=-2.0, hi=2.0, alpha=0.5, gamma=0.9, lam=0.5,
                 epsilon=0.3, temperature=10.0, seed=1):
        if tilings < 1 or not width > 0 or not hi > lo:
            raise ValueError(f"need tilings >= 1, width > 0 and hi > lo, got {tilings}, {width}, [{lo}, {hi}]")
        # One tile more per tiling than [lo, hi] needs: the offset tilings reach past hi.
        self.tiles = int(np.ceil((hi - lo) / width)) + 1
        super().__init__(n_envs, tilings * self.tiles, n_actions, tilings, alpha, gamma, lam, epsilon, temperature,
                         seed)
        self.tilings, self.width, self.lo, self.hi = tilings, width, lo, hi

    @property
    def w(self) -> np.ndarray:
        return self.weights

    def state_of(self, omega_dv: float) -> np.ndarray:
        x = min(max(omega_dv, self.lo), self.hi) - self.lo
        j = np.arange(self.tilings)
        tile = np.floor((x + j * self.width / self.tilings) / self.width).astype(np.int64)
        return j * self.tiles + np.minimum(tile, self.tiles - 1)

    def values(self, s: np.ndarray) -> np.ndarray:
        return self.weights[s].sum(axis=0)


def train(envs, agent: _SharedSarsaLambda, episodes: int, explore_episodes: int, seed: int, trigger: float = 0.1,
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


def greedy_episode(env, agent: _SharedSarsaLambda, seed: int, trigger: float = 0.1) -> dict:
    agent.epsilon = 0.0
    obs, _ = env.reset(seed=seed)
    rewards = []
    while True:
        omega = float(obs[0])
        a = agent.greedy(agent.state_of(omega)) if omega > trigger else 0
        obs, r, term, trunc, info = env.step(a)
        rewards.append(r)
        if term or trunc:
            return {"P": float(np.mean(rewards)), "steps": len(rewards), "outcome": info["outcome"]}
