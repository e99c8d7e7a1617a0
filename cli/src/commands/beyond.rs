//! `biped beyond`: the paper's future work measured — the recommended table agent against the
//! linear tile-coding agent over three feature subsets, on the same seeds and protocols
//! (`biped_core::study::beyond`): learning curves of Figs. 8 and 9, the share of seeds keeping
//! the paper's promises after N trials, Fig. 8's first trial at 95 %, hidden heights, seed
//! groups and the agents' cost. `--out DIR` writes `beyond.json`, `beyond.md` and the figures.

use crate::args::{apply_flag_values, param_error, AgentArgs};
use crate::error::CliError;
use crate::output::{emit, ensure_dir, write_file, Global};
use biped_core::control::agent::AgentKind;
use biped_core::study::beyond::{
    contenders, cost_states, linear_name, run_beyond, BeyondOptions, BeyondReport, Contender, ContenderResult,
};
use clap::Args;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Flags of `biped beyond`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
Contenders: the recommended table (preset C, walk-on chained, 16 bins of 0.25 rad/s, alpha 0.3)
and the linear agent over omega_dv, (omega_dv, step_duration) and (omega_dv, inter_leg_angle),
trained by the recommended protocol (five chained drops of 1-40 mm per trial, 2-6 s apart;
exploration off after 130/150 of the trials). A greedy policy keeps the paper's promises when it
walks the test scenario and overcomes every height of 1-40 mm with a return to the cycle.
The default run is small (12 seeds, two seed groups of 6); the full study of issue 25 is
`--seeds 60 --group-seeds 20 --groups 2,3,4,5,6,8,9,10,11,12`.")]
pub struct BeyondArgs {
    /// Experiments (seeds) of the main study, of Fig. 8 and of the hidden-height test.
    #[arg(long, default_value_t = 12, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub seeds: u32,
    /// The first this many experiments were used for tuning; the others count as held out.
    #[arg(long, default_value_t = 20)]
    pub tuning_seeds: u32,
    /// Base seed of the main study (seed group 1).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Trial counts N at which the greedy policies are judged (ascending; the last is the training length).
    #[arg(long, value_delimiter = ',', default_values_t = [25u32, 50, 100, 150])]
    pub checkpoints: Vec<u32>,
    /// Trials of Fig. 8's protocol (paper: 20, exploration off after 15).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub fig8_trials: u32,
    /// Experiments per seed group (group 1: the first of the main study).
    #[arg(long, default_value_t = 6)]
    pub group_seeds: u32,
    /// Base seeds of the seed groups compared with group 1 (issue 25: 2-6 and 8-12); `0` for no group test.
    #[arg(long, value_delimiter = ',', default_values_t = [2u64, 8])]
    pub groups: Vec<u64>,
    /// Checkpoints at which the seed groups are compared.
    #[arg(long, value_delimiter = ',', default_values_t = [50u32, 150])]
    pub group_checkpoints: Vec<u32>,
    /// Skip the hidden-height test (train on every 4 mm, test every mm of 1-60).
    #[arg(long)]
    pub no_hidden: bool,
    /// Rough-floor ceilings (the terrain study's 20 floors, 250 steps, 90 %) of the first N fully
    /// trained policies of each contender, beside PD alone (0: none).
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub ceilings: u32,
    /// Only contenders whose name contains this (`table`, `linear`, `step_duration`, ...).
    #[arg(long)]
    pub only: Option<String>,
    /// Learning rate alpha of the linear contenders (before the division by the tilings; default the table's).
    #[arg(long)]
    pub linear_alpha: Option<f64>,
    /// A params file (TOML or JSON, shaped like `SimConfig`) laid over every contender, e.g.
    /// `[trial] drop_gap_min = 1.5` (another training protocol for both agents).
    #[arg(long, value_name = "FILE")]
    pub overlay: Option<PathBuf>,
    /// A params file (TOML or JSON, shaped like `SimConfig`) laid over the linear contenders
    /// before the agent flags, e.g. `[learning.sarsa] temperature = 30` (tuning).
    #[arg(long, value_name = "FILE")]
    pub linear_overlay: Option<PathBuf>,
    /// Heel strikes timed for the cost of each agent.
    #[arg(long, default_value_t = 200_000, value_parser = clap::value_parser!(u32).range(1..=100_000_000))]
    pub cost_strikes: u32,
    /// Output folder for beyond.json, beyond.md and the figures (SVG).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The linear agent's features and tiling, laid over the linear contenders (flags from the
    /// core's parameter table; `--features` replaces the three subsets by the one given).
    #[command(flatten)]
    pub agent: AgentArgs,
}

