//! Named parameter sets of the model notes (§4): the calibrated default and its alternatives.
//! Each sets the open mass distribution, the PD gains and the pulse duration; the rest of a
//! configuration is left as it is. `simplest-walker` is the passive benchmark of Garcia et al.
//! (1998) instead and sets the whole walker.

use crate::control::learning::{ChainedEpisode, ConvergedValue, RewardDeviation, Truncation, Untriggered};
use crate::control::sarsa::TieBreak;
use crate::physics::params::{PdParams, WalkerParams};
use crate::sim::simulation::SimConfig;

/// Garcia et al.'s simplest walker (1998) on slope `slope` (rad) in the general model: point
/// feet, massless legs (1e-10 kg at the foot, no inertia), hip mass 1 kg, L = 1 m, g = 1 m/s².
pub fn simplest_walker(slope: f64) -> WalkerParams {
    WalkerParams {
        leg_length: 1.0,
        foot_radius: 0.0,
        leg_mass: 1e-10,
        leg_inertia: 0.0,
        leg_com: 1.0,
        hip_mass: 1.0,
        slope,
        gravity: 1.0,
    }
}

crate::coded_enum! {
    /// A named parameter set.
    #[derive(Default)]
    pub enum Preset {
        /// The calibrated default: c 0.11 m, M_h 2.75 kg, kp 3, kd 0.3, pulse 0.1 s.
        #[default]
        Paper = 0 => "paper": "the calibrated default: c 0.11 m, M_h 2.75 kg, kp 3, kd 0.3, pulse 0.1 s",
        /// The "uniform rod" reading of the paper: c = L/2 = 0.2 m, no hip mass, default gains (its
        /// gait is reached by continuation from the calibrated walker; the fixed guesses miss it).
        UniformRod = 1 => "uniform-rod": "the uniform-rod reading: c = L/2 = 0.2 m, no hip mass",
        /// Alternative B: c 0.10 m, M_h 3.0 kg, kp 3, kd 0.2, pulse 0.05 s.
        B = 2 => "b": "alternative B: c 0.10 m, M_h 3.0 kg, kp 3, kd 0.2, pulse 0.05 s",
        /// Alternative C: c 0.05 m, no hip mass, kp 2, kd 0.25, pulse 0.1 s (needs friction 1.5–1.8).
        C = 3 => "c": "alternative C: c 0.05 m, no hip mass, kp 2, kd 0.25, pulse 0.1 s",
        /// Garcia et al.'s simplest walking model (1998): point feet, leg mass → 0 (1e-10 kg, at the
        /// foot), hip mass 1 kg, L = 1 m, g = 1 m/s², passive, slope 0.009 rad (its parameter),
        /// step time limit 10 s (a step lasts ≈ 3.9 s in these units).
        SimplestWalker = 4 => "simplest-walker": "Garcia et al.'s simplest walking model (1998), passive",
    }
}

impl Preset {
    /// (leg centre of mass m, hip mass kg, kp N·m/rad, kd N·m·s/rad, pulse duration s).
    fn values(self) -> (f64, f64, f64, f64, f64) {
        match self {
            Self::Paper => (0.11, 2.75, 3.0, 0.3, 0.1),
            Self::UniformRod => (0.2, 0.0, 3.0, 0.3, 0.1),
            Self::B => (0.10, 3.0, 3.0, 0.2, 0.05),
            Self::C => (0.05, 0.0, 2.0, 0.25, 0.1),
            Self::SimplestWalker => (1.0, 1.0, 0.0, 0.0, 0.1),
        }
    }

