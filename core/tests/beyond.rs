//! The comparison of issue 25 ("beyond the paper: function approximation") on a tiny
//! configuration: every part runs, its figures are consistent with each other, and two runs give
//! the same report bit for bit.

use biped_core::control::agent::AgentKind;
use biped_core::control::features::{Feature, FeatureSet};
use biped_core::study::beyond::{
    agent_steps, contenders, cost_states, first_kept, linear_contender, policy_size, run_beyond, BeyondOptions,
    Contender, COST_EPISODE,
};

/// Two seeds, a few trials, one other seed group of two.
fn tiny() -> BeyondOptions {
    BeyondOptions {
        seed: 1,
        seeds: 2,
        tuning_seeds: 1,
        checkpoints: vec![3, 6],
        fig8_trials: 4,
        group_seeds: 2,
        groups: vec![2],
        group_checkpoints: vec![6],
        hidden: true,
        ceiling_policies: 0,
    }
}

fn pair() -> Vec<Contender> {
    let all = contenders();
    vec![all[0].clone(), linear_contender(FeatureSet::of(&[Feature::OmegaDv, Feature::StepDuration]))]
}

#[test]
fn the_contenders_are_the_recommended_table_and_the_linear_agent_on_the_same_variant() {
    let all = contenders();
    assert_eq!(all.len(), 4);
    assert_eq!(all[0].kind(), AgentKind::Table);
    for c in &all[1..] {
        assert_eq!(c.kind(), AgentKind::Linear, "{}", c.name);
        // Everything but the agent is the table's: walker, semantics, training heights and trials.
        let mut same = c.variant.config.clone();
        same.learning.agent_kind = AgentKind::Table;
        same.learning.linear = all[0].variant.config.learning.linear;
        assert_eq!(same, all[0].variant.config, "{}", c.name);
        assert_eq!(c.variant.heights, all[0].variant.heights);
    }
    let names: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["table", "linear omega_dv", "linear omega_dv+step_duration", "linear omega_dv+inter_leg_angle"]);
}

#[test]
fn a_tiny_comparison_runs_is_consistent_and_deterministic() {
    let o = tiny();
    let list = pair();
    let mut phases = Vec::new();
    let a = run_beyond(&list, &o, &mut |p| phases.push(p.to_string())).unwrap();
    assert!(phases.iter().any(|p| p.contains("hidden")) && phases.iter().any(|p| p.contains("seed group 2")));
    assert_eq!(a.contenders.len(), 2);
    for c in &a.contenders {
        assert_eq!(c.fig8.curve.mean.len(), 4, "{}", c.name);
        assert_eq!(c.fig8.greedy_overcome.len(), 4);
        assert_eq!(c.fig9.mean.len(), 6);
        assert!(c.fig9.mean.iter().chain(&c.fig8.curve.mean).all(|p| p.is_finite()), "{}", c.name);
        let ns: Vec<u32> = c.checkpoints.iter().map(|k| k.trials).collect();
        assert_eq!(ns, [3, 6]);
        for k in &c.checkpoints {
            assert_eq!(k.experiments.len(), 2);
            assert_eq!(k.held_out().len(), 1);
            // Both promises kept implies each one.
            assert!(k.both() <= k.scenario().min(k.heights()) + 1e-12);
            assert!(k.experiments.iter().all(|p| !p.heights || p.falls == 0));
        }
        let g = c.generalisation.as_ref().expect("hidden heights run");
        assert_eq!((g.every_4_mm.experiments, g.every_mm.experiments), (2, 2));
        assert!(g.every_mm.hidden.is_nan(), "trained on every mm, no height is hidden");
        assert!(g.every_4_mm.hidden.is_finite() && g.every_4_mm.above.is_finite());
        assert!(g.every_4_mm.median_ceiling <= g.every_4_mm.best_ceiling);
        // Group 1 is the main study's two seeds at N = 6.
        assert_eq!(c.groups.len(), 2);
        assert_eq!(c.groups[0].both, [c.at(6).unwrap().both()]);
        assert!(c.group_spread() >= 0.0 && c.group_spread() <= 1.0);
        assert_eq!(c.groups_within_tolerance(), Some(c.group_spread() <= 0.1 + 1e-12));
        // A first trial at 95 % is one from which every later share is ≥ 95 %.
        if let Some(k) = c.fig8.first_95 {
            assert!(c.fig8.greedy_overcome[k as usize - 1..].iter().all(|s| *s >= 0.95));
        }
    }
    let (table, linear) = (&a.contenders[0], &a.contenders[1]);
    assert!(linear.size.values > table.size.values, "8 tilings of 2-D tiles hold more than 16 × 21 entries");
    assert_eq!(table.size.values, 16 * 21);
    assert_eq!(a.recommended.as_deref(), Some(linear.name.as_str()), "the only linear contender");
    let b = run_beyond(&list, &o, &mut |_| {}).unwrap();
    assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
    // Another base seed explores otherwise.
    let c =
        run_beyond(&list[..1], &BeyondOptions { seed: 5, groups: vec![], hidden: false, ..o }, &mut |_| {}).unwrap();
    assert_ne!(c.contenders[0].fig9.mean, a.contenders[0].fig9.mean);
}

