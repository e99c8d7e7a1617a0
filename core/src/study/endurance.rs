//! Endurance runs: a long walk on a flat floor and a long learning run, reduced to the figures
//! that show nothing was lost (heel strikes counted against the limit cycle's period, the
//! energy at every heel strike, the Q-table's values). The `endurance` example of biped-fmu
//! runs them at full size and adds the process's memory; the tests run them shortened.

use crate::control::agent::Agent;
use crate::control::learning::LearningController;
use crate::sim::simulation::{nominal_cycle, SimConfig, SimEvent, Simulation, SimulationError};
use crate::study::analysis::PAPER_HEIGHTS;
use crate::study::experiments::LearningExperiment;

/// Figures of a walk on a flat floor.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkFigures {
    /// Simulated time, s.
    pub seconds: f64,
    /// Period of the nominal limit cycle, s.
    pub period: f64,
    /// Heel strikes counted.
    pub heel_strikes: u64,
    /// Heel strikes the limit cycle predicts in the walk: ⌊seconds / period⌋.
    pub expected_heel_strikes: u64,
    /// Time of the last heel strike minus `heel_strikes · period`, s (the phase drift).
    pub phase_drift: f64,
    /// Largest change of the mechanical energy from one heel strike to the next, J.
    pub max_energy_change_per_step: f64,
    /// Largest minus smallest energy at a heel strike over the whole walk, J.
    pub energy_span: f64,
    /// Mechanical energy just after the last heel strike, J.
    pub energy: f64,
    /// Falls (none expected).
    pub falls: u64,
}

impl WalkFigures {
    /// What the walk lost, in words (empty: nothing): a fall, a heel strike more or fewer than
    /// the limit cycle predicts, or energy that drifts beyond ten times the integrator's
    /// relative tolerance `rtol` of the energy (on the limit cycle the energy after a heel
    /// strike is a fixed point; what is left is the integrator's error).
    pub fn problems(&self, rtol: f64) -> Vec<String> {
        let mut out = Vec::new();
        if self.falls > 0 {
            out.push(format!("{} falls on a flat floor", self.falls));
        }
        // The count is decidable only when the end is further from a heel strike than the drift.
        let margin = (self.seconds / self.period).fract() * self.period;
        let decidable = margin.min(self.period - margin) > self.phase_drift.abs() + 1e-6;
        if decidable && self.heel_strikes != self.expected_heel_strikes {
            out.push(format!(
                "{} heel strikes, the limit cycle predicts {}",
                self.heel_strikes, self.expected_heel_strikes
            ));
        }
        if !decidable {
            out.push(format!(
                "the walk ends within the phase drift of a heel strike: choose another length than {} s",
                self.seconds
            ));
        }
        let bound = 10.0 * rtol * self.energy.abs();
        if !(self.max_energy_change_per_step < bound && self.energy_span < bound) {
            out.push(format!(
                "energy changes by up to {:e} J per step and spans {:e} J (bound {bound:e} J)",
                self.max_energy_change_per_step, self.energy_span
            ));
        }
        out
    }
}

