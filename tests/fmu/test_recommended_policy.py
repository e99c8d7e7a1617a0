"""The recommended policy shipped in the FMU (resources/policy_recommended.json, trained on the
configuration in resources/recommended.json) walks the paper's test scenario through fmpy —
15 step-downs of 12 → 40 mm by 2 mm, set through the step_down_height input every 2 s — and
PD alone on the same walker does not."""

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


def recommended_start_values(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        c = json.loads(z.read("resources/recommended.json"))
    w, pd, lp = c["walker"], c["pd"], c["learning"]
    return {
        "leg_com": w["leg_com"], "hip_mass": w["hip_mass"], "kp": pd["kp"], "kd": pd["kd"], "phi_d": pd["phi_d"],
        "pulse_duration": lp["pulse_duration"], "duration_bins": lp["duration_bins"],
        "duration_min": lp["duration_min"], "duration_step": lp["duration_step"],
        "state_step": lp["state_step"],
    }


def test_the_recommended_policy_walks_the_scenario_and_pd_alone_does_not(fmu_path):
    start = recommended_start_values(fmu_path)
    assert start["state_step"] == 0.25 and start["hip_mass"] == 0.0  # preset C with coarse omega_dv bins
    runs = {}
    for mode, extra in [("learned", {"controller_mode": 1, "policy_file": "policy_recommended.json"}),
                        ("pd", {"controller_mode": 0})]:
        runs[mode] = simulate_fmu(fmu_path, stop_time=STOP, output_interval=0.005, input=scenario_input(),
                                  start_values={**start, **extra},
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
    start = {**recommended_start_values(fmu_path), "controller_mode": 1, "policy_file": "policy_recommended.json"}
    r = simulate_fmu(fmu_path, stop_time=20.0, output_interval=0.02, start_values=start,
                     output=["fallen", "heel_strike_count", "phi_act", "omega_dv"])
    assert not r["fallen"].any()
    assert r["heel_strike_count"][-1] > 40  # about 0.44 s per step
    assert np.abs(r["omega_dv"]).max() < 0.1  # on the cycle: the agent is never triggered
    assert r["phi_act"].max() == 0.0  # sampled every 0.02 s, shorter than a 0.1 s pulse
