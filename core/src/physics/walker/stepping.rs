//! The integration frontier: the swing ODE, stepping to the next event or communication
//! point, the impacts.

use super::*;

/// The swing-phase ODE with PD hip torque: y = (q1, q2, q1', q2', net hip work, |hip work|).
pub struct SwingOde<'a> {
    /// The walker's mechanics.
    pub model: &'a Model,
    /// The hip controller.
    pub pd: &'a PdParams,
    /// Set-point offset added to φ_d, rad.
    pub offset: f64,
}

impl System<6> for SwingOde<'_> {
    // Inlined into the integrator's stages: a call per stage costs more in wasm (its result
    // and the stack pointer go through linear memory) than the body's growth in bytes.
    #[inline(always)]
    fn rhs(&self, y: &OdeState, dy: &mut OdeState) {
        let s = Joint { q1: y[0], q2: y[1], q1d: y[2], q2d: y[3] };
        let tau = self.pd.torque(s.hip_angle(), s.hip_rate(), self.offset);
        let (a1, a2) = self.model.accelerations(&s, tau);
        let power = tau * s.hip_rate();
        *dy = [y[2], y[3], a1, a2, power, power.abs()];
    }
}

impl Walker {
    /// Advances by `dt` seconds with the PD controller alone; returns the events inside.
    pub fn advance_pd(&mut self, dt: f64) -> Result<Vec<Event>, SimError> {
        let mut events = Vec::new();
        self.advance(dt, &mut NoPulse, &mut events)?;
        Ok(events)
    }