/// The agent's measured cost.
#[derive(Debug, Clone, Serialize)]
pub struct Cost {
    /// Contender.
    pub name: String,
    /// Agent time per (triggered, learning) heel strike, ns.
    pub ns_per_strike: f64,
    /// Greedy action time per heel strike, ns.
    pub greedy_ns_per_strike: f64,
    /// Values of the table or weights.
    pub values: u64,
    /// Their size, bytes.
    pub bytes: u64,
}

/// What `--json` prints and `beyond.json` holds.
#[derive(Debug, Clone, Serialize)]
pub struct BeyondOutput {
    /// The study.
    pub report: BeyondReport,
    /// The agents' cost (timed on this machine).
    pub cost: Vec<Cost>,
    /// Wall time of the run, s.
    pub seconds: f64,
}

fn build_contenders(args: &BeyondArgs) -> Result<Vec<Contender>, CliError> {
    let features_given = args.agent.flags.iter().any(|(p, _)| p.key == "learning.linear.features");
    if args.agent.flags.iter().any(|(p, _)| p.key == "learning.agent_kind") {
        return Err(CliError::Usage("--agent-kind: `beyond` compares both agent kinds; use --only to pick".into()));
    }
    let read = |f: &Option<PathBuf>| f.as_deref().map(crate::params_file::read).transpose();
    let (common, overlay) = (read(&args.overlay)?, read(&args.linear_overlay)?);
    let mut out = Vec::new();
    let mut seen_linear = false;
    for mut c in contenders() {
        if let Some(doc) = &common {
            c.variant.config = crate::params_file::overlay(&c.variant.config, doc)
                .and_then(|c| c.validate().map(|()| c).map_err(|e| e.to_string()))
                .map_err(|e| CliError::Usage(format!("--overlay: {e}")))?;
        }
        if c.kind() == AgentKind::Linear {
            if features_given && seen_linear {
                continue;
            }
            seen_linear = true;
            if let Some(doc) = &overlay {
                c.variant.config = crate::params_file::overlay(&c.variant.config, doc)
                    .map_err(|e| CliError::Usage(format!("--linear-overlay: {e}")))?;
            }
            apply_flag_values(&args.agent.flags, &mut c.variant.config)?;
            if let Some(a) = args.linear_alpha {
                c.variant.config.learning.sarsa.alpha = a;
            }
            c.variant.config.validate().map_err(|e| param_error(&e))?;
            c.name = linear_name(c.variant.config.learning.linear.features);
        }
        if args.only.as_deref().is_none_or(|o| c.name.contains(o)) {
            out.push(c);
        }
    }
    if out.is_empty() {
        return Err(CliError::Usage(format!("no contender matches `{}`", args.only.clone().unwrap_or_default())));
    }
    Ok(out)
}

fn options(args: &BeyondArgs) -> Result<BeyondOptions, CliError> {
    let groups = if args.groups == [0] { Vec::new() } else { args.groups.clone() };
    let o = BeyondOptions {
        seed: args.seed,
        seeds: args.seeds,
        tuning_seeds: args.tuning_seeds,
        checkpoints: args.checkpoints.clone(),
        fig8_trials: args.fig8_trials,
        group_seeds: args.group_seeds,
        groups,
        group_checkpoints: args.group_checkpoints.clone(),
        hidden: !args.no_hidden,
        ceiling_policies: args.ceilings,
    };
    o.validate().map_err(CliError::Usage)?;
    Ok(o)
}

