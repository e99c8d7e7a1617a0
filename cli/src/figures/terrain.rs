//! Figures of `biped terrain`: the walk over a rough floor (stick figure and floor), the mean
//! first-passage time against the step height h, and the rough-floor ceilings, PD against learned.

use super::plot_error;
use crate::commands::terrain::{markdown, TerrainReport};
use crate::error::CliError;
use crate::plot::{Colour, Figure, LegendPosition, LinePlot, Marker};
use biped_core::physics::params::ContactRule;
use biped_core::physics::terrain::Terrain;
use biped_core::sim::simulation::SimConfig;
use biped_core::study::terrain::{FirstPassage, FloorWalker};
use std::path::{Path, PathBuf};

/// One bar and one curve of the figures: a label, the ceiling (passed, failed), m, the MFPT
/// curve (if measured) and a palette index (0 PD, 1 learned, 2 push-off).
struct Row<'a> {
    label: String,
    ceiling_m: (f64, f64),
    mfpt: &'a [FirstPassage],
    palette: usize,
}

/// Every controller of the report: PD and learned per walker, PD with each constant push-off,
/// and the best mixed-floor policy.
fn rows(r: &TerrainReport) -> Vec<Row<'_>> {
    let mut rows: Vec<Row> = r
        .controllers
        .iter()
        .map(|c| Row {
            label: format!("{} {}", c.walker, c.controller),
            ceiling_m: c.measures.ceiling_m,
            mfpt: &c.measures.mfpt,
            palette: usize::from(c.controller != "pd"),
        })
        .collect();
    rows.extend(r.push_off.iter().map(|p| Row {
        label: format!("paper PD + push-off {:.2} N·s", p.impulse),
        ceiling_m: p.measures.ceiling_m,
        mfpt: &p.measures.mfpt,
        palette: 2,
    }));
    if let Some(m) = &r.mixed {
        rows.push(Row {
            label: format!("paper mixed-floor {} (best)", m.training.actuator.name()),
            ceiling_m: m.ceilings_m[m.best],
            mfpt: &m.best_mfpt,
            palette: 3,
        });
    }
    rows
}

/// The MFPT curves: one line per controller (a censored-only height is drawn at the cap).
pub fn mfpt_plot(r: &TerrainReport) -> LinePlot {
    let mut plot = LinePlot::new(
        "Mean first-passage time on rough floors (steps in ±h every 0.2–0.6 m)",
        "h [mm]",
        "log10 MFPT [steps] (Σ steps / falls)",
    )
    .legend(LegendPosition::UpperRight);
    // MFPTs span four decades: a log scale, drawn as log10 of the value.
    for (i, row) in rows(r).iter().enumerate() {
        let xs: Vec<f64> = row.mfpt.iter().map(|p| 1e3 * p.h).collect();
        let ys: Vec<f64> = row
            .mfpt
            .iter()
            .map(|p| libm::log10(p.mfpt.unwrap_or(f64::from(p.cap)).min(f64::from(p.cap) * 10.0)))
            .collect();
        let colour = Colour::palette(i);
        plot = plot.series(&row.label, &xs, &ys).colour(colour);
        plot = plot.points("", &xs, &ys, Marker::Dot).colour(colour);
    }
    plot.hline(libm::log10(f64::from(r.cap))).size(720, 480)
}

