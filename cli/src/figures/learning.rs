//! The learning figures: P per trial (Figs. 8, 9), the test scenario (Figs. 10–12), the
//! learned policies and the 40 mm question's variants.

use super::plot_error;
use crate::csv::{Cell, CsvTable};
use crate::error::CliError;
use crate::plot::{Colour, Figure, LinePlot, LineStyle, Marker};
use biped_core::control::learning::LearningParams;
use biped_core::control::sarsa::QTable;
use biped_core::study::experiments::{LearningCurve, ScenarioResult};
use biped_core::study::VariantResult;
use std::path::{Path, PathBuf};

fn write_csv(table: &CsvTable, path: &Path) -> Result<PathBuf, CliError> {
    table.write(path).map_err(|e| CliError::io("write", path, &e))
}

/// Fig. 8 / Fig. 9: P per trial with its 95 % band, the PD baseline, exploration switch-off,
/// and the fraction of experiments that fell; writes `<name>.svg` and `<name>.csv`.
pub fn write_curve(
    dir: &Path,
    name: &str,
    title: &str,
    curve: &LearningCurve,
    baseline: &LearningCurve,
    explore_off: u32,
) -> Result<Vec<PathBuf>, CliError> {
    let trials: Vec<f64> = (1..=curve.mean.len()).map(|k| k as f64).collect();
    let lo: Vec<f64> = curve.mean.iter().zip(&curve.ci95).map(|(m, c)| m - c).collect();
    let hi: Vec<f64> = curve.mean.iter().zip(&curve.ci95).map(|(m, c)| m + c).collect();
    let n = curve.runs.len();
    let p = LinePlot::new(title, "trial", "performance P (mean reward per step)")
        .series("PD alone", &trials, &baseline.mean)
        .style(LineStyle::Dashed)
        .colour(Colour::GREY)
        .series(&format!("Sarsa(λ), mean of {n} experiments (95 % band)"), &trials, &curve.mean)
        .band(&lo, &hi)
        .hline(0.0)
        .vline(f64::from(explore_off) + 0.5);
    let fell: Vec<f64> = curve.fell_fraction.iter().map(|f| 100.0 * f).collect();
    let f = LinePlot::new("trials that fell", "trial", "experiments that fell [%]")
        .step_series("Sarsa(λ)", &trials, &fell)
        .y_range(0.0, 100.0)
        .vline(f64::from(explore_off) + 0.5);
    let svg = dir.join(format!("{name}.svg"));
    Figure::grid(2, 1).panel_size(900, 380).panel(p).panel(f).save_svg(&svg).map_err(plot_error)?;
    let mut t = CsvTable::new(["trial", "p_mean", "p_ci95", "fell_fraction", "p_pd_alone"]);
    for k in 0..curve.mean.len() {
        t.row([
            Cell::from((k + 1) as u32),
            curve.mean[k].into(),
            curve.ci95[k].into(),
            curve.fell_fraction[k].into(),
            baseline.mean.get(k).copied().unwrap_or(f64::NAN).into(),
        ]);
    }
    let csv = write_csv(&t, &dir.join(format!("{name}.csv")))?;
    Ok(vec![svg, csv])
}

