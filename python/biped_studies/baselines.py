"""Baselines of the Gymnasium envs (``biped-studies baselines``): for every registered id, the
mean return with its 95 % confidence interval and the fall rate of

* ``random`` — uniformly random actions (the action space's own sampler, seeded per episode);
* ``pd`` — the PD controller alone (φ_act = 0 at every step);
* ``shipped`` — the greedy policy the FMU ships for the env's walker (``resources/policy_paper.json``
  for the paper's walker, ``resources/policy.json`` for the recommended one), applied as the core
  applies it: act only when ω_dv exceeds the trigger, the state its interval of ω_dv (the
  configuration in ``resources/<walker>.json``), ties to the lowest action (PD alone on rows
  never visited);
* ``sarsa`` — tabular Sarsa(λ) trained through the env itself (:mod:`biped_studies.sarsa_agent`,
  the agent of ``examples/train_sarsa_gym.py``), then run greedily.

Every agent meets the same episodes: episode i of a row is ``reset(seed=first_seed + i)``. The
return is the sum of the rewards of an episode (5 − φ_act − ω_dv per step, −100 on a fall).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import gymnasium as gym
import numpy as np

from . import files
from .fmu import find_fmu, load_model
from .sarsa_agent import SharedSarsaLambda, train
from .terrain import POLICY_OF

AGENTS = ("random", "pd", "shipped", "sarsa")
#: Student's t quantiles, 97.5 %, by degrees of freedom (the 95 % interval of a mean); beyond 30, 1.96.
_T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228,
         12: 2.179, 15: 2.131, 20: 2.086, 25: 2.060, 30: 2.042}


def env_ids() -> list[str]:
    """The ids this package registers."""
    import biped_studies  # noqa: F401  (registers)

    return sorted(i for i, spec in gym.registry.items() if str(spec.entry_point).startswith("biped_studies"))


def t975(dof: int) -> float:
    """The 97.5 % quantile of Student's t with ``dof`` degrees of freedom (tabulated; the next
    smaller tabulated dof, so the interval is never too narrow)."""
    if dof < 1:
        return math.inf
    if dof > 30:
        return 1.96
    return _T975[max(k for k in _T975 if k <= dof)]


@dataclass
class Row:
    """One env id × agent."""

    env_id: str
    agent: str
    walker: str
    episodes: int
    mean_return: float
    ci95: float  # half-width of the 95 % interval of the mean return
    fall_rate: float
    mean_steps: float
    train_episodes: int
    seconds: float


def _phi_to_action(env: gym.Env, phi: float) -> Any:
    """The env action of the pulse ``phi`` rad (discrete: its index; continuous: its place in [−1, 1])."""
    u = env.unwrapped
    if u.continuous:
        return np.array([2.0 * phi / u.max_phi - 1.0], dtype=np.float32)
    return int(round(phi / u.action_step))


class GreedyTable:
    """A Q-table's greedy policy over ω_dv intervals, acting above ``trigger`` (rad/s)."""

    def __init__(self, values: np.ndarray, state_min: float, state_step: float, trigger: float, action_step: float):
        self.q, self.state_min, self.state_step = values, state_min, state_step
        self.trigger, self.action_step = trigger, action_step

    def state_of(self, omega_dv: float) -> int:
        i = math.floor((omega_dv - self.state_min) / self.state_step)
        return min(max(i, 0), self.q.shape[0] - 1)

    def phi(self, omega_dv: float) -> float:
        if not omega_dv > self.trigger:
            return 0.0
        return float(np.argmax(self.q[self.state_of(omega_dv)])) * self.action_step


def shipped_policy(fmu: str | Path | None, walker: str) -> GreedyTable:
    """The FMU's shipped greedy policy for ``walker`` ("paper" or "recommended")."""
    if walker not in POLICY_OF:
        raise ValueError(f"walker must be one of {sorted(POLICY_OF)}, got {walker!r}")
    model = load_model(find_fmu(fmu))
    res = Path(model.unzipdir) / "resources"
    table = json.loads(files.read_text(res / POLICY_OF[walker]))
    learning = json.loads(files.read_text(res / f"{walker}.json"))["learning"]
    if table.get("format") != "biped-rl/q-table" or learning.get("duration_bins", 1) != 1:
        raise ValueError(f"{POLICY_OF[walker]} is not a table over ω_dv alone")
    values = np.array([[0.0 if v is None else float(v) for v in row] for row in table["values"]])
    n = round((learning["state_max"] - learning["state_min"]) / learning["state_step"])
    if values.shape != (n, learning["n_actions"]):
        raise ValueError(f"{POLICY_OF[walker]} has shape {values.shape}, the configuration needs ({n}, "
                         f"{learning['n_actions']})")
    return GreedyTable(values, learning["state_min"], learning["state_step"], learning["trigger"],
                       learning["action_step"])


def _run(env: gym.Env, choose: Callable[[np.ndarray, int], Any], seeds: Sequence[int]) -> tuple[list, list, list]:
    returns, falls, steps = [], [], []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        total, k = 0.0, 0
        while True:
            obs, r, term, trunc, info = env.step(choose(obs, seed))
            total += float(r)
            k += 1
            if term or trunc:
                break
        returns.append(total)
        falls.append(bool(info["fell"]))
        steps.append(k)
    return returns, falls, steps


