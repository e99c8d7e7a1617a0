"""The FMU starts on the gait the core's gait finder finds (issue 10): for parameter sets far
from the calibrated walker (the passive compass gait, the uniform rod, the presets, Garcia's
simplest walker) the instance initialises with no guess, starts on the period-1 gait that
`biped cycle` reports, and walks it: every heel strike lands with omega_dv = 0."""

import json
import subprocess

import pytest

from conftest import ROOT, _cargo, _target_dir
from versions import Fmi2, typed

COMPASS = {"passive": True, "foot_radius": 0.0, "leg_length": 1.0, "leg_com": 0.5, "leg_mass": 5.0,
           "hip_mass": 10.0, "leg_inertia": 0.0, "slope": 0.0525}
ROD = {"leg_com": 0.2, "hip_mass": 0.0, "kp": 2.0, "kd": 0.5, "phi_d": 0.8}
UNIFORM_ROD = {"leg_com": 0.2, "hip_mass": 0.0}
PRESET_B = {"leg_com": 0.10, "hip_mass": 3.0, "kp": 3.0, "kd": 0.2}
PRESET_C = {"leg_com": 0.05, "hip_mass": 0.0, "kp": 2.0, "kd": 0.25}


def simplest(slope):
    # Garcia et al. 1998 in the general model: point feet, massless legs, L = g = 1.
    return {"passive": True, "leg_length": 1.0, "foot_radius": 0.0, "leg_mass": 1e-10, "leg_inertia": 0.0,
            "leg_com": 1.0, "hip_mass": 1.0, "slope": slope, "gravity": 1.0, "step_time_limit": 10.0}


CASES = {
    "compass": (COMPASS, 5.0),
    "rod-kp2-kd0.5-phid0.8": (ROD, 3.0),
    "uniform-rod": (UNIFORM_ROD, 3.0),
    "preset-b": (PRESET_B, 3.0),
    "preset-c": (PRESET_C, 3.0),
    "simplest-0.004": (simplest(0.004), 25.0),
    "simplest-0.009": (simplest(0.009), 25.0),
    "simplest-0.015": (simplest(0.015), 25.0),
}

FLAGS = {"passive": "--passive", "step_time_limit": "--step-time-limit"}


@pytest.fixture(scope="session")
def cycle():
    """cycle(params) -> `biped cycle --json` for the same parameters (the gait finder, no guess)."""
    _cargo("build", "--release", "--quiet", "-p", "biped-cli")
    exe = _target_dir() / "release" / "biped"

    def solve(params):
        args = [str(exe), "--json", "cycle", "--no-figures"]
        for k, v in params.items():
            flag = FLAGS.get(k, "--" + k.replace("_", "-"))
            if isinstance(v, bool):
                args += [flag] if v else []
            else:
                args += [f"{flag}={v!r}"]
        out = subprocess.run(args, cwd=ROOT, check=True, capture_output=True).stdout
        return json.loads(out)

    return solve


@pytest.mark.parametrize("case", list(CASES))
def test_the_fmu_starts_on_the_gait_of_the_finder(case, slave, vr, md, cycle, paper_start_values):
    params, seconds = CASES[case]
    c = cycle(params)
    assert c["stable"], c
    s = slave(case)
    # `biped cycle` starts from the paper's walker, the FMU from the recommended one.
    reals, ints, bools = typed(md, {**paper_start_values, **params})
    Fmi2(md).init(s, reals=reals, ints=ints, bools=bools)
    q = s.getReal([vr["q1"], vr["q2"], vr["q1d"], vr["q2d"]])
    # Just after a heel strike at t = 0, on the fixed point of the Poincaré map.
    assert q[0] == pytest.approx(c["stance_angle"], abs=1e-9)
    assert q[1] == pytest.approx(c["swing_angle"], abs=1e-9)
    assert q[2] == pytest.approx(c["stance_rate"], abs=1e-9)
    assert q[3] == pytest.approx(c["swing_rate"], abs=1e-9)
    h = 0.01
    out, _ = Fmi2(md).run(s, 0.0, int(round(seconds / h)), h=h, names=["step_count", "fallen", "omega_dv"])
    assert out["fallen"].max() == 0, f"{case}: fell"
    steps = int(out["step_count"][-1])
    assert steps >= int(seconds / c["period"]) - 1, f"{case}: {steps} steps in {seconds} s"
    # Walking the gait itself: every landing has the nominal stance rate.
    assert abs(out["omega_dv"]).max() < 1e-6, f"{case}: omega_dv up to {abs(out['omega_dv']).max()}"
