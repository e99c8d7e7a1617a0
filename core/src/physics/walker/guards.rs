//! Event functions (heel strike, failures, scuffing) and their roots on the dense output.

use super::*;

/// Event functions evaluated at a point: each fires on a downward crossing of zero.
#[derive(Debug, Clone, Copy)]
pub(super) struct Guards {
    pub(super) heel: f64,
    pub(super) heel_rate: f64,
    pub(super) stance_rate: f64,
    pub(super) normal_force: f64,
    pub(super) fall_forward: f64,
    pub(super) scuff: f64,
    pub(super) friction: f64,
    /// Where the swing foot meets the floor under it (slope frame x, y), m: the point that
    /// finds the landing segment and passes a step-up's face.
    pub(super) sole_x: f64,
    pub(super) sole_y: f64,
}

/// What an event is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum EventKind {
    /// A heel strike.
    HeelStrike,
    /// A failure.
    Fail(FailureKind, FailureCause),
}

impl Guards {
    pub(super) fn zero() -> Self {
        Self {
            heel: 0.0,
            heel_rate: 0.0,
            stance_rate: 0.0,
            normal_force: 0.0,
            fall_forward: 0.0,
            scuff: 0.0,
            friction: 0.0,
            sole_x: 0.0,
            sole_y: 0.0,
        }
    }
    pub(super) fn value(&self, kind: EventKind) -> f64 {
        match kind {
            EventKind::HeelStrike => self.heel,
            EventKind::Fail(FailureKind::FellBackward, _) => self.stance_rate,
            EventKind::Fail(FailureKind::Flight, _) => self.normal_force,
            EventKind::Fail(_, FailureCause::Scuffing) => self.scuff,
            EventKind::Fail(FailureKind::FellForward, _) => self.fall_forward,
            // Located as the sole's crossing of a face's x, not as a guard's root.
            EventKind::Fail(FailureKind::Tripped, _) => self.sole_x,
        }
    }
}

impl Walker {
    pub(super) fn guards_at(&self, y: &OdeState, f: &OdeState) -> Guards {
        let j = Joint { q1: y[0], q2: y[1], q1d: y[2], q2d: y[3] };
        let d = self.model.d;
        // One sincos per angle serves the sole, the landing point, the rates and the force.
        let trig = (libm::sincos(j.q1), libm::sincos(j.q2));
        let ((s1, c1), (s2, _)) = trig;
        let sole = self.state.floor_y + d * (c1 - trig.1 .1);
        let x = self.state.x0 + self.model.params.foot_radius * j.q1 + d * (s1 - s2);
        // Level stance frame over a level landing segment: the sole's height over the floor,
        // as the walker has always computed it (R cancels); otherwise the general geometry.
        let (heel, heel_rate, sole_x, sole_y) = if self.frame.is_level() && self.state.terrain.line_at(x).slope == 0.0 {
            (sole - self.floor_under(x), d * (-s1 * j.q1d + s2 * j.q2d), x, sole)
        } else {
            let c = self.swing_contact(y);
            (c.above, c.rate, c.point[0], c.point[1])
        };
        let force = self.model.contact_force_with(&j, f[2], f[3], trig);
        let friction = if force[1] > 0.0 { (force[0] / force[1]).abs() } else { f64::INFINITY };
        Guards {
            heel,
            heel_rate,
            stance_rate: j.q1d,
            normal_force: force[1],
            fall_forward: self.options.fall_angle - j.q1,
            scuff: sole - self.state.floor_y + SCUFF_DEPTH,
            friction,
            sole_x,
            sole_y,
        }
    }

