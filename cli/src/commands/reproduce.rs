//! `biped reproduce --out DIR`: everything of the paper in one run — plant figures, PD
//! tolerance, the learning experiments, the test scenario, the 40 mm question — written as
//! figures (SVG), data (CSV/JSON), `REPORT.md` and `summary.json`.

use crate::commands::terrain::{markdown_body, TerrainReport};
use crate::error::CliError;
use crate::figures::{fig4, fig5, learning};
use crate::output::{ensure_dir, write_file, Global};
use crate::paper::reproduction::{explore_off, mm, reproduce, Claim, Column, ReproduceOptions, Reproduction};
use biped_core::physics::walker::FailureKind;
use biped_core::study::analysis::{grid, PAPER_HEIGHTS};
use biped_core::util::files::{read_text, FileKind};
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
    /// Experiments per variant of the learning study.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub variant_experiments: u32,
    /// A `terrain.json` written by `biped terrain --out DIR`: REPORT.md gets the section "Uneven
    /// floors (beyond the paper)" with its ceilings and figures (summary.json stays the claim table).
    #[arg(long, value_name = "FILE")]
    pub terrain: Option<PathBuf>,
}

/// The uneven-floor results of a `biped terrain` run, as `reproduce --terrain` quotes them.
struct TerrainInput {
    /// The report read from the file.
    report: TerrainReport,
    /// The folder of the file relative to the output folder, `/`-separated (empty: the same).
    folder: String,
    /// The figures found beside the file, by name.
    figures: Vec<&'static str>,
}

/// The figures `biped terrain --out` writes beside terrain.json, with their alt texts.
const TERRAIN_FIGURES: [(&str, &str); 3] = [
    ("terrain_mfpt.svg", "MFPT on rough floors"),
    ("terrain_ceiling.svg", "rough-floor ceilings"),
    ("terrain_walk.svg", "a walk over a rough floor"),
];

/// Reads `--terrain FILE` (bounded read): a usage error when it is missing, too large or not a
/// `biped terrain` report.
fn read_terrain(path: &Path) -> Result<TerrainReport, CliError> {
    let text = read_text(path, FileKind::Study).map_err(|e| CliError::Usage(format!("--terrain: {e}")))?;
    let report: TerrainReport = serde_json::from_str(&text).map_err(|e| {
        CliError::Usage(format!("--terrain `{}`: not a terrain.json of `biped terrain`: {e}", path.display()))
    })?;
    if report.controllers.is_empty() {
        return Err(CliError::Usage(format!("--terrain `{}`: the report has no controllers", path.display())));
    }
    Ok(report)
}

/// The terrain report of `path` as the report in `out` (an existing folder) links it.
fn terrain_input(report: TerrainReport, path: &Path, out: &Path) -> TerrainInput {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let figures = TERRAIN_FIGURES.iter().filter(|(f, _)| dir.join(f).is_file()).map(|(f, _)| *f).collect();
    TerrainInput { folder: relative_folder(dir, out), report, figures }
}

/// `dir` relative to `base` (both made absolute), `/`-separated; `dir` itself when no relative
/// path exists (another drive).
fn relative_folder(dir: &Path, base: &Path) -> String {
    let absolute = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (dir, base) = (absolute(dir), absolute(base));
    let (d, b): (Vec<_>, Vec<_>) = (dir.components().collect(), base.components().collect());
    let common = d.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return dir.display().to_string();
    }
    let up = std::iter::repeat_n("..".to_string(), b.len() - common);
    let down = d[common..].iter().map(|c| c.as_os_str().to_string_lossy().into_owned());
    up.chain(down).collect::<Vec<_>>().join("/")
}

/// `name` inside the terrain folder, as a Markdown link target.
fn in_folder(folder: &str, name: &str) -> String {
    if folder.is_empty() {
        name.to_string()
    } else {
        format!("{folder}/{name}")
    }
}

