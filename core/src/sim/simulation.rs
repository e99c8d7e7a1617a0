//! The running simulation that adapters drive (FMU, wasm, CLI): plant, PD, learning controller,
//! trials and their statistics, with one serde snapshot of everything.

use crate::control::agent::Agent;
use crate::control::learning::{AgentMode, LearningController, LearningParams};
use crate::control::linear_sarsa::LinearWeights;
use crate::control::runner::{TrialContext, TrialRunner};
use crate::control::sarsa::QTable;
use crate::control::trial::{TrialEnd, TrialPlan, TrialSetup, TrialStart, TrialSummary};
use crate::gait::finder::{describe_starts, find_gait, GaitFinder};
use crate::gait::LimitCycle;
use crate::physics::params::{ParamError, PdParams, SimOptions, WalkerParams};
use crate::physics::terrain::{FloorError, Segment, StepDown, Terrain};
use crate::physics::walker::{Event, FailureCause, FailureKind, HeelStrike, Pulse, SimError, Walker, WalkerState};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use thiserror::Error;

crate::coded_enum! {
    /// Which controller drives the hip set-point.
    #[derive(Default)]
    pub enum ControllerMode {
        /// The PD controller alone.
        #[default]
        Pd = 0 => "pd": "the PD controller alone",
        /// PD plus the learned policy, greedy (no exploration, no learning).
        Learned = 1 => "learned": "PD plus the learned policy, greedy",
        /// PD plus Sarsa(λ) learning online (exploring, updating).
        Learning = 2 => "learning": "PD plus Sarsa(lambda) learning online",
        /// PD plus an offset set from outside (host-side controller).
        External = 3 => "external": "PD plus an external set-point offset (input set_point_offset)",
    }
}

impl ControllerMode {
    fn agent_mode(self) -> AgentMode {
        match self {
            Self::Pd | Self::External => AgentMode::Off,
            Self::Learned => AgentMode::Greedy,
            Self::Learning => AgentMode::Learning,
        }
    }
}

/// Everything that defines a simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Mechanics.
    pub walker: WalkerParams,
    /// PD hip controller.
    pub pd: PdParams,
    /// Contact, failure and integrator settings.
    pub options: SimOptions,
    /// Learning controller.
    pub learning: LearningParams,
    /// Trial set-up (used when trials restart).
    pub trial: TrialSetup,
    /// Step-downs of the floor (added onto `floor`).
    pub terrain: Vec<StepDown>,
    /// The floor's segments (step-ups, step-downs, slopes; empty: level), sorted by start, as
    /// a `biped-rl/floor` profile or [`crate::physics::terrain::RoughFloor::generate`] gives
    /// them. `terrain`'s step-downs are added onto it.
    pub floor: Vec<Segment>,
    /// Controller mode.
    pub mode: ControllerMode,
    /// Seed of every random draw (exploration, tie-breaks, random trial heights).
    pub seed: u64,
    /// After a fall, start a new trial on the limit cycle (a long run becomes an experiment).
    pub restart_after_fall: bool,
    /// Step-down of each restarted trial, m (0: none). Several values: one drawn per trial.
    pub trial_drops: Vec<f64>,
    /// Trials also end on convergence and at the step cap in every controller mode (by default
    /// only while learning): a PD or learned-policy walk then runs the same step-down trials as
    /// the offline runner, and hosts read their outcome instead of re-deriving it.
    pub end_trials: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            walker: WalkerParams::default(),
            pd: PdParams::default(),
            options: SimOptions::default(),
            learning: LearningParams::default(),
            trial: TrialSetup::default(),
            terrain: Vec::new(),
            floor: Vec::new(),
            mode: ControllerMode::Pd,
            seed: 1,
            restart_after_fall: false,
            trial_drops: Vec::new(),
            end_trials: false,
        }
    }
}

impl SimConfig {
    /// Checks every field; the error names the first bad parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.walker.validate()?;
        self.pd.validate()?;
        self.options.validate()?;
        self.learning.validate()?;
        self.trial.validate()?;
        Terrain::new(self.terrain.clone())?;
        Terrain::from_segments(self.floor.clone()).map_err(|e| e.to_param_error())?;
        for d in &self.trial_drops {
            crate::util::spec::TRIAL_DROPS.check(*d)?;
        }
        Ok(())
    }

    /// The floor a walk starts on: `floor`'s segments with `terrain`'s step-downs added.
    pub fn start_floor(&self) -> Result<Terrain, SimulationError> {
        Ok(self.start_floor_checked()?)
    }

    /// [`SimConfig::start_floor`], its error as a parameter error of `floor` or `terrain`.
    fn start_floor_checked(&self) -> Result<Terrain, ParamError> {
        let mut floor = Terrain::from_segments(self.floor.clone()).map_err(|e| e.to_param_error())?;
        for edge in Terrain::new(self.terrain.clone())?.edges() {
            floor.insert(edge);
        }
        Ok(floor)
    }
}

