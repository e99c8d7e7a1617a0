//! Flags of a (kp, kd) grid, shared by `stability-map`, `calibrate` and `bench`.

use crate::error::CliError;
use biped_core::study::analysis::grid;
use clap::Args;
use serde::Serialize;

const GRID: &str = "Gain grid";

/// A regular kp × kd grid (inclusive ranges). The step counts default per command.
#[derive(Debug, Clone, PartialEq, Args)]
pub struct GainGridArgs {
    /// Smallest kp of the grid, N·m/rad.
    #[arg(long, value_name = "KP", default_value_t = 0.5, allow_negative_numbers = true, help_heading = GRID)]
    pub kp_min: f64,
    /// Largest kp of the grid, N·m/rad.
    #[arg(long, value_name = "KP", default_value_t = 20.0, allow_negative_numbers = true, help_heading = GRID)]
    pub kp_max: f64,
    /// Number of kp values (see the command's help for its default).
    #[arg(long, value_name = "N", help_heading = GRID)]
    pub kp_steps: Option<usize>,
    /// Smallest kd of the grid, N·m·s/rad.
    #[arg(long, value_name = "KD", default_value_t = 0.05, allow_negative_numbers = true, help_heading = GRID)]
    pub kd_min: f64,
    /// Largest kd of the grid, N·m·s/rad.
    #[arg(long, value_name = "KD", default_value_t = 2.0, allow_negative_numbers = true, help_heading = GRID)]
    pub kd_max: f64,
    /// Number of kd values (see the command's help for its default).
    #[arg(long, value_name = "N", help_heading = GRID)]
    pub kd_steps: Option<usize>,
}

/// The grid's values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GainGrid {
    /// kp values, ascending.
    pub kp: Vec<f64>,
    /// kd values, ascending.
    pub kd: Vec<f64>,
}

impl GainGridArgs {
    /// The grid, with `default_steps` (kp, kd) where the step flags are not given.
    pub fn grid(&self, default_steps: (usize, usize)) -> Result<GainGrid, CliError> {
        let kp = axis("kp", self.kp_min, self.kp_max, self.kp_steps.unwrap_or(default_steps.0))?;
        let kd = axis("kd", self.kd_min, self.kd_max, self.kd_steps.unwrap_or(default_steps.1))?;
        Ok(GainGrid { kp, kd })
    }
}

/// A checked axis of `n` evenly spaced values from `lo` to `hi` (`biped_core::study::analysis::grid`,
/// rounded to 1e-12).
pub fn axis(name: &str, lo: f64, hi: f64, n: usize) -> Result<Vec<f64>, CliError> {
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo <= hi) {
        return Err(CliError::Usage(format!(
            "invalid {name} range {lo}..{hi}: --{name}-min and --{name}-max must be finite with 0 <= min <= max"
        )));
    }
    if !(1..=10_000).contains(&n) {
        return Err(CliError::Usage(format!("invalid --{name}-steps {n}: must be in 1..=10000")));
    }
    // Clean values: 0.3 rather than 0.30000000000000004, and the last one exactly `hi`, so
    // that round numbers (e.g. the paper preset's gains) lie on the grid and print as such.
    let mut v = grid(lo, hi, n);
    for x in &mut v {
        *x = (*x * 1e12).round() / 1e12;
    }
    if n > 1 {
        v[n - 1] = hi;
    }
    Ok(v)
}

/// Checks a list flag: non-empty, finite values satisfying `ok`.
pub fn check_list(flag: &str, values: &[f64], ok: impl Fn(f64) -> bool, rule: &str) -> Result<(), CliError> {
    if values.is_empty() {
        return Err(CliError::Usage(format!("{flag} needs at least one value")));
    }
    match values.iter().find(|v| !(v.is_finite() && ok(**v))) {
        Some(v) => Err(CliError::Usage(format!("invalid value {v} in {flag}: {rule}"))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_grids_hold_the_paper_gains() {
        let kp = axis("kp", 0.5, 20.0, 40).unwrap();
        let kd = axis("kd", 0.05, 2.0, 40).unwrap();
        assert!(kp.contains(&3.0) && kd.contains(&0.3), "{kp:?} {kd:?}");
        assert_eq!((kd[0], kd[39]), (0.05, 2.0));
        assert!(axis("kp", 2.0, 1.0, 3).is_err() && axis("kd", 0.0, 1.0, 0).is_err());
        assert!(axis("kp", f64::NAN, 1.0, 3).is_err());
    }
}

/// The Fig. 4 map's flags: the kp × kd grid and the set-points φ_d (one panel each).
#[derive(Debug, Clone, PartialEq, Args)]
pub struct MapGridArgs {
    /// The gain grid.
    #[command(flatten)]
    pub grid: GainGridArgs,
    /// Set-points φ_d, rad (comma-separated), one panel each.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        default_value = "0.3,0.5,1.0",
        allow_negative_numbers = true
    )]
    pub phi_d_list: Vec<f64>,
}

impl MapGridArgs {
    /// Checks the set-points.
    pub fn check_phi_d(&self) -> Result<(), CliError> {
        let phi_d = biped_core::sim::spec::PHI_D;
        let rule = format!("each φ_d must be {}", phi_d.rule());
        check_list("--phi-d-list", &self.phi_d_list, |v| phi_d.admits(v), &rule)
    }
}