    /// Sets the preset's walker, PD and pulse-duration fields of `config` (for
    /// `simplest-walker`: the whole walker, a passive PD and the step time limit).
    pub fn apply(self, config: &mut SimConfig) {
        if self == Self::SimplestWalker {
            config.walker = simplest_walker(0.009);
            config.pd = PdParams::passive();
            config.options.step_time_limit = 10.0;
            return;
        }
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

/// Width of the ω_dv bins of [`Semantics::WalkOnChainedCoarse`], rad/s.
pub const COARSE_STATE_STEP: f64 = 0.25;
/// Learning rate α of [`Semantics::WalkOnChainedCoarse`].
pub const COARSE_ALPHA: f64 = 0.3;

crate::coded_enum! {
    /// Learning semantics of the study, from the faithful reading to the full set of corrections.
    pub enum Semantics {
        /// The paper's reading: terminal convergence, skipped untriggered steps, random ties.
        Faithful = 0 => "faithful": "terminal convergence, untriggered steps skipped, random ties",
        /// Convergence valued as walking on; the step cap bootstraps.
        WalkOn = 1 => "walk-on": "convergence worth walking on, step cap and chained drops bootstrapped",
        /// Walk-on plus untriggered steps chained into semi-Markov transitions.
        WalkOnChained = 2 => "walk-on-chained": "walk-on, untriggered steps chained (semi-Markov)",
        /// Walk-on chained, |ω_dv| in the reward, unvisited rows leave PD alone.
        Full = 3 => "full": "walk-on chained, |ω_dv| in the reward, unvisited rows leave PD alone",
        /// Walk-on with the step duration as a second state feature (3 bins: < 0.40, 0.40–0.47,
        /// > 0.47 s) — a named extension beyond the paper's state.
        WalkOnDuration = 4 => "walk-on-duration": "walk-on, the step duration as a second state feature (3 bins)",
        /// Full with the step-duration feature.
        FullDuration = 5 => "full-duration": "full, the step duration as a second state feature (3 bins)",
        /// Walk-on chained with a coarser state: ω_dv in bins of 0.25 rad/s (16 over ±2 rad/s; the
        /// paper's are 0.1 rad/s, 40 bins) and learning rate α = 0.3 (the paper's 0.5) — a named
        /// extension: each state is visited 2.5 times as often in the same trials, so the greedy
        /// policy settles.
        WalkOnChainedCoarse = 6 => "walk-on-chained-coarse":
            "walk-on chained, ω_dv in 0.25 rad/s bins (16, not 40), α = 0.3",
    }
}

impl Semantics {
    /// Sets the learning options of `config`.
    pub fn apply(self, config: &mut SimConfig) {
        let l = &mut config.learning;
        let walk_on = self != Self::Faithful;
        l.converged_value = if walk_on { ConvergedValue::WalkOn } else { ConvergedValue::Terminal };
        l.truncation = if walk_on { Truncation::Bootstrap } else { Truncation::Terminal };
        let full = matches!(self, Self::Full | Self::FullDuration);
        let chained = matches!(self, Self::WalkOnChained | Self::WalkOnChainedCoarse);
        l.untriggered = if full || chained { Untriggered::Chain } else { Untriggered::Skip };
        l.reward_deviation = if full { RewardDeviation::Absolute } else { RewardDeviation::Signed };
        l.sarsa.tie_break = if full { TieBreak::UnvisitedZero } else { TieBreak::Random };
        l.chained_episode = if walk_on { ChainedEpisode::Drop } else { ChainedEpisode::Trial };
        if matches!(self, Self::WalkOnDuration | Self::FullDuration) {
            (l.duration_bins, l.duration_min, l.duration_step) = (3, 0.40, 0.07);
        }
        if self == Self::WalkOnChainedCoarse {
            (l.state_step, l.sarsa.alpha) = (COARSE_STATE_STEP, COARSE_ALPHA);
        }
    }
}

/// The walker preset of the shipped (recommended) variant.
pub const SHIPPED_PRESET: Preset = Preset::C;
/// The learning semantics of the shipped (recommended) variant.
pub const SHIPPED_SEMANTICS: Semantics = Semantics::WalkOnChainedCoarse;

/// The configuration a host starts from when it ships the recommended variant (preset C with
/// [`Semantics::WalkOnChainedCoarse`], the learning of `study::shipped_variant`) (the FMU's start
/// values, `resources/recommended.json`): the shipped variant's walker, controller and learning
/// options, with the paper's trial set-up (one drop per trial, each trial from the cycle), because
/// such a host sets each trial's drop itself.
pub fn recommended_config() -> SimConfig {
    let mut config = SHIPPED_PRESET.on(&SimConfig::default());
    SHIPPED_SEMANTICS.apply(&mut config);
    config
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_preset_is_the_default_configuration() {
        assert_eq!(Preset::Paper.on(&SimConfig::default()), SimConfig::default());
        assert_ne!(Preset::B.on(&SimConfig::default()), SimConfig::default());
    }

    #[test]
    fn the_simplest_walker_is_passive_with_point_feet() {
        let c = Preset::SimplestWalker.on(&SimConfig::default());
        assert!(c.pd.passive && c.walker.foot_radius == 0.0 && c.walker.slope == 0.009);
        assert!(c.walker.leg_mass < 1e-6 * c.walker.hip_mass);
        c.validate().unwrap();
    }

    fn learning(semantics: Semantics) -> crate::control::learning::LearningParams {
        let mut c = SimConfig::default();
        semantics.apply(&mut c);
        c.learning
    }

    /// The duration semantics are their base semantics plus the step-duration feature and
    /// nothing else (a "full-duration" that silently lost the chaining once went unnoticed).
    #[test]
    fn a_duration_semantics_is_its_base_plus_the_duration_feature() {
        for (with, base) in [(Semantics::WalkOnDuration, Semantics::WalkOn), (Semantics::FullDuration, Semantics::Full)]
        {
            let (mut w, b) = (learning(with), learning(base));
            assert_eq!(w.duration_bins, 3, "{}", with.name());
            assert_eq!(b.duration_bins, 1, "{}", base.name());
            (w.duration_bins, w.duration_min, w.duration_step) = (b.duration_bins, b.duration_min, b.duration_step);
            assert_eq!(w, b, "{} differs from {} beyond the duration feature", with.name(), base.name());
        }
    }

    #[test]
    fn full_semantics_chain_untriggered_steps_and_reward_the_absolute_deviation() {
        for s in [Semantics::Full, Semantics::FullDuration] {
            let l = learning(s);
            assert_eq!(l.untriggered, Untriggered::Chain, "{}", s.name());
            assert_eq!(l.reward_deviation, RewardDeviation::Absolute, "{}", s.name());
            assert_eq!(l.sarsa.tie_break, TieBreak::UnvisitedZero, "{}", s.name());
        }
        let f = learning(Semantics::Faithful);
        assert_eq!((f.untriggered, f.converged_value), (Untriggered::Skip, ConvergedValue::Terminal));
    }
}
