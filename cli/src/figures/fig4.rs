//! Fig. 4: the stable (kp, kd) region of the PD controller, one panel per set-point φ_d.
//!
//! A cell is coloured by the largest Floquet modulus of the period-1 gait when that gait is
//! stable (darker converges faster) and left blank when there is no stable gait reached from
//! the calibrated start. The configured gains are marked.

use super::plot_error;
use crate::csv::CsvTable;
use crate::error::CliError;
use crate::plot::{Figure, HeatMap};
use biped_core::study::analysis::StabilityPoint;
use std::path::Path;

/// The map as CSV (one row per grid point, in grid order).
pub fn csv(points: &[StabilityPoint]) -> CsvTable {
    let mut t = CsvTable::new(["phi_d", "kp", "kd", "stable", "max_floquet", "speed"]);
    for p in points {
        t.row([p.phi_d.into(), p.kp.into(), p.kd.into(), p.stable.into(), p.max_floquet.into(), p.speed.into()]);
    }
    t
}

/// One heat map per φ_d. `points` are in (φ_d, kp, kd) order as built by `stability-map`.
pub fn figure(points: &[StabilityPoint], phi_ds: &[f64], kp: &[f64], kd: &[f64], mark: (f64, f64)) -> Figure {
    let per = kp.len() * kd.len();
    let mut fig = Figure::grid(1, phi_ds.len())
        .title("Fig. 4: stable ranges of kp, kd (colour: largest Floquet modulus; blank: no stable gait)")
        .panel_size(520, 440);
    for (i, phi_d) in phi_ds.iter().enumerate() {
        let values: Vec<Option<f64>> =
            points[i * per..(i + 1) * per].iter().map(|p| p.stable.then_some(p.max_floquet)).collect();
        let map = HeatMap::new(format!("φ_d = {phi_d} rad"), "kp [N·m/rad]", "kd [N·m·s/rad]")
            .cells(kp, kd, &values)
            .value_range(0.0, 1.0)
            .colour_bar("largest |λ|")
            .marker(mark.0, mark.1, format!("({}, {})", mark.0, mark.1));
        fig = fig.panel(map);
    }
    fig
}

/// Writes `fig4.svg` and `fig4.csv` into `dir`.
pub fn write(
    dir: &Path,
    points: &[StabilityPoint],
    phi_ds: &[f64],
    kp: &[f64],
    kd: &[f64],
    mark: (f64, f64),
) -> Result<Vec<std::path::PathBuf>, CliError> {
    crate::output::ensure_dir(dir)?;
    let svg = dir.join("fig4.svg");
    figure(points, phi_ds, kp, kd, mark).save_svg(&svg).map_err(plot_error)?;
    let path = dir.join("fig4.csv");
    csv(points).write(&path).map_err(|e| CliError::io("write", &path, &e))?;
    Ok(vec![svg, path])
}