    /// Looks for the earliest event in the last accepted step [t, t_new].
    pub(super) fn find_event(&mut self, t: f64, t_new: f64, g_new: &Guards) -> Option<(f64, EventKind)> {
        let g_old = self.guards;
        let mut candidates: [Option<EventKind>; 5] = [None; 5];
        let down = |a: f64, b: f64| a > 0.0 && b <= 0.0;
        let hip_angle_new = {
            let y = self.stepper.y_new();
            y[0] - y[1]
        };
        // A step-up's face between the sole's two positions makes the heel guard jump down
        // there (the floor under the sole rises): handled piecewise, never as a crossing.
        let faces = self.state.terrain.rising_faces(g_old.sole_x, g_new.sole_x).next().is_some();
        if !faces && heel_candidate(&g_old, g_new, hip_angle_new > self.options.phi_min) {
            candidates[0] = Some(EventKind::HeelStrike);
        }
        if down(g_old.stance_rate, g_new.stance_rate) {
            candidates[1] = Some(EventKind::Fail(FailureKind::FellBackward, FailureCause::StanceRateZero));
        }
        if down(g_old.normal_force, g_new.normal_force) {
            candidates[2] = Some(EventKind::Fail(FailureKind::Flight, FailureCause::NegativeContactForce));
        }
        if down(g_old.fall_forward, g_new.fall_forward) {
            candidates[3] = Some(EventKind::Fail(FailureKind::FellForward, FailureCause::StanceAngleLimit));
        }
        if self.options.scuff_is_failure && down(g_old.scuff, g_new.scuff) {
            candidates[4] = Some(EventKind::Fail(FailureKind::FellForward, FailureCause::Scuffing));
        }
        if !faces && candidates.iter().all(|c| c.is_none()) {
            return None;
        }
        let ode = Ode { model: &self.model, pd: &self.pd, offset: self.offset_at(t) };
        self.stepper.prepare_dense(&ode);
        let mut best: Option<(f64, EventKind)> = if faces { self.across_faces(t, t_new, &g_old, g_new) } else { None };
        for kind in candidates.into_iter().flatten() {
            let root = match kind {
                EventKind::HeelStrike => self.locate_heel_strike(t, t_new, &g_old, g_new),
                _ => {
                    let field = kind;
                    let ga = g_old.value(field);
                    let gb = g_new.value(field);
                    let r = find_root(|tt| self.guard_value_at(tt, field), t, t_new, ga, gb, EVENT_TIME_TOL);
                    // Scuffing before the heel strike guard opens only counts with the hip closed.
                    if let EventKind::Fail(_, FailureCause::Scuffing) = kind {
                        if self.hip_angle_at(r) > self.options.phi_min {
                            None
                        } else {
                            Some(r)
                        }
                    } else {
                        Some(r)
                    }
                }
            };
            if let Some(r) = root {
                if best.is_none_or(|(bt, _)| r < bt) {
                    best = Some((r, kind));
                }
            }
        }
        best
    }

    pub(super) fn interpolated(&self, t: f64) -> OdeState {
        let mut y = [0.0; 6];
        self.stepper.interpolate(t, &mut y);
        y
    }

    pub(super) fn hip_angle_at(&self, t: f64) -> f64 {
        self.stepper.interpolate_component(t, 0) - self.stepper.interpolate_component(t, 1)
    }

    pub(super) fn guard_value_at(&self, t: f64, kind: EventKind) -> f64 {
        let y = self.interpolated(t);
        let mut f = [0.0; 6];
        if matches!(kind, EventKind::Fail(FailureKind::Flight, _)) {
            Ode { model: &self.model, pd: &self.pd, offset: self.state.frontier_offset }.rhs(&y, &mut f);
        }
        self.guards_at(&y, &f).value(kind)
    }

