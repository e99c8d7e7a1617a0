//! What a greedy policy must do after the step-downs PD alone overcomes: the promises it keeps,
//! and the [`PulseBound`] that says where any policy over its state must pulse.

use crate::control::sarsa::QTable;
use crate::sim::simulation::{SimConfig, SimulationError};
use crate::study::experiments::{
    check_policy, check_policy_until, millimetre_heights, run_scenario, ExperimentRun, Policy, Scenario,
};
use serde::{Deserialize, Serialize};

/// The two promises a greedy policy `q` keeps on `config`'s walker: (every step-down 1–40 mm
/// (1 mm steps) overcome with a return to the cycle, the test scenario walked).
pub fn keeps_promises(config: &SimConfig, q: &QTable) -> Result<(bool, bool), SimulationError> {
    // Walked until the first height not overcome: the rest cannot make it true.
    let chk = check_policy_until(config, Policy::Table(q), &millimetre_heights(40), &[], |survived, _| !survived)?;
    let heights = chk.survived.iter().all(|s| *s);
    let scenario = run_scenario(config, Some(q), &Scenario::default())?.passed();
    Ok((heights, scenario))
}

/// Known promises of Q-table policies: a configuration, runs trained on it and, per run, its
/// promises as [`keeps_promises`] finds them (e.g. from [`crate::study::judge`]).
pub type KnownPromises<'a> = (&'a SimConfig, &'a [ExperimentRun], &'a [(bool, bool)]);

/// [`keeps_promises`] of the Q-table of every run of `runs` on `config`, walked in parallel, in
/// the order of `runs`. A run of `known` on the same configuration with the same index and
/// Q-table (both without linear weights) is not walked again: its promises are taken as known.
pub fn promises_of(
    config: &SimConfig,
    runs: &[ExperimentRun],
    known: Option<KnownPromises<'_>>,
) -> Result<Vec<(bool, bool)>, SimulationError> {
    let known_of = |run: &ExperimentRun| {
        let (c, known_runs, promises) = known?;
        if c != config || run.weights.is_some() {
            return None;
        }
        let i = known_runs.iter().position(|k| k.index == run.index && k.weights.is_none() && k.q == run.q)?;
        promises.get(i).copied()
    };
    crate::study::analysis::par_map(runs, |run| match known_of(run) {
        Some(p) => Ok(p),
        None => keeps_promises(config, &run.q),
    })
    .into_iter()
    .collect()
}

/// Which of the heights 1–40 mm (1 mm steps) PD alone overcomes on `config`'s walker.
fn absorbed_by_pd(config: &SimConfig) -> Result<Vec<bool>, SimulationError> {
    Ok(check_policy(config, None, &millimetre_heights(40))?.survived)
}

/// Where a greedy policy pulses after the step-downs PD alone overcomes, judged by a
/// [`PulseBound`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PulseCheck {
    /// The absorbed heights after which it pulses, m.
    pub pulsed: Vec<f64>,
    /// Of them, those after which the bound shows a pulse is avoidable, m.
    pub avoidable: Vec<f64>,
    /// Its largest pulse after any absorbed height, rad.
    pub largest: f64,
    /// Its largest pulse after the avoidable ones, rad (0: it pulses only where every policy
    /// over its state must).
    pub largest_avoidable: f64,
}

impl PulseCheck {
    /// Whether the policy pulses after step-downs PD alone overcomes only where every policy over
    /// its state must: "after disturbances PD absorbs, it does not pulse", as far as the state
    /// allows. The shipped policy must (`cargo xtask fmu` refuses another); the report says which.
    pub fn pulses_only_where_forced(&self) -> bool {
        self.avoidable.is_empty()
    }
}