/// The section "Uneven floors (beyond the paper)": the terrain command's own Markdown under this
/// report's heading, with its figures linked.
fn terrain_section(t: &TerrainInput) -> String {
    let mut s = String::from("## Uneven floors (beyond the paper)\n\n");
    let _ = writeln!(
        s,
        "From `{}`, written by `biped terrain` (its own report: `{}`): PD alone and the learned policies (the shipped ones, unless that run was given other Q-tables) on the paper walker and the recommended preset — single step-downs and step-ups under both contact rules, the slope range of the nominal gait, and first-passage times and the ceiling on seeded rough floors.\n",
        in_folder(&t.folder, "terrain.json"),
        in_folder(&t.folder, "terrain.md")
    );
    for (file, alt) in TERRAIN_FIGURES.iter().filter(|(f, _)| t.figures.contains(f)) {
        let _ = writeln!(s, "![{alt}]({})\n", in_folder(&t.folder, file));
    }
    s.push_str(&markdown_body(&t.report));
    s.push('\n');
    s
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
    // A bad --terrain file stops the run before anything is written or computed.
    let terrain = args.terrain.as_deref().map(|p| read_terrain(p).map(|r| (r, p))).transpose()?;
    ensure_dir(&args.out)?;
    let terrain = terrain.map(|(r, p)| terrain_input(r, p, &args.out));
    let start = Instant::now();
    let bar = crate::progress::bar(3, "reproduce", global.hide_progress());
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
    let report = report_markdown(&rep, compute, total, terrain.as_ref().map(terrain_section).as_deref());
    write_file(&args.out.join("REPORT.md"), &report)?;
    // The claim table, one shape with or without --terrain (whose numbers are in terrain.json).
    let summary = serde_json::to_string_pretty(&rep.claims).map_err(|e| CliError::Runtime(e.to_string()))?;
    write_file(&args.out.join("summary.json"), &summary)?;
    let held = rep.claims.iter().filter(|c| c.holds).count();
    let held_rec = rep.claims.iter().filter(|c| c.recommended_holds).count();
    crate::output::emit(
        global,
        &serde_json::json!({
            "out": args.out.display().to_string(),
            "claims": rep.claims,
            "claims_holding": held,
            "claims_holding_recommended": held_rec,
            "recommended": rep.recommended.name,
            "seconds": total,
            "files": files.len() + 2,
        }),
        || {
            format!(
                "{held} of {} claims hold faithfully, {held_rec} with the recommended variant `{}`; report {} ({} files) in {total:.1} s\n",
                rep.claims.len(),
                rep.recommended.name,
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
    for (prefix, col) in [("", &rep.faithful), ("recommended_", &rep.recommended)] {
        files.extend(write_column(dir, prefix, col, &rep.options)?);
    }
    files.extend(learning::write_study(dir, &rep.study)?);
    let full = serde_json::to_string(rep).map_err(|e| CliError::Runtime(e.to_string()))?;
    files.push(write_file(&dir.join("reproduction.json"), &full)?);
    Ok(files)
}

/// Figs. 8–12, the scenario policy and every Fig. 9 Q-table of one column.
fn write_column(dir: &Path, prefix: &str, col: &Column, o: &ReproduceOptions) -> Result<Vec<PathBuf>, CliError> {
    let mut files = Vec::new();
    let label = if prefix.is_empty() { "faithful" } else { "recommended" };
    files.extend(learning::write_curve(
        dir,
        &format!("{prefix}fig8"),
        &format!("Fig. 8 ({label}): performance P for a 36 mm step-down"),
        &col.fixed,
        &col.fixed_baseline,
        explore_off(o.trials_fixed, 15, 20),
    )?);
    files.extend(learning::write_curve(
        dir,
        &format!("{prefix}fig9"),
        &format!("Fig. 9 ({label}): performance P for random step-downs"),
        &col.random,
        &col.random_baseline,
        explore_off(o.trials_random, 130, 150),
    )?);
    let sc = biped_core::study::experiments::Scenario::default();
    let drops: Vec<f64> = (0..sc.heights.len()).map(|i| sc.first + sc.interval * i as f64).collect();
    files.extend(learning::write_scenario(dir, prefix, &col.scenario, &col.scenario_pd, &drops)?);
    files.extend(learning::write_policy(
        dir,
        &format!("{prefix}policy_scenario"),
        &col.scenario_policy,
        &col.config.learning,
    )?);
    for run in &col.random.runs {
        let path = dir.join(format!("{prefix}q_table_fig9_experiment_{:02}.json", run.index + 1));
        let text = run.q.to_json().map_err(|e| CliError::Runtime(e.to_string()))?;
        files.push(write_file(&path, &text)?);
    }
    Ok(files)
}

/// Text for a Markdown table cell (a `|` would end the cell).
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "**no**"
    }
}

fn claims_table(claims: &[Claim], recommended: &str) -> String {
    let mut s = format!(
        "| claim of the paper | paper (and our criterion) | faithful | holds | recommended (`{recommended}`) | holds |\n|---|---|---|---|---|---|\n"
    );
    for c in claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            cell(&c.claim),
            cell(&c.paper),
            cell(&c.ours),
            yes(c.holds),
            cell(&c.recommended),
            yes(c.recommended_holds)
        );
    }
    s
}