/// The rough-floor ceilings as bars (one per controller, numbered as in the legend; whisker:
/// the bisection's failed height).
pub fn ceiling_plot(r: &TerrainReport) -> LinePlot {
    let rows = rows(r);
    let mut plot = LinePlot::new(
        format!(
            "Rough-floor ceiling: largest h with ≥ 90 % of {} floors walked {} steps",
            r.rough.floors, r.ceiling_steps
        ),
        "controller (bars numbered from 1 in legend order)",
        "ceiling h [mm]",
    )
    .legend(LegendPosition::UpperLeft);
    for (i, row) in rows.iter().enumerate() {
        let x = i as f64 + 1.0;
        let colour = Colour::palette(row.palette);
        plot = plot
            .series(&format!("{} {}", i + 1, row.label), &[x, x], &[0.0, 1e3 * row.ceiling_m.0])
            .colour(colour)
            .width(40)
            .points("", &[x], &[1e3 * row.ceiling_m.1], Marker::Circle)
            .colour(colour);
    }
    plot.x_range(0.3, rows.len() as f64 + 0.7)
        .y_range(0.0, 1.6e3 * rows.iter().map(|c| c.ceiling_m.1).fold(1e-3, f64::max))
        .size(720, 480)
}

/// The walk of the paper walker (PD) over rough floor seed `r.rough.seed` at the largest MFPT
/// height: stick figures every 0.15 s, and the floor.
pub fn walk_plot(r: &TerrainReport, config: &SimConfig) -> Result<LinePlot, CliError> {
    let runtime = |e: biped_core::sim::simulation::SimulationError| CliError::Runtime(e.to_string());
    let h = r.controllers.first().map_or(0.004, |c| c.measures.ceiling_m.0.max(0.001));
    let w = FloorWalker::new(config, None).map_err(runtime)?;
    let segments = w.rough_floor(h, r.rough.slope, r.rough.spacing, 20, r.rough.seed).map_err(runtime)?;
    let frames = w.trace(segments.clone(), ContactRule::Footholds, 12, 0.15).map_err(runtime)?;
    let floor = Terrain::from_segments(segments).map_err(|e| CliError::Runtime(e.to_string()))?;
    let x_end = frames.iter().map(|f| f[0][0]).fold(0.5, f64::max) + 0.3;
    let xs: Vec<f64> = (0..=((x_end + 0.3) / 0.002) as usize).map(|i| -0.3 + i as f64 * 0.002).collect();
    let ys: Vec<f64> = xs.iter().map(|&x| floor.height_at(x)).collect();
    let (mut sx, mut sy) = (Vec::new(), Vec::new());
    for f in &frames {
        for p in [f[1], f[0], f[2]] {
            sx.push(p[0]);
            sy.push(p[1]);
        }
        sx.push(f64::NAN);
        sy.push(f64::NAN);
    }
    let plot = LinePlot::new(
        format!("The paper walker (PD) over rough floor seed {} (h = {:.1} mm, every 0.15 s)", r.rough.seed, 1e3 * h),
        "x along the slope [m]",
        "height [m]",
    )
    .series("floor", &xs, &ys)
    .colour(Colour(90, 90, 90))
    .series("legs", &sx, &sy)
    .width(1)
    .size(1200, 420);
    Ok(plot)
}

/// Writes terrain.json, terrain.md, terrain_walk.svg, terrain_mfpt.svg and terrain_ceiling.svg
/// into `dir`.
pub fn write(dir: &Path, r: &TerrainReport, config: &SimConfig) -> Result<Vec<PathBuf>, CliError> {
    crate::output::ensure_dir(dir)?;
    let json = serde_json::to_string_pretty(r).map_err(|e| CliError::Runtime(e.to_string()))?;
    let mut files = vec![crate::output::write_file(&dir.join("terrain.json"), &json)?];
    files.push(crate::output::write_file(&dir.join("terrain.md"), &markdown(r))?);
    let walk = dir.join("terrain_walk.svg");
    Figure::grid(1, 1).panel(walk_plot(r, config)?).panel_size(1200, 420).save_svg(&walk).map_err(plot_error)?;
    let mfpt = dir.join("terrain_mfpt.svg");
    mfpt_plot(r).save_svg(&mfpt).map_err(plot_error)?;
    let ceiling = dir.join("terrain_ceiling.svg");
    ceiling_plot(r).save_svg(&ceiling).map_err(plot_error)?;
    files.extend([walk, mfpt, ceiling]);
    Ok(files)
}
