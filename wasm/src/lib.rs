//! biped-wasm: the WebAssembly package of biped-rl, a thin wasm-bindgen wrapper over
//! [`biped_core::Simulation`] (JS naming lives here, the model lives in the core).
//!
//! Units are SI throughout: m, s, rad, rad/s, N·m. Every failure is a thrown JS `Error`
//! (with `error.field` naming the offending parameter when there is one); no code path of this
//! crate panics.

mod convert;
pub mod shapes;
#[cfg(not(target_arch = "wasm32"))]
pub mod typescript;

use biped_core::control::agent::Agent;
use biped_core::control::linear_sarsa::{LINEAR_WEIGHTS_FORMAT, LINEAR_WEIGHTS_VERSION};
use biped_core::control::sarsa::{Q_TABLE_FORMAT, Q_TABLE_VERSION};
use biped_core::sim::golden;
use biped_core::sim::simulation::{ControllerMode, SimEvent};
use convert::{config_from_js, error, events_to_js, merge_into, param_error, sim_error, step_error, to_js};
use wasm_bindgen::prelude::*;

/// Longest interval one `advance` call accepts, s (split longer runs so a page stays responsive).
pub const MAX_ADVANCE: f64 = 60.0;
/// Most trials one `trainTrials` call accepts (call it repeatedly, in chunks, from a page).
pub const MAX_TRAIN_CHUNK: u32 = 100_000;

// The declarations of the plain data (configuration, events, summaries), generated from the
// serde types (`typescript`); wasm-bindgen puts them into biped_wasm.d.ts.
#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &'static str = include_str!("types.d.ts");

/// Indices into the array filled by `Simulation.drawState` (the `DrawIndex.Length` entries of
/// one frame). Positions are in the slope frame, m (x along the walk, y up; with `walker.slope`
/// 0, the level world); angles rad.
#[wasm_bindgen]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrawIndex {
    /// Time, s.
    Time = 0,
    /// Stance leg angle from the stance segment's normal, rad.
    Q1,
    /// Swing leg angle, rad.
    Q2,
    /// Stance leg rate, rad/s.
    Q1d,
    /// Swing leg rate, rad/s.
    Q2d,
    /// Hip angle φ_r = q1 − q2, rad.
    HipAngle,
    /// Hip torque, N·m.
    HipTorque,
    /// Hip x, m.
    HipX,
    /// Hip y, m.
    HipY,
    /// Stance foot arc centre x, m.
    StanceArcX,
    /// Stance foot arc centre y, m.
    StanceArcY,
    /// Swing foot arc centre x, m.
    SwingArcX,
    /// Swing foot arc centre y, m.
    SwingArcY,
    /// Stance sole (contact point) x, m.
    StanceSoleX,
    /// Stance sole (contact point) y, m.
    StanceSoleY,
    /// Swing sole (lowest point of the swing foot) x, m.
    SwingSoleX,
    /// Swing sole y, m.
    SwingSoleY,
    /// Physical leg (0 or 1) in stance (swaps at each heel strike).
    StanceLeg,
    /// Foot radius R, m.
    FootRadius,
    /// Leg length L (hip to sole), m.
    LegLength,
    /// Height of the stance floor, m.
    FloorY,
    /// Height of the floor the swing foot will land on (with a scheduled step-down), m.
    LandingFloorY,
    /// Scheduled step-down for the next landing, m (0: none).
    PendingDrop,
    /// Set-point pulse φ_act in effect now, rad.
    PhiAct,
    /// Hip set-point φ_d + offsets now, rad.
    SetPoint,
    /// ω_dv at the last heel strike, rad/s.
    OmegaDv,
    /// Heel strikes in this trial.
    Steps,
    /// Trials started so far.
    Trials,
    /// 1 when the walker lies fallen, else 0.
    Fallen,
    /// Failure kind: 0 none, 1 fell forward, 2 fell backward, 3 flight.
    FallKind,
    /// Controller mode code: 0 PD, 1 learned, 2 learning, 3 external.
    Mode,
    /// Slope σ of the stance segment relative to the slope frame, rad, positive downhill (the
    /// stance frame, in which `Q1` and `Q2` are measured from the normal, is turned by it).
    StanceSlope,
    /// Number of entries (the length the output array needs).
    Length,
}