/// The section of one column: Figs. 8, 9 and the scenario with their numbers.
fn column_section(s: &mut String, prefix: &str, col: &Column, o: &ReproduceOptions) {
    let f = &col.fixed;
    let n8 = f.mean.len();
    let off8 = explore_off(o.trials_fixed, 15, 20) as usize;
    let _ = writeln!(s, "### Fig. 8: a fixed 36 mm step-down\n\n![Fig. 8]({prefix}fig8.svg)\n");
    let _ = writeln!(
        s,
        "P in trial 1: {:.2} (PD alone {:.2}); mean P with exploration off (trials {}–{}): {:.2}; experiments that fell: {:.0} % in trial 1, {:.1} % of the greedy trials.\n",
        f.mean[0],
        col.fixed_baseline.mean[0],
        off8 + 1,
        n8,
        f.mean_over(off8, n8),
        100.0 * f.fell_fraction[0],
        100.0 * f.fell_over(off8, n8)
    );
    let rr = &col.random;
    let n9 = rr.mean.len();
    let off9 = explore_off(o.trials_random, 130, 150) as usize;
    let t = &col.config.trial;
    let protocol = if t.drops_per_trial > 1 {
        format!(
            "{} chained drops per trial, each scheduled {:.1}–{:.1} s after the previous landing",
            t.drops_per_trial, t.drop_gap_min, t.drop_gap_max
        )
    } else {
        "one drop per trial".to_string()
    };
    let _ = writeln!(
        s,
        "### Fig. 9: random step-downs ({} heights {}–{}, {protocol})\n\n![Fig. 9]({prefix}fig9.svg)\n",
        col.heights.len(),
        mm(col.heights.first().copied().unwrap_or(0.0)),
        mm(col.heights.last().copied().unwrap_or(0.0)),
    );
    let _ = writeln!(
        s,
        "Mean P over trials 1–20: {:.2}; over the greedy trials {}–{}: {:.2} (PD alone {:.2}); {:.1} % of the greedy trials fell.\n",
        rr.mean_over(0, 20),
        off9 + 1,
        n9,
        rr.mean_over(off9, n9),
        col.random_baseline.mean_over(off9, n9),
        100.0 * rr.fell_over(off9, n9)
    );
    let sc = &col.scenario;
    let fate = |r: &biped_core::study::experiments::ScenarioResult| {
        r.fall.map_or(" and walked to the end".into(), |(t, k)| format!(" and fell ({}) at t = {t:.2} s", k.name()))
    };
    let _ = writeln!(s, "### Test scenario (Figs. 10–12)\n\n![Figs. 10-12]({prefix}fig10_12.svg)\n");
    let _ = writeln!(
        s,
        "Policy: the Fig. 9 experiment whose greedy policy walks on after the most paper heights (experiment {}; survives without a fall: {} of 8; back on the cycle: {} of 8). It met {} of {} step-downs{}. PD alone met {}{}. Of all {} Fig. 9 policies, {} walk the whole scenario and {} overcome every step-down from 1 to 40 mm (1 mm steps) and return to the cycle.\n",
        col.scenario_policy_index + 1,
        col.scenario_policy_check.walked_on.iter().filter(|x| **x).count(),
        col.scenario_policy_check.survived.iter().filter(|x| **x).count(),
        sc.drops_met,
        sc.drops_total,
        fate(sc),
        col.scenario_pd.drops_met,
        fate(&col.scenario_pd),
        rr.runs.len(),
        col.scenario_passes,
        col.all_heights_passes
    );
    let (hs, wl, wp) = &col.disturbed_energy;
    let _ = writeln!(
        s,
        "Energy: on a flat floor the policy acted {} times in 20 s (hip work {:.3} J/m learned, {:.3} J/m PD alone). On the {} single step-downs that both overcome, the mean hip work is {:.3} J/m learned and {:.3} J/m PD alone; in the test scenario the learned controller spends {:.3} J/m over {:.2} m.\n",
        col.flat_learned.actions,
        col.flat_learned.work_per_metre(),
        col.flat_pd.work_per_metre(),
        hs.len(),
        wl,
        wp,
        sc.work_per_metre(),
        sc.distance
    );
    let _ = writeln!(
        s,
        "Greedy policy of that experiment (`{prefix}policy_scenario.json`, all Q-tables `{prefix}q_table_fig9_experiment_*.json`):\n\n![policy]({prefix}policy_scenario.svg)\n"
    );
}

