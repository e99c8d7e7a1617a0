//! `biped stability-map`: the paper's Fig. 4, the stable (kp, kd) region for several φ_d.

use crate::args::{ParamArgs, Resolved};
use crate::error::CliError;
use crate::figures::fig4;
use crate::grid_args::{GainGrid, MapGridArgs};
use crate::output::{emit, path_strings, Global};
use crate::progress;
use crate::table::TextTable;
use biped_core::gait::finder::{find_gait, GaitFinder};
use biped_core::study::analysis::{stability_map, MapMethod, StabilityPoint};
use biped_core::PdParams;
use biped_core::{SimOptions, WalkerParams};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Default grid resolution (kp, kd).
pub const DEFAULT_STEPS: (usize, usize) = (40, 40);

/// Flags of `biped stability-map`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
The map is computed by continuation from converged neighbours (biped_core::study::analysis::
stability_map): each point starts a short damped Newton solve from a neighbouring point's gait,
falling back to the fixed guesses (settle 30 steps from each of gait::GUESSES, Newton-solve the
period-1 cycle) where that finds no stable gait; then points are retried from every converged
neighbour until the stable region stops growing. --fixed-guesses computes the map from the fixed
guesses alone (the method before continuation). A point is stable when every Floquet multiplier
has modulus < 1. Points are evaluated in parallel (rayon, --threads) but the results and the CSV
do not depend on the thread count.
The walker and integrator parameters come from the parameter flags; --kp/--kd only place the
marker. Default grid: 40 kp values x 40 kd values.

Files: DIR/fig4.svg (one panel per φ_d) and DIR/fig4.csv (phi_d,kp,kd,stable,max_floquet,speed).")]
pub struct StabilityMapArgs {
    /// Parameters.
    #[command(flatten)]
    pub params: ParamArgs,
    /// The map's kp × kd grid (default 40 x 40) and set-points.
    #[command(flatten)]
    pub map: MapGridArgs,
    /// Directory for fig4.svg and fig4.csv.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Do not write the SVG (the CSV is still written).
    #[arg(long)]
    pub no_figures: bool,
    /// Evaluate every point from the fixed guesses alone (no continuation between points).
    #[arg(long)]
    pub fixed_guesses: bool,
}

/// Summary of one φ_d panel.
#[derive(Debug, Clone, Serialize)]
pub struct PanelSummary {
    /// φ_d, rad.
    pub phi_d: f64,
    /// Grid points.
    pub points: usize,
    /// Points with a stable gait.
    pub stable: usize,
    /// Smallest and largest kp with a stable gait.
    pub kp_range: Option<[f64; 2]>,
    /// Smallest and largest kd with a stable gait.
    pub kd_range: Option<[f64; 2]>,
    /// The configured gains at this φ_d (by the gait finder).
    pub marked: StabilityPoint,
}

/// The JSON result of `biped stability-map`.
#[derive(Debug, Clone, Serialize)]
pub struct MapReport {
    /// φ_d values, rad.
    pub phi_d: Vec<f64>,
    /// The grid.
    pub grid: GainGrid,
    /// Per-panel summary.
    pub summary: Vec<PanelSummary>,
    /// All points, in (φ_d, kp, kd) order.
    pub points: Vec<StabilityPoint>,
    /// Wall time of the map, s.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// Files written.
    pub files: Vec<String>,
    /// Parameters used.
    pub params: Resolved,
}

/// Evaluates the map: every (φ_d, kp, kd) in that order, in parallel, with a progress bar; by
/// continuation from neighbours, or with `fixed_guesses` point by point from the fixed guesses.
pub fn compute(
    walker: &WalkerParams,
    options: &SimOptions,
    phi_ds: &[f64],
    grid: &GainGrid,
    hide_progress: bool,
    fixed_guesses: bool,
) -> Vec<StabilityPoint> {
    let bar = progress::bar(phi_ds.len() * grid.kp.len() * grid.kd.len(), "stability map", hide_progress);
    let method = if fixed_guesses { MapMethod::FixedGuesses } else { MapMethod::Continuation };
    let points = stability_map(walker, options, phi_ds, &grid.kp, &grid.kd, method, &|| bar.inc(1));
    bar.finish_and_clear();
    points
}

