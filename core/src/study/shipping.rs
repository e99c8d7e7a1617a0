//! The policy a product ships: which variant, which of its experiments, and why.

use crate::control::sarsa::QTable;
use crate::sim::presets::{SHIPPED_PRESET, SHIPPED_SEMANTICS};
use crate::sim::simulation::{SimConfig, SimulationError};
use crate::study::experiments::{ExperimentRun, LearningCurve};
use crate::study::pulse::{promises_of, pulse_bound, PulseBound, PulseCheck};
use crate::study::variants::{experiment, variant, Protocol, StudyVariant};

/// The variant whose policy the FMU (`resources/policy.json`, its default) and the web demo
/// (`policy_recommended.json`) ship besides the faithful one: preset C, convergence valued as walking on, untriggered steps
/// chained, ω_dv in 0.25 rad/s bins with α = 0.3, five chained drops of 1–40 mm per trial 2–6 s
/// apart. It is the one `reproduce`'s study recommended when it was fixed here; the report says
/// whether it still does.
pub fn shipped_variant() -> StudyVariant {
    variant(&SimConfig::default(), SHIPPED_PRESET, SHIPPED_SEMANTICS, Protocol::ChainedLongFrom1)
}

/// A policy chosen for shipping, with why.
#[derive(Debug, Clone, PartialEq)]
pub struct ShippedPolicy {
    /// The greedy policy's Q-table.
    pub q: QTable,
    /// Its experiment index among the 20 of the Fig. 9 protocol.
    pub experiment: u32,
    /// How many of the 20 keep both promises.
    pub keeping: u32,
    /// How many of those pulse after step-downs PD alone overcomes only where every policy over
    /// their state must ([`PulseCheck::pulses_only_where_forced`]).
    pub forced_only: u32,
    /// Where it pulses after step-downs PD alone overcomes.
    pub pulses: PulseCheck,
    /// The bound on the walker and state it was judged by.
    pub bound: PulseBound,
}

/// The policy shipped for a variant: of the 20 experiments of its Fig. 9 protocol (base seed
/// `seed`), the one [`ship_from`] chooses; None when no experiment keeps both promises.
pub fn shipped_policy(v: &StudyVariant, seed: u64) -> Result<Option<ShippedPolicy>, SimulationError> {
    ship_from(&v.config, &experiment(v, 20, 150, seed).run()?)
}

/// Of a learning curve's experiments, among those whose greedy policy keeps both promises
/// ([`keeps_promises`]), the one that pulses least after the step-downs PD alone overcomes where a
/// pulse is avoidable ([`PulseBound`]), then least after any of them (ties to the earlier
/// experiment); None when none keeps both promises.
pub fn ship_from(config: &SimConfig, curve: &LearningCurve) -> Result<Option<ShippedPolicy>, SimulationError> {
    ship_by_promises(config, curve, &promises_of(config, &curve.runs, None)?)
}

/// [`ship_from`] with the promises of each run's policy known (`promises[i]` those of
/// `curve.runs[i]`, as [`crate::study::promises_of`] finds them).
pub fn ship_by_promises(
    config: &SimConfig,
    curve: &LearningCurve,
    promises: &[(bool, bool)],
) -> Result<Option<ShippedPolicy>, SimulationError> {
    if promises.len() != curve.runs.len() {
        return Err(SimulationError::Policy(format!(
            "{} promises for {} experiments",
            promises.len(),
            curve.runs.len()
        )));
    }
    let bound = pulse_bound(config)?;
    let keeping_runs: Vec<&ExperimentRun> =
        curve.runs.iter().zip(promises).filter(|(_, p)| **p == (true, true)).map(|(r, _)| r).collect();
    let checks = crate::study::analysis::par_map(&keeping_runs, |run| bound.check(config, &run.q));
    let mut best: Option<ShippedPolicy> = None;
    let (mut keeping, mut forced_only) = (0, 0);
    for (run, pulses) in keeping_runs.into_iter().zip(checks) {
        keeping += 1;
        let pulses = pulses?;
        forced_only += u32::from(pulses.pulses_only_where_forced());
        let key = |p: &PulseCheck| (p.largest_avoidable, p.largest);
        if best.as_ref().is_none_or(|b| key(&pulses) < key(&b.pulses)) {
            best = Some(ShippedPolicy {
                q: run.q.clone(),
                experiment: run.index,
                keeping: 0,
                forced_only: 0,
                pulses,
                bound: bound.clone(),
            });
        }
    }
    Ok(best.map(|b| ShippedPolicy { keeping, forced_only, ..b }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets::recommended_config;

    /// The hosts' start values are the shipped variant's walker, controller and learning with the
    /// paper's single-drop trials.
    #[test]
    fn the_recommended_configuration_is_the_shipped_variant_with_the_paper_trials() {
        assert_eq!(recommended_config(), SimConfig { trial: SimConfig::default().trial, ..shipped_variant().config });
    }
}
