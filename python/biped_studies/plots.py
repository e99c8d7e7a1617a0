"""Figures of the studies (matplotlib, Agg backend): PNG and/or SVG."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Iterable, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.ticker  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

CLASS_STYLE = {
    "stable": ("#2a9d8f", "o", "stable"),
    "not_converged": ("#e9c46a", "s", "no fall, |ω_dv| ≥ 0.1"),
    "too_few_steps": ("#f4a261", "v", "< 10 steps"),
    "fell": ("#e76f51", "x", "fell"),
    "no_gait": ("#bbbbbb", ".", "no stable cycle (FMU init)"),
    "error": ("#000000", "+", "run error"),
}


def _save(fig, out_dir: str | os.PathLike, stem: str, formats: Iterable[str]) -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        p = out / f"{stem}.{fmt}"
        fig.savefig(p, dpi=130, bbox_inches="tight")
        paths.append(p)
    plt.close(fig)
    return paths


def _ok(df: pd.DataFrame) -> pd.DataFrame:
    return df[df["status"] == "ok"] if "status" in df else df


def stability_map(df: pd.DataFrame, out_dir, formats: Sequence[str] = ("png", "svg"),
                  marker: tuple[float, float] | None = (3.0, 0.3)) -> list[Path]:
    """The paper's Fig. 4: one (kp, kd) panel per φ_d, points coloured by classification."""
    df = df.copy()
    df["cls"] = np.where(df["status"] == "ok", df.get("classification", "error"), "error")
    phis = sorted(df["phi_d"].dropna().unique()) if "phi_d" in df else [float("nan")]
    fig, axes = plt.subplots(1, len(phis), figsize=(4.2 * len(phis), 3.8), squeeze=False, sharey=True)
    for ax, phi in zip(axes[0], phis):
        sub = df[df["phi_d"] == phi] if "phi_d" in df else df
        for cls, (color, mk, label) in CLASS_STYLE.items():
            s = sub[sub["cls"] == cls]
            if len(s):
                ax.scatter(s["kp"], s["kd"], c=color, marker=mk, s=28, label=label, linewidths=1)
        n_st = int((sub["cls"] == "stable").sum())
        ax.set_title(f"φ_d = {phi:g} rad  ({n_st}/{len(sub)} stable)")
        ax.set_xlabel("kp [N·m/rad]")
        if marker:
            ax.plot(*marker, marker="*", color="k", ms=11, ls="none")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("kd [N·m·s/rad]")
    handles, labels = [], []
    for ax in axes[0]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), bbox_to_anchor=(0.5, -0.08), frameon=False)
    fig.suptitle("PD stability map through the FMU (20 s from the FMU's default start)")
    return _save(fig, out_dir, "stability_map", formats)