/// Errors creating or restoring a simulation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimulationError {
    /// A parameter is invalid.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The simulation itself failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The parameters give no stable walking cycle to start from.
    #[error("no stable walking limit cycle for these parameters: {0}")]
    NoGait(String),
    /// A snapshot or policy could not be read.
    #[error("invalid snapshot: {0}")]
    Snapshot(String),
    /// A policy (Q-table) does not fit the learning parameters.
    #[error("invalid policy: {0}")]
    Policy(String),
    /// The floor's segments are refused (the message names the field).
    #[error("invalid floor: {0}")]
    Floor(String),
}

impl From<FloorError> for SimulationError {
    fn from(e: FloorError) -> Self {
        Self::Floor(e.to_string())
    }
}

/// Something that happened during `advance`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SimEvent {
    /// A heel strike with the controller's ω_dv and φ_act.
    HeelStrike {
        /// The impact.
        strike: HeelStrike,
        /// ω_dv just after it, rad/s.
        omega_dv: f64,
        /// Set-point pulse chosen, rad.
        phi_act: f64,
    },
    /// The walker fell.
    Fall(crate::physics::walker::Failure),
    /// A trial ended (fall, convergence or step cap) and its summary was recorded.
    TrialEnded(TrialSummary),
}

/// Values for display and FMU outputs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Observation {
    /// Time, s.
    pub time: f64,
    /// Stance leg angle, rad.
    pub q1: f64,
    /// Swing leg angle, rad.
    pub q2: f64,
    /// Stance leg rate, rad/s.
    pub q1d: f64,
    /// Swing leg rate, rad/s.
    pub q2d: f64,
    /// Hip angle φ_r, rad.
    pub hip_angle: f64,
    /// Hip torque, N·m.
    pub hip_torque: f64,
    /// Hip position (x, y), m.
    pub hip: [f64; 2],
    /// Stance sole point, m.
    pub stance_foot: [f64; 2],
    /// Swing sole point, m.
    pub swing_foot: [f64; 2],
    /// Physical leg (0/1) in stance.
    pub stance_leg: u8,
    /// Heel strikes in this trial.
    pub steps: u32,
    /// Trials started so far (1 for the first).
    pub trials: u32,
    /// Whether the walker lies fallen.
    pub fallen: bool,
    /// ω_dv at the last heel strike, rad/s.
    pub omega_dv: f64,
    /// Set-point offset from the learning controller in effect now, rad.
    pub phi_act: f64,
    /// Reward of the latest step (heel strike or fall), also when that step ended a trial
    /// and a new one has started.
    pub last_reward: f64,
    /// Average reward of the last finished trial.
    pub last_trial_average_reward: f64,
    /// How the last finished trial ended: the [`TrialEnd`] code (0 none yet).
    pub last_trial_end: i32,
    /// How the walker lying fallen fell: the [`FailureKind`] code (0 while it walks).
    pub failure_kind: i32,
    /// What was detected at that fall: the `FailureCause` code (0 while it walks).
    pub failure_cause: i32,
    /// Steps (rewards, the failure included) of the last finished trial (0 before).
    pub last_trial_steps: u32,
    /// Time of the last heel strike, s (the walk starts just after one at t = 0).
    pub last_heel_strike_time: f64,
    /// Heel strikes since the simulation started (over all trials).
    pub heel_strikes: u64,
    /// Steps (rewards) in the running trial.
    pub trial_steps: u32,
    /// Mechanical energy, J.
    pub energy: f64,
    /// Height of the floor under the hip, m (slope frame; a scheduled step not yet landed is
    /// not counted).
    pub floor_height: f64,
    /// Slope of the floor segment under the hip relative to `walker.slope`, rad, positive downhill.
    pub floor_slope: f64,
}