/// A running simulation: walker, PD hip controller, learning controller, trials.
#[wasm_bindgen]
pub struct Simulation {
    inner: biped_core::Simulation,
    events: Vec<SimEvent>,
}

impl Simulation {
    fn wrap(inner: biped_core::Simulation) -> Self {
        Self { inner, events: Vec::new() }
    }

    /// The draw state of this frame into `out`, indexed by `DrawIndex`.
    fn fill_draw_state(&self, out: &mut [f64; DrawIndex::Length as usize]) {
        let w = self.inner.walker();
        let s = w.state();
        let j = s.joint;
        let model = w.model();
        let r = model.params.foot_radius;
        // The core's positions, in the slope frame: the hip, and the feet's lowest points towards
        // the stance floor. Each arc centre is a foot radius from its sole along the stance
        // segment's normal (which is turned by the stance slope σ; up on a level floor).
        let hip = w.hip();
        let (stance_sole, swing_sole) = w.feet();
        let (sin, cos) = libm::sincos(s.stance_slope);
        let arc = |sole: [f64; 2]| [sole[0] + r * sin, sole[1] + r * cos];
        let (stance_arc, swing_arc) = (arc(stance_sole), arc(swing_sole));
        let landing = w.landing_floor_now();
        let phi_act = w.phi_act_now();
        let values: [(DrawIndex, f64); DrawIndex::Length as usize] = [
            (DrawIndex::Time, s.time),
            (DrawIndex::Q1, j.q1),
            (DrawIndex::Q2, j.q2),
            (DrawIndex::Q1d, j.q1d),
            (DrawIndex::Q2d, j.q2d),
            (DrawIndex::HipAngle, j.hip_angle()),
            (DrawIndex::HipTorque, w.hip_torque()),
            (DrawIndex::HipX, hip[0]),
            (DrawIndex::HipY, hip[1]),
            (DrawIndex::StanceArcX, stance_arc[0]),
            (DrawIndex::StanceArcY, stance_arc[1]),
            (DrawIndex::SwingArcX, swing_arc[0]),
            (DrawIndex::SwingArcY, swing_arc[1]),
            (DrawIndex::StanceSoleX, stance_sole[0]),
            (DrawIndex::StanceSoleY, stance_sole[1]),
            (DrawIndex::SwingSoleX, swing_sole[0]),
            (DrawIndex::SwingSoleY, swing_sole[1]),
            (DrawIndex::StanceLeg, f64::from(s.stance_leg)),
            (DrawIndex::FootRadius, r),
            (DrawIndex::LegLength, model.params.leg_length),
            (DrawIndex::FloorY, s.floor_y),
            (DrawIndex::LandingFloorY, landing),
            (DrawIndex::PendingDrop, s.pending_drop),
            (DrawIndex::PhiAct, phi_act),
            (DrawIndex::SetPoint, w.pd().phi_d + w.offset_at(s.time)),
            (DrawIndex::OmegaDv, self.inner.last_omega_dv()),
            (DrawIndex::Steps, f64::from(s.steps)),
            (DrawIndex::Trials, f64::from(self.inner.trials_started())),
            (DrawIndex::Fallen, if s.fallen.is_some() { 1.0 } else { 0.0 }),
            (DrawIndex::FallKind, convert::kind_code(w.fallen().map(|f| f.kind))),
            (DrawIndex::Mode, f64::from(self.inner.config().mode.code())),
            (DrawIndex::StanceSlope, s.stance_slope),
        ];
        for (index, value) in values {
            if let Some(slot) = out.get_mut(index as usize) {
                *slot = value;
            }
        }
    }
}