/// The report: claims first, then each figure with its numbers, the learning study, the
/// `terrain` section when given (Markdown with its heading) and the assumptions where the paper
/// is silent.
pub fn report_markdown(r: &Reproduction, compute: f64, total: f64, terrain: Option<&str>) -> String {
    let mut s = String::new();
    let c = &r.cycle;
    let o = &r.options;
    let rec = &r.recommended;
    let _ = writeln!(s, "# Reproduction report: RL control of a dynamic biped on step-downs\n");
    let _ = writeln!(
        s,
        "Produced by `biped reproduce` (seed {}, {} experiments, {} / {} trials, Fig. 4 grid {}×{}, {} experiments per study variant) in {total:.1} s wall ({compute:.1} s computing).\n",
        o.seed, o.experiments, o.trials_fixed, o.trials_random, o.map_steps, o.map_steps, o.variant_experiments
    );
    let held = r.claims.iter().filter(|c| c.holds).count();
    let held_rec = r.claims.iter().filter(|c| c.recommended_holds).count();
    let _ = writeln!(
        s,
        "## Claims: {held} of {n} hold faithfully, {held_rec} of {n} with the recommended variant\n\n{}",
        claims_table(&r.claims, &rec.name),
        n = r.claims.len()
    );
    let _ = writeln!(
        s,
        "*Faithful*: the paper's open choices read literally (model notes defaults). *Recommended*: the variant of the learning study below chosen by its rule — it keeps every promise (≤ 2 % greedy falls, ≥ 90 % of the policies overcome 1–40 mm and walk the scenario) with the most policies doing both, ties to fewer greedy falls; when no variant keeps every promise, the one closest by the same order. The same table is in `summary.json`.\n"
    );
    let _ = writeln!(
        s,
        "The scenario, flat-floor and energy rows use one policy per column. Faithful: {} (experiment {}). Recommended: {} (experiment {}).\n",
        r.faithful.selection,
        r.faithful.scenario_policy_index + 1,
        rec.selection,
        rec.scenario_policy_index + 1
    );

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
    let gains: Vec<String> = r
        .map_gain
        .iter()
        .map(|g| {
            format!(
                "φ_d = {}: {} stable by continuation from converged neighbours, {} from the fixed start guesses alone ({} gained, {} lost)",
                g.phi_d, g.stable_continuation, g.stable_fixed_guesses, g.gained, g.lost
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "![Fig. 4](fig4.svg)\n\n{}.\n\nThe map continues each gait from its converged neighbours across the grid: {}.\n\n![Fig. 5](fig5.svg)\n",
        stable.join("; "),
        gains.join("; ")
    );

    let _ = writeln!(s, "## PD step-down tolerance\n");
    let f = &r.faithful;
    let _ = writeln!(
        s,
        "Bisection (0.5 mm): the PD controller alone survives up to **{}** (recommended variant's walker: {}).\n",
        mm(f.pd_tolerance),
        mm(rec.pd_tolerance)
    );
    let _ = writeln!(s, "| step-down | back on the limit cycle (faithful) | failure | recommended walker | failure |\n|---|---|---|---|---|");
    for (i, h) in PAPER_HEIGHTS.iter().enumerate() {
        let kind = |k: Option<biped_core::physics::walker::FailureKind>| k.map_or("–", FailureKind::name);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            mm(*h),
            f.pd_heights.survived[i],
            kind(f.pd_heights.failures[i]),
            rec.pd_heights.survived[i],
            kind(rec.pd_heights.failures[i])
        );
    }
    let _ = writeln!(s);

    let _ = writeln!(s, "## Learning, faithful reading\n");
    column_section(&mut s, "", &r.faithful, o);
    let _ = writeln!(s, "## Learning, recommended variant `{}`\n", rec.name);
    column_section(&mut s, "recommended_", rec, o);

    let _ = writeln!(s, "## The learning study (the 40 mm question)\n\n![study](learning_study.svg)\n");
    let _ = writeln!(
        s,
        "Each variant trains {} experiments with the Fig. 9 protocol of its training heights ({} trials, exploration off after {}); each experiment's greedy policy is then tried on every step-down from 1 to 50 mm (1 mm steps) and on the test scenario. The *cycle ceiling* is the largest height up to which every height is overcome with a return to the nominal cycle (10 steps with |ω_dv| < 0.1 within 200 steps); *no-fall* only asks for no fall. The hand feedback rule φ_act = round(clip(1.25 (ω_dv − 0.1), 0, 2)) reaches **{}** on the faithful walker. The full grid, with seeds as a dimension, is `biped learning-study`.\n",
        o.variant_experiments,
        o.trials_random,
        explore_off(o.trials_random, 130, 150),
        mm(r.rule_ceiling)
    );
    let _ = writeln!(s, "| # | variant | PD alone | early P | greedy P | greedy trials fell | cycle ceiling median / best | no-fall ceiling median | overcome 1–40 mm | walk the scenario | both |\n|---|---|---|---|---|---|---|---|---|---|---|");
    for (i, v) in r.study.iter().enumerate() {
        let mark = if i == r.recommended_index { " **(recommended)**" } else { "" };
        let _ = writeln!(
            s,
            "| {} | `{}`{mark} — {} | {} | {:.2} | {:.2} | {:.1} % | {} / {} | {} | {}/{n} | {}/{n} | {}/{n} |",
            i + 1,
            v.name,
            cell(&v.description),
            mm(v.pd_tolerance),
            v.early_p,
            v.greedy_p,
            100.0 * v.greedy_fell,
            mm(v.median_ceiling),
            mm(v.best_ceiling),
            mm(v.median_ceiling_no_fall),
            v.all_heights_to_40,
            v.scenario_passes,
            v.both,
            n = v.experiments
        );
    }
    let _ = writeln!(s, "\nWhere the greedy policies fall on the paper's heights (failure kind, step after the landing on the lower floor: 0 = the landing step itself, 1 = the next step, …; count over all experiments and heights):\n");
    for v in &r.study {
        let falls: Vec<String> = v.falls.iter().map(|(k, st, n)| format!("{k} at step +{st}: {n}")).collect();
        let _ =
            writeln!(s, "* {}: {}", v.name, if falls.is_empty() { "no falls".to_string() } else { falls.join(", ") });
    }
    let _ = writeln!(s, "\n{}", study_reading(r));
    if let Some(section) = terrain {
        s.push_str(section);
    }
    let _ = writeln!(s, "## Assumptions where the paper is silent\n\n{}", ASSUMPTIONS);
    s
}

/// What the study shows, computed from its rows (no fixed numbers).
fn study_reading(r: &Reproduction) -> String {
    let find = |name: &str| r.study.iter().find(|v| v.name == name);
    let mut s = String::from("Reading the study:\n\n");
    if let (Some(a), Some(b)) = (find("paper/faithful/paper-heights"), find("paper/walk-on/paper-heights")) {
        let _ = writeln!(
            s,
            "* **What the end of a trial is worth.** With convergence closed as a terminal transition, an action that keeps ω_dv above the trigger is worth ≈ r/(1 − γ) while one that returns to the cycle is worth r: the faithful cycle ceiling is {} (median). Valuing the return as walking on along the nominal gait lifts it to {} on the same walker.",
            mm(a.median_ceiling),
            mm(b.median_ceiling)
        );
    }
    let best_heights = r.study.iter().max_by_key(|v| v.all_heights_to_40);
    let best_scenario = r.study.iter().max_by_key(|v| v.scenario_passes);
    if let (Some(h), Some(sc)) = (best_heights, best_scenario) {
        let _ = writeln!(
            s,
            "* **Best of each promise.** Every height 1–40 mm: `{}` with {}/{} policies. The test scenario: `{}` with {}/{} policies.",
            h.name, h.all_heights_to_40, h.experiments, sc.name, sc.scenario_passes, sc.experiments
        );
    }
    let best_of = |chained: bool| {
        r.study
            .iter()
            .filter(|v| v.name.rsplit('/').next().is_some_and(|p| p.starts_with("chained")) == chained)
            .map(|v| v.scenario_passes)
            .max()
            .unwrap_or(0)
    };
    let _ = writeln!(
        s,
        "* **Drops that arrive before the gait has settled.** Single-drop training never shows one; chained drops do. Best scenario count with single drops: {}; with chained drops: {}.",
        best_of(false),
        best_of(true)
    );
    let rule = &r.recommended_rule;
    let _ = writeln!(
        s,
        "* **Does a policy over ω_dv alone suffice?** The hand rule φ_act = round₀.₁(clip({} (ω_dv − 0.1), 0, 2)) on the recommended walker {} the test scenario and overcomes {} of the 40 heights of 1–40 mm; the recommended variant's learned policies walk it {} times in {}. The example `scenario_sensitivity` (core) retrains that variant with any learning setting changed.",
        rule.gain,
        if rule.scenario_walked { "walks" } else { "does not walk" },
        rule.heights_overcome,
        r.study[r.recommended_index].scenario_passes,
        r.study[r.recommended_index].experiments
    );
    let _ = writeln!(s, "{}", pulses_after_absorbed(r));
    let shipped = biped_core::study::shipped_variant().name;
    let _ = writeln!(
        s,
        "* **Shipped.** The FMUs start as `{shipped}`, and their default policy `resources/policy.json` is trained for it; this run's study {}.",
        if shipped == r.study[r.recommended_index].name {
            "recommends the same variant".to_string()
        } else {
            format!("recommends `{}` instead", r.study[r.recommended_index].name)
        }
    );
    let rec = &r.study[r.recommended_index];
    let _ = writeln!(
        s,
        "* **Recommended: `{}`** — {}/{} policies overcome 1–40 mm, {}/{} walk the scenario, {:.1} % of the greedy trials fall{}.",
        rec.name,
        rec.all_heights_to_40,
        rec.experiments,
        rec.scenario_passes,
        rec.experiments,
        100.0 * rec.greedy_fell,
        if rec.keeps_promise() { "; it keeps every promise" } else { "; no variant keeps every promise, so the targets of the claim table are missed where it says **no**, and the measured ceilings above are the result" }
    );
    s
}

/// The bullet on pulses after step-downs PD alone overcomes: where each column's policy pulses,
/// and where any policy over its state must ([`biped_core::study::PulseBound`]).
fn pulses_after_absorbed(r: &Reproduction) -> String {
    use crate::describe::millimetre_list;
    let column = |c: &Column| {
        let (b, p) = (&c.pulse_bound, &c.pulses);
        let verdict = if p.pulses_only_where_forced() {
            "so none of its pulses there is avoidable".to_string()
        } else {
            format!("so its pulses after {} are avoidable", millimetre_list(&p.avoidable))
        };
        format!(
            "{}: PD alone overcomes {}; the policy pulses after {} (at most {:.1} rad); every policy over its state that overcomes 1–40 mm pulses after {}, {verdict}",
            c.name,
            millimetre_list(&b.absorbed_heights()),
            millimetre_list(&p.pulsed),
            p.largest,
            millimetre_list(&b.unavoidable_heights()),
        )
    };
    let pair = match r.recommended.pulse_bound.closest_pair {
        Some((lo, hi)) => format!(
            " The tightest case: at the first heel strike that triggers the agent, ω_dv is {lo:.3} rad/s after the highest step-down PD absorbs and {hi:.3} rad/s after the lowest it does not, where PD falls within the next step unless the agent pulses; only a state edge inside those {:.3} rad/s could tell them apart.",
            hi - lo
        ),
        None => String::new(),
    };
    format!(
        "* **Pulses after step-downs PD alone overcomes.** Where PD alone falls right after the first heel strike that triggers the agent, any policy that overcomes that height must pulse in that strike's state; the walk after some step-downs PD absorbs meets the same states, so there a pulse is unavoidable for a policy over ω_dv (`study::PulseBound`). {}. {}.{pair} \"Does not pulse after disturbances PD already absorbs\" therefore holds only where the state allows it.",
        column(&r.recommended),
        column(&r.faithful),
    )
}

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