/// Snapshot header: format tag and version.
pub const SNAPSHOT_FORMAT: &str = "biped-rl/simulation";
/// Current snapshot version (3: the controller's agent is `{"table": …}` or `{"linear": …}`,
/// and the learning parameters have `agent_kind` and `linear`; 4: the walker's floor is segments
/// with slopes, its state has the stance segment's slope, the options the contact rule; 5: the
/// walker's push-off input, the learning parameters' actuator and push-off step).
pub const SNAPSHOT_VERSION: u32 = 5;

/// The bookkeeping of trials, shared by the running simulation and its snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrialBook {
    trials: Vec<TrialSummary>,
    trial_rng: Xoshiro256PlusPlus,
    trial_drop: f64,
    trial_count: u32,
    last_omega_dv: f64,
    last_heel_strike_time: f64,
    heel_strikes: u64,
    /// Reward of the latest step (heel strike or fall), kept when a new trial starts.
    #[serde(default)]
    last_reward: f64,
}

/// The whole state of a [`Simulation`] as one serde value (the snapshot of the FMU, the CLI and
/// wasm). [`Simulation::snapshot`] writes it as versioned JSON; an adapter that needs another
/// serde encoding (wasm: no JSON code in the module) goes through [`Simulation::to_snapshot`] and
/// [`Simulation::from_snapshot`], which checks it as [`Simulation::restore`] does.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Snapshot {
    format: String,
    version: u32,
    config: SimConfig,
    nominal: LimitCycle,
    walker: WalkerState,
    controller: LearningController,
    book: TrialBook,
}

/// The running simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    config: SimConfig,
    nominal: LimitCycle,
    walker: Walker,
    controller: LearningController,
    book: TrialBook,
    scratch: Vec<Event>,
}

impl Simulation {
    /// Builds a simulation: validates the configuration, finds the nominal limit cycle (ω*_st)
    /// and puts the walker on it just after a heel strike at t = 0.
    pub fn new(config: SimConfig) -> Result<Self, SimulationError> {
        config.validate()?;
        let nominal = nominal_cycle(&config)?;
        let controller =
            LearningController::new(config.learning, nominal.omega_st, config.mode.agent_mode(), config.seed)?;
        let trial_rng = Xoshiro256PlusPlus::seed_from_u64(config.seed ^ 0x7472_6961_6c73);
        let walker = Walker::new(
            config.walker,
            config.pd,
            config.options,
            config.start_floor()?,
            context(&config, &nominal).start_joint(),
        )?;
        let book = TrialBook {
            trials: Vec::new(),
            trial_rng,
            trial_drop: 0.0,
            trial_count: 1,
            last_omega_dv: 0.0,
            last_heel_strike_time: 0.0,
            heel_strikes: 0,
            last_reward: 0.0,
        };
        let mut sim = Self { config, nominal, walker, controller, book, scratch: Vec::new() };
        sim.begin_trial()?;
        Ok(sim)
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }
    /// The nominal limit cycle of the PD gait.
    pub fn nominal(&self) -> &LimitCycle {
        &self.nominal
    }
    /// The hybrid walker.
    pub fn walker(&self) -> &Walker {
        &self.walker
    }
    /// The learning controller.
    pub fn controller(&self) -> &LearningController {
        &self.controller
    }
    /// Summaries of the finished trials (the P curve is their `average_reward`).
    pub fn trials(&self) -> &[TrialSummary] {
        &self.book.trials
    }
    /// Time, s.
    pub fn time(&self) -> f64 {
        self.walker.time()
    }

    /// ω_dv at the last heel strike, rad/s (cheap; `observe` gives everything at once).
    pub fn last_omega_dv(&self) -> f64 {
        self.book.last_omega_dv
    }

    /// Trials started so far (1 for the first).
    pub fn trials_started(&self) -> u32 {
        self.book.trial_count
    }

    /// Hip work since the walk started (net, absolute), J.
    pub fn hip_work(&mut self) -> (f64, f64) {
        self.walker.hip_work()
    }

    fn trial_context(&self) -> TrialContext {
        context(&self.config, &self.nominal)
    }

    /// Draws the next trial's drops from `trial_drops` (heights uniformly, gaps by the set-up).
    fn draw_plan(&mut self) -> TrialPlan {
        self.config.trial.plan(&self.config.trial_drops, &mut self.book.trial_rng)
    }