/// What the step-downs of 1–40 mm (1 mm steps) force on any greedy policy over `config`'s
/// learning state that overcomes them all, read off PD alone's heel strikes.
///
/// Where PD alone falls right after the first heel strike that triggers the agent, the policy
/// must pulse in that strike's state: until its first pulse the walk is PD's, so without one it
/// falls too. Such *forced* states are then also met after some step-downs PD alone overcomes,
/// and there every such policy pulses as well: those pulses are *unavoidable* for this state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PulseBound {
    /// Heights tried, m (1–40 mm).
    pub heights: Vec<f64>,
    /// Whether PD alone overcomes each (back on the cycle without falling).
    pub absorbed: Vec<bool>,
    /// States in which such a policy must pulse, ascending.
    pub forced_states: Vec<u32>,
    /// Whether each height is absorbed by PD yet meets a forced state at a triggered heel strike.
    pub unavoidable: Vec<bool>,
    /// ω_dv at the first triggering heel strike after the highest absorbed height and after the
    /// lowest height PD alone does not overcome, rad/s: a policy over ω_dv that pulses after
    /// the one and not after the other needs a bin edge between them.
    pub closest_pair: Option<(f64, f64)>,
}

impl PulseBound {
    /// Absorbed heights at which a pulse is unavoidable, m.
    pub fn unavoidable_heights(&self) -> Vec<f64> {
        self.pick(&self.unavoidable)
    }

    /// Absorbed heights, m.
    pub fn absorbed_heights(&self) -> Vec<f64> {
        self.pick(&self.absorbed)
    }

    fn pick(&self, flags: &[bool]) -> Vec<f64> {
        self.heights.iter().zip(flags).filter(|(_, f)| **f).map(|(h, _)| *h).collect()
    }

    /// Where greedy policy `q` pulses after the absorbed heights (one walk per height).
    pub fn check(&self, config: &SimConfig, q: &QTable) -> Result<PulseCheck, SimulationError> {
        let pulses = check_policy(config, Some(q), &self.heights)?.largest_pulse;
        let pulsed: Vec<bool> = self.absorbed.iter().zip(&pulses).map(|(a, p)| *a && *p > 0.0).collect();
        let avoidable: Vec<bool> = pulsed.iter().zip(&self.unavoidable).map(|(p, u)| *p && !*u).collect();
        let largest_where =
            |flags: &[bool]| pulses.iter().zip(flags).filter(|(_, f)| **f).map(|(p, _)| *p).fold(0.0, f64::max);
        Ok(PulseCheck {
            largest: largest_where(&pulsed),
            largest_avoidable: largest_where(&avoidable),
            pulsed: self.pick(&pulsed),
            avoidable: self.pick(&avoidable),
        })
    }
}

/// The states of the heel strikes that trigger the agent in a PD-alone trial after a step-down
/// of `height` m, and whether the trial ended in a fall.
fn pd_triggered_states(config: &SimConfig, height: f64) -> Result<(Vec<(u32, f64)>, bool), SimulationError> {
    // Action 0 everywhere is PD alone, and the records then carry the triggered states.
    let never = crate::study::experiments::feedback_rule_policy_from(config, 0.0, 0.0);
    let (summary, records) = crate::study::experiments::policy_trial(config, Some(&never), height)?;
    let states = records.iter().filter_map(|r| r.state.map(|s| (s, r.omega_dv))).collect();
    Ok((states, summary.end() == crate::control::trial::TrialEnd::Fell))
}

