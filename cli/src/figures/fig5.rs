//! Fig. 5: the walking limit cycle of the PD controller over one stride (two steps).
//!
//! Top left: leg 1 angle vs rate; top right: the hip (relative) angle vs rate; bottom left: the
//! set-point φ_d (solid) and the hip angle φ_r (dotted) vs time; bottom right: the hip torque τ.
//! Contact instants are marked with circles (both the pre- and the post-impact state).
//!
//! The hip quantities are drawn in the frame of the physical legs, φ_r = φ₁ − φ₂ (leg 1 minus
//! leg 2), like a potentiometer on the robot: φ_r is continuous, and the set-point and torque
//! change sign at each heel strike (the paper's "the sign of φ_d is inverted"). The CSV also
//! holds the step-frame values of the core (stance minus swing leg).

use super::plot_error;
use crate::csv::CsvTable;
use crate::error::CliError;
use crate::plot::{Colour, Figure, LegendPosition, LinePlot, LineStyle, Marker};
use biped_core::gait::{sample_cycle, step_map, CycleSample, LimitCycle};
use biped_core::physics::dynamics::Joint;
use biped_core::physics::walker::HeelStrike;
use biped_core::SimConfig;
use std::path::{Path, PathBuf};

/// One point of the stride: a core sample or an exact impact state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StridePoint {
    /// The sample (step-frame hip values, leg-1 angle and rate).
    pub sample: CycleSample,
    /// Step of the stride, 1 or 2.
    pub step: u32,
    /// Whether leg 1 is the stance leg.
    pub leg1_stance: bool,
    /// `""` for a sample, `pre_impact` or `post_impact` for the exact states at a heel strike.
    pub event: &'static str,
}

impl StridePoint {
    /// +1 when leg 1 is the stance leg, −1 otherwise: step frame → leg frame.
    fn sign(&self) -> f64 {
        if self.leg1_stance {
            1.0
        } else {
            -1.0
        }
    }
    /// Hip angle φ₁ − φ₂, rad.
    pub fn rel_angle(&self) -> f64 {
        self.sign() * self.sample.hip_angle
    }
    /// Hip angle rate in the leg frame, rad/s.
    pub fn rel_rate(&self) -> f64 {
        self.sign() * self.sample.hip_rate
    }
    /// Set-point in the leg frame, rad.
    pub fn rel_set_point(&self) -> f64 {
        self.sign() * self.sample.set_point
    }
    /// Hip torque in the leg frame (opening leg 1 ahead of leg 2 is positive), N·m.
    pub fn rel_torque(&self) -> f64 {
        self.sign() * self.sample.torque
    }
}

/// The stride from the cycle's section state: samples every `dt` s, with the exact pre- and
/// post-impact states inserted at the two heel strikes.
pub fn stride(config: &SimConfig, cycle: &LimitCycle, dt: f64) -> Result<Vec<StridePoint>, CliError> {
    let (w, pd, o) = (&config.walker, &config.pd, &config.options);
    let gait = |e: biped_core::gait::GaitError| CliError::Runtime(format!("cannot sample the limit cycle: {e}"));
    let samples = sample_cycle(w, pd, o, &cycle.section, 2, dt).map_err(gait)?;
    let (x1, hs1) = step_map(w, pd, o, &cycle.section).map_err(gait)?;
    let (_, mut hs2) = step_map(w, pd, o, &x1).map_err(gait)?;
    hs2.time += hs1.time;
    let strikes = [hs1, hs2];
    let exact = |j: &Joint, t: f64, leg1_stance: bool| CycleSample {
        t,
        leg1_angle: if leg1_stance { j.q1 } else { j.q2 },
        leg1_rate: if leg1_stance { j.q1d } else { j.q2d },
        hip_angle: j.hip_angle(),
        hip_rate: j.hip_rate(),
        set_point: pd.phi_d,
        torque: pd.torque(j.hip_angle(), j.hip_rate(), 0.0),
        contact: true,
    };
    let mut out = Vec::with_capacity(samples.len() + 4);
    let (mut step, mut leg1_stance) = (1_u32, true);
    for (i, s) in samples.iter().enumerate() {
        if i > 0 && s.contact {
            let hs: &HeelStrike = &strikes[(step - 1) as usize];
            out.push(StridePoint {
                sample: exact(&hs.pre, hs.time, leg1_stance),
                step,
                leg1_stance,
                event: "pre_impact",
            });
            if step == 2 {
                break;
            }
            step += 1;
            leg1_stance = !leg1_stance;
            out.push(StridePoint {
                sample: exact(&hs.post, hs.time, leg1_stance),
                step,
                leg1_stance,
                event: "post_impact",
            });
            continue;
        }
        let event = if i == 0 { "post_impact" } else { "" };
        out.push(StridePoint { sample: *s, step, leg1_stance, event });
    }
    Ok(out)
}