fn mode_from_str(mode: &str) -> Result<ControllerMode, js_sys::Error> {
    ControllerMode::from_name(mode).ok_or_else(|| {
        let names: Vec<String> = ControllerMode::ALL.iter().map(|m| format!("\"{}\"", m.name())).collect();
        error(&format!("invalid parameter `mode` = \"{mode}\": must be one of {}", names.join(", ")), Some("mode"))
    })
}

#[wasm_bindgen]
impl Simulation {
    /// Builds a simulation from a (partial) configuration object; missing fields take the
    /// defaults. Throws an `Error` naming the field for an unknown field, a value of the wrong
    /// type or an invalid value. The walker starts on its nominal limit cycle at t = 0 s.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_optional_param_type = "SimConfigInput")] config: Option<JsValue>,
    ) -> Result<Simulation, js_sys::Error> {
        let config = config_from_js(config.unwrap_or(JsValue::UNDEFINED))?;
        let inner = biped_core::Simulation::new(config).map_err(|e| sim_error("new Simulation", &e))?;
        Ok(Self::wrap(inner))
    }

    /// The default configuration (every field), as plain data.
    #[wasm_bindgen(js_name = defaultConfig, unchecked_return_type = "SimConfig")]
    pub fn default_config() -> Result<JsValue, js_sys::Error> {
        to_js(&biped_core::SimConfig::default())
    }

    /// The current configuration (every field), as plain data.
    #[wasm_bindgen(unchecked_return_type = "SimConfig")]
    pub fn config(&self) -> Result<JsValue, js_sys::Error> {
        to_js(self.inner.config())
    }

    /// Rebuilds the simulation from the current configuration with `patch` deep-merged into it
    /// (e.g. `{ pd: { kp: 4 } }`); the walk restarts at t = 0 s, finished trials are cleared and
    /// the policy (Q-table or linear weights) is kept when `keepPolicy` (default true) and it
    /// still fits (the same agent kind, and the table's shape or the weights' coder). On error
    /// the simulation is left unchanged.
    pub fn reconfigure(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "SimConfigInput")] patch: JsValue,
        #[wasm_bindgen(js_name = keepPolicy)] keep_policy: Option<bool>,
    ) -> Result<(), js_sys::Error> {
        let base = to_js(self.inner.config())?;
        merge_into(&base, &convert::plain_copy(&patch, "the configuration patch must be plain data")?)?;
        let config = config_from_js(base)?;
        let mut next = biped_core::Simulation::new(config).map_err(|e| sim_error("reconfigure", &e))?;
        let agent = self.inner.controller().agent();
        if keep_policy.unwrap_or(true) && next.config().learning.check_agent(agent).is_ok() {
            match agent {
                Agent::Table(a) => next.load_policy(a.q().clone()),
                Agent::Linear(a) => next.load_weights(a.weights().clone()),
            }
            .map_err(|e| sim_error("reconfigure", &e))?;
        }
        self.inner = next;
        Ok(())
    }

    /// Restarts the walk at t = 0 s with the same configuration; finished trials are cleared and
    /// the Q-table is kept when `keepPolicy` (default true).
    pub fn reset(
        &mut self,
        #[wasm_bindgen(js_name = keepPolicy)] keep_policy: Option<bool>,
    ) -> Result<(), js_sys::Error> {
        self.inner.reset(keep_policy.unwrap_or(true)).map_err(|e| sim_error("reset", &e))?;
        Ok(())
    }

    /// Advances by `dt` seconds (0 ≤ dt ≤ 60) and returns the events inside the interval, in
    /// order: heel strikes (with ω_dv and φ_act), falls (with their kind) and trial ends.
    /// `step` is the same advance without building the array, for a per-frame loop.
    #[wasm_bindgen(unchecked_return_type = "SimEvent[]")]
    pub fn advance(&mut self, dt: f64) -> Result<js_sys::Array, js_sys::Error> {
        self.step(dt)?;
        Ok(events_to_js(&self.events))
    }

    /// Advances by `dt` seconds (0 ≤ dt ≤ 60), as `advance` does, and returns how many events
    /// happened inside the interval; `lastEvents` returns them. Most frames have none, so a
    /// per-frame loop then creates no JS object at all.
    pub fn step(&mut self, dt: f64) -> Result<usize, js_sys::Error> {
        self.events.clear();
        if !(dt.is_finite() && (0.0..=MAX_ADVANCE).contains(&dt)) {
            return Err(error(
                &format!("invalid argument `dt` = {dt}: must be a duration in [0, {MAX_ADVANCE}] s"),
                Some("dt"),
            ));
        }
        if let Err(e) = self.inner.advance_into(dt, &mut self.events) {
            self.events.clear();
            return Err(step_error(&e));
        }
        Ok(self.events.len())
    }

    /// The events of the last `step` or `advance`, in order (empty before the first, and after
    /// a refused or failed one).
    #[wasm_bindgen(js_name = lastEvents, unchecked_return_type = "SimEvent[]")]
    pub fn last_events(&self) -> js_sys::Array {
        events_to_js(&self.events)
    }

    /// Mechanical energy of the walker now (kinetic + potential), J.
    #[wasm_bindgen(getter)]
    pub fn energy(&self) -> f64 {
        self.inner.walker().energy()
    }

    /// Time, s.
    #[wasm_bindgen(getter)]
    pub fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Number of entries of the draw state (`DrawIndex.Length`).
    #[wasm_bindgen(js_name = drawStateLength)]
    pub fn draw_state_length() -> usize {
        DrawIndex::Length as usize
    }

    /// Writes the state for drawing into `out` (a `Float64Array` of at least
    /// `DrawIndex.Length` entries, indexed by `DrawIndex`; reuse one array for every frame: no
    /// JS object is allocated); returns the number of entries written.
    #[wasm_bindgen(js_name = drawState)]
    pub fn draw_state(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Float64Array")] out: &JsValue,
    ) -> Result<usize, js_sys::Error> {
        let mut buf = [0.0; DrawIndex::Length as usize];
        self.fill_draw_state(&mut buf);
        convert::copy_to_f64_array(&buf, buf.len(), out)
    }

    /// Number of segments of the floor (grows when a scheduled step lands).
    #[wasm_bindgen(js_name = floorSegmentCount)]
    pub fn floor_segment_count(&self) -> usize {
        self.inner.walker().terrain().segments().len()
    }

    /// Writes the floor into `out` as triples per segment, sorted by start: its start x (m), the
    /// floor height just beyond the start's step (m) and its slope (rad, relative to
    /// `walker.slope`, positive downhill: the height falls by tan(slope) per metre). The floor is
    /// level at height 0 before the first segment. Returns the number of segments written (at
    /// most `out.length / 3`).
    #[wasm_bindgen(js_name = floorSegments)]
    pub fn floor_segments(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Float64Array")] out: &JsValue,
    ) -> Result<usize, js_sys::Error> {
        let terrain = self.inner.walker().terrain();
        let capacity = js_sys::Reflect::get(out, &"length".into()).ok().and_then(|v| v.as_f64()).unwrap_or(0.0);
        let n = terrain.segments().len().min((capacity / 3.0) as usize);
        let mut triples = Vec::with_capacity(3 * n);
        for i in 0..n {
            let line = terrain.line(i);
            triples.extend([line.x, line.y, line.slope]);
        }
        convert::copy_to_f64_array(&triples, triples.len(), out).map(|written| written / 3)
    }

    /// Changes the floor under the next landing foot by `rise` m (> 0 a step-up, < 0 a
    /// step-down; |rise| ≤ 0.5).
    #[wasm_bindgen(js_name = scheduleFloorStep)]
    pub fn schedule_floor_step(&mut self, rise: f64) -> Result<(), js_sys::Error> {
        self.inner.schedule_floor_step(rise).map_err(|e| param_error(&e))
    }

    /// Lowers the floor under the next landing foot by `height` m (0 ≤ height ≤ 0.5).
    #[wasm_bindgen(js_name = scheduleStepDown)]
    pub fn schedule_step_down(&mut self, height: f64) -> Result<(), js_sys::Error> {
        self.inner.schedule_step_down(height).map_err(|e| param_error(&e))
    }

    /// Sets the push-off impulse along the trailing leg applied just before every following heel
    /// strike, N·s (0 ≤ impulse ≤ 1; 0: none), until changed; throws naming `push_off` and
    /// changes nothing for a value outside, NaN included. With `learning.actuator` "push_off" a
    /// learning or greedy agent sets it at each heel strike instead.
    #[wasm_bindgen(js_name = setPushOff)]
    pub fn set_push_off(&mut self, impulse: f64) -> Result<(), js_sys::Error> {
        self.inner.set_push_off(impulse).map_err(|e| param_error(&e))
    }

    /// The controller mode.
    #[wasm_bindgen(getter, unchecked_return_type = "ControllerMode")]
    pub fn mode(&self) -> String {
        self.inner.config().mode.name().to_string()
    }

    /// Changes the controller mode (the Q-table is kept); throws for an unknown mode.
    #[wasm_bindgen(js_name = setMode)]
    pub fn set_mode(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "ControllerMode")] mode: &JsValue,
    ) -> Result<(), js_sys::Error> {
        self.inner.set_mode(mode_from_str(&convert::string_arg("mode", mode)?)?);
        Ok(())
    }

    /// Sets the external set-point offset, rad (|offset| ≤ 3; acts in "external" mode only).
    #[wasm_bindgen(js_name = setExternalOffset)]
    pub fn set_external_offset(&mut self, offset: f64) -> Result<(), js_sys::Error> {
        self.inner.set_external_offset(offset).map_err(|e| param_error(&e))
    }

    /// Sets the exploration probability ε of learning (0 ≤ ε ≤ 1).
    #[wasm_bindgen(js_name = setEpsilon)]
    pub fn set_epsilon(&mut self, epsilon: f64) -> Result<(), js_sys::Error> {
        self.inner.set_epsilon(epsilon).map_err(|e| param_error(&e))
    }

    /// Runs `n` complete learning trials off-line (each from the limit cycle with a step-down
    /// drawn from `trial_drops`), updating the Q-table; the displayed walk is not disturbed.
    /// Synchronous: call it in small chunks (e.g. one trial per `setTimeout`) to keep a page
    /// responsive. Returns the new trial summaries.
    #[wasm_bindgen(js_name = trainTrials, unchecked_return_type = "TrialSummary[]")]
    pub fn train_trials(&mut self, n: f64) -> Result<JsValue, js_sys::Error> {
        let n = convert::count("n", n, MAX_TRAIN_CHUNK)?;
        let trials = self.inner.train_trials(n).map_err(|e| sim_error("trainTrials", &e))?;
        to_js(&trials)
    }

    /// Number of finished trials.
    #[wasm_bindgen(js_name = trialCount)]
    pub fn trial_count(&self) -> usize {
        self.inner.trials().len()
    }

    /// The P curve so far: average reward per step of each finished trial (paper eq. 6).
    #[wasm_bindgen(js_name = pCurve)]
    pub fn p_curve(&self) -> Vec<f64> {
        self.inner.trials().iter().map(|t| t.average_reward).collect()
    }

    /// Summaries of the finished trials.
    #[wasm_bindgen(unchecked_return_type = "TrialSummary[]")]
    pub fn trials(&self) -> Result<JsValue, js_sys::Error> {
        to_js(self.inner.trials())
    }

    /// The greedy policy: φ_act (rad) for each ω_dv interval (see `stateCentres`).
    #[wasm_bindgen(js_name = greedyPolicy)]
    pub fn greedy_policy(&self) -> Vec<f64> {
        self.inner.controller().greedy_policy()
    }

    /// The step-duration bin of a step lasting `duration` s (0 without the duration feature):
    /// `greedyPolicy()` and `stateCentres()` hold one block of ω_dv intervals per bin. Throws
    /// unless `duration` is finite and ≥ 0.
    #[wasm_bindgen(js_name = durationBin)]
    pub fn duration_bin(&self, duration: f64) -> Result<u32, js_sys::Error> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(convert::error(&format!("duration: {duration} is not a finite time >= 0 s"), Some("duration")));
        }
        Ok(self.inner.config().learning.duration_bin(duration))
    }

    /// Centre of each ω_dv interval of the learning controller, rad/s.
    #[wasm_bindgen(js_name = stateCentres)]
    pub fn state_centres(&self) -> Vec<f64> {
        let p = &self.inner.config().learning;
        (0..p.n_states()).map(|s| p.state_centre(s)).collect()
    }

    /// The learned policy as JSON: the Q-table (format `biped-rl/q-table`) of the table agent, or
    /// the weights (format `biped-rl/linear-weights`) of the linear one; the CLI and the FMU read
    /// both, and every value round-trips exactly.
    pub fn policy(&self) -> Result<String, js_sys::Error> {
        match self.inner.controller().agent() {
            Agent::Table(a) => convert::to_json_text(a.q()),
            Agent::Linear(a) => convert::to_json_text(a.weights()),
        }
    }

    /// Loads a policy written by `policy()` (or the CLI/FMU) for this simulation's agent kind:
    /// a Q-table for `agent_kind` table, linear weights for linear; its shape (or coder) must fit
    /// the learning parameters. Throws on malformed JSON, a foreign format or a wrong shape.
    #[wasm_bindgen(js_name = loadPolicy)]
    pub fn load_policy(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "string")] json: &JsValue,
    ) -> Result<(), js_sys::Error> {
        let json = convert::string_arg("json", json)?;
        let loaded = match self.inner.controller().agent() {
            Agent::Table(_) => {
                self.inner.load_policy(convert::policy_from_json(&json, Q_TABLE_FORMAT, Q_TABLE_VERSION)?)
            }
            Agent::Linear(_) => self.inner.load_weights(convert::policy_from_json(
                &json,
                LINEAR_WEIGHTS_FORMAT,
                LINEAR_WEIGHTS_VERSION,
            )?),
        };
        loaded.map_err(|e| sim_error("loadPolicy", &e))
    }

    /// The whole state (plant, controllers, Q-table, traces, random generators, trials) as bytes:
    /// the core's snapshot (format `biped-rl/simulation`) in postcard encoding.
    pub fn snapshot(&self) -> Result<Vec<u8>, js_sys::Error> {
        self.inner.to_snapshot().to_postcard().map_err(|e| error(&format!("snapshot: {e}"), None))
    }

    /// A simulation restored from `snapshot()` bytes; it continues bit-identically. Throws on
    /// garbage, truncated or inconsistent bytes.
    pub fn restore(
        #[wasm_bindgen(unchecked_param_type = "Uint8Array")] bytes: &JsValue,
    ) -> Result<Simulation, js_sys::Error> {
        if !bytes.is_instance_of::<js_sys::Uint8Array>() {
            return Err(error("invalid argument `bytes`: must be a Uint8Array (from snapshot())", Some("bytes")));
        }
        let bytes = js_sys::Uint8Array::new(bytes).to_vec();
        let snapshot = convert::snapshot_from_bytes(&bytes)?;
        let inner = biped_core::Simulation::from_snapshot(snapshot).map_err(|e| sim_error("restore", &e))?;
        Ok(Self::wrap(inner))
    }

    /// The nominal limit cycle of the PD gait (ω*_st, period, step length, speed, Floquet moduli).
    #[wasm_bindgen(unchecked_return_type = "NominalGait")]
    pub fn nominal(&self) -> Result<JsValue, js_sys::Error> {
        let c = self.inner.nominal();
        to_js(&shapes::NominalGait {
            omega_st: c.omega_st,
            period: c.period,
            step_length: c.step_length,
            speed: c.speed,
            floquet_moduli: c.floquet_moduli.clone(),
            stable: c.stable,
        })
    }
}