def _sarsa(env_id: str, fmu: str | Path | None, walker: str, episodes: int, seed: int) -> SharedSarsaLambda:
    """Sarsa(λ) trained through the env (8 sub-envs of its vector entry point, one Q-table)."""
    envs = gym.make_vec(env_id, 8, vectorization_mode="vector_entry_point", fmu_path=fmu, configuration=walker)
    one = envs.envs[0]
    try:
        agent = SharedSarsaLambda(8, seed=seed)
        train(envs, agent, episodes, explore_episodes=int(0.75 * episodes), seed=seed,
              action_of=lambda a: _phi_to_action(one, 0.1 * int(a)))
    finally:
        envs.close()
    return agent


def evaluate(env_id: str, agent: str, *, episodes: int = 50, first_seed: int = 1000, walker: str = "paper",
             train_episodes: int = 150, fmu: str | Path | None = None) -> Row:
    """One row: ``agent`` on ``episodes`` episodes of ``env_id`` (seeds first_seed, first_seed + 1, …)."""
    if agent not in AGENTS:
        raise ValueError(f"agent must be one of {AGENTS}, got {agent!r}")
    if not (isinstance(episodes, int) and episodes >= 2):
        raise ValueError(f"episodes must be an integer >= 2, got {episodes!r}")
    t0 = time.perf_counter()
    env = gym.make(env_id, fmu_path=fmu, configuration=walker)
    trained = 0
    try:
        if agent == "random":
            choose = lambda obs, seed: env.action_space.sample()  # noqa: E731
        elif agent == "pd":
            zero = _phi_to_action(env, 0.0)
            choose = lambda obs, seed: zero  # noqa: E731
        else:
            if agent == "shipped":
                policy = shipped_policy(fmu, walker)
            else:
                learner = _sarsa(env_id, fmu, walker, train_episodes, seed=first_seed)
                trained = train_episodes
                policy = GreedyTable(learner.q, learner.state_min, learner.step_width, 0.1, 0.1)
            choose = lambda obs, seed: _phi_to_action(env, policy.phi(float(obs[0])))  # noqa: E731
        returns, falls, steps = _run(env, choose, range(first_seed, first_seed + episodes))
    finally:
        env.close()
    r = np.asarray(returns)
    return Row(env_id, agent, walker, episodes, float(r.mean()), float(t975(episodes - 1) * r.std(ddof=1) / math.sqrt(episodes)),
               float(np.mean(falls)), float(np.mean(steps)), trained, time.perf_counter() - t0)


def run(ids: Sequence[str] | None = None, agents: Sequence[str] = AGENTS, walkers: Sequence[str] = ("paper",),
        **kwargs: Any) -> list[Row]:
    """Every id × walker × agent."""
    return [evaluate(i, a, walker=w, **kwargs) for i in (ids or env_ids()) for w in walkers for a in agents]


def markdown(rows: Sequence[Row]) -> str:
    """The table as Markdown."""
    out = ["| env id | agent | walker | episodes | mean return ± 95 % CI | fall rate | steps |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        agent = r.agent + (f" ({r.train_episodes} training episodes)" if r.train_episodes else "")
        out.append(f"| {r.env_id} | {agent} | {r.walker} | {r.episodes} | {r.mean_return:+.1f} ± {r.ci95:.1f} | "
                   f"{100 * r.fall_rate:.0f} % | {r.mean_steps:.1f} |")
    return "\n".join(out) + "\n"


def plot(rows: Sequence[Row], path: str | Path) -> None:
    """Mean return ± 95 % CI per agent, one group per env id."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ids = list(dict.fromkeys(r.env_id for r in rows))
    agents = list(dict.fromkeys(r.agent for r in rows))
    fig, ax = plt.subplots(figsize=(2.2 + 1.6 * len(ids), 3.6))
    width = 0.8 / max(1, len(agents))
    for j, a in enumerate(agents):
        xs, ys, es = [], [], []
        for i, env_id in enumerate(ids):
            for r in rows:
                if r.env_id == env_id and r.agent == a:
                    xs.append(i + (j - (len(agents) - 1) / 2) * width)
                    ys.append(r.mean_return)
                    es.append(r.ci95)
        ax.bar(xs, ys, width, yerr=es, capsize=3, label=a)
    ax.axhline(0, color="0.3", lw=0.8)
    ax.set_xticks(range(len(ids)), ids, fontsize=8)
    ax.set_ylabel("mean return (95 % CI)")
    ax.legend(fontsize=8, ncols=len(agents))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write(rows: Sequence[Row], out_dir: str | Path) -> list[Path]:
    """baselines.json, baselines.md and baselines.png in ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "baselines.json", out / "baselines.md", out / "baselines.png"]
    paths[0].write_text(json.dumps([asdict(r) for r in rows], indent=2) + "\n")
    paths[1].write_text(markdown(rows))
    plot(rows, paths[2])
    return paths
