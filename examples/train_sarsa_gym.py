#!/usr/bin/env python3
"""Sarsa(λ) in Python on the vector environment of ``BipedStepDown-v0`` (n FMU instances in one
process), the paper's 36 mm task: the paper's tabular agent, or (``--agent linear``) biped-core's
linear tile-coding agent.

The paper's agent (§III): state = the interval of ω_dv among the boundaries {−2.0, −1.9, …, 2.0}
(40 intervals, values outside go to the end intervals), actions φ_act = 0.1·a, a ∈ 0..20;
α = 0.5, γ = 0.9, λ = 0.5, replacing traces, Max-Boltzmann exploration (ε = 0.3, T = 10),
greedy ties broken at random. The agent acts only when ω_dv > 0.1 rad/s (else action 0, no
update); the pending transition's reward is the one of the step right after its action, the
failure's −100 closes it, as in biped-core's learning controller.

``--agent linear``: Q(s, a) = Σ w[i, a] over the active tiles of ``--tilings`` (8) offset tilings
of ω_dv on [−2, 2], tiles of ``--width`` (0.6) rad/s, step size α/tilings (the core's
``agent_kind = "linear"`` over ω_dv alone, its default tiling); the rest as above.

Every sub-env runs its own episodes with its own eligibility traces; they share one Q-table
(parallel experience). Exploration stops after ``--explore-episodes`` finished episodes; then one
greedy episode is run. Prints P (average reward per step, paper eq. 6) per finished episode and
the wall time until the first P > 0:

    python3 examples/train_sarsa_gym.py [--agent table|linear] [--envs 8] [--episodes 40] [--seed 1] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import gymnasium as gym

import biped_studies  # noqa: F401  (registers BipedStepDown-v0)
from biped_studies.sarsa_agent import SharedLinearSarsaLambda, SharedSarsaLambda, greedy_episode, train


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--agent", choices=("table", "linear"), default="table",
                    help="the paper's Q-table or the linear tile-coding agent")
    ap.add_argument("--tilings", type=int, default=8, help="linear agent: offset tilings")
    ap.add_argument("--width", type=float, default=0.6, help="linear agent: tile width, rad/s")
    ap.add_argument("--envs", type=int, default=8, help="sub-envs of the vector env")
    ap.add_argument("--episodes", type=int, default=40, help="finished episodes to train")
    ap.add_argument("--explore-episodes", type=int, default=30, help="ε = 0 after this many finished episodes")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--step-down", type=float, default=0.036, help="m")
    ap.add_argument("--fmu", default=None)
    ap.add_argument("--json", action="store_true", help="print the results as JSON at the end")
    args = ap.parse_args(argv)

    t_start = time.perf_counter()
    envs = gym.make_vec("BipedStepDown-v0", args.envs, vectorization_mode="vector_entry_point", fmu_path=args.fmu,
                        step_down=args.step_down)
    t_made = time.perf_counter()
    if args.agent == "linear":
        agent = SharedLinearSarsaLambda(args.envs, tilings=args.tilings, width=args.width, seed=args.seed)
    else:
        agent = SharedSarsaLambda(args.envs, seed=args.seed)
    print(f"{args.agent} Sarsa(lambda) on {args.envs} x BipedStepDown-v0 (one process), step-down {args.step_down} m, "
          f"seed {args.seed}; {t_made - t_start:.2f} s to create the envs")
    results = train(envs, agent, args.episodes, args.explore_episodes, args.seed)
    envs.close()
    for i, res in enumerate(results, 1):
        print(f"episode {i:3d} (env {res['env']})  P = {res['P']:+8.3f}  steps {res['steps']:3d}  "
              f"{res['outcome']:<9}  at {res['seconds']:.3f} s", flush=True)
    env = gym.make("BipedStepDown-v0", fmu_path=args.fmu, step_down=args.step_down)
    greedy = greedy_episode(env, agent, seed=args.seed)
    env.close()
    ps = [r["P"] for r in results]
    first = next((i for i, p in enumerate(ps) if p > 0), None)
    wall = time.perf_counter() - t_start
    first_s = None if first is None else results[first]["seconds"] + (t_made - t_start)
    print(f"first positive P at episode {None if first is None else first + 1}"
          f"{'' if first_s is None else f', {first_s:.2f} s after start (env creation included)'}; "
          f"greedy episode: P = {greedy['P']:+.3f}, {greedy['outcome']} after {greedy['steps']} steps; "
          f"{wall:.2f} s in all")
    if args.json:
        print(json.dumps({"agent": args.agent, "P": ps, "first_positive_episode": None if first is None else first + 1,
                          "seconds_to_first_positive": first_s, "greedy_P": greedy["P"],
                          "greedy_outcome": greedy["outcome"], "seconds": wall}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