/// Walks `config` (its terrain emptied: a flat floor) for `seconds` of simulated time, s,
/// stopping at every heel strike to read the energy.
pub fn walk_flat(config: &SimConfig, seconds: f64) -> Result<WalkFigures, SimulationError> {
    let config = SimConfig { terrain: Vec::new(), trial_drops: Vec::new(), ..config.clone() };
    let mut sim = Simulation::new(config)?;
    let period = sim.nominal().period;
    let mut events = Vec::new();
    let (mut strikes, mut falls, mut last_time) = (0u64, 0u64, 0.0);
    let (mut previous, mut max_change, mut lo, mut hi) = (None::<f64>, 0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    while sim.time() < seconds {
        events.clear();
        let at_strike = sim.advance_to_next_step(seconds - sim.time(), &mut events)?;
        for e in &events {
            match e {
                SimEvent::HeelStrike { strike, .. } => {
                    strikes += 1;
                    last_time = strike.time;
                }
                SimEvent::Fall(_) => falls += 1,
                SimEvent::TrialEnded(_) => {}
            }
        }
        if at_strike {
            let energy = sim.observe().energy;
            if let Some(p) = previous {
                max_change = max_change.max((energy - p).abs());
            }
            previous = Some(energy);
            lo = lo.min(energy);
            hi = hi.max(energy);
        }
    }
    Ok(WalkFigures {
        seconds,
        period,
        heel_strikes: strikes,
        expected_heel_strikes: (seconds / period).floor() as u64,
        phase_drift: last_time - strikes as f64 * period,
        max_energy_change_per_step: max_change,
        energy_span: if hi >= lo { hi - lo } else { 0.0 },
        energy: previous.unwrap_or(f64::NAN),
        falls,
    })
}

/// Figures of a learning run.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnFigures {
    /// Trials run.
    pub trials: u32,
    /// Steps walked over all trials.
    pub steps: u64,
    /// Trials that ended in a fall.
    pub falls: u64,
    /// Whether every Q-value was finite after every chunk.
    pub q_finite: bool,
    /// Largest |Q| at the end.
    pub q_max_abs: f64,
}

/// The learned values of either agent: the Q-table or the linear weights.
fn values(agent: &Agent) -> &[f64] {
    agent.weights().map_or(agent.q().values(), |w| w.values())
}

/// A learning run of `trials` trials over the paper's random step-downs (exploration on
/// throughout), calling `on_chunk(trials done)` every `chunk` trials (the example measures the
/// process's memory there).
pub fn learn(
    config: &SimConfig,
    trials: u32,
    seed: u64,
    chunk: u32,
    mut on_chunk: impl FnMut(u32),
) -> Result<LearnFigures, SimulationError> {
    let experiment = LearningExperiment {
        experiments: 1,
        trials,
        explore_trials: trials,
        heights: PAPER_HEIGHTS.to_vec(),
        ..LearningExperiment::random_steps(config.clone(), seed)
    };
    config.validate()?;
    let nominal = nominal_cycle(config)?;
    let (mut done, mut steps, mut falls, mut q_finite) = (0u32, 0u64, 0u64, true);
    let finite = |c: &LearningController| values(c.agent()).iter().all(|q| q.is_finite());
    let (_, agent) = experiment.for_each_trial(&nominal, 0, |summary, controller| {
        done += 1;
        steps += u64::from(summary.steps);
        falls += u64::from(summary.fell());
        if done % chunk.max(1) == 0 {
            q_finite &= finite(controller);
            on_chunk(done);
        }
    })?;
    let q_finite = q_finite && values(&agent).iter().all(|v| v.is_finite());
    let q_max_abs = values(&agent).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Ok(LearnFigures { trials: done, steps, falls, q_finite, q_max_abs })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_2000_s_flat_walk_counts_every_heel_strike_and_keeps_its_energy() {
        let config = SimConfig::default();
        let w = walk_flat(&config, 2000.0).unwrap();
        assert_eq!(w.problems(config.options.rtol), Vec::<String>::new(), "{w:?}");
        assert!(w.heel_strikes > 4000 && w.energy > 0.0, "{w:?}");
        // The check can fail: a walk that lost a step or drifted is reported.
        let lost = WalkFigures { heel_strikes: w.heel_strikes - 1, energy_span: 1.0, falls: 1, ..w };
        assert_eq!(lost.problems(config.options.rtol).len(), 3);
    }

    #[test]
    fn a_learning_run_keeps_the_q_table_finite() {
        let mut chunks = Vec::new();
        let f = learn(&SimConfig::default(), 300, 15, 100, |n| chunks.push(n)).unwrap();
        assert_eq!(chunks, [100, 200, 300]);
        assert_eq!(f.trials, 300);
        assert!(f.q_finite && f.q_max_abs > 0.0 && f.q_max_abs.is_finite(), "{f:?}");
        assert!(f.steps > 300 && f.falls > 0, "{f:?}");
    }
}
