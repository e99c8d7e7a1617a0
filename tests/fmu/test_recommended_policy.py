"""The FMU starts as the recommended configuration (resources/recommended.json) with its policy
(resources/policy.json). Through fmpy, with no start values at all, that policy walks the paper's
test scenario — 15 step-downs of 12 → 40 mm by 2 mm, set through the step_down_height input every
2 s — and PD alone on the same walker does not. The paper's walker (resources/paper.json) with its
policy (resources/policy_paper.json) is one set of start values away."""

import json
import zipfile

import numpy as np
from fmpy import simulate_fmu

HEIGHTS = [0.012 + 0.002 * i for i in range(15)]
STOP = 2.0 + 2.0 * 14 + 4.0


def scenario_input():
    rows = [(0.0, 0.0)]
    for i, h in enumerate(HEIGHTS):
        t = 2.0 * (i + 1)
        rows += [(t, rows[-1][1]), (t, h)]
    rows.append((STOP, HEIGHTS[-1]))
    return np.array(rows, dtype=[("time", np.float64), ("step_down_height", np.float64)])


def test_the_start_values_are_the_recommended_configuration(fmu_path, paper_start_values):
    from fmpy import read_model_description
    parse = {"Real": float, "Integer": int, "Enumeration": int, "Boolean": lambda x: x == "true"}
    starts = {v.name: parse[v.type](v.start) for v in read_model_description(fmu_path).modelVariables
              if v.causality == "parameter" and v.type in parse}
    with zipfile.ZipFile(fmu_path) as z:
        c = json.loads(z.read("resources/recommended.json"))
    w, pd, lp = c["walker"], c["pd"], c["learning"]
    recommended = {"leg_com": w["leg_com"], "hip_mass": w["hip_mass"], "kp": pd["kp"], "kd": pd["kd"],
                   "pulse_duration": lp["pulse_duration"], "state_step": lp["state_step"],
                   "alpha": lp["sarsa"]["alpha"]}
    assert all(starts[k] == x for k, x in recommended.items()), (starts, recommended)
    assert set(paper_start_values) <= set(starts)
    differ = sorted(k for k, x in paper_start_values.items() if starts[k] != x)
    # Preset C (no hip mass, c 0.05 m, kp 2, kd 0.25) with 0.25 rad/s bins and alpha 0.3, and the
    # recommended learning rules (convergence worth walking on, untriggered steps chained).
    assert differ == ["alpha", "chain_untriggered", "converged_walks_on", "episode_per_drop", "hip_mass", "kd",
                      "kp", "leg_com", "state_step", "truncation_bootstraps"], differ


def test_the_recommended_policy_walks_the_scenario_and_pd_alone_does_not(fmu_path):
    runs = {}
    for mode, start in [("learned", {"controller_mode": 1}), ("pd", {"controller_mode": 0})]:
        runs[mode] = simulate_fmu(fmu_path, stop_time=STOP, output_interval=0.005, input=scenario_input(),
                                  start_values=start,
                                  output=["fallen", "heel_strike_count", "stance_foot_y", "phi_act"])
    learned, pd = runs["learned"], runs["pd"]
    # Learned: never falls, lands on every one of the 15 lowered floors (the floor ends 390 mm
    # down), and acts only after the drops.
    assert not learned["fallen"].any()
    assert abs(learned["stance_foot_y"][-1] + sum(HEIGHTS)) < 1e-9, learned["stance_foot_y"][-1]
    assert learned["phi_act"][: int(2.0 / 0.005)].max() == 0.0
    # PD alone falls at the 16 mm drop or soon after.
    assert pd["fallen"].any()
    t_fall = pd["time"][np.argmax(pd["fallen"])]
    assert t_fall < 8.0, t_fall


def test_the_recommended_policy_never_pulses_on_a_flat_floor(fmu_path):
    r = simulate_fmu(fmu_path, stop_time=20.0, output_interval=0.02, start_values={"controller_mode": 1},
                     output=["fallen", "heel_strike_count", "phi_act", "omega_dv"])
    assert not r["fallen"].any()
    assert r["heel_strike_count"][-1] > 40  # about 0.44 s per step
    assert np.abs(r["omega_dv"]).max() < 0.1  # on the cycle: the agent is never triggered
    assert r["phi_act"].max() == 0.0  # sampled every 0.02 s, shorter than a 0.1 s pulse


def test_the_papers_walker_is_one_set_of_start_values_away(fmu_path, paper_start_values):
    """With paper_start_values.json and policy_paper.json, the FMU is the paper's walker: PD alone
    overcomes 12 mm and falls after 16 mm, and the paper's policy overcomes 16 mm."""
    out = {}
    for label, extra in [("pd12", {"controller_mode": 0, "step_down_1_height": 0.012}),
                         ("pd16", {"controller_mode": 0, "step_down_1_height": 0.016}),
                         ("learned16", {"controller_mode": 1, "policy_file": "policy_paper.json",
                                        "step_down_1_height": 0.016})]:
        out[label] = simulate_fmu(fmu_path, stop_time=8.0, output_interval=0.01,
                                  start_values={**paper_start_values, **extra}, output=["fallen", "phi_act"])
    assert not out["pd12"]["fallen"].any()
    assert out["pd16"]["fallen"].any()
    assert not out["learned16"]["fallen"].any() and out["learned16"]["phi_act"].max() > 0.0