/// The configured gains at `phi_d` through the gait finder (the gains need not lie on the grid).
fn marked_point(walker: &WalkerParams, options: &SimOptions, phi_d: f64, (kp, kd): (f64, f64)) -> StabilityPoint {
    let pd = PdParams { kp, kd, phi_d, passive: false };
    match find_gait(walker, &pd, options, &GaitFinder::default()) {
        Ok(f) => StabilityPoint {
            phi_d,
            kp,
            kd,
            stable: f.cycle.stable,
            max_floquet: f.cycle.floquet_moduli[0],
            speed: f.cycle.speed,
        },
        Err(_) => StabilityPoint { phi_d, kp, kd, stable: false, max_floquet: f64::NAN, speed: f64::NAN },
    }
}

/// Runs `biped stability-map`.
pub fn run(args: &StabilityMapArgs, global: &Global) -> Result<(), CliError> {
    let resolved = args.params.resolve()?;
    let grid = args.map.grid.grid(DEFAULT_STEPS)?;
    args.map.check_phi_d()?;
    let c = &resolved.config;
    let start = Instant::now();
    let points =
        compute(&c.walker, &c.options, &args.map.phi_d_list, &grid, global.hide_progress(), args.fixed_guesses);
    let wall_s = start.elapsed().as_secs_f64();
    let mark = (c.pd.kp, c.pd.kd);
    let per = grid.kp.len() * grid.kd.len();
    let summary: Vec<PanelSummary> = args
        .map
        .phi_d_list
        .iter()
        .enumerate()
        .map(|(i, phi_d)| {
            let panel = &points[i * per..(i + 1) * per];
            let stable: Vec<&StabilityPoint> = panel.iter().filter(|p| p.stable).collect();
            let range = |f: fn(&StabilityPoint) -> f64| {
                let v: Vec<f64> = stable.iter().map(|p| f(p)).collect();
                (!v.is_empty()).then(|| {
                    [
                        v.iter().copied().fold(f64::INFINITY, f64::min),
                        v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                    ]
                })
            };
            PanelSummary {
                phi_d: *phi_d,
                points: panel.len(),
                stable: stable.len(),
                kp_range: range(|p| p.kp),
                kd_range: range(|p| p.kd),
                marked: marked_point(&c.walker, &c.options, *phi_d, mark),
            }
        })
        .collect();
    let files = if args.no_figures {
        crate::output::ensure_dir(&args.out)?;
        let path = args.out.join("fig4.csv");
        fig4::csv(&points).write(&path).map_err(|e| CliError::io("write", &path, &e))?;
        vec![path]
    } else {
        fig4::write(&args.out, &points, &args.map.phi_d_list, &grid.kp, &grid.kd, mark)?
    };
    let report = MapReport {
        phi_d: args.map.phi_d_list.clone(),
        grid,
        summary,
        points,
        wall_s,
        threads: rayon::current_num_threads(),
        files: path_strings(&files),
        params: resolved,
    };
    emit(global, &report, || human(&report))
}

fn human(r: &MapReport) -> String {
    let g = &r.grid;
    let span = |v: &[f64]| format!("{}–{}", v[0], v[v.len() - 1]);
    let mut out = format!(
        "Stable (kp, kd) region (Fig. 4): {} kp values {} x {} kd values {}; {} points in {:.2} s on {} threads\n",
        g.kp.len(),
        span(&g.kp),
        g.kd.len(),
        span(&g.kd),
        r.points.len(),
        r.wall_s,
        r.threads
    );
    let m = r.summary.first().map(|s| (s.marked.kp, s.marked.kd)).unwrap_or_default();
    let mut t = TextTable::with_header([
        "φ_d [rad]".to_string(),
        "stable".to_string(),
        "kp range".to_string(),
        "kd range".to_string(),
        format!("(kp, kd) = ({}, {})", m.0, m.1),
    ])
    .align_right(1);
    let range = |r: Option<[f64; 2]>| r.map_or("—".to_string(), |[a, b]| format!("{a:.3}–{b:.3}"));
    for s in &r.summary {
        let marked = if s.marked.stable {
            format!("stable, |λ|max {:.3}", s.marked.max_floquet)
        } else {
            "not stable".to_string()
        };
        t.row([
            format!("{}", s.phi_d),
            format!("{}/{}", s.stable, s.points),
            range(s.kp_range),
            range(s.kd_range),
            marked,
        ]);
    }
    out.push_str(&t.render(2));
    for f in &r.files {
        out.push_str(&format!("wrote {f}\n"));
    }
    out
}