    /// Advances by `dt` seconds, appending the events inside to `events`. After a failure the
    /// walker stays where it fell and only time advances.
    ///
    /// The integrator takes its own steps and the state at the end of the interval is read from
    /// its dense output, so the trajectory does not depend on how the time is sliced (a host's
    /// communication step, a browser frame) as long as no input changes.
    pub fn advance(&mut self, dt: f64, hook: &mut dyn HeelStrikeHook, events: &mut Vec<Event>) -> Result<(), SimError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(SimError::BadInterval(dt));
        }
        let t_end = self.state.time + dt;
        self.advance_to(t_end, false, hook, events)
    }

    /// Runs until `n` more heel strikes happened or the walker fell (or `t_max` seconds passed).
    pub fn run_steps(
        &mut self,
        n: u32,
        t_max: f64,
        hook: &mut dyn HeelStrikeHook,
        events: &mut Vec<Event>,
    ) -> Result<(), SimError> {
        let target = self.state.steps + n;
        let t_end = self.state.time + t_max;
        while self.state.steps < target && self.state.fallen.is_none() && self.state.time < t_end {
            self.advance_until_event(t_end, hook, events)?;
        }
        Ok(())
    }

    /// Advances until the next heel strike or failure, or until the absolute time `t_end`.
    pub fn advance_until_event(
        &mut self,
        t_end: f64,
        hook: &mut dyn HeelStrikeHook,
        events: &mut Vec<Event>,
    ) -> Result<(), SimError> {
        if !t_end.is_finite() {
            return Err(SimError::BadInterval(t_end));
        }
        self.advance_to(t_end, true, hook, events)
    }

    /// The integration loop: steps the integrator's frontier past `t_end` (or to the next
    /// discontinuity), handles events up to `t_end`, and reads the state at `t_end` from the
    /// dense output. With `stop_at_event`, returns right after the first event.
    pub(super) fn advance_to(
        &mut self,
        t_end: f64,
        stop_at_event: bool,
        hook: &mut dyn HeelStrikeHook,
        events: &mut Vec<Event>,
    ) -> Result<(), SimError> {
        loop {
            if self.state.fallen.is_some() {
                self.state.time = self.state.time.max(t_end);
                return Ok(());
            }
            if let Some(ev) = self.state.pending_event {
                if ev.time <= t_end {
                    self.handle_event((ev.time, ev.kind), hook, events)?;
                    if stop_at_event {
                        return Ok(());
                    }
                    continue;
                }
                self.report_at(t_end);
                return Ok(());
            }
            let (t, y) = match self.state.frontier {
                Some(f) if f.t0 + f.h >= t_end => {
                    self.report_at(t_end);
                    return Ok(());
                }
                Some(f) => (f.t0 + f.h, *self.stepper.y_new()),
                None => {
                    if self.state.time >= t_end {
                        return Ok(());
                    }
                    (self.state.time, self.ode_state())
                }
            };
            // Discontinuities of the right-hand side and the step time limit bound the step.
            let offset = self.offset_at(t);
            if self.state.frontier.is_some() && offset != self.state.frontier_offset {
                let ode = Ode { model: &self.model, pd: &self.pd, offset };
                self.stepper.reset(&ode, &y);
            }
            let limit = self.state.step_start + self.options.step_time_limit;
            let mut t_stop = limit;
            if let Some(p) = self.state.pulse {
                if p.until > t {
                    t_stop = t_stop.min(p.until);
                }
            }
            if t >= limit {
                let joint = Joint { q1: y[0], q2: y[1], q1d: y[2], q2d: y[3] };
                self.move_reported(t, &y);
                self.fail(t, FailureKind::FellForward, FailureCause::StepTimeLimit, joint, events);
                return Ok(());
            }
            let remaining = t_stop - t;
            let mut h = self.stepper.h_next.min(self.options.max_step);
            if h >= remaining * 0.999 {
                h = remaining;
            }
            if h <= t.abs().max(1.0) * 1e-15 {
                return Err(SimError::StepUnderflow(t));
            }
            let ode = Ode { model: &self.model, pd: &self.pd, offset };
            if self.stepper.attempt(&ode, t, &y, h) == StepOutcome::Rejected {
                self.state.h_next = self.stepper.h_next;
                continue;
            }
            let y_new = *self.stepper.y_new();
            if !y_new.iter().all(|v| v.is_finite()) {
                return Err(SimError::NonFinite(t));
            }
            self.state.frontier = Some(FrontierStep { t0: t, y0: y, h });
            self.state.frontier_offset = offset;
            self.state.h_next = self.stepper.h_next;
            let f_new = *self.stepper.f_new();
            let g_new = self.guards_at(&y_new, &f_new);
            let t_new = if h == remaining { t_stop } else { t + h };
            if let Some((time, kind)) = self.find_event(t, t_new, &g_new) {
                self.state.pending_event = Some(PendingEvent { time, kind });
            } else {
                // Diagnostics at integrator nodes.
                if g_new.heel < 0.0 && (y_new[0] - y_new[1]) <= self.options.phi_min {
                    self.state.scuff_depth = self.state.scuff_depth.max(-(g_new.scuff - SCUFF_DEPTH));
                }
                self.state.friction_needed = self.state.friction_needed.max(g_new.friction);
                self.guards = g_new;
            }
        }
    }

    /// Sets the reported state to the dense output at `t` (inside the frontier step).
    pub(super) fn report_at(&mut self, t: f64) {
        if self.state.time == t {
            return;
        }
        let y = match self.state.frontier {
            Some(f) if f.t0 + f.h == t => *self.stepper.y_new(),
            Some(_) => {
                let ode = Ode { model: &self.model, pd: &self.pd, offset: self.state.frontier_offset };
                self.stepper.prepare_dense(&ode);
                // Only the joint: the hip work is read off the dense output when asked for
                // (`hip_work`, restarts), which keeps a host's communication step cheap.
                let mut q = [0.0; 4];
                self.stepper.interpolate_leading(t, &mut q);
                self.state.time = t;
                self.state.joint = Joint { q1: q[0], q2: q[1], q1d: q[2], q2d: q[3] };
                return;
            }
            None => return,
        };
        self.move_reported(t, &y);
    }

    /// Hip work since the start (net, absolute) at the reported time, J.
    pub fn hip_work(&mut self) -> (f64, f64) {
        self.sync_work();
        self.state.work
    }

    /// Brings `state.work` to the reported time (it lags behind when only the joint was read).
    pub(super) fn sync_work(&mut self) {
        if let Some(f) = self.state.frontier {
            let end = f.t0 + f.h;
            if self.state.time == end {
                let y = self.stepper.y_new();
                self.state.work = (y[4], y[5]);
            } else if self.state.time > f.t0 {
                let ode = Ode { model: &self.model, pd: &self.pd, offset: self.state.frontier_offset };
                self.stepper.prepare_dense(&ode);
                self.state.work = (
                    self.stepper.interpolate_component(self.state.time, 4),
                    self.stepper.interpolate_component(self.state.time, 5),
                );
            }
        }
    }

    pub(super) fn move_reported(&mut self, t: f64, y: &OdeState) {
        self.state.time = t;
        self.state.joint = Joint { q1: y[0], q2: y[1], q1d: y[2], q2d: y[3] };
        self.state.work = (y[4], y[5]);
    }

    pub(super) fn handle_event(
        &mut self,
        (t_ev, kind): (f64, EventKind),
        hook: &mut dyn HeelStrikeHook,
        events: &mut Vec<Event>,
    ) -> Result<(), SimError> {
        let ode = Ode { model: &self.model, pd: &self.pd, offset: self.state.frontier_offset };
        self.stepper.prepare_dense(&ode);
        let y = self.interpolated(t_ev);
        self.move_reported(t_ev, &y);
        self.state.frontier = None;
        self.state.pending_event = None;
        match kind {
            EventKind::HeelStrike => self.heel_strike(hook, events),
            EventKind::Fail(k, c) => {
                let s = self.state.joint;
                self.fail(t_ev, k, c, s, events);
            }
        }
        Ok(())
    }

    pub(super) fn fail(
        &mut self,
        time: f64,
        kind: FailureKind,
        cause: FailureCause,
        state: Joint,
        events: &mut Vec<Event>,
    ) {
        let f = Failure { time, kind, cause, state };
        self.state.fallen = Some(f);
        self.state.pulse = None;
        events.push(Event::Failure(f));
    }

    pub(super) fn heel_strike(&mut self, hook: &mut dyn HeelStrikeHook, events: &mut Vec<Event>) {
        let line = self.swing_contact(&self.ode_state()).line;
        if self.frame.is_level() && line.slope == 0.0 {
            self.level_strike(hook, events);
        } else {
            self.sloped_strike(line, hook, events);
        }
    }

    /// The impact map with the push-off in effect, if any (`trailing_normal`: the trailing
    /// foot's floor normal in the impact's frame).
    fn impact(&self, pre: &Joint, hip: Vec2, trailing_normal: Vec2) -> Option<ImpactResult> {
        let push = PushOff { impulse: self.state.push_off, floor_normal: trailing_normal };
        impact_after_push_off(&self.model, pre, hip, push)
    }

    /// The impact's checks (model notes §1); `None` once the failure is recorded.
    fn checked_impact(
        &mut self,
        imp: Option<ImpactResult>,
        pre: Joint,
        events: &mut Vec<Event>,
    ) -> Option<ImpactResult> {
        let t = self.state.time;
        let Some(imp) = imp else {
            self.fail(t, FailureKind::FellForward, FailureCause::ImpactReverses, pre, events);
            return None;
        };
        if imp.impulse[1] <= 0.0 {
            self.fail(t, FailureKind::Flight, FailureCause::ImpactPulls, pre, events);
            return None;
        }
        if imp.q2d <= 0.0 {
            self.fail(t, FailureKind::FellBackward, FailureCause::ImpactReverses, pre, events);
            return None;
        }
        if imp.trailing_lift_speed < 0.0 {
            self.fail(t, FailureKind::FellBackward, FailureCause::TrailingFootStuck, pre, events);
            return None;
        }
        Some(imp)
    }

    /// A heel strike with the stance frame and the landing segment level (the slope frame's):
    /// the walker's original arithmetic, kept bit for bit.
    fn level_strike(&mut self, hook: &mut dyn HeelStrikeHook, events: &mut Vec<Event>) {
        let pre = self.state.joint;
        let hip = self.hip();
        let imp = self.impact(&pre, hip, [0.0, 1.0]);
        let Some(imp) = self.checked_impact(imp, pre, events) else {
            return;
        };
        let r = self.model.params.foot_radius;
        let old_contact = [self.state.x0 + r * pre.q1, self.state.floor_y];
        let arc = self.model.arc_centre(hip, pre.q2);
        let landing_floor = self.landing_floor(&self.ode_state());
        self.land_pending_drop(old_contact[0], arc[0]);
        let post = Joint { q1: pre.q2, q2: pre.q1, q1d: imp.q2d, q2d: imp.q1d };
        let strike = Landing {
            pre,
            post,
            hip,
            contact: [arc[0], landing_floor],
            drop: self.state.floor_y - landing_floor,
            impulse: imp.impulse,
            x0: arc[0] - r * post.q1,
            floor_y: landing_floor,
        };
        self.finish_strike(strike, hook, events);
    }

    /// A heel strike on (or from) a sloped segment: the impact map is the global-slope one in
    /// the landing segment's frame (angles from its normal, the impulse along it), so on a
    /// segment of slope γ it is the walker's impact at `slope = γ`; angular momenta are
    /// invariant under the turn. The trailing foot's lift-off is judged along its own floor.
    fn sloped_strike(&mut self, line: FloorLine, hook: &mut dyn HeelStrikeHook, events: &mut Vec<Event>) {
        let old = self.frame;
        let new = if line.slope == old.slope { old } else { Frame::new(line.slope) };
        let turn = new.slope - old.slope;
        let pre_old = self.state.joint;
        let turned = |q: f64| if turn == 0.0 { q } else { q - turn };
        let pre = Joint { q1: turned(pre_old.q1), q2: turned(pre_old.q2), ..pre_old };
        let hip_g = self.hip();
        let hip = if new == old { self.stance_hip() } else { new.stance_of(hip_g) };
        let (s, c) = libm::sincos(-turn);
        let mut imp = self.impact(&pre, hip, [s, c]);
        if let (Some(i), false) = (imp.as_mut(), turn == 0.0) {
            // The trailing arc centre's velocity (its contact point's normal velocity) along
            // the old stance floor's normal, which is the new frame's normal turned by −turn.
            let d = self.model.d;
            let v =
                [i.hip_velocity[0] - d * libm::cos(pre.q1) * i.q1d, i.hip_velocity[1] + d * libm::sin(pre.q1) * i.q1d];
            i.trailing_lift_speed = v[0] * s + v[1] * c;
        }
        let Some(imp) = self.checked_impact(imp, pre_old, events) else {
            return;
        };
        let r = self.model.params.foot_radius;
        let old_contact = old.slope_of([self.state.x0 + r * pre_old.q1, self.state.floor_y]);
        let arc = self.model.arc_centre(hip, pre.q2);
        // The landing floor in the new frame is level at the height of its line (any point).
        let floor_y = new.stance_of([line.x, line.y - self.state.pending_drop])[1];
        let contact = new.slope_of([arc[0], floor_y]);
        self.land_pending_drop(old_contact[0], new.slope_of(arc)[0]);
        let post = Joint { q1: pre.q2, q2: pre.q1, q1d: imp.q2d, q2d: imp.q1d };
        let strike = Landing {
            pre: pre_old,
            post,
            hip: hip_g,
            contact,
            drop: old_contact[1] - contact[1],
            impulse: imp.impulse,
            x0: arc[0] - r * post.q1,
            floor_y,
        };
        if new != old {
            // Validated at construction: every segment's slope plus walker.slope is admitted.
            if let Ok(model) = Model::new(WalkerParams { slope: self.base.slope + new.slope, ..self.base }) {
                self.model = model;
            }
            self.frame = new;
            self.state.stance_slope = new.slope;
        }
        self.finish_strike(strike, hook, events);
    }

    /// A scheduled drop becomes an edge between the feet: the floor stays lower from here.
    fn land_pending_drop(&mut self, old_contact_x: f64, landing_x: f64) {
        if self.state.pending_drop != 0.0 {
            let edge = 0.5 * (old_contact_x + landing_x);
            self.state.terrain.insert(StepDown { position: edge, height: self.state.pending_drop });
            self.state.pending_drop = 0.0;
        }
        self.state.pending_drop = -std::mem::take(&mut self.state.deferred_rise);
    }

    /// Records the heel strike and makes the landing foot the stance foot.
    fn finish_strike(&mut self, l: Landing, hook: &mut dyn HeelStrikeHook, events: &mut Vec<Event>) {
        let t = self.state.time;
        self.state.steps += 1;
        let strike = HeelStrike {
            time: t,
            step: self.state.steps,
            pre: l.pre,
            post: l.post,
            hip: l.hip,
            contact: l.contact,
            drop: l.drop,
            step_length: l.contact[0] - self.state.landing_x,
            step_duration: t - self.state.step_start,
            hip_work: (
                self.state.work.0 - self.state.work_at_step_start.0,
                self.state.work.1 - self.state.work_at_step_start.1,
            ),
            scuff_depth: self.state.scuff_depth,
            impulse: l.impulse,
            friction_needed: self.state.friction_needed,
            push_off: self.state.push_off,
        };
        self.state.joint = l.post;
        self.state.stance_leg ^= 1;
        self.state.x0 = l.x0;
        self.state.floor_y = l.floor_y;
        self.state.step_start = t;
        self.state.landing_x = l.contact[0];
        self.state.work_at_step_start = self.state.work;
        self.state.scuff_depth = 0.0;
        self.state.friction_needed = 0.0;
        self.state.pulse = hook.on_heel_strike(&strike);
        if let Some(push) = hook.push_off() {
            self.state.push_off = push;
        }
        events.push(Event::HeelStrike(strike));
        self.restart_stepper();
    }
}

/// What a heel strike leaves: the states around it and where the new stance foot stands.
struct Landing {
    pre: Joint,
    post: Joint,
    hip: Vec2,
    contact: Vec2,
    drop: f64,
    impulse: Vec2,
    /// The new stance frame's x0 and floor height, m.
    x0: f64,
    floor_y: f64,
}
