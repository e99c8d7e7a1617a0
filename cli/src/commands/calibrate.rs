//! `biped calibrate`: the documented, reproducible search for the open parameters.

use crate::args::{ParamArgs, Resolved};
use crate::csv::CsvTable;
use crate::error::CliError;
use crate::grid_args::{check_list, GainGrid, GainGridArgs};
use crate::output::{emit, ensure_dir, Global};
use crate::progress;
use crate::table::{num, TextTable};
use biped_core::study::analysis::{calibration_candidate, par_map, CalibrationCandidate};
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Default grid resolution (kp, kd).
pub const DEFAULT_STEPS: (usize, usize) = (40, 40);

/// The window the PD-only tolerance must fall in to meet the paper's fact, m: survives 12 mm,
/// fails 16 mm. Its centre is the `margin` rule's target.
const FACT_WINDOW: (f64, f64) = (0.012, 0.016);

/// How the recommended candidate is chosen among those meeting the paper's fact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// Smallest largest Floquet modulus (fastest return to the limit cycle after a disturbance);
    /// ties: tolerance closest to 14 mm.
    #[default]
    Floquet,
    /// PD-only tolerance closest to 14 mm, the middle of the 12–16 mm window (most margin on
    /// both sides of the fact); ties: smallest Floquet modulus.
    Margin,
    /// Closest to the starting configuration (preset/file/flags) in (kp, kd, c, M_h), each
    /// coordinate scaled by its search span; ties: smallest Floquet modulus.
    Preset,
}

impl Rule {
    /// A one-line statement of the rule (printed with the result).
    pub fn describe(self) -> &'static str {
        match self {
            Self::Floquet => {
                "among candidates meeting the fact, the smallest largest Floquet modulus (ties: tolerance closest to 14 mm)"
            }
            Self::Margin => {
                "among candidates meeting the fact, the PD-only tolerance closest to 14 mm (ties: smallest Floquet modulus)"
            }
            Self::Preset => {
                "among candidates meeting the fact, the closest to the starting parameters in (kp, kd, c, M_h) scaled by the search spans (ties: smallest Floquet modulus)"
            }
        }
    }
}

/// Flags of `biped calibrate`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
The search: for every (c, M_h, kp, kd) of the grid at φ_d = --phi-d (default 0.5), find the
stable limit cycle (biped_core::study::analysis::calibration_candidate), run PD-only step-downs of the
paper's heights 12, 16, ..., 40 mm and bisect the tolerance to 0.5 mm. A candidate meets the
paper's fact when PD alone survives 12 mm and fails every height of 16-40 mm. Candidates are
evaluated in parallel (--threads); the results do not depend on the thread count.

Recommendation rules (--rule), applied to the candidates meeting the fact:
  floquet  smallest largest Floquet modulus (fastest return to the cycle; the model notes' lever
           for the 2-s test scenario); ties: tolerance closest to 14 mm   [default]
  margin   PD-only tolerance closest to 14 mm, the middle of the 12-16 mm window
  preset   closest to the starting parameters in (kp, kd, c, M_h), scaled by the search spans

Default grid: 40 kp values 0.5-20 x 40 kd values 0.05-2 (steps 0.5 and 0.05, so the paper
preset's (3, 0.3) is on it) at the configured c and M_h. The model notes' search spans
c 0.05-0.3 m and M_h 0-3 kg too, e.g.
  biped calibrate --leg-com-list 0.05,0.1,0.15,0.2 --hip-mass-list 0,1,2,3
File: DIR/calibration.csv with every candidate and its rank.")]
pub struct CalibrateArgs {
    /// Parameters (the walker and options are the base; --kp/--kd/c/M_h are the `preset` rule's reference).
    #[command(flatten)]
    pub params: ParamArgs,
    /// The gain grid (default 40 x 40).
    #[command(flatten)]
    pub grid: GainGridArgs,
    /// Leg centre-of-mass positions c to search, m (comma-separated; default: the configured c).
    #[arg(long, value_name = "LIST", value_delimiter = ',', allow_negative_numbers = true)]
    pub leg_com_list: Option<Vec<f64>>,
    /// Hip masses M_h to search, kg (comma-separated; default: the configured M_h).
    #[arg(long, value_name = "LIST", value_delimiter = ',', allow_negative_numbers = true)]
    pub hip_mass_list: Option<Vec<f64>>,
    /// How the recommended candidate is chosen.
    #[arg(long, value_enum, default_value_t = Rule::Floquet)]
    pub rule: Rule,
    /// Directory for calibration.csv.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Candidates listed in the summary.
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub top: usize,
}

/// A candidate with its rank under the rule (1 = recommended).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Ranked {
    /// The candidate.
    #[serde(flatten)]
    pub candidate: CalibrationCandidate,
    /// Whether a stable gait was found.
    pub stable: bool,
    /// Rank among those meeting the fact (None: does not meet it).
    pub rank: Option<usize>,
}

