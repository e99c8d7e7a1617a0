"""``biped-studies`` / ``python -m biped_studies``: run the FMU studies on dask.

    biped-studies stability-map [--phi-d 0.3,0.5,1.0] [--kp 0.5:20:14] [--kd 0.05:2:14]
    biped-studies tolerance     [--kp 2:4:5] [--kd 0.2,0.3,0.4] [--heights-mm 12,16,...,40]
    biped-studies learning      [--seeds 1:20] [--agents table,linear] [--trials 20] [--step-down 0.036]
    biped-studies bench         [--kind tolerance|stability-map] [--runs 48] [--workers-list 1,2]
    biped-studies bench --kind gym [--steps 20000]  (Gymnasium env steps/s: 1 env, vectors of 8 and 32)
    biped-studies bench --kind render [--steps 5000]  (frames/s of the Gym env's 480x320 frames, one core)
    biped-studies consolidate   --out DIR       (rebuild results.parquet + figures from runs/)
    biped-studies fmu-info                      (the FMU's variables)
    biped-studies baselines     [--episodes 50] [--train-episodes 150] [--walkers paper,recommended] --out DIR
                                (the Gym envs' baseline table: random, PD, shipped policy, Sarsa)

Common options: --fmu, --out, --study-file, --workers, --scheduler, --ship-fmu, --ship-package,
--batch, --set NAME=VALUE, --retry-errors, --rerun-stale, --run-log, --no-progress, --formats,
--no-plots, --dry-run (see python/README.md). Exit code 0 when every run
finished (errors of single runs included: they are results), 1 when runs were lost (worker
failures), 2 for usage errors.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import pandas as pd

from . import plots
from .fmu import default_fmu_path, find_fmu, load_model
from .protocols import PAPER_HEIGHTS
from .study import STUDIES, Store, Study, build_study, default_grid, linspace, load_study_file


class UsageError(Exception):
    pass


def parse_floats(text: str) -> list[float]:
    """``a,b,c`` or ``lo:hi:n`` (n values from lo to hi inclusive)."""
    text = text.strip()
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
            if n < 1:
                raise ValueError
            return linspace(lo, hi, n)
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected `a,b,c` or `lo:hi:n`, got {text!r}") from None


def parse_ints(text: str) -> list[int]:
    """``a,b,c`` or ``lo:hi`` (inclusive)."""
    text = text.strip()
    try:
        if ":" in text:
            lo, hi = (int(x) for x in text.split(":"))
            return list(range(lo, hi + 1))
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected `a,b,c` or `lo:hi`, got {text!r}") from None


def parse_names(text: str) -> list[str]:
    """``a,b,c``: names (checked by the FMU's model description when the run starts)."""
    names = [x.strip() for x in text.split(",") if x.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"expected `a,b,c`, got {text!r}")
    return names


def parse_value(text: str) -> Any:
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def parse_set(items: Sequence[str] | None) -> dict[str, Any]:
    out = {}
    for it in items or []:
        if "=" not in it:
            raise UsageError(f"--set expects NAME=VALUE, got {it!r}")
        k, v = it.split("=", 1)
        out[k.strip()] = parse_value(v)
    return out


def _same(values: list[Any]) -> list[Any]:
    return values


def _mm_to_m(values: list[float]) -> list[float]:
    return [round(h / 1e3, 9) for h in values]


@dataclass(frozen=True)
class GridFlag:
    """A flag that replaces a grid axis of its study; left out (or empty) it keeps the default axis."""

    dest: str  # the option is --dest with - for _
    axis: str
    parse: Callable[[str], list[Any]]
    help: str
    convert: Callable[[list[Any]], list[Any]] = _same

    @property
    def option(self) -> str:
        return "--" + self.dest.replace("_", "-")


# Per study, its grid flags in the order they are listed and the axes are added.
GRID_FLAGS: dict[str, tuple[GridFlag, ...]] = {
    "stability-map": (
        GridFlag("phi_d", "phi_d", parse_floats, "set-points, rad (default 0.3,0.5,1.0)"),
        GridFlag("kp", "kp", parse_floats, "kp values (default 0.5:20:14)"),
        GridFlag("kd", "kd", parse_floats, "kd values (default 0.05:2:14)"),
    ),
    "tolerance": (
        GridFlag("kp", "kp", parse_floats, "kp values (default 2,2.5,3,3.5,4)"),
        GridFlag("kd", "kd", parse_floats, "kd values (default 0.2,0.3,0.4)"),
        GridFlag("phi_d", "phi_d", parse_floats, "set-points, rad (default: the FMU's, 0.5)"),
        GridFlag("heights_mm", "height", parse_floats, "step-down heights, mm (default 12,16,...,40)", _mm_to_m),
    ),
    "learning": (
        GridFlag("seeds", "seed", parse_ints, "seeds (default 1:20)"),
        GridFlag("agents", "agent_kind", parse_names,
                 "agent kinds: table (the paper's Q-table), linear (tile coding) (default: the FMU's, table); "
                 "the linear agent's tilings, hash_size and width_* go in --set or a study file's grid"),
    ),
    "terrain": (
        GridFlag("h_mm", "h", parse_floats, "rough-floor step bounds h, mm (steps in ±h; default 2,4,6,8)", _mm_to_m),
        GridFlag("controllers", "controller", lambda t: [c.strip() for c in t.split(",") if c.strip()],
                 "controllers: pd, shipped (default both)"),
        GridFlag("floor_seeds", "floor_seed", parse_ints, "floor seeds (default 1:10)"),
    ),
}


def _grid_flags(p: argparse.ArgumentParser, study: str) -> None:
    for g in GRID_FLAGS[study]:
        p.add_argument(g.option, type=g.parse, default=None, help=g.help)


def _common(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("execution")
    g.add_argument("--fmu", type=Path, default=None, help=f"the FMU (default: $BIPED_FMU or {default_fmu_path()})")
    g.add_argument("--out", type=Path, default=None, help="result directory (default: out/studies/<study>)")
    g.add_argument("--study-file", type=Path, default=None, help="TOML/JSON study file with the grid (overrides grid flags)")
    g.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (default 2)")
    g.add_argument("--scheduler", default=None, metavar="ADDRESS", help="use an existing dask scheduler, e.g. tcp://host:8786")
    g.add_argument("--ship-fmu", choices=("auto", "path", "upload"), default="auto",
                   help="how workers get the FMU: its path (shared FS) or Client.upload_file (auto: upload iff --scheduler)")
    g.add_argument("--ship-package", action="store_true",
                   help="upload biped_studies itself to the workers (they need only the requirements)")
    g.add_argument("--batch", type=int, default=None, help="runs per dask task (default: auto, 1-16)")
    g.add_argument("--set", action="append", metavar="NAME=VALUE", help="fixed FMU parameter (or protocol key) of every run")
    g.add_argument("--retry-errors", action="store_true", help="rerun runs stored with status error")
    g.add_argument("--rerun-stale", action="store_true", help="rerun runs stored with results of another FMU build")
    g.add_argument("--run-log", type=Path, default=None, help="append one line per executed FMU run to this file")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    g.add_argument("--formats", default="png,svg", help="figure formats (default png,svg)")
    g.add_argument("--no-plots", action="store_true", help="do not draw figures")
    g.add_argument("--dry-run", action="store_true", help="list how many runs there are and how many are done, then stop")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="biped-studies", description="Run the FMU studies on dask.distributed.",
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__.split("\n\n", 1)[1])
    sub = ap.add_subparsers(dest="command", required=True)

    s = sub.add_parser("stability-map", help="Fig. 4: stable (kp, kd) per phi_d through the FMU")
    _grid_flags(s, "stability-map")
    s.add_argument("--sim-time", type=float, default=None, help="simulated seconds per run (default 20)")
    s.add_argument("--kick", type=float, default=None, help="set-point pulse at t=0, rad (default 0: none)")
    _common(s)

    t = sub.add_parser("tolerance", help="PD step-down outcome over gains x the paper's heights")
    _grid_flags(t, "tolerance")
    t.add_argument("--max-steps", type=int, default=None, help="step cap (default 200)")
    t.add_argument("--drop-via", choices=("input", "parameter"), default=None,
                   help="step_down_height input at step_count 2 (default) or the FMU's trial_step_down")
    _common(t)

    le = sub.add_parser("learning", help="Sarsa(lambda) learning experiments in the FMU (P curve per seed)")
    _grid_flags(le, "learning")
    le.add_argument("--trials", type=int, default=None, help="trials per experiment (default 20)")
    le.add_argument("--step-down", type=float, default=None, help="trial_step_down, m (default 0.036)")
    _common(le)

    te = sub.add_parser("terrain", help="rough floors (issue 24): fall rate and mean steps to fall over h x "
                                        "controller (pd, shipped policy) x floor seeds")
    _grid_flags(te, "terrain")
    te.add_argument("--max-steps", type=int, default=None, help="steps of a walk that has not fallen (default 250)")
    _common(te)

    b = sub.add_parser("bench", help="throughput (runs/s) in-process and with 1, 2, ... LocalCluster workers; "
                                     "--kind gym: Gymnasium env steps/s for 1 env and vectors of 8 and 32; "
                                     "--kind render: frames/s of the Gym env's frames")
    b.add_argument("--kind", choices=("tolerance", "stability-map", "gym", "render"), default="tolerance",
                   help="short PD step-down trials (10-40 ms), 20 s stability runs, the Gymnasium environment, "
                        "or its frames (default tolerance)")
    b.add_argument("--steps", type=int, default=None,
                   help="--kind gym: env steps per measurement (default 20000); --kind render: frames (default 5000)")
    b.add_argument("--runs", type=int, default=48, help="runs per measurement (default 48)")
    b.add_argument("--workers-list", type=parse_ints, default=[1, 2], help="worker counts (default 1,2)")
    b.add_argument("--batch", type=int, default=None, help="runs per dask task (default: auto)")
    b.add_argument("--fmu", type=Path, default=None)
    b.add_argument("--json", action="store_true", help="print the figures as JSON")

    c = sub.add_parser("consolidate", help="rebuild results.parquet and the figures from a result directory")
    c.add_argument("--out", type=Path, required=True)
    c.add_argument("--formats", default="png,svg")
    c.add_argument("--no-plots", action="store_true")

    f = sub.add_parser("fmu-info", help="list the FMU's variables")
    f.add_argument("--fmu", type=Path, default=None)

    bl = sub.add_parser("baselines", help="the Gymnasium envs' baselines: mean return +- 95 %% CI and fall rate of "
                                          "random actions, PD alone, the shipped policy and Sarsa(lambda) trained "
                                          "through the env, for every registered id")
    bl.add_argument("--fmu", type=Path, default=None)
    bl.add_argument("--out", type=Path, required=True, help="writes baselines.json, baselines.md, baselines.png")
    bl.add_argument("--episodes", type=int, default=50, help="evaluation episodes per row (>= 2, default 50)")
    bl.add_argument("--first-seed", type=int, default=1000, help="episode i is reset(seed=first_seed + i)")
    bl.add_argument("--train-episodes", type=int, default=150, help="Sarsa's training episodes (default 150)")
    bl.add_argument("--walkers", default="paper,recommended",
                    help="comma-separated walkers: paper (the paper's, read faithfully), recommended (the study's "
                         "recommended variant, the FMU's default); default both")
    bl.add_argument("--ids", default=None, help="comma-separated env ids (default: every registered id)")
    bl.add_argument("--agents", default=None, help="comma-separated agents (default random,pd,shipped,sarsa)")
    return ap


def study_from_args(args: argparse.Namespace) -> Study:
    name = args.command
    fixed = parse_set(args.set)
    if args.study_file:
        st = load_study_file(args.study_file, name)
        if fixed:
            runs = [{**r.params, **r.protocol, **fixed} for r in st.runs]
            st = build_study(name, runs=runs)
        return st
    grid, base = default_grid(name)
    for g in GRID_FLAGS.get(name, ()):
        values = getattr(args, g.dest)
        if values:
            grid[g.axis] = g.convert(values)
    if name == "stability-map":
        if args.sim_time is not None:
            base["sim_time"] = args.sim_time
        if args.kick:
            base["kick"] = args.kick
    elif name == "tolerance":
        if args.max_steps is not None:
            base["max_steps"] = args.max_steps
        if args.drop_via:
            base["drop_via"] = args.drop_via
    elif name == "terrain":
        if args.max_steps is not None:
            base["max_steps"] = args.max_steps
    elif name == "learning":
        if args.trials is not None:
            base["n_trials"] = args.trials
        if args.step_down is not None:
            base["trial_step_down"] = args.step_down
    base.update(fixed)
    for k in list(grid):
        if k in fixed:
            del grid[k]
    return build_study(name, grid, base)


def run_label(spec: Any) -> str:
    """``kp=nan, kd=0.3, height=0.012`` from a row's canonical spec JSON."""
    try:
        d = json.loads(spec)
        return ", ".join(f"{k}={v}" for k, v in {**d["params"], **d["protocol"]}.items())
    except (TypeError, ValueError, KeyError):
        return "?"


def summarize(name: str, df: pd.DataFrame) -> str:
    ok = df[df["status"] == "ok"] if "status" in df else df
    lines = []
    if name == "stability-map" and len(ok):
        for phi, g in ok.groupby("phi_d"):
            st = g[g["stable"].astype(bool)]
            rng = ""
            if len(st):
                rng = (f" kp {st['kp'].min():g}–{st['kp'].max():g}, kd {st['kd'].min():g}–{st['kd'].max():g}")
            counts = g["classification"].value_counts().to_dict()
            lines.append(f"  phi_d {phi:g}: {len(st)}/{len(g)} stable{rng}  {counts}")
    elif name == "tolerance" and len(ok):
        summ = plots.tolerance_summary(ok)
        for _, r in summ.iterrows():
            key = ", ".join(f"{k} {r[k]:g}" for k in ("phi_d", "kp", "kd") if k in r and not pd.isna(r[k]))
            lines.append(f"  {key}: tolerance {1e3 * r['tolerance_m']:.0f} mm; survived {r['survived_heights_mm']} mm")
    elif name == "learning" and len(ok):
        import numpy as np

        agents = ok["agent"] if "agent" in ok else pd.Series(["table"] * len(ok), index=ok.index)
        for agent, g in ok.groupby(agents, sort=True):
            mat = np.array([list(c) for c in g["trial_average_reward"]], dtype=float)
            mean = np.nanmean(mat, axis=0)
            who = f" ({agent} agent)" if agents.nunique() > 1 else ""
            lines.append("  P per trial (mean over %d seeds)%s: %s" % (len(mat), who, " ".join(f"{x:.1f}" for x in mean)))
            fell = [int(sum(o[i] == "fell" for o in g["trial_outcome"])) for i in range(mat.shape[1])]
            lines.append(f"  fell per trial{who}: {fell}")
        notes = {n for n in ok.get("note", []) if n}
        for n in notes:
            lines.append(f"  note: {n}")
    elif name == "terrain" and len(ok):
        from .terrain import lines as terrain_lines

        lines.extend(terrain_lines(ok))
    err = df[df["status"] != "ok"] if "status" in df else df.iloc[0:0]
    for _, r in err.head(20).iterrows():
        lines.append(f"  ERROR run {r['run_id']} ({run_label(r.get('spec'))}): {str(r['error']).splitlines()[0][:240]}")
    if len(err) > 20:
        lines.append(f"  ... {len(err) - 20} more errors")
    return "\n".join(lines)


def draw(name: str, df: pd.DataFrame, out: Path, formats: str) -> list[Path]:
    fmts = [f.strip() for f in formats.split(",") if f.strip()]
    paths = plots.PLOTS[name](df, out, fmts)
    if name == "learning" and len(df):
        long = plots.learning_long(df)
        long.to_parquet(out / "learning_trials.parquet", index=False)
    return paths


def cmd_study(args: argparse.Namespace) -> int:
    from .execute import run_study

    fmu = find_fmu(args.fmu)
    out = args.out or Path("out") / "studies" / args.command
    st = study_from_args(args)
    store = Store(out)
    done = store.finished(retry_errors=args.retry_errors)
    n_done = sum(1 for r in st.runs if r.run_id in done)
    print(f"{args.command}: {len(st)} runs ({n_done} already in {out}); FMU {fmu}", flush=True)
    if args.dry_run:
        return 0
    rep = run_study(st, out, fmu, n_workers=args.workers, scheduler=args.scheduler, ship=args.ship_fmu,
                    progress=not args.no_progress, retry_errors=args.retry_errors, run_log=args.run_log,
                    batch=args.batch, upload_package=args.ship_package, rerun_stale=args.rerun_stale)
    print(rep.summary())
    df = rep.frame
    cur = df[df["run_id"].isin(st.ids())] if df is not None and len(df) else df
    if cur is not None and len(cur):
        print(summarize(args.command, cur))
        if not args.no_plots:
            for p in draw(args.command, cur, out, args.formats):
                print(f"wrote {p}")
    print(f"wrote {store.parquet} ({0 if df is None else len(df)} rows)")
    for rid, e in rep.lost[:20]:
        print(f"LOST run {rid}: {e}", file=sys.stderr)
    if len(rep.lost) > 20:
        print(f"... {len(rep.lost) - 20} more lost runs", file=sys.stderr)
    return 1 if rep.lost else 0


def cmd_consolidate(args: argparse.Namespace) -> int:
    store = Store(args.out)
    df = store.consolidate()
    print(f"wrote {store.parquet} ({len(df)} rows)")
    if len(df) and not args.no_plots:
        for name in df["study"].dropna().unique():
            sub = df[df["study"] == name]
            print(summarize(name, sub))
            for p in draw(name, sub, Path(args.out), args.formats):
                print(f"wrote {p}")
    return 0


def bench_study(n: int, kind: str = "tolerance") -> Study:
    """``n`` distinct runs around the paper's gains: step-down trials cycling the paper's heights,
    or stable 20 s walks (kp 3-4, kd 0.3-0.4)."""
    runs = []
    for i in range(n):
        if kind == "tolerance":
            runs.append({"kp": 2.5 + 0.5 * ((i // len(PAPER_HEIGHTS)) % 3) + 0.01 * (i // (3 * len(PAPER_HEIGHTS))),
                         "kd": 0.3, "height": PAPER_HEIGHTS[i % len(PAPER_HEIGHTS)]})
        else:
            runs.append({"phi_d": 0.5, "kp": 3.0 + 0.1 * (i % 10), "kd": 0.3 + 0.01 * (i // 10)})
    return build_study(kind, runs=runs)


def cmd_bench_gym(args: argparse.Namespace) -> int:
    from .gym_env import benchmark

    if args.steps is None:
        args.steps = 20_000
    if args.steps < 100:
        raise UsageError(f"--steps must be >= 100, got {args.steps}")
    res = benchmark(find_fmu(args.fmu), steps=args.steps)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    import os

    print(f"bench: BipedStepDown-v0 (36 mm), uniformly random actions, {args.steps} env steps (walking steps) "
          f"per row; {os.cpu_count()} CPUs")
    for r in res:
        share = ("FMU share n/a (other processes)" if r["fmu_share"] is None else
                 f"{100 * r['fmu_share']:4.1f} % in the FMU, {100 * (1 - r['fmu_share']):4.1f} % in Python")
        cpu = "" if r["env_steps_per_cpu_s"] is None else f", {r['env_steps_per_cpu_s']:.0f} per CPU-s"
        print(f"  {r['what']:<34} {r['env_steps_per_s']:9.0f} env steps/s{cpu}  ({share}; "
              f"{r['steps_per_episode']:.1f} steps/episode)")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from .execute import bench

    if args.kind == "gym":
        return cmd_bench_gym(args)
    if args.kind == "render":
        from .render import benchmark

        if args.steps is not None and args.steps < 100:
            raise UsageError(f"--steps must be >= 100, got {args.steps}")
        b = benchmark(args.steps or 5_000)
        if args.json:
            print(json.dumps(b, indent=2))
        else:
            print(f"render: {b['frames']} frames of {b['width']}x{b['height']} in {b['seconds']:.3f} s: "
                  f"{b['fps']:,.0f} frames/s ({b['fps_cpu']:,.0f} per CPU second, one core)")
        return 0
    fmu = find_fmu(args.fmu)
    st = bench_study(args.runs, args.kind)
    res = bench(st, fmu, args.workers_list, args.batch)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    what = ("PD step-down trials, kp 2.5-3.5, kd 0.3, heights 12-40 mm" if args.kind == "tolerance"
            else "20 s PD walks, phi_d 0.5, kp 3-4, kd 0.3-0.4")
    import os

    print(f"bench: {len(st)} {args.kind} runs ({what}); {os.cpu_count()} CPUs")
    base = res[0]["runs_per_s"]
    for r in res:
        print(f"  {r['mode']:<18} workers {r['workers']} ({r['batch']:>2} runs/task): {r['runs_per_s']:7.2f} runs/s "
              f"({r['seconds']:.2f} s; cluster start {r['startup_s']:.1f} s; x{r['runs_per_s'] / base:.2f} vs in-process)")
    return 0


def cmd_baselines(args: argparse.Namespace) -> int:
    from . import baselines

    ids = args.ids.split(",") if args.ids else baselines.env_ids()
    unknown = sorted(set(ids) - set(baselines.env_ids()))
    if unknown:
        raise UsageError(f"unknown env ids {unknown}; registered: {baselines.env_ids()}")
    agents = args.agents.split(",") if args.agents else list(baselines.AGENTS)
    if set(agents) - set(baselines.AGENTS):
        raise UsageError(f"unknown agents {sorted(set(agents) - set(baselines.AGENTS))}; known: {baselines.AGENTS}")
    walkers = args.walkers.split(",")
    if set(walkers) - {"paper", "recommended"} or not walkers:
        raise UsageError(f"--walkers must name paper and/or recommended, got {args.walkers!r}")
    if args.episodes < 2 or args.train_episodes < 8:
        raise UsageError("--episodes must be >= 2 and --train-episodes >= 8")
    fmu = find_fmu(args.fmu)
    rows = baselines.run(ids, agents, walkers, episodes=args.episodes, first_seed=args.first_seed,
                         train_episodes=args.train_episodes, fmu=fmu)
    print(baselines.markdown(rows), end="")
    for p in baselines.write(rows, args.out):
        print(f"wrote {p}")
    return 0


def cmd_fmu_info(args: argparse.Namespace) -> int:
    m = load_model(find_fmu(args.fmu))
    print(f"{m.path}\n  guid {m.guid}, modelIdentifier {m.model_identifier}, sha256 {m.sha256[:16]}, "
          f"canGetAndSetFMUstate {m.can_get_set_state}")
    for v in m.variables.values():
        rng = "" if v.min is None and v.max is None else f" [{v.min}, {v.max}]"
        print(f"  {v.vr:4d} {v.causality:<9} {v.type:<7} {v.name:<24} start={v.start}{rng} {v.unit or ''}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        if args.command in STUDIES:
            return cmd_study(args)
        if args.command == "bench":
            return cmd_bench(args)
        if args.command == "consolidate":
            return cmd_consolidate(args)
        if args.command == "fmu-info":
            return cmd_fmu_info(args)
        if args.command == "baselines":
            return cmd_baselines(args)
    except (UsageError, ValueError, FileNotFoundError) as e:
        print(f"biped-studies: error: {e}", file=sys.stderr)
        return 2
    ap.error(f"unknown command {args.command}")
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
