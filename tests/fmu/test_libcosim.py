"""A second, independent FMI host: libcosim (via libcosimpy) runs the BipedWalker FMU."""

import numpy as np
import pytest

NS = 1_000_000_000
H_NS = 1_000_000  # 1 ms


def _execution(fmu_path, name):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import log_output_level, CosimLogLevel
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    from libcosimpy._internal import get_last_error_message

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=H_NS)
    slave = CosimLocalSlave(fmu_path=str(fmu_path), instance_name=name)
    assert slave.ptr(), get_last_error_message()
    idx = ex.add_local_slave(local_slave=slave)
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(observer=obs)
    ts = CosimObserver.create_time_series(buffer_size=20000)
    assert ex.add_observer(observer=ts)
    variables = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    return ex, idx, obs, ts, variables, slave


def test_libcosim_walks_like_the_native_core(fmu_path, native):
    from libcosimpy.CosimEnums import CosimVariableType
    ex, idx, obs, ts, vr, _slave = _execution(fmu_path, "biped_native")
    for name in ("q1", "hip_x"):
        ts.start_time_series(idx, value_reference=vr[name], variable_type=CosimVariableType.REAL)
    assert ex.simulate_until(target_time=5 * NS)
    assert ex.status().current_time == 5 * NS
    q1, hip_x = obs.last_real_values(slave_index=idx, variable_references=[vr["q1"], vr["hip_x"]])
    steps, = obs.last_integer_values(slave_index=idx, variable_references=[vr["step_count"]])
    fallen, = obs.last_boolean_values(slave_index=idx, variable_references=[vr["fallen"]])
    nat = native("--stop", 5, "--h", 0.001)
    assert not fallen and steps == nat["step_count"][-1]
    # libcosim computes communication points from integer nanoseconds, so the step sizes differ
    # from fmpy's in the last bits: the trajectories agree to round-off, not bit for bit.
    assert q1 == pytest.approx(nat["q1"][-1], abs=1e-9)
    assert hip_x == pytest.approx(nat["hip_x"][-1], abs=1e-9)
    t_ns, _, samples = ts.time_series_real_samples(idx, value_reference=vr["q1"], from_step=1, sample_count=4000)
    assert len(samples) > 3000
    k = np.array(t_ns) // H_NS  # sample index on the 1 ms grid
    np.testing.assert_allclose(np.array(samples), nat["q1"][k], atol=1e-9, rtol=0)


def test_libcosim_36_mm_step_down_with_parameters_and_inputs(fmu_path):
    from libcosimpy.CosimManipulator import CosimManipulator
    ex, idx, obs, _ts, vr, _slave = _execution(fmu_path, "biped_pd")
    # libcosim ignores FMI 2.0 Enumeration variables ("Enumeration variable type not supported"):
    # controller_mode, tie_break, trial_end and the failure outputs are not among its variables,
    # so under libcosim the FMU runs with their start values (controller_mode 0, PD alone).
    assert {"controller_mode", "tie_break", "trial_end", "failure_kind", "failure_cause"}.isdisjoint(vr)
    man = CosimManipulator.create_override()
    assert ex.add_manipulator(manipulator=man)
    assert ex.integer_initial_value(idx, vr["seed"], 7)  # an Integer parameter still can be set
    assert ex.simulate_until(target_time=2 * NS)
    assert man.slave_real_values(idx, [vr["step_down_height"]], [0.036])  # the input, at t = 2 s
    assert ex.simulate_until(target_time=8 * NS)
    fallen, = obs.last_boolean_values(slave_index=idx, variable_references=[vr["fallen"]])
    steps, = obs.last_integer_values(slave_index=idx, variable_references=[vr["step_count"]])
    assert fallen and steps > 4, f"PD alone falls after the 36 mm step-down: {(fallen, steps)}"