/// Digest of the cross-target determinism reference run (`biped_core::sim::golden`), hex; equal to
/// `goldenExpected()` when this build computes bit-for-bit what the native build computes.
/// The keys of [`vocabulary`]'s object, in its order (also its TypeScript declaration's).
pub const VOCABULARY_KEYS: [&str; 6] =
    ["controllerMode", "agentKind", "tieBreak", "failureKind", "failureCause", "trialEnd"];

/// The core's names of the coded values the package reports, each as `[{ name, code,
/// description }]` in code order: `{ controllerMode, agentKind, tieBreak, failureKind,
/// failureCause, trialEnd }` (code 0 of the last three is "none"). Pages take their texts from here.
#[wasm_bindgen(unchecked_return_type = "Vocabulary")]
pub fn vocabulary() -> JsValue {
    use biped_core::control::{agent::AgentKind, sarsa::TieBreak, trial::TrialEnd};
    use biped_core::physics::walker::{FailureCause, FailureKind};
    use convert::vocabulary_of;
    let out = js_sys::Object::new();
    let lists = [
        vocabulary_of::<ControllerMode>(),
        vocabulary_of::<AgentKind>(),
        vocabulary_of::<TieBreak>(),
        vocabulary_of::<FailureKind>(),
        vocabulary_of::<FailureCause>(),
        vocabulary_of::<TrialEnd>(),
    ];
    for (key, list) in VOCABULARY_KEYS.into_iter().zip(lists) {
        // Setting a property on a fresh plain object cannot fail; ignore the impossible case.
        let _ = js_sys::Reflect::set(&out, &key.into(), &list);
    }
    out.into()
}