def tolerance_summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per (phi_d, kp, kd): the largest height survived with every smaller grid height survived."""
    ok = _ok(df)
    keys = [k for k in ("phi_d", "kp", "kd") if k in ok.columns]
    rows = []
    for key, g in ok.groupby(keys, dropna=False) if keys else [((), ok)]:
        g = g.sort_values("height")
        tol = 0.0
        for _, r in g.iterrows():
            if bool(r["survived"]):
                tol = float(r["height"])
            else:
                break
        rows.append({**dict(zip(keys, key if isinstance(key, tuple) else (key,))), "tolerance_m": tol,
                     "survived_heights_mm": [round(1e3 * h) for h in g.loc[g["survived"].astype(bool), "height"]],
                     "n_heights": len(g)})
    return pd.DataFrame(rows)


def tolerance(df: pd.DataFrame, out_dir, formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Heat map of the grid tolerance over (kp, kd), and outcome × height per gain pair."""
    ok = _ok(df).copy()
    if ok.empty:
        return []
    summ = tolerance_summary(ok)
    kps = sorted(ok["kp"].unique()) if "kp" in ok else [np.nan]
    kds = sorted(ok["kd"].unique()) if "kd" in ok else [np.nan]
    heights = sorted(ok["height"].unique())
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [1, 1.4]})
    grid = np.full((len(kds), len(kps)), np.nan)
    for _, r in summ.iterrows():
        i = kds.index(r["kd"]) if "kd" in r else 0
        j = kps.index(r["kp"]) if "kp" in r else 0
        grid[i, j] = 1e3 * r["tolerance_m"]
    im = a1.imshow(grid, origin="lower", aspect="auto", cmap="viridis", vmin=0, vmax=1e3 * max(heights))
    a1.set_xticks(range(len(kps)), [f"{k:g}" for k in kps])
    a1.set_yticks(range(len(kds)), [f"{k:g}" for k in kds])
    for i in range(len(kds)):
        for j in range(len(kps)):
            if not math.isnan(grid[i, j]):
                a1.text(j, i, f"{grid[i, j]:.0f}", ha="center", va="center", color="w", fontsize=8)
    a1.set_xlabel("kp [N·m/rad]")
    a1.set_ylabel("kd [N·m·s/rad]")
    a1.set_title("largest step-down survived [mm]\n(all smaller grid heights survived too)")
    fig.colorbar(im, ax=a1, shrink=0.8)
    pairs = ok.groupby(["kp", "kd"]) if {"kp", "kd"} <= set(ok.columns) else [((np.nan, np.nan), ok)]
    labels = []
    for y, ((kp, kd), g) in enumerate(pairs):
        labels.append(f"kp {kp:g}, kd {kd:g}")
        for _, r in g.iterrows():
            color = "#2a9d8f" if r["survived"] else ("#e76f51" if r["outcome"] == "fell" else "#e9c46a")
            a2.scatter(1e3 * r["height"], y, c=color, s=60, marker="s")
            a2.text(1e3 * r["height"], y + 0.25, str(int(r["steps"])), ha="center", fontsize=6)
    a2.set_yticks(range(len(labels)), labels, fontsize=7)
    a2.set_xlabel("step-down height [mm]")
    a2.set_title("outcome (green survived, red fell, yellow step cap); numbers: steps")
    a2.grid(alpha=0.3)
    return _save(fig, out_dir, "tolerance", formats)


def learning(df: pd.DataFrame, out_dir, formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """P (average reward per step) over trials: each seed thin, the mean over seeds thick (Fig. 8);
    one mean per agent kind when the study has several."""
    ok = _ok(df)
    if ok.empty:
        return []
    agents = ok["agent"] if "agent" in ok else pd.Series(["table"] * len(ok), index=ok.index)
    several = agents.nunique() > 1
    fig, ax = plt.subplots(figsize=(7, 4))
    n = 0
    for k, (agent, group) in enumerate(ok.groupby(agents, sort=True)):
        curves = [np.asarray(list(c), dtype=float) for c in group["trial_average_reward"]]
        n = max(n, max(len(c) for c in curves))
        mat = np.full((len(curves), max(len(c) for c in curves)), np.nan)
        for i, c in enumerate(curves):
            mat[i, : len(c)] = c
        trials = np.arange(1, mat.shape[1] + 1)
        colour = ("#264653", "#e76f51", "#2a9d8f", "#8d5a97")[k % 4]
        for c in mat:
            ax.plot(trials, c, color=colour if several else "0.7", lw=0.8, alpha=0.35 if several else 1.0)
        label = f"P = mean over {len(curves)} seeds" + (f" ({agent} agent)" if several else "")
        ax.plot(trials, np.nanmean(mat, axis=0), color=colour, lw=2.2, marker="o", ms=3, label=label)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("trial")
    ax.set_ylabel("average reward per step")
    drop = ok["trial_step_down"].iloc[0] if "trial_step_down" in ok else float("nan")
    eps = ok["epsilon_used"].iloc[0] if "epsilon_used" in ok else float("nan")
    ax.set_title(f"Sarsa(λ) learning in the FMU, step-down {1e3 * drop:.0f} mm, ε = {eps:g} throughout")
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    ax.legend()
    ax.grid(alpha=0.3)
    return _save(fig, out_dir, "learning", formats)


def learning_long(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (seed, trial) from the list columns of the learning study."""
    rows = []
    for _, r in _ok(df).iterrows():
        for i, p in enumerate(r["trial_average_reward"]):
            rows.append({"run_id": r["run_id"], "seed": r.get("seed"), "agent": r.get("agent", "table"),
                         "trial": i + 1, "average_reward": p,
                         "outcome": r["trial_outcome"][i], "steps": r["trial_steps"][i]})
    return pd.DataFrame(rows)


def terrain(df: pd.DataFrame, out_dir, formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    from .terrain import plot

    return plot(df, out_dir, formats)


PLOTS = {"stability-map": stability_map, "tolerance": tolerance, "learning": learning, "terrain": terrain}