/// Times the agent of `c` over `n` heel strikes (learning steps, then greedy choices).
fn cost_of(c: &ContenderResult, n: u32) -> Result<Cost, CliError> {
    let states = cost_states(&c.config, n as usize, 7);
    let fail = |e: String| CliError::Runtime(format!("{}: {e}", c.name));
    let mut agent = c.config.learning.new_agent(7).map_err(|e| fail(e.to_string()))?;
    // One warm-up pass, then the timed one.
    biped_core::study::beyond::agent_steps(&mut agent, &states, 4.0, 0.9).map_err(|e| fail(e.to_string()))?;
    let start = Instant::now();
    let sum = biped_core::study::beyond::agent_steps(&mut agent, &states, 4.0, 0.9).map_err(|e| fail(e.to_string()))?;
    let learn = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let mut greedy_sum = 0u64;
    for s in &states {
        greedy_sum += u64::from(agent.greedy_action(s).map_err(|e| fail(e.to_string()))?);
    }
    let greedy = start.elapsed().as_secs_f64();
    std::hint::black_box((sum, greedy_sum));
    Ok(Cost {
        name: c.name.clone(),
        ns_per_strike: learn * 1e9 / f64::from(n),
        greedy_ns_per_strike: greedy * 1e9 / f64::from(n),
        values: c.size.values,
        bytes: c.size.bytes,
    })
}

/// Runs the comparison.
pub fn run(args: &BeyondArgs, global: &Global) -> Result<(), CliError> {
    let list = build_contenders(args)?;
    let o = options(args)?;
    let start = Instant::now();
    let quiet = global.hide_progress();
    let report = run_beyond(&list, &o, &mut |phase| {
        if !quiet {
            eprintln!("[{:7.1} s] {phase}", start.elapsed().as_secs_f64());
        }
    })
    .map_err(|e| CliError::Runtime(format!("the comparison failed: {e}")))?;
    let cost = report.contenders.iter().map(|c| cost_of(c, args.cost_strikes)).collect::<Result<Vec<_>, _>>()?;
    let out = BeyondOutput { report, cost, seconds: start.elapsed().as_secs_f64() };
    let md = markdown(&out, &command_line());
    if let Some(dir) = &args.out {
        ensure_dir(dir)?;
        let json = serde_json::to_string_pretty(&out).map_err(|e| CliError::Runtime(e.to_string()))?;
        write_file(&dir.join("beyond.json"), &json)?;
        write_file(&dir.join("beyond.md"), &md)?;
        crate::figures::beyond::write(dir, &out.report)?;
    }
    emit(global, &out, || md.clone())
}

fn command_line() -> String {
    let args: Vec<String> = std::env::args().skip(1).collect();
    format!("biped {}", args.join(" "))
}

/// A share as a percentage, or a dash when undefined.
fn pct(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else {
        format!("{:.0} %", 100.0 * x)
    }
}

fn mm(x: f64) -> String {
    format!("{:.0} mm", 1e3 * x)
}

/// A rough-floor ceiling, mm to the bisection's 0.25 mm (whole millimetres would round 1.5 to 2).
fn ceiling_mm(x: f64) -> String {
    format!("{:.2} mm", 1e3 * x)
}