    /// Starts a trial of the running walk: draws its plan and hands its first drop to the walker.
    fn begin_trial(&mut self) -> Result<(), ParamError> {
        let plan = self.draw_plan();
        self.book.trial_drop = plan.heights.first().copied().unwrap_or(0.0);
        let ends = self.trials_end_without_fall();
        self.controller.begin_trial(plan, &self.config.trial, ends);
        self.schedule_due_drop()
    }

    fn schedule_due_drop(&mut self) -> Result<(), ParamError> {
        match self.controller.trial_mut().take_due_drop() {
            Some(h) => crate::control::runner::schedule_drop(&mut self.walker, h),
            None => Ok(()),
        }
    }

    /// Whether trials end on convergence and at the step cap (learning, or `end_trials`).
    fn trials_end_without_fall(&self) -> bool {
        self.config.mode == ControllerMode::Learning || self.config.end_trials
    }

    /// Changes the controller mode (keeps the Q-table).
    pub fn set_mode(&mut self, mode: ControllerMode) {
        self.config.mode = mode;
        self.controller.set_mode(mode.agent_mode());
        let ends = self.trials_end_without_fall();
        self.controller.trial_mut().set_ends_without_fall(ends);
    }

    /// Sets the external set-point offset, rad (used in `External` mode; ignored otherwise).
    pub fn set_external_offset(&mut self, offset: f64) -> Result<(), ParamError> {
        let effective = if self.config.mode == ControllerMode::External { offset } else { 0.0 };
        crate::util::spec::EXTERNAL_OFFSET.check(offset)?;
        self.walker.set_external_offset(effective)
    }

    /// Lowers the floor under the next landing foot by `height` m.
    pub fn schedule_step_down(&mut self, height: f64) -> Result<(), ParamError> {
        self.walker.schedule_step_down(height)
    }

    /// Changes the floor under the next landing foot by `rise` m (> 0 a step-up, < 0 a
    /// step-down), under the options' contact rule.
    pub fn schedule_floor_step(&mut self, rise: f64) -> Result<(), ParamError> {
        self.walker.schedule_floor_step(rise)
    }

    /// Sets the push-off impulse along the trailing leg at each following heel strike, N·s (0:
    /// none); with `learning.actuator` push_off a learning or greedy agent sets it at each heel
    /// strike instead.
    pub fn set_push_off(&mut self, impulse: f64) -> Result<(), ParamError> {
        self.walker.set_push_off(impulse)
    }

    /// Replaces the Q-table (the learned policy); its shape must match the learning parameters.
    pub fn load_policy(&mut self, q: QTable) -> Result<(), SimulationError> {
        let seed = self.config.seed;
        self.controller.set_q_table(q, seed).map_err(|e| SimulationError::Policy(e.to_string()))
    }

    /// Replaces the linear agent's weights (the learned policy of `agent_kind` linear); their
    /// coder and actions must be the learning parameters'.
    pub fn load_weights(&mut self, weights: LinearWeights) -> Result<(), SimulationError> {
        let seed = self.config.seed;
        self.controller.set_weights(weights, seed).map_err(SimulationError::Policy)
    }

    /// Loads a policy from JSON: a Q-table (format `biped-rl/q-table`) for the table agent,
    /// linear weights (format `biped-rl/linear-weights`) for the linear one.
    pub fn load_policy_json(&mut self, json: &str) -> Result<(), SimulationError> {
        let policy = |e: &dyn std::fmt::Display| SimulationError::Policy(e.to_string());
        match self.controller.agent() {
            Agent::Table(_) => self.load_policy(QTable::from_json(json).map_err(|e| policy(&e))?),
            Agent::Linear(_) => self.load_weights(LinearWeights::from_json(json).map_err(|e| policy(&e))?),
        }
    }

    /// The learned policy as JSON: the Q-table, or the linear agent's weights.
    pub fn policy_json(&self) -> String {
        match self.controller.agent() {
            Agent::Table(a) => a.q().to_json().unwrap_or_default(),
            Agent::Linear(a) => a.weights().to_json().unwrap_or_default(),
        }
    }