/// Figs. 10–12: foot contacts, ω_dv with the discretized input marked, the adapted set-point;
/// the learned policy and PD alone side by side. Writes `fig10_12.svg` and CSVs.
pub fn write_scenario(
    dir: &Path,
    prefix: &str,
    learned: &ScenarioResult,
    pd: &ScenarioResult,
    drop_times: &[f64],
) -> Result<Vec<PathBuf>, CliError> {
    let mut panels = Vec::new();
    for (label, s) in [("learned policy", learned), ("PD alone", pd)] {
        let t: Vec<f64> = s.strikes.iter().map(|h| h.time).collect();
        let x: Vec<f64> = s.strikes.iter().map(|h| h.contact[0]).collect();
        let y: Vec<f64> = s.strikes.iter().map(|h| h.contact[1] * 1e3).collect();
        let fate =
            s.fall.map_or("walked the whole scenario".to_string(), |(t, k)| format!("fell ({}) at {t:.2} s", k.name()));
        let contacts = LinePlot::new(
            format!("Fig. 10 ({label}): foot contacts — {fate}"),
            "contact position x [m]",
            "floor height [mm]",
        )
        .points("heel strikes", &x, &y, Marker::Asterisk);
        let w: Vec<f64> = s.strikes.iter().map(|h| h.omega_dv).collect();
        let (ts, ws): (Vec<f64>, Vec<f64>) =
            s.strikes.iter().filter_map(|h| h.state_centre.map(|c| (h.time, c))).unzip();
        let mut omega = LinePlot::new(format!("Fig. 11 ({label}): ω_dv at heel strikes"), "t [s]", "ω_dv [rad/s]")
            .series("ω_dv", &t, &w)
            .points("discretized input (interval centre)", &ts, &ws, Marker::Asterisk)
            .hline(0.1);
        for d in drop_times {
            omega = omega.vline(*d);
        }
        let setp = LinePlot::new(format!("Fig. 12 ({label}): set-point φ_d + φ_act"), "t [s]", "set-point [rad]")
            .series("φ_d + φ_act", &s.time, &s.set_point);
        panels.push(contacts);
        panels.push(omega);
        panels.push(setp);
    }
    let svg = dir.join(format!("{prefix}fig10_12.svg"));
    let mut fig = Figure::grid(3, 2).panel_size(640, 340).title("Test scenario: step-downs 12 → 40 mm every 2 s");
    // Column-major: learned on the left, PD on the right.
    for i in 0..3 {
        fig = fig.panel(panels[i].clone()).panel(panels[i + 3].clone());
    }
    fig.save_svg(&svg).map_err(plot_error)?;
    let mut out = vec![svg];
    for (name, s) in [("scenario_learned", learned), ("scenario_pd", pd)] {
        let mut t = CsvTable::new(["time", "contact_x", "contact_y", "drop", "omega_dv", "state_centre", "phi_act"]);
        for h in &s.strikes {
            t.row([
                h.time.into(),
                h.contact[0].into(),
                h.contact[1].into(),
                h.drop.into(),
                h.omega_dv.into(),
                h.state_centre.map_or(Cell::Empty, Cell::from),
                h.phi_act.into(),
            ]);
        }
        out.push(write_csv(&t, &dir.join(format!("{prefix}{name}_strikes.csv")))?);
        let mut t = CsvTable::new(["time", "set_point", "hip_angle", "hip_y"]);
        for k in 0..s.time.len() {
            t.row([s.time[k].into(), s.set_point[k].into(), s.hip_angle[k].into(), s.hip_y[k].into()]);
        }
        out.push(write_csv(&t, &dir.join(format!("{prefix}{name}_trajectory.csv")))?);
    }
    Ok(out)
}

/// The greedy policy φ_act over ω_dv of a Q-table (states never updated show their tie-break).
pub fn write_policy(dir: &Path, name: &str, q: &QTable, params: &LearningParams) -> Result<Vec<PathBuf>, CliError> {
    let centres: Vec<f64> = (0..params.n_states()).map(|s| params.state_centre(s)).collect();
    let acts: Vec<f64> = (0..params.n_states())
        .map(|s| {
            let g = q.greedy(s).unwrap_or_default();
            // Unvisited rows are all zero: every action ties; show NaN (no learned preference).
            if g.len() == params.n_actions as usize {
                f64::NAN
            } else {
                params.action_value(g[0])
            }
        })
        .collect();
    let svg = dir.join(format!("{name}.svg"));
    LinePlot::new("greedy policy (blank: state never learned)", "ω_dv [rad/s]", "φ_act [rad]")
        .points("greedy φ_act", &centres, &acts, Marker::Circle)
        .vline(params.trigger)
        .y_range(0.0, params.action_value(params.n_actions - 1))
        .save_svg(&svg)
        .map_err(plot_error)?;
    let json = dir.join(format!("{name}.json"));
    let text = q.to_json().map_err(|e| CliError::Runtime(e.to_string()))?;
    crate::output::write_file(&json, &text)?;
    // The greedy policy itself: φ_act per ω_dv interval (null: the state was never learned).
    let rows: Vec<serde_json::Value> = (0..params.n_states())
        .map(|s| {
            let lo = params.state_min + f64::from(s) * params.state_step;
            let act = acts[s as usize];
            serde_json::json!({
                "omega_dv_from": lo,
                "omega_dv_to": params.state_min + f64::from(s + 1) * params.state_step,
                "phi_act": if act.is_finite() { serde_json::json!(act) } else { serde_json::Value::Null },
            })
        })
        .collect();
    let greedy = dir.join(format!("{name}_greedy.json"));
    let doc = serde_json::json!({ "trigger_omega_dv": params.trigger, "states": rows });
    crate::output::write_file(&greedy, &serde_json::to_string_pretty(&doc).unwrap_or_default())?;
    Ok(vec![svg, json, greedy])
}

