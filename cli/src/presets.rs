//! Named parameter sets of the model notes (§4): the calibrated default and its alternatives.

use biped_core::SimConfig;
use clap::ValueEnum;
use serde::Serialize;

/// A named set of walker, PD and pulse-duration values (`--preset`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The calibrated default: c 0.11 m, M_h 2.75 kg, kp 3, kd 0.3, pulse 0.1 s (PD-only tolerance 13.6 mm).
    #[default]
    Paper,
    /// The "uniform rod" reading of the paper: c = L/2 = 0.2 m, no hip mass (default gains).
    UniformRod,
    /// Alternative B: c 0.10 m, M_h 3.0 kg, kp 3, kd 0.2, pulse 0.05 s (PD-only 15.2 mm).
    B,
    /// Alternative C: c 0.05 m, no hip mass, kp 2, kd 0.25, pulse 0.1 s (needs friction 1.5–1.8).
    C,
}

/// The values a preset sets: (leg_com m, hip_mass kg, kp, kd, pulse duration s).
struct Values {
    leg_com: f64,
    hip_mass: f64,
    kp: f64,
    kd: f64,
    pulse_duration: f64,
}

impl Preset {
    /// The flag value of the preset (`paper`, `uniform-rod`, `b`, `c`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::UniformRod => "uniform-rod",
            Self::B => "b",
            Self::C => "c",
        }
    }

    fn values(self) -> Values {
        match self {
            Self::Paper => Values { leg_com: 0.11, hip_mass: 2.75, kp: 3.0, kd: 0.3, pulse_duration: 0.1 },
            Self::UniformRod => Values { leg_com: 0.2, hip_mass: 0.0, kp: 3.0, kd: 0.3, pulse_duration: 0.1 },
            Self::B => Values { leg_com: 0.10, hip_mass: 3.0, kp: 3.0, kd: 0.2, pulse_duration: 0.05 },
            Self::C => Values { leg_com: 0.05, hip_mass: 0.0, kp: 2.0, kd: 0.25, pulse_duration: 0.1 },
        }
    }

    /// Sets the preset's walker, PD and pulse-duration fields of `config` (the rest is untouched).
    pub fn apply(self, config: &mut SimConfig) {
        let v = self.values();
        config.walker.leg_com = v.leg_com;
        config.walker.hip_mass = v.hip_mass;
        config.pd.kp = v.kp;
        config.pd.kd = v.kd;
        config.learning.pulse_duration = v.pulse_duration;
    }

    /// The configuration of this preset on top of the defaults.
    pub fn config(self) -> SimConfig {
        let mut c = SimConfig::default();
        self.apply(&mut c);
        c
    }
}