/// The report section "beyond the paper: function approximation".
pub fn markdown(out: &BeyondOutput, command: &str) -> String {
    let r = &out.report;
    let o = &r.options;
    let mut s = String::from("## Beyond the paper: function approximation\n\n");
    let held = o.seeds.saturating_sub(o.tuning_seeds);
    let _ = writeln!(
        s,
        "`{command}` ({:.0} s). {} seeds (base seed {}; experiments 1–{} were used for tuning, {} held out), \
         the recommended variant's training (five chained drops of 1–40 mm per trial, 2–6 s apart, exploration \
         off after 130/150 of the trials). A greedy policy keeps the paper's promises when it walks the test \
         scenario and overcomes every height of 1–40 mm with a return to the cycle.\n",
        out.seconds,
        o.seeds,
        o.seed,
        o.tuning_seeds.min(o.seeds),
        held
    );
    let ns: Vec<String> = o.checkpoints.iter().map(|n| format!("N = {n}")).collect();
    let _ = writeln!(
        s,
        "| agent | {} | held out at N = {} | Fig. 8: 36 mm ≥ 95 % from trial | greedy falls (Fig. 9) |",
        ns.join(" | "),
        o.checkpoints.iter().find(|n| **n >= 50).or(o.checkpoints.last()).copied().unwrap_or(0)
    );
    let _ = writeln!(s, "|---|{}---|---|---|", "---|".repeat(ns.len()));
    let key_n = o.checkpoints.iter().find(|n| **n >= 50).or(o.checkpoints.last()).copied().unwrap_or(0);
    for c in &r.contenders {
        let cells: Vec<String> = c.checkpoints.iter().map(|k| pct(k.both())).collect();
        let held_out = c.at(key_n).map_or(f64::NAN, |k| k.both_held_out());
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            c.name,
            cells.join(" | "),
            if held == 0 { "—".into() } else { format!("{} of {held}", pct(held_out)) },
            c.fig8.first_95.map_or(format!("not reached in {}", o.fig8_trials), |k| k.to_string()),
            pct(c.fig9.greedy_fell())
        );
    }
    s.push_str("\nEach promise on its own after the full training, and the greedy policies' falls on 1–40 mm:\n\n");
    s.push_str("| agent | scenario walked | 1–40 mm overcome | falls per policy on 1–40 mm |\n|---|---|---|---|\n");
    for c in &r.contenders {
        if let Some(k) = c.checkpoints.last() {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.2} |",
                c.name,
                pct(k.scenario()),
                pct(k.heights()),
                k.falls_per_experiment()
            );
        }
    }
    if r.contenders.iter().any(|c| c.generalisation.is_some()) {
        s.push_str(
            "\nHidden heights: trained on every 4 mm (4, 8, …, 40) or on every mm of 1–40, tested on every mm of \
             1–60 after the full training.\n\n",
        );
        s.push_str(
            "| agent | training | all of 1–40 mm | trained heights | hidden heights | 41–60 mm | median ceiling | best ceiling |\n\
             |---|---|---|---|---|---|---|---|\n",
        );
        for c in &r.contenders {
            if let Some(g) = &c.generalisation {
                for (label, h) in [("every 4 mm", &g.every_4_mm), ("every mm", &g.every_mm)] {
                    let _ = writeln!(
                        s,
                        "| {} | {label} | {} of {} | {} | {} | {} | {} | {} |",
                        c.name,
                        h.all_to_40,
                        h.experiments,
                        pct(h.trained),
                        pct(h.hidden),
                        pct(h.above),
                        mm(h.median_ceiling),
                        mm(h.best_ceiling)
                    );
                }
            }
        }
    }
    if r.contenders.iter().any(|c| c.rough_ceilings.is_some()) {
        s.push_str(
            "\nRough-floor ceilings, trained on step-downs only: the largest h (steps in ±h every \
             0.2–0.6 m) at which ≥ 90 % of 20 seeded floors are walked for 250 steps (bisection to \
             0.25 mm), for the first fully trained policies.\n\n\
             | agent | PD alone | policies | median | each |\n|---|---|---|---|---|\n",
        );
        for c in &r.contenders {
            if let Some(k) = &c.rough_ceilings {
                let each: Vec<String> = k.policies.iter().map(|h| ceiling_mm(*h)).collect();
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} |",
                    c.name,
                    ceiling_mm(k.pd),
                    k.policies.len(),
                    ceiling_mm(k.median()),
                    each.join(", ")
                );
            }
        }
    }
    if r.contenders.iter().any(|c| c.groups.len() > 1) {
        let _ = writeln!(
            s,
            "\nSeed groups ({} seeds each; group {} is the main study's first): share keeping both promises at N = {:?}.\n",
            o.group_seeds, o.seed, o.group_checkpoints
        );
        s.push_str("| agent | ");
        let groups: Vec<String> = r.contenders[0].groups.iter().map(|g| format!("group {}", g.base_seed)).collect();
        let _ = writeln!(s, "{} | largest distance from group {} |", groups.join(" | "), o.seed);
        let _ = writeln!(s, "|---|{}---|", "---|".repeat(groups.len()));
        for c in &r.contenders {
            let cells: Vec<String> =
                c.groups.iter().map(|g| g.both.iter().map(|x| pct(*x)).collect::<Vec<_>>().join(" / ")).collect();
            let within = match c.groups_within_tolerance() {
                Some(true) => " (within 10 points)",
                Some(false) => " (not within 10 points)",
                None => "",
            };
            let _ =
                writeln!(s, "| {} | {} | {:.0} points{within} |", c.name, cells.join(" | "), 100.0 * c.group_spread());
        }
    }
    s.push_str("\nCost (this machine): the agent alone per triggered heel strike, one Sarsa(λ) step (update and Max-Boltzmann choice) or one greedy choice; the learned values as f64.\n\n");
    s.push_str("| agent | learning step | greedy choice | values | bytes |\n|---|---|---|---|---|\n");
    for c in &out.cost {
        let _ = writeln!(
            s,
            "| {} | {:.0} ns | {:.0} ns | {} | {} |",
            c.name, c.ns_per_strike, c.greedy_ns_per_strike, c.values, c.bytes
        );
    }
    if let Some(name) = &r.recommended {
        let _ = writeln!(
            s,
            "\nRecommended linear contender (most seeds keeping both promises summed over the checkpoints): **{name}**."
        );
        if let Some(c) = r.contenders.iter().find(|c| &c.name == name) {
            s.push_str(&targets(c, out.cost.iter().find(|k| &k.name == name)));
        }
    }
    s
}

