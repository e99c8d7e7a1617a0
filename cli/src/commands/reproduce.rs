//! `biped reproduce --out DIR`: everything of the paper in one run — plant figures, PD
//! tolerance, the learning experiments, the test scenario, the 40 mm question — written as
//! figures (SVG), data (CSV/JSON), `REPORT.md` and `summary.json`.

use crate::error::CliError;
use crate::figures::{fig4, fig5, learning};
use crate::output::{ensure_dir, write_file, Global};
use biped_core::analysis::{grid, PAPER_HEIGHTS};
use biped_core::reproduction::{explore_off, mm, reproduce, Claim, ReproduceOptions, Reproduction};
use clap::Args;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Flags of `reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output folder (created if missing).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Base seed of every experiment.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Experiments per learning figure (paper: 20).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub experiments: u32,
    /// Trials per experiment of both learning figures (paper: 20 for Fig. 8 and 150 for Fig. 9;
    /// exploration then stops after the same fraction: 15/20 and 130/150).
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub trials: Option<u32>,
    /// Grid points per axis of the Fig. 4 map.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u64).range(2..=400))]
    pub map_steps: u64,
    /// Experiments per variant of the 40 mm question.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub variant_experiments: u32,
}

/// Runs the reproduction and writes the report.
pub fn run(args: &ReproduceArgs, global: &Global) -> Result<(), CliError> {
    let options = ReproduceOptions {
        seed: args.seed,
        experiments: args.experiments,
        trials_fixed: args.trials.unwrap_or(20),
        trials_random: args.trials.unwrap_or(150),
        map_steps: args.map_steps as usize,
        variant_experiments: args.variant_experiments,
    };
    ensure_dir(&args.out)?;
    let start = Instant::now();
    let bar = crate::progress::bar(7, "reproduce", global.hide_progress());
    let mut first = true;
    let quiet = global.hide_progress() || global.json;
    let rep = reproduce(&options, &mut |phase| {
        if !first {
            bar.inc(1);
        }
        first = false;
        bar.set_message(phase.to_string());
        if quiet {
            return;
        }
        if bar.is_hidden() {
            eprintln!("[{:6.1} s] {phase}", start.elapsed().as_secs_f64());
        }
    })
    .map_err(|e| CliError::Runtime(format!("reproduction failed: {e}")))?;
    bar.finish_and_clear();
    let compute = start.elapsed().as_secs_f64();
    let files = write_all(&args.out, &rep)?;
    let total = start.elapsed().as_secs_f64();
    let report = report_markdown(&rep, compute, total);
    write_file(&args.out.join("REPORT.md"), &report)?;
    let summary = serde_json::to_string_pretty(&rep.claims).map_err(|e| CliError::Runtime(e.to_string()))?;
    write_file(&args.out.join("summary.json"), &summary)?;
    let held = rep.claims.iter().filter(|c| c.holds).count();
    crate::output::emit(
        global,
        &serde_json::json!({
            "out": args.out.display().to_string(),
            "claims": rep.claims,
            "claims_holding": held,
            "seconds": total,
            "files": files.len() + 2,
        }),
        || {
            format!(
                "{held} of {} claims hold; report {} ({} files) in {total:.1} s\n",
                rep.claims.len(),
                args.out.join("REPORT.md").display(),
                files.len() + 2
            )
        },
    )
}

fn write_all(dir: &Path, rep: &Reproduction) -> Result<Vec<PathBuf>, CliError> {
    let mut files = Vec::new();
    let kps = grid(0.5, 20.0, rep.options.map_steps);
    let kds = grid(0.05, 2.0, rep.options.map_steps);
    files.extend(fig4::write(dir, &rep.map, &rep.map_phi_d, &kps, &kds, (rep.config.pd.kp, rep.config.pd.kd))?);
    let stride = fig5::stride(&rep.config, &rep.cycle, 0.002)?;
    files.extend(fig5::write(dir, &stride)?);
    let off8 = explore_off(rep.options.trials_fixed, 15, 20);
    let off9 = explore_off(rep.options.trials_random, 130, 150);
    files.extend(learning::write_curve(
        dir,
        "fig8",
        "Fig. 8: performance P for a 36 mm step-down",
        &rep.fixed,
        &rep.fixed_baseline,
        off8,
    )?);
    files.extend(learning::write_curve(
        dir,
        "fig9",
        "Fig. 9: performance P for random step-downs 12–40 mm",
        &rep.random,
        &rep.random_baseline,
        off9,
    )?);
    let sc = biped_core::experiments::Scenario::default();
    let drops: Vec<f64> = (0..sc.heights.len()).map(|i| sc.first + sc.interval * i as f64).collect();
    files.extend(learning::write_scenario(dir, &rep.scenario, &rep.scenario_pd, &drops)?);
    files.extend(learning::write_policy(dir, "policy_scenario", &rep.scenario_policy, &rep.config.learning)?);
    for run in &rep.random.runs {
        let path = dir.join(format!("q_table_fig9_experiment_{:02}.json", run.index + 1));
        let text = run.q.to_json().map_err(|e| CliError::Runtime(e.to_string()))?;
        files.push(write_file(&path, &text)?);
    }
    files.extend(learning::write_variants(dir, &rep.variants)?);
    let full = serde_json::to_string(rep).map_err(|e| CliError::Runtime(e.to_string()))?;
    files.push(write_file(&dir.join("reproduction.json"), &full)?);
    Ok(files)
}

fn claims_table(claims: &[Claim]) -> String {
    let mut s = String::from("| claim of the paper | paper | ours | holds |\n|---|---|---|---|\n");
    for c in claims {
        let _ = writeln!(s, "| {} | {} | {} | {} |", c.claim, c.paper, c.ours, if c.holds { "yes" } else { "**no**" });
    }
    s
}

/// The report: claims first, then each figure with its numbers, the 40 mm question and the
/// assumptions where the paper is silent.
pub fn report_markdown(r: &Reproduction, compute: f64, total: f64) -> String {
    let mut s = String::new();
    let c = &r.cycle;
    let o = &r.options;
    let _ = writeln!(s, "# Reproduction report: RL control of a dynamic biped on step-downs\n");
    let _ = writeln!(
        s,
        "Produced by `biped reproduce` (seed {}, {} experiments, {} / {} trials, Fig. 4 grid {}×{}, {} experiments per variant) in {total:.1} s wall ({compute:.1} s computing).\n",
        o.seed, o.experiments, o.trials_fixed, o.trials_random, o.map_steps, o.map_steps, o.variant_experiments
    );
    let held = r.claims.iter().filter(|c| c.holds).count();
    let _ = writeln!(s, "## Claims: {held} of {} hold\n\n{}", r.claims.len(), claims_table(&r.claims));
    let _ = writeln!(s, "The same table is in `summary.json` (`claim`, `paper`, `ours`, `holds`).\n");

    let _ = writeln!(s, "## Phase times\n\n| phase | seconds |\n|---|---|");
    for p in &r.timings {
        let _ = writeln!(s, "| {} | {:.2} |", p.phase, p.seconds);
    }
    let _ = writeln!(s, "| writing figures and data | {:.2} |\n", total - compute);

    let _ = writeln!(s, "## The plant and the PD gait (Figs. 4 and 5)\n");
    let _ = writeln!(
        s,
        "Limit cycle just after heel strike: q1 = {:.4} rad, q1' = ω*_st = {:.4} rad/s, q2' = {:.4} rad/s; step period {:.3} s, step length {:.3} m, speed {:.3} m/s; Floquet moduli {}; hip work {:.2} J/m (cost of transport {:.3}); friction needed {:.2}; scuffing depth {:.1} mm (ignored, as in the paper's knee-less abstraction).\n",
        c.section[0],
        c.omega_st,
        c.section[2],
        c.period,
        c.step_length,
        c.speed,
        c.floquet_moduli.iter().map(|m| format!("{m:.3}")).collect::<Vec<_>>().join(", "),
        c.hip_work_per_metre,
        c.cost_of_transport,
        c.friction_needed,
        c.scuff_depth * 1e3
    );
    let stable: Vec<String> = r
        .map_phi_d
        .iter()
        .map(|phi| {
            let pts: Vec<_> = r.map.iter().filter(|p| p.phi_d == *phi).collect();
            let n = pts.iter().filter(|p| p.stable).count();
            format!("φ_d = {phi}: {n} of {} grid points stable", pts.len())
        })
        .collect();
    let _ = writeln!(s, "![Fig. 4](fig4.svg)\n\n{}.\n\n![Fig. 5](fig5.svg)\n", stable.join("; "));

    let _ = writeln!(s, "## PD step-down tolerance\n");
    let _ = writeln!(s, "Bisection (0.5 mm): the PD controller alone survives up to **{}**.\n", mm(r.pd_tolerance));
    let _ = writeln!(s, "| step-down | back on the limit cycle | failure |\n|---|---|---|");
    for (i, h) in PAPER_HEIGHTS.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            mm(*h),
            r.pd_heights.survived[i],
            r.pd_heights.failures[i].map_or("–".into(), |f| format!("{f:?}"))
        );
    }
    let _ = writeln!(s);

    let f = &r.fixed;
    let n8 = f.mean.len();
    let off8 = explore_off(o.trials_fixed, 15, 20) as usize;
    let _ = writeln!(s, "## Fig. 8: a fixed 36 mm step-down\n\n![Fig. 8](fig8.svg)\n");
    let _ = writeln!(
        s,
        "P in trial 1: {:.2} (PD alone {:.2}); mean P with exploration off (trials {}–{}): {:.2}; experiments that fell: {:.0} % in trial 1, {:.1} % of the greedy trials.\n",
        f.mean[0],
        r.fixed_baseline.mean[0],
        off8 + 1,
        n8,
        f.mean_over(off8, n8),
        100.0 * f.fell_fraction[0],
        100.0 * f.fell_over(off8, n8)
    );
    let rr = &r.random;
    let n9 = rr.mean.len();
    let off9 = explore_off(o.trials_random, 130, 150) as usize;
    let _ = writeln!(s, "## Fig. 9: random step-downs from {{12, 16, …, 40}} mm\n\n![Fig. 9](fig9.svg)\n");
    let _ = writeln!(
        s,
        "Mean P over trials 1–20: {:.2}; over the greedy trials {}–{}: {:.2} (PD alone {:.2}); {:.1} % of the greedy trials fell.\n",
        rr.mean_over(0, 20),
        off9 + 1,
        n9,
        rr.mean_over(off9, n9),
        r.random_baseline.mean_over(off9, n9),
        100.0 * rr.fell_over(off9, n9)
    );

    let sc = &r.scenario;
    let _ = writeln!(s, "## Test scenario (Figs. 10–12)\n\n![Figs. 10-12](fig10_12.svg)\n");
    let _ = writeln!(
        s,
        "The paper says \"16 steps\" with heights 12 → 40 mm by 2 mm (that is 15 heights), the first at t = 2 s and \"the subsequent 13\" every 2 s. We take the heights as the definition: **15 step-downs at t = 2, 4, …, 30 s**, each applied to the first landing after its time, then 4 s more walking.\n"
    );
    let _ = writeln!(
        s,
        "Policy: the Fig. 9 experiment whose greedy policy walks on after the most paper heights (experiment {}; survives without a fall: {}; back on the cycle: {}). It met {} of {} step-downs{}. PD alone met {}{}. Of all {} Fig. 9 policies, {} walk the whole scenario.\n",
        r.scenario_policy_index + 1,
        r.scenario_policy_check.walked_on.iter().filter(|x| **x).count(),
        r.scenario_policy_check.survived.iter().filter(|x| **x).count(),
        sc.drops_met,
        sc.drops_total,
        sc.fall.map_or(" and walked to the end".into(), |(t, k)| format!(" and fell ({k:?}) at t = {t:.2} s")),
        r.scenario_pd.drops_met,
        r.scenario_pd.fall.map_or(" and walked to the end".into(), |(t, k)| format!(" and fell ({k:?}) at t = {t:.2} s")),
        rr.runs.len(),
        r.scenario_passes
    );
    let _ = writeln!(s, "Greedy policy of that experiment (`policy_scenario.json`, all Q-tables `q_table_fig9_experiment_*.json`):\n\n![policy](policy_scenario.svg)\n");

    let _ = writeln!(s, "## Natural gait and energy\n");
    let _ = writeln!(
        s,
        "On a flat floor the learned controller never acts (ω_dv stays below the 0.1 rad/s trigger: {} actions in 20 s), so the gait is the PD gait bit for bit: hip work {:.3} J/m with and {:.3} J/m without learning. During the test scenario the learned controller spends {:.3} J/m (it walked {:.2} m).\n",
        r.flat_learned.actions,
        r.flat_learned.work_per_metre(),
        r.flat_pd.work_per_metre(),
        sc.work_per_metre(),
        sc.distance
    );

    let _ = writeln!(s, "## The 40 mm question\n\n![variants](forty_mm_question.svg)\n");
    let _ = writeln!(
        s,
        "Each variant trains {} experiments with the Fig. 9 protocol; each experiment's greedy policy is then tried on every step-down from 1 to 60 mm (1 mm steps). The *no-fall ceiling* is the largest height up to which every height is walked without a fall (within the trial's 200-step cap); the *cycle ceiling* also requires the return to the nominal cycle (10 steps with |ω_dv| < 0.1). The hand feedback rule φ_act = round(clip(1.25 (ω_dv − 0.1), 0, 2)) reaches **{}** (cycle ceiling).\n",
        o.variant_experiments,
        mm(r.rule_ceiling)
    );
    let _ = writeln!(s, "| # | variant | PD alone | greedy P | greedy trials fell | no-fall ceiling median / best | cycle ceiling median / best | policies overcoming all of 12–40 mm | policies walking the scenario |\n|---|---|---|---|---|---|---|---|---|");
    for (i, v) in r.variants.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {} — {} | {} | {:.2} | {:.0} % | {} / {} | {} / {} | {} | {} |",
            i + 1,
            v.name,
            v.description,
            mm(v.pd_tolerance),
            v.greedy_p,
            100.0 * v.greedy_fell,
            mm(v.median_ceiling_no_fall),
            mm(v.best_ceiling_no_fall),
            mm(v.median_ceiling),
            mm(v.best_ceiling),
            v.all_paper_heights,
            v.scenario_passes
        );
    }
    let _ = writeln!(s, "\nWhere the greedy policies fall on the paper's heights (failure kind, step after the landing on the lower floor: 0 = the landing step itself, 1 = the next step, …; count over all experiments and heights):\n");
    for v in &r.variants {
        let falls: Vec<String> = v.falls.iter().map(|(k, st, n)| format!("{k} at step +{st}: {n}")).collect();
        let _ =
            writeln!(s, "* {}: {}", v.name, if falls.is_empty() { "no falls".to_string() } else { falls.join(", ") });
    }
    let _ = writeln!(s, "\n{}", FORTY_MM_DISCUSSION);
    let _ = writeln!(s, "## Assumptions where the paper is silent\n\n{}", ASSUMPTIONS);
    s
}

const FORTY_MM_DISCUSSION: &str = "\
Why the learned policies fall short of the paper's 40 mm, and what we found:

* **The physics allows 40 mm.** A single pulse of 1.1–1.3 rad right after the landing rescues 36 and
  40 mm, and the hand feedback rule above rescues everything up to about 41 mm: the limit is in
  what tabular Sarsa(λ) finds in 150 trials, not in the walker.
* **Non-convergence is rewarded.** The reward 5 − φ_act − ω_dv stays positive while the walker
  settles into another, pulsed gait with ω_dv ≈ 0.3–0.4 rad/s (the agent pulses every step). Such
  a gait does not fall, so it scores well, but it never returns to the nominal cycle. This is why
  the cycle ceilings are near 0 mm: even a 2–3 mm step-down, which PD alone absorbs, makes ω_dv
  cross the 0.1 rad/s trigger in the next steps, and the greedy policy then drives the walker into
  the pulsed gait.
* **Narrow action windows and bin aliasing.** Only 1–4 of the 21 actions rescue 28–40 mm, and
  several heights share an ω_dv interval (e.g. 34/32 and 38/36 mm), so one Q-row must serve two
  situations that need different pulses.
* **Variants.** A shorter pulse (0.05 s) or a lower discount changes little; holding the pulse
  until the next heel strike, or a longer pulse, makes learning fail; γ = 0.99 learns too slowly in
  150 trials. Preset B/C (other mass distribution and gains, still meeting the PD-only fact) reach
  the highest single ceilings. The faithful choices stay the defaults; the variants are presets
  (`--preset b|c`) and flags.
* **The test scenario.** With this gait (largest Floquet multiplier 0.77, about 5 steps per 2 s) the
  walker has not settled before the next drop; even the hand rule can fail there. The paper's
  scenario is therefore the hardest claim to reproduce.
";

const ASSUMPTIONS: &str = "\
* Leg centre of mass 0.11 m below the hip and a 2.75 kg hip mass (the paper gives only leg length,
  foot radius, leg mass and inertia); PD gains kp = 3 N·m/rad, kd = 0.3 N·m·s/rad at φ_d = 0.5 rad,
  found by `biped calibrate` so that PD alone survives 12 mm but none of 16–40 mm, inside Fig. 4's
  stable region.
* Heel strike: the first downward crossing of the landing floor by the swing sole while the hip
  angle exceeds 0.1 rad; mid-swing scuffing of the knee-less model is ignored (an option makes it a
  failure). Impacts are plastic with both angular momenta conserved.
* Failures: stance rate reversing (fell backward), stance angle beyond 1.2 rad or no heel strike
  within 3 s (fell forward), vertical contact force turning negative (flight, the paper's
  \"running\").
* Learning: discount γ = 0.9 (not given); the pulse is rectangular, 0.1 s from the heel strike; the
  agent neither acts nor learns while ω_dv ≤ 0.1 rad/s, and a pending transition is closed at the
  next decision with the reward of the step after its action, by −100 on a failure, or at
  convergence; greedy ties are broken at random by the agent's seeded generator.
* Trials start on the nominal limit cycle just after a heel strike; the third landing meets the
  lowered floor; a trial ends on a failure, after 10 consecutive steps with |ω_dv| < 0.1 rad/s, or
  after 200 steps (counted as not fallen). P is the mean reward per step over all steps of the trial
  including the failing one.
* The action unit (the paper prints rad/s) is rad: φ_act is added to the set-point angle.
* The policy of the test scenario is the Fig. 9 experiment whose greedy policy walks on after most of
  the paper's heights (the paper used \"one of the experiments\").
";