    /// Current values for display and outputs.
    pub fn observe(&self) -> Observation {
        let s = self.walker.state();
        let (stance_foot, swing_foot) = self.walker.feet();
        let j = s.joint;
        let phi_act = self.walker.phi_act_now();
        Observation {
            time: s.time,
            q1: j.q1,
            q2: j.q2,
            q1d: j.q1d,
            q2d: j.q2d,
            hip_angle: j.hip_angle(),
            hip_torque: self.walker.hip_torque(),
            hip: self.walker.hip(),
            stance_foot,
            swing_foot,
            stance_leg: s.stance_leg,
            steps: s.steps,
            trials: self.trials_started(),
            fallen: s.fallen.is_some(),
            omega_dv: self.last_omega_dv(),
            phi_act,
            last_reward: self.book.last_reward,
            last_trial_average_reward: self.book.trials.last().map_or(0.0, |t| t.average_reward),
            last_trial_end: self.book.trials.last().map_or(0, |t| t.end().code()),
            failure_kind: FailureKind::code_of(s.fallen.map(|f| f.kind)),
            failure_cause: FailureCause::code_of(s.fallen.map(|f| f.cause)),
            last_trial_steps: self.book.trials.last().map_or(0, |t| t.steps),
            last_heel_strike_time: self.book.last_heel_strike_time,
            heel_strikes: self.book.heel_strikes,
            trial_steps: self.controller.trial().steps(),
            energy: self.walker.energy(),
            floor_height: s.terrain.height_at(self.walker.hip()[0]),
            floor_slope: s.terrain.line_at(self.walker.hip()[0]).slope,
        }
    }

    /// Advances by `dt` seconds and returns the events inside the interval.
    pub fn advance(&mut self, dt: f64) -> Result<Vec<SimEvent>, SimError> {
        let mut out = Vec::new();
        self.advance_into(dt, &mut out)?;
        Ok(out)
    }

    /// Advances by `dt` seconds, appending events to `out` (no allocation when nothing happens).
    pub fn advance_into(&mut self, dt: f64, out: &mut Vec<SimEvent>) -> Result<(), SimError> {
        self.advance_inner(dt, false, out).map(|_| ())
    }

    /// Advances by at most `dt` seconds, stopping right after the first heel strike or fall
    /// (and the trial end and restart it causes), so that a host sees every step's outcome at
    /// its exact time. Returns whether it stopped early; events are appended to `out`.
    pub fn advance_to_next_step(&mut self, dt: f64, out: &mut Vec<SimEvent>) -> Result<bool, SimError> {
        self.advance_inner(dt, true, out)
    }

    /// Whether the walker stands just after a heel strike (or at the start of the walk, or of
    /// a trial): the moment a host-side controller chooses the step's pulse
    /// ([`Simulation::set_step_action`]).
    pub fn at_heel_strike(&self) -> bool {
        self.walker.fallen().is_none() && self.walker.time() == self.walker.state().step_start
    }

    /// Sets the host's set-point pulse φ_act (rad) for the step that begins at the heel strike
    /// where the walker stands ([`Simulation::at_heel_strike`]), in [`ControllerMode::External`]:
    /// it is applied from that heel strike for `pulse_duration` s (<= 0: the whole step), as the
    /// learning controller's pulses are, recorded as the step's action and charged in the next
    /// step's reward 5 − φ_act − ω_dv. The trial state machine thus scores a host's actions
    /// exactly as its own. 0 means no pulse.
    pub fn set_step_action(&mut self, phi_act: f64) -> Result<(), ParamError> {
        crate::util::spec::STEP_ACTION.check(phi_act)?;
        if self.config.mode != ControllerMode::External {
            return Err(ParamError {
                name: "step_action",
                value: phi_act,
                rule: "needs controller mode external (3)".into(),
            });
        }
        if !self.at_heel_strike() {
            return Err(ParamError {
                name: "step_action",
                value: phi_act,
                rule: "can only be set while the walker stands at a heel strike (stop at each step)".into(),
            });
        }
        let start = self.walker.state().step_start;
        let d = self.config.learning.pulse_duration;
        let until = if d > 0.0 { start + d } else { f64::INFINITY };
        let pulse = (phi_act != 0.0).then_some(Pulse { amplitude: phi_act, until });
        self.walker.set_pulse(pulse)?;
        self.controller.record_host_action(phi_act);
        Ok(())
    }