/// The segments of a seeded rough floor (the core's `RoughFloor`): from `start` over `length` m,
/// steps uniform in ±`h` m every `minLength`–`maxLength` m, slopes uniform in ±`slope` rad; the
/// same seed gives the same floor on every target. Put them in the configuration's `floor`.
/// Throws an `Error` naming the bad value (e.g. `rise.high` for an `h` out of range).
#[wasm_bindgen(js_name = roughFloor, unchecked_return_type = "Segment[]")]
pub fn rough_floor(
    start: f64,
    length: f64,
    h: f64,
    #[wasm_bindgen(js_name = minLength)] min_length: f64,
    #[wasm_bindgen(js_name = maxLength)] max_length: f64,
    slope: f64,
    seed: f64,
) -> Result<JsValue, js_sys::Error> {
    let seed = convert::seed("seed", seed)?;
    let floor = biped_core::physics::terrain::RoughFloor::new(start, length, h, (min_length, max_length), slope);
    let terrain = floor.generate(seed).map_err(|e| convert::floor_error("roughFloor", &e))?;
    to_js(terrain.segments())
}

#[wasm_bindgen(js_name = goldenDigest)]
pub fn golden_digest() -> Result<String, js_sys::Error> {
    golden::reference_run().map(|r| r.digest()).map_err(|e| sim_error("goldenDigest", &e))
}

/// The committed reference digest (recorded natively).
#[wasm_bindgen(js_name = goldenExpected)]
pub fn golden_expected() -> String {
    golden::GOLDEN_DIGEST.to_string()
}

/// Speed benchmark workload: walks the nominal PD gait of `sim` for `seconds` s in `advance`
/// steps of `frame` s inside wasm (the same loop as `core/examples/sim_speed.rs`); returns the
/// heel strikes taken.
#[wasm_bindgen(js_name = benchNominalWalk)]
pub fn bench_nominal_walk(sim: &mut Simulation, seconds: f64, frame: f64) -> Result<u32, js_sys::Error> {
    if !(seconds.is_finite() && (0.0..=3600.0).contains(&seconds)) {
        return Err(error(&format!("benchNominalWalk: seconds = {seconds} must be in [0, 3600] s"), Some("seconds")));
    }
    if !(frame.is_finite() && frame > 1e-4) {
        return Err(error(&format!("benchNominalWalk: frame = {frame} must be finite and > 1e-4 s"), Some("frame")));
    }
    golden::nominal_walk(&mut sim.inner, seconds, frame).map_err(|e| sim_error("benchNominalWalk", &e))
}

/// Version of this package (the workspace version).
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}
