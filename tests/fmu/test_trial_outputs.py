"""The core's trial state machine seen through the FMU: heel-strike time and count, the trial's
end reason and reward as outputs, so hosts (the Python studies, the Gymnasium environment) read
them instead of re-deriving them. The figures below are the paper's walker's (a step of about
0.417 s), so every run starts from its start values."""

import numpy as np
from fmpy import simulate_fmu

H = 1e-3


def drop_input(at, height, stop):
    return np.array([(0.0, 0.0), (at, 0.0), (at, height), (stop, height)],
                    dtype=[("time", np.float64), ("step_down_height", np.float64)])


def test_heel_strike_outputs_count_every_strike_and_hold_its_exact_time(fmu_path, paper_start_values):
    res = simulate_fmu(fmu_path, stop_time=5.0, output_interval=H, start_values=paper_start_values,
                       output=["heel_strike_count", "last_heel_strike_time", "step_count", "time"])
    count = res["heel_strike_count"].astype(int)
    t_hs = res["last_heel_strike_time"]
    assert np.all(np.diff(count) >= 0) and np.all(np.diff(t_hs) >= 0)
    changed = np.flatnonzero(np.diff(count)) + 1
    # One strike per step of about 0.417 s: 11 or 12 in 5 s, never two in one 1 ms step.
    assert 11 <= count[-1] <= 12 and np.all(np.diff(count) <= 1)
    # The strike lies inside the communication step in which the count changed.
    for k in changed:
        assert res["time"][k - 1] < t_hs[k] <= res["time"][k] + 1e-12
    # Steps in a trial equal strikes while no trial restarts.
    assert np.array_equal(res["step_count"].astype(int), count)
    periods = np.diff(np.unique(t_hs))
    assert np.allclose(periods, periods[-1], atol=2e-3) and abs(periods[-1] - 0.417) < 0.002


def test_trial_end_reports_a_fall_with_pd_and_convergence_when_learning(fmu_path, paper_start_values):
    pd = simulate_fmu(fmu_path, stop_time=6.0, output_interval=0.01, input=drop_input(2.0, 0.036, 6.0),
                      start_values=paper_start_values,
                      output=["trial_end", "fallen", "last_reward"])
    assert pd["trial_end"][0] == 0 and pd["fallen"][-1]
    assert pd["trial_end"][-1] == 1 and pd["last_reward"][-1] == -100.0
    # Learning online (mode 2) with no drop: the walker is on the cycle, so the trial converges
    # after the set-up's steps and a new one starts.
    learn = simulate_fmu(fmu_path, stop_time=8.0, output_interval=0.01,
                         start_values={**paper_start_values, "controller_mode": 2},
                         output=["trial_end", "trial_count", "fallen"])
    assert not learn["fallen"].any()
    assert learn["trial_end"][-1] == 2 and learn["trial_count"][-1] >= 2


def test_end_trials_runs_the_cores_step_down_trials_in_pd_mode(fmu_path, paper_start_values):
    # PD alone survives 12 mm (back on the cycle) and falls at 36 mm: the trial machine says so.
    for height, end in [(0.012, 2), (0.036, 1)]:
        res = simulate_fmu(fmu_path, stop_time=12.0, output_interval=0.01,
                           start_values={**paper_start_values, "end_trials": True, "trial_step_down": height},
                           output=["trial_end", "trial_count", "trial_steps_done", "fallen"])
        ended = np.flatnonzero(res["trial_end"] != 0)
        assert ended.size, height
        k = ended[0]
        assert res["trial_end"][k] == end, (height, res["trial_end"][k])
        # 2 level steps, the landing, then 10 quiet steps; a fall one or two steps after the landing.
        steps = res["trial_steps_done"][k]
        assert (13 <= steps <= 20) if end == 2 else (3 <= steps <= 6), (height, steps)
    # Without end_trials, PD walks one endless trial.
    res = simulate_fmu(fmu_path, stop_time=12.0, output_interval=0.01, start_values={**paper_start_values, "trial_step_down": 0.012},
                       output=["trial_end", "trial_count"])
    assert (res["trial_end"] == 0).all() and (res["trial_count"] == 1).all()
