//! Named parameter sets of the model notes (§4): the calibrated default and its alternatives.
//! Each sets the open mass distribution, the PD gains and the pulse duration; the rest of a
//! configuration is left as it is.

use crate::simulation::SimConfig;
use serde::{Deserialize, Serialize};

/// A named parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The calibrated default: c 0.11 m, M_h 2.75 kg, kp 3, kd 0.3, pulse 0.1 s.
    #[default]
    Paper,
    /// The "uniform rod" reading of the paper: c = L/2 = 0.2 m, no hip mass (default gains,
    /// with which this walker finds no gait; it walks with e.g. kp 6, kd 1).
    UniformRod,
    /// Alternative B: c 0.10 m, M_h 3.0 kg, kp 3, kd 0.2, pulse 0.05 s.
    B,
    /// Alternative C: c 0.05 m, no hip mass, kp 2, kd 0.25, pulse 0.1 s (needs friction 1.5–1.8).
    C,
}

impl Preset {
    /// Every preset.
    pub const ALL: [Preset; 4] = [Self::Paper, Self::UniformRod, Self::B, Self::C];

    /// The preset's name (`paper`, `uniform-rod`, `b`, `c`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::UniformRod => "uniform-rod",
            Self::B => "b",
            Self::C => "c",
        }
    }

    /// (leg centre of mass m, hip mass kg, kp N·m/rad, kd N·m·s/rad, pulse duration s).
    fn values(self) -> (f64, f64, f64, f64, f64) {
        match self {
            Self::Paper => (0.11, 2.75, 3.0, 0.3, 0.1),
            Self::UniformRod => (0.2, 0.0, 3.0, 0.3, 0.1),
            Self::B => (0.10, 3.0, 3.0, 0.2, 0.05),
            Self::C => (0.05, 0.0, 2.0, 0.25, 0.1),
        }
    }

    /// Sets the preset's walker, PD and pulse-duration fields of `config`.
    pub fn apply(self, config: &mut SimConfig) {
        let (leg_com, hip_mass, kp, kd, pulse) = self.values();
        config.walker.leg_com = leg_com;
        config.walker.hip_mass = hip_mass;
        config.pd.kp = kp;
        config.pd.kd = kd;
        config.learning.pulse_duration = pulse;
    }

    /// `base` with this preset applied.
    pub fn on(self, base: &SimConfig) -> SimConfig {
        let mut c = base.clone();
        self.apply(&mut c);
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_preset_is_the_default_configuration() {
        assert_eq!(Preset::Paper.on(&SimConfig::default()), SimConfig::default());
        assert_ne!(Preset::B.on(&SimConfig::default()), SimConfig::default());
    }
}
