#!/usr/bin/env python3
"""Tabular Sarsa(λ) in Python against the Gymnasium environment ``BipedStepDown-v0`` (the FMU).

The paper's agent (§III): state = the interval of ω_dv among the boundaries {−2.0, −1.9, …, 2.0}
(40 intervals, values outside go to the end intervals), actions φ_act = 0.1·a, a ∈ 0..20;
α = 0.5, γ = 0.9, λ = 0.5, replacing traces, Max-Boltzmann exploration (ε = 0.3, T = 10,
ε = 0 after episode 15), greedy ties broken at random. The agent acts only when ω_dv > 0.1
rad/s (else action 0, no update); the pending transition's reward is the one of the step right
after its action, the failure's −100 closes it, as in biped-core's learning controller.

Prints P (average reward per step, paper eq. 6) per episode on the 36 mm step-down:

    python3 examples/train_sarsa_gym.py [--episodes 30] [--seed 1] [--step-down 0.036]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import gymnasium as gym
import numpy as np

import biped_studies.gym_env  # noqa: F401  (registers BipedStepDown-v0)


class SarsaLambda:
    def __init__(self, n_states=40, n_actions=21, alpha=0.5, gamma=0.9, lam=0.5, epsilon=0.3, temperature=10.0,
                 state_min=-2.0, state_max=2.0, seed=1):
        self.q = np.zeros((n_states, n_actions))
        self.e = np.zeros_like(self.q)
        self.alpha, self.gamma, self.lam = alpha, gamma, lam
        self.epsilon, self.temperature = epsilon, temperature
        self.state_min, self.n_states = state_min, n_states
        self.step_width = (state_max - state_min) / n_states
        self.rng = np.random.default_rng(seed)
        self.pending: tuple[int, int] | None = None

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

    def begin_episode(self) -> None:
        self.e[:] = 0.0
        self.pending = None

    def _update(self, delta: float) -> None:
        s, a = self.pending
        self.e *= self.gamma * self.lam
        self.e[s, a] = 1.0  # replacing trace
        self.q += self.alpha * delta * self.e

    def act(self, s: int, reward_of_pending: float | None) -> int:
        """Chooses a' in s; with a pending (s, a) first does the Sarsa(λ) update with its reward."""
        a2 = self.select(s)
        if self.pending is not None:
            s1, a1 = self.pending
            self._update(reward_of_pending + self.gamma * self.q[s, a2] - self.q[s1, a1])
        self.pending = (s, a2)
        return a2

    def end(self, reward: float) -> None:
        """Terminal transition (no bootstrap)."""
        if self.pending is not None:
            s1, a1 = self.pending
            self._update(reward - self.q[s1, a1])
            self.pending = None


def run_episode(env, agent: SarsaLambda, seed: int | None, trigger: float = 0.1) -> dict:
    obs, info = env.reset(seed=seed)
    agent.begin_episode()
    rewards: list[float] = []
    pending_reward = None  # reward of the step right after the pending action
    actions = []
    while True:
        omega = float(obs[0])
        if omega > trigger:
            a = agent.act(agent.state_of(omega), pending_reward)
            pending_reward = None
        else:
            a = 0
        actions.append(a)
        obs, r, terminated, truncated, info = env.step(a)
        rewards.append(r)
        if agent.pending is not None and pending_reward is None:
            pending_reward = r
        if terminated or truncated:
            agent.end(r if info["fell"] else pending_reward)
            break
    return {"P": float(np.mean(rewards)), "steps": len(rewards), "fell": info["fell"],
            "converged": info["converged"], "actions": [a for a in actions if a]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=int, default=30)
    ap.add_argument("--explore-episodes", type=int, default=15, help="ε = 0 after this many episodes")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--step-down", type=float, default=0.036, help="m, or use --random-heights")
    ap.add_argument("--random-heights", action="store_true", help="draw each episode's height from 12..40 mm")
    ap.add_argument("--fmu", default=None)
    ap.add_argument("--json", action="store_true", help="print the per-episode results as JSON at the end")
    args = ap.parse_args(argv)

    env = gym.make("BipedStepDown-v0", fmu_path=args.fmu,
                   step_down="random" if args.random_heights else args.step_down)
    agent = SarsaLambda(seed=args.seed)
    results = []
    t0 = time.perf_counter()
    print(f"Sarsa(lambda) on BipedStepDown-v0, step-down {'random' if args.random_heights else args.step_down} m, "
          f"seed {args.seed}")
    for ep in range(1, args.episodes + 1):
        agent.epsilon = 0.3 if ep <= args.explore_episodes else 0.0
        res = run_episode(env, agent, seed=args.seed * 1000 + ep)
        results.append(res)
        outcome = "fell" if res["fell"] else ("converged" if res["converged"] else "step cap")
        print(f"episode {ep:3d}  eps {agent.epsilon:.1f}  P = {res['P']:+8.3f}  steps {res['steps']:3d}  "
              f"{outcome:<9}  actions {res['actions'][:6]}", flush=True)
    env.close()
    ps = [r["P"] for r in results]
    first_pos = next((i + 1 for i, p in enumerate(ps) if p > 0), None)
    greedy = ps[args.explore_episodes:]
    print(f"first positive P at episode {first_pos}; greedy episodes ({len(greedy)}): mean P "
          f"{np.mean(greedy) if greedy else float('nan'):+.3f}, all positive: {all(p > 0 for p in greedy)}; "
          f"{time.perf_counter() - t0:.1f} s")
    if args.json:
        print(json.dumps({"P": ps, "first_positive_episode": first_pos}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