/// The [`PulseBound`] of `config`'s walker and learning state.
pub fn pulse_bound(config: &SimConfig) -> Result<PulseBound, SimulationError> {
    let heights = millimetre_heights(40);
    let absorbed = absorbed_by_pd(config)?;
    let traces = crate::study::analysis::par_map(&heights, |h| pd_triggered_states(config, *h));
    let traces = traces.into_iter().collect::<Result<Vec<_>, _>>()?;
    let mut forced_states: Vec<u32> = Vec::new();
    for ((states, fell), absorbed) in traces.iter().zip(&absorbed) {
        if let ([(s, _)], true, false) = (states.as_slice(), *fell, *absorbed) {
            if !forced_states.contains(s) {
                forced_states.push(*s);
            }
        }
    }
    forced_states.sort_unstable();
    let unavoidable = traces
        .iter()
        .zip(&absorbed)
        .map(|((states, _), a)| *a && states.iter().any(|(s, _)| forced_states.contains(s)))
        .collect();
    let first_omega = |i: usize| traces[i].0.first().map(|(_, w)| *w);
    let last_absorbed = absorbed.iter().rposition(|a| *a);
    let first_not = absorbed.iter().position(|a| !*a);
    let closest_pair = match (last_absorbed.and_then(first_omega), first_not.and_then(first_omega)) {
        (Some(a), Some(b)) => Some((a, b)),
        _ => None,
    };
    Ok(PulseBound { heights, absorbed, forced_states, unavoidable, closest_pair })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::shipping::shipped_variant;

    /// A policy that pulses in the forced states and nowhere else pulses after exactly the
    /// absorbed heights the bound calls unavoidable (the bound's PD traces and the checks' walks
    /// agree), and one that overcomes every height pulses after each of them (it is a bound).
    #[test]
    fn the_pulse_bound_is_met_exactly_by_pulsing_only_in_forced_states() {
        let v = shipped_variant();
        let b = pulse_bound(&v.config).unwrap();
        assert!(!b.forced_states.is_empty());
        assert!(b.unavoidable.iter().zip(&b.absorbed).all(|(u, a)| !u || *a));
        let (ns, na) = (v.config.learning.n_states(), v.config.learning.n_actions);
        let values = (0..ns * na)
            .map(|i| {
                let pulse = if b.forced_states.contains(&(i / na)) { 4 } else { 0 };
                if i % na == pulse {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        let forced_only = QTable::from_values(ns, na, values).unwrap();
        let check = b.check(&v.config, &forced_only).unwrap();
        assert_eq!(check.pulsed, b.unavoidable_heights());
        assert!(check.avoidable.is_empty() && check.largest_avoidable == 0.0 && check.largest > 0.0);
        assert!(check.pulses_only_where_forced());
        let rule = crate::study::experiments::feedback_rule_policy_from(&v.config, 1.5, 0.1);
        let rule_check = check_policy(&v.config, Some(&rule), &b.heights).unwrap();
        assert!(rule_check.survived.iter().all(|s| *s), "the hand rule overcomes 1–40 mm on this walker");
        for (i, u) in b.unavoidable.iter().enumerate() {
            assert!(!u || rule_check.largest_pulse[i] > 0.0, "{} m", b.heights[i]);
        }
        let (lo, hi) = b.closest_pair.unwrap();
        assert!(lo < hi, "a higher step-down lands faster");
    }

    /// A policy that never pulses leaves every absorbed step-down to PD; one that always pulses
    /// 0.3 rad above the trigger shows that pulse.
    #[test]
    fn pulse_check_reports_the_largest_pulse_on_heights_pd_overcomes() {
        let v = shipped_variant();
        let (ns, na) = (v.config.learning.n_states(), v.config.learning.n_actions);
        let table = |action: u32| {
            let values = (0..ns * na).map(|i| if i % na == action { 1.0 } else { 0.0 }).collect();
            QTable::from_values(ns, na, values).unwrap()
        };
        let b = pulse_bound(&v.config).unwrap();
        assert_eq!(b.check(&v.config, &table(0)).unwrap().largest, 0.0);
        let always = b.check(&v.config, &table(3)).unwrap();
        assert!((always.largest - 0.3).abs() < 1e-12, "{}", always.largest);
        // Pulsing wherever it is triggered, it also pulses where no policy needs to.
        assert!(!always.avoidable.is_empty() && (always.largest_avoidable - 0.3).abs() < 1e-12, "{always:?}");
        assert!(!always.pulses_only_where_forced());
        assert!(b.check(&v.config, &table(0)).unwrap().pulses_only_where_forced());
    }
}