    fn advance_inner(&mut self, dt: f64, stop_at_step: bool, out: &mut Vec<SimEvent>) -> Result<bool, SimError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(SimError::BadInterval(dt));
        }
        let t_end = self.walker.time() + dt;
        while self.walker.time() < t_end {
            self.scratch.clear();
            if self.walker.fallen().is_some() {
                // Lying fallen: only time passes.
                let remaining = t_end - self.walker.time();
                self.walker.advance(remaining, &mut crate::physics::walker::NoPulse, &mut self.scratch)?;
                break;
            }
            self.walker.advance_until_event(t_end, &mut self.controller, &mut self.scratch)?;
            let mut restart_at = None;
            if let Some(ev) = self.scratch.first().copied() {
                match ev {
                    Event::HeelStrike(hs) => {
                        let rec = self.controller.trial_steps().last().copied();
                        let omega_dv = rec.map_or(hs.post.q1d - self.nominal.omega_st, |r| r.omega_dv);
                        self.book.last_omega_dv = omega_dv;
                        self.book.last_heel_strike_time = hs.time;
                        self.book.heel_strikes += 1;
                        self.book.last_reward = rec.map_or(0.0, |r| r.reward);
                        out.push(SimEvent::HeelStrike {
                            strike: hs,
                            omega_dv,
                            phi_act: rec.map_or(0.0, |r| r.phi_act),
                        });
                        // Heights were validated; scheduling cannot fail.
                        let _ = self.schedule_due_drop();
                        if let Some(end) = self.controller.trial().end() {
                            self.record_trial(None, end == TrialEnd::Converged, out);
                            restart_at = Some(hs.time);
                        }
                    }
                    Event::Failure(f) => {
                        out.push(SimEvent::Fall(f));
                        self.controller.fail_trial(f.time);
                        self.book.last_reward = self.config.learning.failure_reward;
                        self.record_trial(Some(f.kind), false, out);
                        if self.config.restart_after_fall {
                            restart_at = Some(f.time);
                        }
                    }
                }
            }
            let stepped = !self.scratch.is_empty();
            if let Some(t) = restart_at {
                self.restart_trial(t)?;
            }
            if stop_at_step && stepped {
                return Ok(true);
            }
        }
        Ok(false)
    }

    fn record_trial(&mut self, failure: Option<FailureKind>, converged: bool, out: &mut Vec<SimEvent>) {
        let trial = self.controller.trial();
        let summary = TrialSummary {
            index: self.book.trials.len() as u32,
            drop: self.book.trial_drop,
            steps: trial.steps(),
            average_reward: trial.average_reward(),
            failure,
            converged,
        };
        self.book.trials.push(summary);
        out.push(SimEvent::TrialEnded(summary));
    }

    /// Starts the next trial at `time`: on the cycle (after a fall, or always with
    /// [`TrialStart::OnCycle`]) or where the walker is.
    fn restart_trial(&mut self, time: f64) -> Result<(), SimError> {
        let on_cycle = self.walker.fallen().is_some() || self.config.trial.start == TrialStart::OnCycle;
        if on_cycle {
            let ctx = self.trial_context();
            let offset = self.walker.state().external_offset;
            self.walker = Walker::new_at(
                self.config.walker,
                self.config.pd,
                self.config.options,
                self.config.start_floor_checked()?,
                ctx.start_joint(),
                time,
            )?;
            self.walker.set_external_offset(offset)?;
        }
        self.book.trial_count += 1;
        let explore = self.config.trial.explore_trials;
        if explore > 0 && self.book.trial_count > explore {
            // Validated parameters: ε = 0 is always accepted.
            let _ = self.controller.set_epsilon(0.0);
        }
        self.begin_trial()?;
        Ok(())
    }

    /// Resets to a fresh start with the same configuration (the Q-table or the weights are
    /// kept when `keep_policy`).
    pub fn reset(&mut self, keep_policy: bool) -> Result<(), SimulationError> {
        let agent = self.controller.agent().clone();
        *self = Self::new(self.config.clone())?;
        if keep_policy {
            match agent {
                Agent::Table(a) => self.load_policy(a.q().clone())?,
                Agent::Linear(a) => self.load_weights(a.weights().clone())?,
            }
        }
        Ok(())
    }

    /// Runs `n` complete learning trials off-line (each with a drawn plan of drops, from the
    /// limit cycle or where the previous off-line trial left off), updating the Q-table; the
    /// displayed walk is not disturbed.
    pub fn train_trials(&mut self, n: u32) -> Result<Vec<TrialSummary>, SimulationError> {
        let mut runner = TrialRunner::new(self.trial_context());
        let saved = self.controller.suspend();
        self.controller.set_mode(AgentMode::Learning);
        let mut out = Vec::with_capacity(n as usize);
        let mut result = Ok(());
        for _ in 0..n {
            let plan = self.draw_plan();
            let index = self.book.trials.len() as u32;
            match runner.run(&mut self.controller, plan, index) {
                Ok(summary) => {
                    self.book.trials.push(summary);
                    out.push(summary);
                }
                Err(e) => {
                    result = Err(e);
                    break;
                }
            }
        }
        self.controller.resume(saved);
        result?;
        Ok(out)
    }

    /// Sets the exploration probability ε.
    pub fn set_epsilon(&mut self, epsilon: f64) -> Result<(), ParamError> {
        self.controller.set_epsilon(epsilon).map_err(|_| ParamError {
            name: "epsilon",
            value: epsilon,
            rule: format!("must be {}", crate::util::spec::EPSILON.rule()).into(),
        })
    }

    /// The whole state as bytes (versioned JSON): plant, controller, the agent (Q-table or
    /// weights, traces), RNGs, trials.
    pub fn snapshot(&self) -> Vec<u8> {
        serde_json::to_vec(&self.to_snapshot()).unwrap_or_default()
    }

    /// The whole state as a serde value, for an encoding other than [`Simulation::snapshot`]'s JSON.
    pub fn to_snapshot(&self) -> Snapshot {
        Snapshot {
            format: SNAPSHOT_FORMAT.to_string(),
            version: SNAPSHOT_VERSION,
            config: self.config.clone(),
            nominal: self.nominal.clone(),
            walker: self.walker.state().clone(),
            controller: self.controller.clone(),
            book: self.book.clone(),
        }
    }

    /// Restores a simulation from `snapshot()` bytes; garbage, truncated or inconsistent bytes
    /// give an error.
    pub fn restore(bytes: &[u8]) -> Result<Self, SimulationError> {
        let text = std::str::from_utf8(bytes)
            .map_err(|e| SimulationError::Snapshot(format!("not a biped-rl snapshot: {e}")))?;
        crate::util::envelope::check(text, SNAPSHOT_FORMAT, SNAPSHOT_VERSION)
            .map_err(|e| SimulationError::Snapshot(format!("not a biped-rl snapshot: {e}")))?;
        let snap: Snapshot =
            serde_json::from_slice(bytes).map_err(|e| SimulationError::Snapshot(format!("corrupt snapshot: {e}")))?;
        Self::from_snapshot(snap)
    }

    /// A simulation from a decoded [`Snapshot`], with the checks of [`Simulation::restore`]: the
    /// format tag and version, the configuration, the plant state and the controller.
    pub fn from_snapshot(snap: Snapshot) -> Result<Self, SimulationError> {
        crate::util::envelope::check_tags(&snap.format, snap.version, SNAPSHOT_FORMAT, SNAPSHOT_VERSION)
            .map_err(|e| SimulationError::Snapshot(format!("not a biped-rl snapshot: {e}")))?;
        snap.config.validate()?;
        let walker = Walker::from_parts(snap.config.walker, snap.config.pd, snap.config.options, snap.walker)?;
        snap.controller.validate().map_err(SimulationError::Snapshot)?;
        if snap.controller.params() != &snap.config.learning {
            return Err(SimulationError::Snapshot("controller parameters differ from the configuration".into()));
        }
        Ok(Self {
            config: snap.config,
            nominal: snap.nominal,
            walker,
            controller: snap.controller,
            book: snap.book,
            scratch: Vec::new(),
        })
    }
}

fn context(config: &SimConfig, nominal: &LimitCycle) -> TrialContext {
    TrialContext {
        walker: config.walker,
        pd: config.pd,
        options: config.options,
        nominal: nominal.section,
        setup: config.trial,
    }
}

/// The nominal limit cycle for a configuration: the stable period-1 gait of the gait finder
/// ([`crate::gait::finder::find_gait`], which tries the calibrated gait first).
pub fn nominal_cycle(config: &SimConfig) -> Result<LimitCycle, SimulationError> {
    // The default finder settles the calibrated gait for 20 steps before Newton, as before.
    let found = find_gait(&config.walker, &config.pd, &config.options, &GaitFinder::default())
        .map_err(|e| SimulationError::NoGait(e.to_string()))?;
    let c = found.cycle;
    if !c.stable {
        return Err(SimulationError::NoGait(format!(
            "the limit cycle is unstable (|λ|max = {:.3}); tried {}",
            c.floquet_moduli[0],
            describe_starts(&found.starts)
        )));
    }
    Ok(c)
}