/// The stride as CSV.
pub fn csv(points: &[StridePoint]) -> CsvTable {
    let mut t = CsvTable::new([
        "t",
        "step",
        "leg1_stance",
        "event",
        "leg1_angle",
        "leg1_rate",
        "hip_angle",
        "hip_rate",
        "set_point",
        "torque",
        "phi_r_leg1",
        "phi_r_rate_leg1",
        "phi_d_leg1",
        "torque_leg1",
    ]);
    for p in points {
        let s = &p.sample;
        t.row([
            s.t.into(),
            p.step.into(),
            p.leg1_stance.into(),
            p.event.into(),
            s.leg1_angle.into(),
            s.leg1_rate.into(),
            s.hip_angle.into(),
            s.hip_rate.into(),
            s.set_point.into(),
            s.torque.into(),
            p.rel_angle().into(),
            p.rel_rate().into(),
            p.rel_set_point().into(),
            p.rel_torque().into(),
        ]);
    }
    t
}

/// The four panels: leg-1 phase plot, hip phase plot, set-point and hip angle, torque.
pub fn panels(points: &[StridePoint]) -> [LinePlot; 4] {
    let col = |f: &dyn Fn(&StridePoint) -> f64| points.iter().map(f).collect::<Vec<f64>>();
    let contacts: Vec<&StridePoint> = points.iter().filter(|p| !p.event.is_empty()).collect();
    let ccol = |f: &dyn Fn(&StridePoint) -> f64| contacts.iter().map(|p| f(p)).collect::<Vec<f64>>();
    let t = col(&|p| p.sample.t);
    let leg1 = LinePlot::new("Leg 1 phase plot", "φ₁ (leg 1 angle) [rad]", "ω₁ [rad/s]")
        .series("leg 1", &col(&|p| p.sample.leg1_angle), &col(&|p| p.sample.leg1_rate))
        .points("foot contact", &ccol(&|p| p.sample.leg1_angle), &ccol(&|p| p.sample.leg1_rate), Marker::Circle)
        .colour(Colour::BLACK)
        .legend(LegendPosition::Hidden);
    let hip = LinePlot::new("Hip phase plot", "φ_r = φ₁ − φ₂ [rad]", "ω_r [rad/s]")
        .series("hip", &col(&StridePoint::rel_angle), &col(&StridePoint::rel_rate))
        .points("foot contact", &ccol(&StridePoint::rel_angle), &ccol(&StridePoint::rel_rate), Marker::Circle)
        .colour(Colour::BLACK)
        .legend(LegendPosition::Hidden);
    let angles = LinePlot::new("Set-point and hip angle", "t [s]", "angle [rad]")
        .series("φ_d", &t, &col(&StridePoint::rel_set_point))
        .colour(Colour::BLACK)
        .series("φ_r", &t, &col(&StridePoint::rel_angle))
        .style(LineStyle::Dotted)
        .colour(Colour::palette(0))
        .legend(LegendPosition::UpperRight);
    let torque = LinePlot::new("Hip torque", "t [s]", "τ [N·m]")
        .series("τ", &t, &col(&StridePoint::rel_torque))
        .colour(Colour::BLACK)
        .hline(0.0)
        .legend(LegendPosition::Hidden);
    [leg1, hip, angles, torque]
}

/// Writes fig5.svg (2 × 2), the four panels fig5_*.svg and fig5.csv into `dir`.
pub fn write(dir: &Path, points: &[StridePoint]) -> Result<Vec<PathBuf>, CliError> {
    crate::output::ensure_dir(dir)?;
    let [leg1, hip, angles, torque] = panels(points);
    let mut files = Vec::new();
    let figure = Figure::grid(2, 2)
        .title("Fig. 5: walking limit cycle of the PD controller (one stride)")
        .panel(leg1.clone())
        .panel(hip.clone())
        .panel(angles.clone())
        .panel(torque.clone());
    let path = dir.join("fig5.svg");
    figure.save_svg(&path).map_err(plot_error)?;
    files.push(path);
    for (name, p) in [("leg1_phase", leg1), ("hip_phase", hip), ("angles", angles), ("torque", torque)] {
        let path = dir.join(format!("fig5_{name}.svg"));
        p.save_svg(&path).map_err(plot_error)?;
        files.push(path);
    }
    let path = dir.join("fig5.csv");
    csv(points).write(&path).map_err(|e| CliError::io("write", &path, &e))?;
    files.push(path);
    Ok(files)
}