/// The JSON result of `biped calibrate`.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationReport {
    /// φ_d of the search, rad.
    pub phi_d: f64,
    /// The gain grid.
    pub grid: GainGrid,
    /// c values, m.
    pub leg_com: Vec<f64>,
    /// M_h values, kg.
    pub hip_mass: Vec<f64>,
    /// The recommendation rule.
    pub rule: Rule,
    /// Its statement.
    pub rule_description: &'static str,
    /// Candidates evaluated.
    pub total: usize,
    /// Candidates with a stable gait.
    pub stable: usize,
    /// Candidates meeting the paper's fact.
    pub meeting_fact: usize,
    /// The recommended candidate.
    pub recommended: Option<Ranked>,
    /// The starting configuration's own candidate, when it lies on the grid.
    pub reference: Option<Ranked>,
    /// The best candidates under the rule (at most --top).
    pub top: Vec<Ranked>,
    /// Every candidate in grid order (c, M_h, kp, kd).
    pub candidates: Vec<Ranked>,
    /// Wall time, s.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// The CSV file.
    pub csv: String,
    /// Parameters used.
    pub params: Resolved,
}

fn nan_last(v: f64) -> f64 {
    if v.is_nan() {
        f64::INFINITY
    } else {
        v
    }
}

/// The sort key of a candidate under `rule` (smaller is better); `reference` is (kp, kd, c, M_h)
/// and `spans` their search spans.
fn key(rule: Rule, c: &CalibrationCandidate, reference: [f64; 4], spans: [f64; 4]) -> (f64, f64) {
    let centre = 0.5 * (FACT_WINDOW.0 + FACT_WINDOW.1);
    let margin = nan_last((c.tolerance - centre).abs());
    let floquet = nan_last(c.max_floquet);
    match rule {
        Rule::Floquet => (floquet, margin),
        Rule::Margin => (margin, floquet),
        Rule::Preset => {
            let x = [c.kp, c.kd, c.leg_com, c.hip_mass];
            let d2: f64 = (0..4).filter(|i| spans[*i] > 0.0).map(|i| ((x[i] - reference[i]) / spans[i]).powi(2)).sum();
            (d2.sqrt(), floquet)
        }
    }
}

fn span(v: &[f64]) -> f64 {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    hi - lo
}

/// Runs `biped calibrate`.
pub fn run(args: &CalibrateArgs, global: &Global) -> Result<(), CliError> {
    let resolved = args.params.resolve()?;
    let c = &resolved.config;
    let grid = args.grid.grid(DEFAULT_STEPS)?;
    let leg_com = args.leg_com_list.clone().unwrap_or_else(|| vec![c.walker.leg_com]);
    let hip_mass = args.hip_mass_list.clone().unwrap_or_else(|| vec![c.walker.hip_mass]);
    let l = c.walker.leg_length;
    check_list("--leg-com-list", &leg_com, |v| (0.0..=l).contains(&v), "each c must satisfy 0 <= c <= leg_length")?;
    check_list("--hip-mass-list", &hip_mass, |v| v >= 0.0, "each M_h must be >= 0 kg")?;
    let mut items = Vec::new();
    for lc in &leg_com {
        for mh in &hip_mass {
            for kp in &grid.kp {
                for kd in &grid.kd {
                    items.push((*lc, *mh, *kp, *kd));
                }
            }
        }
    }
    let start = Instant::now();
    let bar = progress::bar(items.len(), "calibration", global.hide_progress());
    let phi_d = c.pd.phi_d;
    let results = par_map(&items, |(lc, mh, kp, kd)| {
        let r = calibration_candidate(&c.walker, &c.options, phi_d, *lc, *mh, *kp, *kd);
        bar.inc(1);
        r
    });
    bar.finish_and_clear();
    let wall_s = start.elapsed().as_secs_f64();

    let reference = [c.pd.kp, c.pd.kd, c.walker.leg_com, c.walker.hip_mass];
    let spans = [span(&grid.kp), span(&grid.kd), span(&leg_com), span(&hip_mass)];
    let mut order: Vec<usize> = (0..results.len()).filter(|i| results[*i].meets_paper_fact).collect();
    order.sort_by(|a, b| {
        let (ka, kb) = (key(args.rule, &results[*a], reference, spans), key(args.rule, &results[*b], reference, spans));
        ka.0.total_cmp(&kb.0).then(ka.1.total_cmp(&kb.1)).then(a.cmp(b))
    });
    let mut candidates: Vec<Ranked> =
        results.iter().map(|r| Ranked { candidate: *r, stable: !r.max_floquet.is_nan(), rank: None }).collect();
    for (rank, i) in order.iter().enumerate() {
        candidates[*i].rank = Some(rank + 1);
    }
    let top: Vec<Ranked> = order.iter().take(args.top).map(|i| candidates[*i]).collect();
    let reference_candidate = candidates.iter().copied().find(|r| {
        let c = &r.candidate;
        [c.kp, c.kd, c.leg_com, c.hip_mass] == reference
    });

    ensure_dir(&args.out)?;
    let path = args.out.join("calibration.csv");
    csv(&candidates).write(&path).map_err(|e| CliError::io("write", &path, &e))?;
    let report = CalibrationReport {
        phi_d,
        grid,
        leg_com,
        hip_mass,
        rule: args.rule,
        rule_description: args.rule.describe(),
        total: candidates.len(),
        stable: candidates.iter().filter(|r| r.stable).count(),
        meeting_fact: order.len(),
        recommended: top.first().copied(),
        reference: reference_candidate,
        top,
        candidates,
        wall_s,
        threads: rayon::current_num_threads(),
        csv: path.display().to_string(),
        params: resolved,
    };
    emit(global, &report, || human(&report))
}