#[test]
fn bad_options_are_refused_with_the_option_named() {
    let e = |o: BeyondOptions| run_beyond(&pair(), &o, &mut |_| {}).unwrap_err().to_string();
    assert!(e(BeyondOptions { checkpoints: vec![6, 3], ..tiny() }).contains("checkpoints"));
    assert!(e(BeyondOptions { checkpoints: vec![], ..tiny() }).contains("checkpoints"));
    assert!(e(BeyondOptions { group_checkpoints: vec![5], ..tiny() }).contains("group checkpoint 5"));
    assert!(e(BeyondOptions { group_seeds: 3, ..tiny() }).contains("group_seeds"));
    assert!(e(BeyondOptions { seeds: 0, ..tiny() }).contains("seeds"));
}

#[test]
fn first_kept_is_the_start_of_the_last_run_at_the_level() {
    assert_eq!(first_kept(&[0.5, 1.0, 0.9, 0.95, 1.0], 0.95), Some(4));
    assert_eq!(first_kept(&[1.0, 1.0], 0.95), Some(1));
    assert_eq!(first_kept(&[1.0, 0.5], 0.95), None);
    assert_eq!(first_kept(&[], 0.95), None);
}

#[test]
fn the_cost_workload_runs_either_agent_the_same_way_twice() {
    for c in pair() {
        let states = cost_states(&c.variant.config, 3 * COST_EPISODE + 1, 7);
        assert_eq!(states, cost_states(&c.variant.config, 3 * COST_EPISODE + 1, 7));
        assert!(states.iter().all(
            |s| s.vector().len() == c.variant.config.learning.linear.features.len() || c.kind() == AgentKind::Table
        ));
        let run = || {
            let mut agent = c.variant.config.learning.new_agent(3).unwrap();
            let sum = agent_steps(&mut agent, &states, 4.0, 0.9).unwrap();
            (sum, agent)
        };
        let ((s1, a1), (s2, a2)) = (run(), run());
        assert_eq!((s1, &a1), (s2, &a2), "{}", c.name);
        assert!(a1.pending().is_none(), "every episode is closed");
        let size = policy_size(&a1);
        assert_eq!(size.bytes, 8 * size.values);
        let learned = a1.weights().map_or(a1.q().values(), |w| w.values());
        assert!(learned.iter().any(|v| *v != 0.0), "{}: the steps updated the values", c.name);
    }
}

#[test]
fn rough_floor_ceilings_are_measured_for_either_agent_kind_and_repeat() {
    use biped_core::study::beyond::rough_ceilings;
    use biped_core::study::terrain::{FloorWalker, RoughStudy};
    for c in pair() {
        let config = &c.variant.config;
        let trained = |seed| {
            let mut agent = config.learning.new_agent(seed).unwrap();
            let states = cost_states(config, 40, seed);
            agent_steps(&mut agent, &states, 4.0, 0.9).unwrap();
            agent
        };
        let agents = vec![trained(3)];
        let k = rough_ceilings(config, &agents).unwrap();
        assert_eq!(k, rough_ceilings(config, &agents).unwrap(), "{}: deterministic", c.name);
        assert_eq!(k.policies.len(), 1);
        // PD through this path is the terrain study's PD walker on the same floors.
        let pd = FloorWalker::new(config, None).unwrap();
        let (walked, _) = pd.rough_ceiling(&RoughStudy::default(), 250, 0.9, 0.012, 0.25e-3).unwrap();
        assert_eq!(k.pd, walked, "{}", c.name);
        assert!(k.pd > 0.0 && k.pd < 0.012, "{}: PD's ceiling {} m is inside the bisection", c.name, k.pd);
        assert!(k.policies[0] < 0.012, "{}", c.name);
        assert_eq!(k.median(), k.policies[0]);
    }
}