/// Issue 25's targets for the recommended contender, each with the figure reached.
fn targets(c: &ContenderResult, cost: Option<&Cost>) -> String {
    let mut s = String::from("\n| target (issue 25) | reached | met |\n|---|---|---|\n");
    let mut row = |what: &str, reached: String, met: Option<bool>| {
        let m = match met {
            Some(true) => "yes",
            Some(false) => "no",
            None => "not measured",
        };
        let _ = writeln!(s, "| {what} | {reached} | {m} |");
    };
    let at = |n: u32| c.at(n).map(|k| k.both());
    let cell = |x: Option<f64>| x.map_or("—".into(), pct);
    row("≥ 90 % keep both promises after 50 trials", cell(at(50)), at(50).map(|x| x >= 0.9));
    let later = [at(100), at(150)];
    row(
        "and keep it at 100 and 150 trials",
        format!("{} / {}", cell(later[0]), cell(later[1])),
        later.iter().all(Option::is_some).then(|| later.iter().all(|x| x.is_some_and(|x| x >= 0.9))),
    );
    row("moonshot: ≥ 90 % after 25 trials", cell(at(25)), at(25).map(|x| x >= 0.9));
    row(
        "Fig. 8: 36 mm overcome by ≥ 95 % from ≤ 6 trials on",
        c.fig8.first_95.map_or("not reached".into(), |k| format!("from trial {k}")),
        Some(c.fig8.first_95.is_some_and(|k| k <= 6)),
    );
    row(
        "seed groups within 10 points of group 1",
        format!("{:.0} points", 100.0 * c.group_spread()),
        c.groups_within_tolerance(),
    );
    if let Some(k) = cost {
        row("agent cost ≤ 2 µs per heel strike", format!("{:.0} ns", k.ns_per_strike), Some(k.ns_per_strike <= 2000.0));
    }
    s
}