fn csv(candidates: &[Ranked]) -> CsvTable {
    let mut t = CsvTable::new([
        "leg_com",
        "hip_mass",
        "kp",
        "kd",
        "stable",
        "tolerance_m",
        "meets_paper_fact",
        "max_floquet",
        "speed",
        "rank",
    ]);
    for r in candidates {
        let c = &r.candidate;
        t.row([
            c.leg_com.into(),
            c.hip_mass.into(),
            c.kp.into(),
            c.kd.into(),
            r.stable.into(),
            c.tolerance.into(),
            c.meets_paper_fact.into(),
            c.max_floquet.into(),
            c.speed.into(),
            r.rank.into(),
        ]);
    }
    t
}

fn human(r: &CalibrationReport) -> String {
    let g = &r.grid;
    let list = |v: &[f64]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", ");
    let mut out = format!(
        "Calibration search at φ_d = {} rad: c ∈ {{{}}} m, M_h ∈ {{{}}} kg, {} kp values {}–{}, {} kd values {}–{}\n",
        r.phi_d,
        list(&r.leg_com),
        list(&r.hip_mass),
        g.kp.len(),
        g.kp[0],
        g.kp[g.kp.len() - 1],
        g.kd.len(),
        g.kd[0],
        g.kd[g.kd.len() - 1],
    );
    out.push_str(&format!(
        "  {} candidates in {:.1} s on {} threads: {} with a stable gait, {} meet the paper's fact \
         (PD survives 12 mm, fails every height 16–40 mm)\n",
        r.total, r.wall_s, r.threads, r.stable, r.meeting_fact
    ));
    out.push_str(&format!("  rule ({}): {}\n", serde_plain(r.rule), r.rule_description));
    if r.top.is_empty() {
        out.push_str(
            "  no candidate meets the fact; widen the grid (--kp-*, --kd-*, --leg-com-list, --hip-mass-list)\n",
        );
    } else {
        let mut t = TextTable::with_header([
            "rank",
            "c [m]",
            "M_h [kg]",
            "kp",
            "kd",
            "tolerance [mm]",
            "|λ|max",
            "speed [m/s]",
        ]);
        for k in 0..8 {
            t = t.align_right(k);
        }
        for x in &r.top {
            let c = &x.candidate;
            t.row([
                x.rank.map_or(String::new(), |k| k.to_string()),
                num(c.leg_com, 4),
                num(c.hip_mass, 4),
                num(c.kp, 4),
                num(c.kd, 4),
                format!("{:.1}", 1e3 * c.tolerance),
                format!("{:.3}", c.max_floquet),
                format!("{:.3}", c.speed),
            ]);
        }
        out.push_str(&t.render(2));
        if let Some(best) = &r.recommended {
            let c = &best.candidate;
            out.push_str(&format!(
                "recommended: --leg-com {} --hip-mass {} --kp {} --kd {}\n",
                c.leg_com, c.hip_mass, c.kp, c.kd
            ));
        }
    }
    let p = &r.params.config;
    let start = format!("kp {}, kd {}, c {}, M_h {}", p.pd.kp, p.pd.kd, p.walker.leg_com, p.walker.hip_mass);
    match &r.reference {
        Some(x) => out.push_str(&format!(
            "starting parameters ({start}): tolerance {:.1} mm, |λ|max {:.3}, {}\n",
            1e3 * x.candidate.tolerance,
            x.candidate.max_floquet,
            match x.rank {
                Some(k) => format!("meet the fact, rank {k} of {}", r.meeting_fact),
                None => "do not meet the fact".to_string(),
            }
        )),
        None => out.push_str(&format!("starting parameters ({start}) are not on the grid\n")),
    }
    out.push_str(&format!("wrote {}\n", r.csv));
    out
}

fn serde_plain(rule: Rule) -> &'static str {
    match rule {
        Rule::Floquet => "floquet",
        Rule::Margin => "margin",
        Rule::Preset => "preset",
    }
}
