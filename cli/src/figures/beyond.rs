//! The figures of "beyond the paper: function approximation": both agents' learning curves for
//! Figs. 8 and 9, the greedy policies' 36 mm share per trial, and the share of seeds keeping the
//! paper's promises after N trials.

use super::plot_error;
use crate::error::CliError;
use crate::plot::{Colour, Figure, LinePlot, Marker};
use biped_core::study::beyond::{BeyondReport, ContenderResult, CurveSummary, FIG8_SHARE};
use std::path::{Path, PathBuf};

/// P per trial of every contender, each with its 95 % band.
fn curves<'a>(title: &str, named: impl Iterator<Item = (&'a str, &'a CurveSummary)>) -> LinePlot {
    let mut p = LinePlot::new(title, "trial", "performance P (mean reward per step)");
    let mut off = None;
    for (name, c) in named {
        let trials: Vec<f64> = (1..=c.mean.len()).map(|k| k as f64).collect();
        let lo: Vec<f64> = c.mean.iter().zip(&c.ci95).map(|(m, h)| m - h).collect();
        let hi: Vec<f64> = c.mean.iter().zip(&c.ci95).map(|(m, h)| m + h).collect();
        p = p.series(name, &trials, &c.mean).band(&lo, &hi);
        off = Some(c.explore_off);
    }
    match off {
        Some(k) => p.vline(f64::from(k) + 0.5),
        None => p,
    }
}

/// One line per contender of a per-trial share (`share(c)[k]` after trial k + 1), in percent.
fn per_trial_percent(mut p: LinePlot, r: &BeyondReport, share: impl Fn(&ContenderResult) -> &[f64]) -> LinePlot {
    for c in &r.contenders {
        let xs = share(c);
        let ks: Vec<f64> = (1..=xs.len()).map(|k| k as f64).collect();
        let pct: Vec<f64> = xs.iter().map(|s| 100.0 * s).collect();
        p = p.series(&c.name, &ks, &pct);
    }
    p
}

/// Writes `beyond_fig8.svg`, `beyond_fig9.svg` and `beyond_promises.svg` into `dir`.
pub fn write(dir: &Path, r: &BeyondReport) -> Result<Vec<PathBuf>, CliError> {
    let named = || r.contenders.iter().map(|c| c.name.as_str());
    let fig8 = curves(
        "Fig. 8's protocol (36 mm every trial): P per trial, mean and 95 % band",
        named().zip(r.contenders.iter().map(|c| &c.fig8.curve)),
    );
    let greedy = LinePlot::new(
        "greedy policy after k trials overcomes 36 mm",
        "trials trained k",
        "experiments whose greedy policy overcomes 36 mm [%]",
    )
    .y_range(0.0, 100.0)
    .hline(100.0 * FIG8_SHARE);
    let greedy = per_trial_percent(greedy, r, |c| &c.fig8.greedy_overcome);
    let f8 = dir.join("beyond_fig8.svg");
    Figure::grid(2, 1).panel_size(900, 380).panel(fig8).panel(greedy).save_svg(&f8).map_err(plot_error)?;

    let fig9 = curves(
        "Fig. 9's protocol (five chained drops of 1–40 mm per trial): P per trial, mean and 95 % band",
        named().zip(r.contenders.iter().map(|c| &c.fig9)),
    );
    let fell = LinePlot::new("trials that fell", "trial", "experiments that fell [%]").y_range(0.0, 100.0);
    let fell = per_trial_percent(fell, r, |c| &c.fig9.fell_fraction);
    let f9 = dir.join("beyond_fig9.svg");
    Figure::grid(2, 1).panel_size(900, 380).panel(fig9).panel(fell).save_svg(&f9).map_err(plot_error)?;

    let mut promises = LinePlot::new(
        format!(
            "greedy policy walks the test scenario and overcomes every height of 1–40 mm ({} seeds)",
            r.options.seeds
        ),
        "trials of five chained drops N",
        "seeds keeping both promises [%]",
    )
    .y_range(0.0, 100.0)
    .hline(90.0);
    for (i, c) in r.contenders.iter().enumerate() {
        let ns: Vec<f64> = c.checkpoints.iter().map(|k| f64::from(k.trials)).collect();
        let pct: Vec<f64> = c.checkpoints.iter().map(|k| 100.0 * k.both()).collect();
        promises = promises
            .series(&c.name, &ns, &pct)
            .colour(Colour::palette(i))
            .points("", &ns, &pct, Marker::Asterisk)
            .colour(Colour::palette(i));
    }
    let fp = dir.join("beyond_promises.svg");
    promises.size(900, 480).save_svg(&fp).map_err(plot_error)?;
    Ok(vec![f8, f9, fp])
}