    /// The heel strike or trip in [t, t_new] when the sole passes step-up faces there: the
    /// interval is cut where the sole passes each face's x, the heel guard is continuous on each
    /// piece (one landing segment), and at each cut the rule decides what the face does.
    fn across_faces(&self, t: f64, t_new: f64, g_old: &Guards, g_new: &Guards) -> Option<(f64, EventKind)> {
        let faces: Vec<usize> = self.state.terrain.rising_faces(g_old.sole_x, g_new.sole_x).collect();
        let mut a = t;
        let mut ga = *g_old;
        for f in faces {
            let xf = self.state.terrain.segments()[f].start;
            let tc = find_root(
                |tt| self.guards_at_time(tt).sole_x - xf,
                a,
                t_new,
                ga.sole_x - xf,
                g_new.sole_x - xf,
                EVENT_TIME_TOL,
            );
            let y = self.interpolated(tc);
            // The floor before the face, then the face's own segment, at the cut.
            let before = self.heel_against(&y, self.state.terrain.line_before(f));
            let open = self.hip_angle_at(tc) > self.options.phi_min;
            if heel_candidate(&ga, &before, open) {
                if let Some(r) = self.locate_heel_strike(a, tc, &ga, &before) {
                    return Some((r, EventKind::HeelStrike));
                }
            }
            let top = self.state.terrain.line(f).y - self.state.pending_drop;
            if self.options.contact_rule == ContactRule::Faces && before.sole_y < top {
                return Some((tc, EventKind::Fail(FailureKind::Tripped, FailureCause::TrippedOnFace)));
            }
            a = tc;
            ga = self.heel_against(&y, self.state.terrain.line(f));
        }
        let open = self.hip_angle_at(t_new) > self.options.phi_min;
        if heel_candidate(&ga, g_new, open) {
            return self.locate_heel_strike(a, t_new, &ga, g_new).map(|r| (r, EventKind::HeelStrike));
        }
        None
    }

    /// The guards at `t` on the dense output (the heel guard against the floor under the sole).
    fn guards_at_time(&self, t: f64) -> Guards {
        self.guards_at(&self.interpolated(t), &[0.0; 6])
    }

    /// The heel guard of state `y` against the floor `line` (a limit at a face), general geometry.
    fn heel_against(&self, y: &OdeState, line: FloorLine) -> Guards {
        let c = self.swing_contact_on(y, Some(line));
        Guards {
            heel: c.above,
            heel_rate: c.rate,
            sole_x: c.point[0],
            sole_y: c.point[1],
            ..self.guards_at(y, &[0.0; 6])
        }
    }

    /// Heel strike: a genuine downward crossing of the landing floor with φ_r > φ_min at the root.
    pub(super) fn locate_heel_strike(&self, t: f64, t_new: f64, g_old: &Guards, g_new: &Guards) -> Option<f64> {
        let heel = |tt: f64| self.guard_value_at(tt, EventKind::HeelStrike);
        let mut a = t;
        let mut ga = g_old.heel;
        if ga <= 0.0 {
            // Both ends below the floor: the sole may rise above it and come down again inside.
            let rate = |tt: f64| {
                let y = self.interpolated(tt);
                if self.frame.is_level() {
                    self.model.d * (-sin(y[0]) * y[2] + sin(y[1]) * y[3])
                } else {
                    self.swing_contact(&y).rate
                }
            };
            let t_peak = find_root(rate, t, t_new, g_old.heel_rate, g_new.heel_rate, EVENT_TIME_TOL);
            let g_peak = heel(t_peak);
            if g_peak <= 0.0 {
                return None;
            }
            a = t_peak;
            ga = g_peak;
        }
        let r = find_root(heel, a, t_new, ga, g_new.heel, EVENT_TIME_TOL);
        (self.hip_angle_at(r) > self.options.phi_min).then_some(r)
    }
}

/// Whether the heel guard's values at the ends of a piece (`a`, `b`) can hold a heel strike: a
/// downward crossing, or both ends below the floor with the sole rising then falling in between
/// and the hip open (`open`: φ_r > φ_min at `b`).
fn heel_candidate(a: &Guards, b: &Guards, open: bool) -> bool {
    (a.heel > 0.0 && b.heel <= 0.0)
        || (a.heel <= 0.0 && b.heel <= 0.0 && a.heel_rate > 0.0 && b.heel_rate < 0.0 && open)
}
