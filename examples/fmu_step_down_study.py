#!/usr/bin/env python3
"""Step-down study through the BipedWalker FMU with fmpy: PD control alone vs the learned policy.

The walker is the FMU's default, the recommended configuration whose policy the FMU ships (the
paper's walker: the start values of the FMU's resources/paper_start_values.json with
policy_file = policy_paper.json). For each height (default 12, 14, ..., 40 mm) the walker starts
on its limit cycle. At --drop-time
the input `step_down_height` is set, so the floor under the next landing foot is that much
lower. The FMU is then simulated to --stop in controller_mode 0 (PD only) and 1 (the shipped
learned policy, or --policy FILE). The table shows whether the walker fell, and when, and the
largest set-point pulse phi_act the policy used. A fall is an output of the FMU (`fallen`), not
an FMI error.

    cargo xtask fmu                                 # builds dist/BipedWalker.fmu
    python3 examples/fmu_step_down_study.py [--plot] [--heights 16 36 40] [--policy q.json]
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

ROOT = Path(__file__).resolve().parents[1]


def run(fmu, mode, height, args):
    # Every input has a column (fmpy warns about missing ones); only step_down_height changes.
    inputs = np.array([(0.0, 0.0, 0.0, 0.0), (args.drop_time, 0.0, 0.0, 0.0), (args.drop_time, height, 0.0, 0.0),
                       (args.stop, height, 0.0, 0.0)],
                      dtype=[("time", np.float64), ("step_down_height", np.float64), ("set_point_offset", np.float64),
                             ("step_action", np.float64)])
    start = {"controller_mode": mode}
    if args.policy and mode == 1:
        start["policy_file"] = str(Path(args.policy).resolve())
    return simulate_fmu(fmu, stop_time=args.stop, output_interval=args.step, input=inputs, start_values=start,
                        output=["hip_x", "hip_y", "fallen", "step_count", "omega_dv", "phi_act", "last_reward"])


def describe(res, drop_time):
    fallen = res["fallen"].astype(bool)
    after = res["time"] >= drop_time
    pulse = float(res["phi_act"][after].max()) if after.any() else 0.0
    if fallen.any():
        return False, f"fell at {res['time'][np.argmax(fallen)]:.2f} s", pulse
    return True, f"walks ({int(res['step_count'][-1])} steps)", pulse


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu", default=str(ROOT / "dist" / "BipedWalker.fmu"))
    p.add_argument("--heights", type=float, nargs="+", default=list(range(12, 41, 2)), help="mm")
    p.add_argument("--drop-time", type=float, default=2.0, help="time the input changes, s")
    p.add_argument("--stop", type=float, default=10.0, help="stop time, s")
    p.add_argument("--step", type=float, default=0.005, help="communication step, s")
    p.add_argument("--policy", help="Q-table JSON for mode 1 (default: the policy shipped in the FMU)")
    p.add_argument("--plot", action="store_true", help="plot hip height and omega_dv (needs matplotlib)")
    p.add_argument("--save", help="with --plot: save the figure to this file instead of showing it")
    args = p.parse_args()
    if not Path(args.fmu).exists():
        sys.exit(f"{args.fmu} not found: build it with `cargo xtask fmu`")

    rows, traces = [], {}
    print(f"{'height':>8} | {'PD only':<22} | {'learned policy':<22} | max phi_act")
    print("-" * 72)
    for mm in args.heights:
        h = mm * 1e-3
        pd = run(args.fmu, 0, h, args)
        rl = run(args.fmu, 1, h, args)
        traces[mm] = (pd, rl)
        ok_pd, text_pd, _ = describe(pd, args.drop_time)
        ok_rl, text_rl, pulse = describe(rl, args.drop_time)
        rows.append((mm, ok_pd, ok_rl))
        print(f"{mm:>6.0f}mm | {text_pd:<22} | {text_rl:<22} | {pulse:.1f} rad")
    print("-" * 72)
    print(f"walking at the end: PD only {sum(r[1] for r in rows)}/{len(rows)}, "
          f"learned policy {sum(r[2] for r in rows)}/{len(rows)}")

    if args.plot:
        import matplotlib
        if args.save:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
        cmap = plt.get_cmap("viridis")
        for i, (mm, (pd, rl)) in enumerate(traces.items()):
            c = cmap(i / max(1, len(traces) - 1))
            for col, res in enumerate((pd, rl)):
                axes[0, col].plot(res["time"], res["hip_y"], color=c, label=f"{mm:.0f} mm")
                axes[1, col].plot(res["time"], res["omega_dv"], color=c)
        for col, title in enumerate(("PD only (mode 0)", "learned policy (mode 1)")):
            axes[0, col].set_title(title)
            axes[0, col].set_ylabel("hip height, m")
            axes[1, col].set_ylabel("omega_dv, rad/s")
            axes[1, col].set_xlabel("time, s")
            for ax in axes[:, col]:
                ax.axvline(args.drop_time, color="grey", ls=":")
        axes[0, 1].legend(fontsize=7, ncol=2)
        fig.tight_layout()
        if args.save:
            fig.savefig(args.save, dpi=120)
            print(f"saved {args.save}")
        else:
            plt.show()


if __name__ == "__main__":
    main()