/// The learning study: each variant's cycle ceilings and its policies that keep the promises.
pub fn write_study(dir: &Path, variants: &[VariantResult]) -> Result<Vec<PathBuf>, CliError> {
    let idx: Vec<f64> = (1..=variants.len()).map(|i| i as f64).collect();
    let med: Vec<f64> = variants.iter().map(|v| v.median_ceiling * 1e3).collect();
    let best: Vec<f64> = variants.iter().map(|v| v.best_ceiling * 1e3).collect();
    let pd: Vec<f64> = variants.iter().map(|v| v.pd_tolerance * 1e3).collect();
    let share = |k: u32, n: u32| 100.0 * f64::from(k) / f64::from(n.max(1));
    let heights: Vec<f64> = variants.iter().map(|v| share(v.all_heights_to_40, v.experiments)).collect();
    let scenario: Vec<f64> = variants.iter().map(|v| share(v.scenario_passes, v.experiments)).collect();
    let svg = dir.join("learning_study.svg");
    let ceilings = LinePlot::new(
        "Learning study: cycle ceiling of the greedy policies (variant number: see REPORT.md)",
        "variant",
        "step-down [mm]",
    )
    .points("median over experiments", &idx, &med, Marker::Circle)
    .points("best experiment", &idx, &best, Marker::Asterisk)
    .points("PD alone", &idx, &pd, Marker::Cross)
    .hline(40.0);
    let promises = LinePlot::new("policies keeping the promises", "variant", "policies [%]")
        .points("overcome every height 1–40 mm", &idx, &heights, Marker::Circle)
        .points("walk the test scenario", &idx, &scenario, Marker::Asterisk)
        .y_range(0.0, 100.0)
        .hline(90.0);
    Figure::grid(2, 1).panel_size(900, 380).panel(ceilings).panel(promises).save_svg(&svg).map_err(plot_error)?;
    let mut t = CsvTable::new([
        "variant",
        "description",
        "experiments",
        "pd_tolerance_m",
        "early_p",
        "greedy_p",
        "greedy_fell",
        "median_ceiling_m",
        "best_ceiling_m",
        "median_ceiling_no_fall_m",
        "all_paper_heights",
        "all_heights_to_40",
        "scenario_passes",
        "both",
    ]);
    for v in variants {
        t.row([
            Cell::Text(v.name.clone()),
            Cell::Text(v.description.clone()),
            v.experiments.into(),
            v.pd_tolerance.into(),
            v.early_p.into(),
            v.greedy_p.into(),
            v.greedy_fell.into(),
            v.median_ceiling.into(),
            v.best_ceiling.into(),
            v.median_ceiling_no_fall.into(),
            v.all_paper_heights.into(),
            v.all_heights_to_40.into(),
            v.scenario_passes.into(),
            v.both.into(),
        ]);
    }
    let csv = write_csv(&t, &dir.join("learning_study.csv"))?;
    Ok(vec![svg, csv])
}
