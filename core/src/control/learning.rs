//! The paper's learning controller (§III): at each heel strike it reads ω_dv, the deviation of
//! the stance rate from its nominal value, and — when ω_dv > 0.1 rad/s — adds a short pulse
//! φ_act ∈ {0, 0.1, …, 2.0} rad to the PD set-point, chosen by Sarsa(λ): the paper's Q-table,
//! or (the paper's future work, [`LearningParams::agent_kind`]) linear Sarsa(λ) over tile-coded
//! features of what the robot measures ([`crate::control::features`]). Both agents sit behind
//! one interface ([`crate::control::agent::Agent`]) and get the same exploration, rewards, trial
//! machine and learning options: everything below is written once, for either.
//!
//! Open choices of the paper are named parameters here (defaults from the model notes):
//! discount γ = 0.9, rectangular pulse of 0.1 s from the heel strike, no action and no update
//! while ω_dv ≤ 0.1, and a pending transition is closed at the next decision (its reward is the
//! one of the step right after the action), at a failure (−100) or at convergence.

use crate::control::agent::{Agent, AgentError, AgentKind, AgentState, LinearParams};
use crate::control::features::{Feature, Measured};
use crate::control::linear_sarsa::{LinearSarsaAgent, LinearWeights};
use crate::control::sarsa::{QTable, SarsaAgent, SarsaError, SarsaParams};
use crate::control::tile_coding::MAX_FEATURES;
use crate::control::trial::{StepRecord, Trial, TrialEnd, TrialPlan, TrialSetup};
use crate::physics::params::{check, ParamError};
use crate::physics::walker::{HeelStrike, HeelStrikeHook, Pulse};
use crate::util::spec as table;
use serde::{Deserialize, Serialize};

/// Parameters of the learning controller and of its reward.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearningParams {
    /// Sarsa(λ) parameters (α 0.5, γ 0.9, λ 0.5, ε 0.3, T 10, replacing traces).
    pub sarsa: SarsaParams,
    /// Lowest interval boundary of ω_dv, rad/s (paper: −2.0).
    pub state_min: f64,
    /// Highest interval boundary of ω_dv, rad/s (paper: 2.0).
    pub state_max: f64,
    /// Width of a state interval, rad/s (paper: 0.1).
    pub state_step: f64,
    /// Number of actions: φ_act = i · action_step for i in 0..n_actions (paper: 21).
    pub n_actions: u32,
    /// Spacing of the actions, rad (paper: 0.1).
    pub action_step: f64,
    /// The agent acts only when ω_dv exceeds this, rad/s (paper: 0.1).
    pub trigger: f64,
    /// Duration of the rectangular set-point pulse from the heel strike, s (open; 0.1).
    /// Zero or less means "until the next heel strike".
    pub pulse_duration: f64,
    /// Constant of the step reward 5 − φ_act(k−1) − ω_dv(k) (paper: 5).
    pub reward_constant: f64,
    /// Reward of a failure (paper: −100).
    pub failure_reward: f64,
    /// |ω_dv| below this counts as a converged step, rad/s (paper: 0.1).
    pub converge_threshold: f64,
    /// Consecutive converged steps that end a trial (paper: 10).
    pub converge_steps: u32,
    /// What the return to the limit cycle is worth to the pending action (faithful: terminal).
    pub converged_value: ConvergedValue,
    /// What a trial cut by the step cap is worth (faithful reading so far: terminal).
    pub truncation: Truncation,
    /// How steps on which the agent is not triggered enter the pending transition.
    pub untriggered: Untriggered,
    /// How ω_dv enters the step reward (paper eq. 5: signed).
    pub reward_deviation: RewardDeviation,
    /// With chained drops: one learning episode per trial, or one per drop.
    pub chained_episode: ChainedEpisode,
    /// A second state feature (extension, not in the paper): the duration of the step that just
    /// ended, in this many bins (1: no feature, the paper's state).
    pub duration_bins: u32,
    /// Upper edge of the first duration bin, s (shorter steps fall in it).
    pub duration_min: f64,
    /// Width of the middle duration bins, s (the last bin takes every longer step).
    pub duration_step: f64,
    /// Which agent learns (default the paper's table). The table reads the ω_dv grid and the
    /// duration bins above; the linear agent reads `linear`.
    pub agent_kind: AgentKind,
    /// The linear agent's features and tiling (used with [`AgentKind::Linear`]).
    pub linear: LinearParams,
    /// Symmetric trigger (extension, not in the paper): the agent acts when |ω_dv| exceeds
    /// `trigger`, so also after the slow steps a step-up causes (false: the paper's ω_dv >
    /// trigger).
    pub symmetric_trigger: bool,
    /// What the action drives (extension): the paper's hip pulse, or a push-off along the
    /// trailing leg. The step reward charges action a as a · action_step either way.
    pub actuator: Actuator,
    /// Spacing of the push-off actions, N·s (with [`Actuator::PushOff`]).
    pub push_off_step: f64,
}

crate::coded_enum! {
    /// What the agent's action drives.
    #[derive(Default)]
    pub enum Actuator {
        /// A set-point pulse φ_act = a · action_step at the heel strike (the paper's).
        #[default]
        HipPulse = 0 => "hip_pulse": "a hip set-point pulse phi_act = a * action_step after the heel strike (the paper's)",
        /// An impulsive push-off a · push_off_step along the trailing leg just before the next
        /// heel strike (extension; Byl & Tedrake's actuated compass gait): it adds energy.
        PushOff = 1 => "push_off": "a push-off impulse a * push_off_step along the trailing leg just before the next heel strike (extension)",
    }
}

/// Learning episodes of a trial with chained drops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChainedEpisode {
    /// The trial is one episode: the return of an action includes the later, exogenous drops.
    #[default]
    Trial,
    /// Each drop starts an episode: when the next drop is scheduled, the pending action is
    /// truncated (bootstrapped as by [`Truncation::Bootstrap`]), so its value is that of the
    /// recovery it led to, not of drops that no action could have prevented.
    Drop,
}

/// The value of a trial's return to the limit cycle, for the pending action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConvergedValue {
    /// A terminal transition: the target is the reward alone (the faithful reading; it pays
    /// an action that keeps ω_dv above the trigger ≈ r/(1 − γ) but one that converges only r).
    #[default]
    Terminal,
    /// The value of walking on along the nominal gait: target r + γⁿ · c/(1 − γ), with c the
    /// reward constant (the reward of a nominal step).
    WalkOn,
}

/// The value of a trial cut by the step cap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Truncation {
    /// Closed as if terminal (target r).
    #[default]
    Terminal,
    /// Truncated, not terminated (as Gymnasium separates them): bootstrapped with the greedy
    /// value of the current state, or the nominal gait's c/(1 − γ) when not triggered.
    Bootstrap,
}

/// How untriggered steps (ω_dv ≤ trigger) enter the pending transition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Untriggered {
    /// Skipped: the transition's reward is that of the step right after the action, and it
    /// bootstraps with γ at the next decision (the faithful reading).
    #[default]
    Skip,
    /// Chained into one semi-Markov step: reward Σ γʲ r_j over the n steps, bootstrap γⁿ.
    Chain,
}

/// How ω_dv enters the step reward c − φ_act(k−1) − dev(ω_dv(k)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardDeviation {
    /// dev = ω_dv (paper eq. 5: a slow step earns more).
    #[default]
    Signed,
    /// dev = |ω_dv| (too slow and too fast cost alike).
    Absolute,
}

impl Default for LearningParams {
    fn default() -> Self {
        Self {
            sarsa: SarsaParams::default(),
            state_min: -2.0,
            state_max: 2.0,
            state_step: 0.1,
            n_actions: 21,
            action_step: 0.1,
            trigger: 0.1,
            pulse_duration: 0.1,
            reward_constant: 5.0,
            failure_reward: -100.0,
            converge_threshold: 0.1,
            converge_steps: 10,
            converged_value: ConvergedValue::Terminal,
            truncation: Truncation::Terminal,
            untriggered: Untriggered::Skip,
            reward_deviation: RewardDeviation::Signed,
            chained_episode: ChainedEpisode::Trial,
            duration_bins: 1,
            duration_min: 0.4,
            duration_step: 0.05,
            agent_kind: AgentKind::Table,
            linear: LinearParams::default(),
            symmetric_trigger: false,
            actuator: Actuator::HipPulse,
            push_off_step: 0.02,
        }
    }
}

impl LearningParams {
    /// Whether a step of ω_dv (rad/s) triggers the agent: ω_dv > trigger (the paper), or
    /// |ω_dv| > trigger with [`LearningParams::symmetric_trigger`].
    pub fn triggers(&self, omega_dv: f64) -> bool {
        if self.symmetric_trigger {
            omega_dv.abs() > self.trigger
        } else {
            omega_dv > self.trigger
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.sarsa.validate().map_err(|e| match e {
            SarsaError::InvalidParam { field, value, rule } => {
                ParamError { name: field, value, rule: format!("must be {rule}").into() }
            }
            _ => ParamError { name: "sarsa", value: f64::NAN, rule: "invalid Sarsa parameters".into() },
        })?;
        table::STATE_MIN.check(self.state_min)?;
        check("state_min", self.state_min, self.state_min < self.state_max, "must be finite and below state_max")?;
        table::STATE_MAX.check(self.state_max)?;
        table::STATE_STEP.check(self.state_step)?;
        let n = (self.state_max - self.state_min) / self.state_step;
        check("state_step", self.state_step, (1.0..=10_000.0).contains(&n), "must give 1..10000 intervals")?;
        table::N_ACTIONS.check_count(self.n_actions)?;
        table::ACTION_STEP.check(self.action_step)?;
        let largest = self.action_step * f64::from(self.n_actions - 1);
        check(
            "action_step",
            self.action_step,
            table::PULSE_AMPLITUDE.admits(largest),
            "the largest action (n_actions - 1)·action_step must be a set-point pulse the walker accepts",
        )?;
        table::PUSH_OFF_STEP.check(self.push_off_step)?;
        // Like the linear agent's relations below, this one matters only to its actuator.
        check(
            "push_off_step",
            self.push_off_step,
            self.actuator != Actuator::PushOff
                || table::PUSH_OFF.admits(self.push_off_step * f64::from(self.n_actions - 1)),
            "the largest action (n_actions - 1)·push_off_step must be a push-off the walker accepts",
        )?;
        table::TRIGGER.check(self.trigger)?;
        table::PULSE_DURATION.check(self.pulse_duration)?;
        table::REWARD_CONSTANT.check(self.reward_constant)?;
        table::FAILURE_REWARD.check(self.failure_reward)?;
        table::CONVERGE_THRESHOLD.check(self.converge_threshold)?;
        table::CONVERGE_STEPS.check_count(self.converge_steps)?;
        table::DURATION_BINS.check_count(self.duration_bins)?;
        table::DURATION_MIN.check(self.duration_min)?;
        table::DURATION_STEP.check(self.duration_step)?;
        self.linear.validate()?;
        if self.agent_kind == AgentKind::Linear {
            // The relations of the linear parameters (a coder they can make) matter only to it.
            self.linear.coder(self.omega_grid(), self.n_actions)?;
        }
        Ok(())
    }

    /// The ω_dv grid `(state_min, state_max)`, rad/s: the table's, and the linear agent's ω_dv range.
    pub fn omega_grid(&self) -> (f64, f64) {
        (self.state_min, self.state_max)
    }

    /// A fresh agent of [`LearningParams::agent_kind`] (zero values, or the linear agent's [`LinearParams::initial_weights`]; RNG seeded by `seed`).
    pub fn new_agent(&self, seed: u64) -> Result<Agent, ParamError> {
        let failed = |e: AgentError| ParamError { name: "learning", value: f64::NAN, rule: e.to_string().into() };
        Ok(match self.agent_kind {
            AgentKind::Table => Agent::Table(
                SarsaAgent::new(self.n_states(), self.n_actions, self.sarsa, seed).map_err(|e| failed(e.into()))?,
            ),
            AgentKind::Linear => {
                let coder = self.linear.coder(self.omega_grid(), self.n_actions)?;
                let weights = self.linear.initial_weights(coder, self.n_actions).map_err(failed)?;
                Agent::Linear(LinearSarsaAgent::with_weights(weights, self.sarsa, seed).map_err(failed)?)
            }
        })
    }

    /// Checks that an agent fits these parameters: its kind, and the table's shape or the
    /// linear agent's coder and actions.
    pub fn check_agent(&self, agent: &Agent) -> Result<(), String> {
        match agent {
            Agent::Table(a) if self.agent_kind == AgentKind::Table => {
                self.check_q_shape(a.q()).map_err(|e| e.to_string())
            }
            Agent::Linear(a) if self.agent_kind == AgentKind::Linear => self.check_weights(a.weights()),
            _ => Err(format!(
                "a {} agent, but the learning parameters ask for agent_kind {}",
                agent.kind().name(),
                self.agent_kind.name()
            )),
        }
    }

    /// Checks that linear weights have the coder and the actions these parameters make.
    pub fn check_weights(&self, w: &LinearWeights) -> Result<(), String> {
        let coder = self.linear.coder(self.omega_grid(), self.n_actions).map_err(|e| e.to_string())?;
        if w.coder().spec() != coder.spec() || w.n_actions() != self.n_actions {
            return Err(format!(
                "the weights' coder or actions ({} actions) differ from those of the learning parameters ({} actions, features {})",
                w.n_actions(),
                self.n_actions,
                self.linear.features.names()
            ));
        }
        Ok(())
    }

    /// The state of a heel strike for either agent: the table's index
    /// ([`LearningParams::state_of_strike`]) and the selected features' values.
    pub fn agent_state(&self, m: &Measured) -> AgentState {
        let mut values = [0.0; MAX_FEATURES];
        let mut len = 0;
        if self.agent_kind == AgentKind::Linear {
            for (slot, f) in values.iter_mut().zip(self.linear.features.iter()) {
                *slot = m.get(f);
                len += 1;
            }
        }
        AgentState { index: self.state_of_strike(m.omega_dv, m.step_duration), values, len }
    }

    /// Number of ω_dv intervals.
    pub fn n_omega_states(&self) -> u32 {
        libm::round((self.state_max - self.state_min) / self.state_step) as u32
    }

    /// Number of states: ω_dv intervals × duration bins.
    pub fn n_states(&self) -> u32 {
        self.n_omega_states() * self.duration_bins
    }

    /// Checks that a Q-table has the shape these parameters need (states × actions).
    pub fn check_q_shape(&self, q: &QTable) -> Result<(), SarsaError> {
        if q.n_states() == self.n_states() && q.n_actions() == self.n_actions {
            return Ok(());
        }
        Err(SarsaError::InvalidShape {
            n_states: q.n_states(),
            n_actions: q.n_actions(),
            reason: format!("the learning parameters need {} x {}", self.n_states(), self.n_actions),
        })
    }

    /// The duration bin of a step lasting `duration` s (0 without the feature).
    pub fn duration_bin(&self, duration: f64) -> u32 {
        if self.duration_bins <= 1 || duration.is_nan() || duration < self.duration_min {
            return 0;
        }
        let i = 1.0 + libm::floor((duration - self.duration_min) / self.duration_step);
        if i >= f64::from(self.duration_bins - 1) {
            self.duration_bins - 1
        } else {
            i as u32
        }
    }

    /// The state of a heel strike: its ω_dv interval, in the block of its step's duration bin.
    pub fn state_of_strike(&self, omega_dv: f64, duration: f64) -> u32 {
        self.state_of(omega_dv) + self.n_omega_states() * self.duration_bin(duration)
    }

    /// The state interval of `omega_dv` (values outside the boundaries fall in the end intervals).
    pub fn state_of(&self, omega_dv: f64) -> u32 {
        let n = self.n_omega_states();
        let i = libm::floor((omega_dv - self.state_min) / self.state_step);
        if i.is_nan() || i < 0.0 {
            0
        } else if i >= f64::from(n) {
            n - 1
        } else {
            i as u32
        }
    }

    /// Centre of the ω_dv interval of state `s`, rad/s (for plots of the policy).
    pub fn state_centre(&self, s: u32) -> f64 {
        self.state_min + (f64::from(s % self.n_omega_states().max(1)) + 0.5) * self.state_step
    }

    /// The set-point offset of action `a`, rad; with [`Actuator::PushOff`] what the step reward
    /// charges for it (the pulse of the same index).
    pub fn action_value(&self, a: u32) -> f64 {
        f64::from(a) * self.action_step
    }

    /// The push-off impulse of action `a`, N·s (0 unless the actuator is the push-off).
    pub fn push_off_value(&self, a: u32) -> f64 {
        match self.actuator {
            Actuator::HipPulse => 0.0,
            Actuator::PushOff => f64::from(a) * self.push_off_step,
        }
    }

    /// The reward of a step that ends with `omega_dv` after a pulse of `last_phi_act` rad.
    pub fn step_reward(&self, last_phi_act: f64, omega_dv: f64) -> f64 {
        let dev = match self.reward_deviation {
            RewardDeviation::Signed => omega_dv,
            RewardDeviation::Absolute => omega_dv.abs(),
        };
        self.reward_constant - last_phi_act - dev
    }

    /// The discounted value of walking on along the nominal gait, c/(1 − γ), in reward units;
    /// for γ = 1 the sum diverges and one nominal step's reward c stands for it.
    pub fn walk_on_value(&self) -> f64 {
        let g = self.sarsa.gamma;
        if g < 1.0 {
            self.reward_constant / (1.0 - g)
        } else {
            self.reward_constant
        }
    }
}

/// How the learning controller behaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AgentMode {
    /// Never acts: the PD controller alone (rewards are still computed for comparison).
    Off,
    /// Acts greedily on its Q-table, no exploration, no updates.
    Greedy,
    /// Explores and learns (Sarsa(λ) updates).
    Learning,
}

/// The return gathered for the pending (state, action) pair since it was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PendingReturn {
    /// Σ γʲ r_j of the steps since the action (the first step's reward when skipping).
    reward: f64,
    /// γⁿ for the n steps gathered.
    discount: f64,
    /// Steps gathered.
    steps: u32,
}

/// What the controller keeps of the displayed walk while it trains off-line.
#[derive(Debug, Clone, PartialEq)]
pub struct Suspended {
    mode: AgentMode,
    trial: Trial,
    last_phi_act: f64,
    pending: Option<PendingReturn>,
}

/// The learning controller: Sarsa(λ) (table or linear) on the measured state, acting through
/// set-point pulses; it owns the trial state machine and feeds it every heel strike.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningController {
    params: LearningParams,
    omega_star: f64,
    mode: AgentMode,
    agent: Agent,
    trial: Trial,
    /// What the reward charges for the last action (its pulse φ_act, rad, with the hip pulse).
    last_phi_act: f64,
    pending: Option<PendingReturn>,
    error: Option<String>,
    /// The push-off chosen at the heel strike just handled, N·s, until the walker asks for it
    /// (always set with [`Actuator::PushOff`]); transient, so not part of the state.
    #[serde(skip)]
    next_push_off: Option<f64>,
}

impl LearningController {
    /// A controller with a fresh agent of `params.agent_kind` (all values zero) and an RNG
    /// seeded by `seed`.
    pub fn new(params: LearningParams, omega_star: f64, mode: AgentMode, seed: u64) -> Result<Self, ParamError> {
        params.validate()?;
        check("omega_star", omega_star, true, "must be finite")?;
        let agent = params.new_agent(seed)?;
        Ok(Self {
            params,
            omega_star,
            mode,
            agent,
            trial: Trial::walk(params.converge_steps, params.converge_threshold),
            last_phi_act: 0.0,
            pending: None,
            error: None,
            next_push_off: None,
        })
    }

    /// A controller acting greedily on `q` (its shape must fit `params`).
    pub fn with_policy(
        params: LearningParams,
        omega_star: f64,
        mode: AgentMode,
        q: QTable,
        seed: u64,
    ) -> Result<Self, ParamError> {
        let mut c = Self::new(params, omega_star, mode, seed)?;
        c.set_q_table(q, seed).map_err(|_| ParamError {
            name: "policy",
            value: f64::NAN,
            rule: "Q-table shape must match the learning parameters".into(),
        })?;
        Ok(c)
    }

    /// The parameters.
    pub fn params(&self) -> &LearningParams {
        &self.params
    }
    /// Nominal stance rate just after the heel strike ω*_st, rad/s.
    pub fn omega_star(&self) -> f64 {
        self.omega_star
    }
    /// Behaviour.
    pub fn mode(&self) -> AgentMode {
        self.mode
    }
    /// Changes the behaviour (the Q-table is kept).
    pub fn set_mode(&mut self, mode: AgentMode) {
        self.mode = mode;
    }
    /// The agent (Q-table or weights, traces, RNG).
    pub fn agent(&self) -> &Agent {
        &self.agent
    }
    /// Sets exploration ε.
    pub fn set_epsilon(&mut self, epsilon: f64) -> Result<(), SarsaError> {
        self.agent.set_epsilon(epsilon)
    }
    /// Replaces the agent by one starting from `q` (traces cleared, RNG seeded by `seed`);
    /// refused unless the agent kind is the table.
    pub fn set_q_table(&mut self, q: QTable, seed: u64) -> Result<(), SarsaError> {
        if self.params.agent_kind != AgentKind::Table {
            return Err(SarsaError::InvalidShape {
                n_states: q.n_states(),
                n_actions: q.n_actions(),
                reason: "a Q-table needs agent_kind table (this agent is linear: load linear weights)".into(),
            });
        }
        self.params.check_q_shape(&q)?;
        self.agent = Agent::Table(SarsaAgent::with_q_table(q, self.params.sarsa, seed)?);
        self.pending = None;
        Ok(())
    }

    /// Replaces the agent by a linear one starting from `weights` (traces cleared, RNG seeded
    /// by `seed`); refused unless the agent kind is linear and the weights' coder and actions
    /// are the parameters'.
    pub fn set_weights(&mut self, weights: LinearWeights, seed: u64) -> Result<(), String> {
        if self.params.agent_kind != AgentKind::Linear {
            return Err("linear weights need agent_kind linear (this agent is the table: load a Q-table)".into());
        }
        self.params.check_weights(&weights)?;
        self.agent =
            Agent::Linear(LinearSarsaAgent::with_weights(weights, self.params.sarsa, seed).map_err(|e| e.to_string())?);
        self.pending = None;
        Ok(())
    }
    /// The running trial.
    pub fn trial(&self) -> &Trial {
        &self.trial
    }
    /// The running trial, to take its due drops.
    pub fn trial_mut(&mut self) -> &mut Trial {
        &mut self.trial
    }
    /// The steps of the current trial.
    pub fn trial_steps(&self) -> &[StepRecord] {
        self.trial.records()
    }
    /// A Sarsa error met inside the hook (the controller then stops acting that step).
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Checks what a snapshot cannot check by its types: the agent fits the parameters.
    pub fn validate(&self) -> Result<(), String> {
        self.params.validate().map_err(|e| e.to_string())?;
        self.params.check_agent(&self.agent)
    }

    /// Starts a trial with `plan`: clears traces and the trial's record.
    /// `ends_without_fall`: convergence and the step cap end the trial (learning trials).
    pub fn begin_trial(&mut self, plan: TrialPlan, setup: &TrialSetup, ends_without_fall: bool) {
        self.agent.begin_episode();
        self.last_phi_act = 0.0;
        self.pending = None;
        self.trial =
            Trial::new(plan, setup, self.params.converge_steps, self.params.converge_threshold, ends_without_fall);
    }

    /// Sets the running trial aside (mode, trial, pending return) for off-line training.
    pub fn suspend(&mut self) -> Suspended {
        Suspended {
            mode: self.mode,
            trial: self.trial.clone(),
            last_phi_act: self.last_phi_act,
            pending: self.pending.take(),
        }
    }

    /// Takes up the trial set aside by [`LearningController::suspend`]; the agent's traces and
    /// pending pair are cleared (the off-line trials have closed theirs).
    pub fn resume(&mut self, s: Suspended) {
        self.mode = s.mode;
        self.trial = s.trial;
        self.last_phi_act = s.last_phi_act;
        self.pending = None;
        self.agent.begin_episode();
    }

    /// Whether the trial has converged (enough consecutive steps near the limit cycle).
    pub fn converged(&self) -> bool {
        self.trial.converged()
    }

    /// Records the set-point pulse φ_act (rad) that a host-side controller chose at the latest
    /// heel strike (this controller does not act then: [`AgentMode::Off`]): it is that step's
    /// action in the trial's records and is charged in the next step's reward, as this
    /// controller's own pulses are.
    pub fn record_host_action(&mut self, phi_act: f64) {
        self.trial.record_action(None, None, phi_act);
        self.last_phi_act = phi_act;
    }

    /// Ends the trial with a failure: the failure reward closes the pending transition.
    pub fn fail_trial(&mut self, time: f64) {
        let r = self.params.failure_reward;
        self.trial.fail(time, r);
        // Chained, the fall is one more step of the pending return; skipped, it replaces it.
        let (target, discount) = match (self.params.untriggered, self.pending) {
            (Untriggered::Chain, Some(p)) if p.steps > 0 => (p.reward + p.discount * r, p.discount),
            _ => (r, self.params.sarsa.gamma),
        };
        self.close(target, 0.0, discount);
    }

    /// Mean reward per step of the current trial (paper eq. 6).
    pub fn average_reward(&self) -> f64 {
        self.trial.average_reward()
    }

    /// Closes the pending pair towards `reward + tail` (learning mode only).
    fn close(&mut self, reward: f64, tail: f64, discount: f64) {
        self.pending = None;
        if self.mode == AgentMode::Learning && self.agent.pending().is_some() {
            if let Err(e) = self.agent.close_with(reward, tail, discount) {
                self.error = Some(e.to_string());
            }
        }
    }

    /// Closes the pending transition when the walker is back on the cycle or the trial is cut.
    /// `current` is the reward of the step just finished, `m` its measurements.
    fn close_at_end(&mut self, end: TrialEnd, current: f64, m: &Measured, decided_now: bool) {
        let Some(p) = self.pending else { return };
        let gamma = self.params.sarsa.gamma;
        // The return gathered so far; a pair chosen at this very step has gathered nothing, and
        // the faithful rule then closes it with the step's own reward.
        let (reward, discount) = if p.steps == 0 { (current, gamma) } else { (p.reward, p.discount) };
        match end {
            TrialEnd::Fell => {}
            TrialEnd::Converged => match self.params.converged_value {
                ConvergedValue::Terminal => self.close(reward, 0.0, discount),
                ConvergedValue::WalkOn => {
                    let v = self.params.walk_on_value();
                    if p.steps == 0 {
                        self.close(v, 0.0, gamma);
                    } else {
                        self.close(reward, discount * v, discount);
                    }
                }
            },
            TrialEnd::Truncated => match self.params.truncation {
                Truncation::Terminal => self.close(reward, 0.0, discount),
                Truncation::Bootstrap => {
                    if decided_now {
                        // The previous transition bootstrapped on this pair; the cut leaves it open.
                        self.pending = None;
                        self.agent.begin_episode();
                    } else {
                        self.bootstrap_pending(m);
                    }
                }
            },
        }
    }

    /// Closes a pending transition that has gathered at least one step by bootstrapping on the
    /// current state: its greedy value when triggered, else the nominal gait's c/(1 − γ).
    fn bootstrap_pending(&mut self, m: &Measured) {
        let Some(p) = self.pending else { return };
        if p.steps == 0 {
            return;
        }
        let v = if self.params.triggers(m.omega_dv) {
            self.agent.state_value(&self.params.agent_state(m)).unwrap_or(0.0)
        } else {
            self.params.walk_on_value()
        };
        self.close(p.reward, p.discount * v, p.discount);
    }

    /// The greedy policy: φ_act (rad) per state interval of the table's grid (lowest tied
    /// action). For the linear agent, at each interval's centre of ω_dv, its step-duration bin's
    /// lower edge (the first bin: the middle of the feature's range), and every other feature at
    /// the middle of its coding range.
    pub fn greedy_policy(&self) -> Vec<f64> {
        let n_omega = self.params.n_omega_states().max(1);
        let mut row = vec![0.0; self.params.n_actions as usize];
        (0..self.params.n_states())
            .map(|s| {
                let state = match self.agent {
                    Agent::Table(_) => AgentState { index: s, values: [0.0; MAX_FEATURES], len: 0 },
                    Agent::Linear(_) => self.params.agent_state(&self.probe(s / n_omega, s)),
                };
                let best = match self.agent.action_values(&state, &mut row) {
                    // The first of the largest values, as `QTable::greedy` lists ties.
                    Ok(()) => row.iter().enumerate().fold(0, |b, (a, &q)| if q > row[b] { a } else { b }) as u32,
                    Err(_) => 0,
                };
                self.params.action_value(best)
            })
            .collect()
    }

    /// Measurements that stand for the table state `s` (duration bin `bin`) in a policy plot.
    fn probe(&self, bin: u32, s: u32) -> Measured {
        let mid = |f: Feature| {
            let (lo, hi) = f.range(self.params.omega_grid());
            0.5 * (lo + hi)
        };
        let step_duration = if bin == 0 {
            mid(Feature::StepDuration)
        } else {
            self.params.duration_min + f64::from(bin - 1) * self.params.duration_step
        };
        Measured {
            omega_dv: self.params.state_centre(s),
            step_duration,
            stance_angle: mid(Feature::StanceAngle),
            inter_leg_angle: mid(Feature::InterLegAngle),
            hip_rate: mid(Feature::HipRate),
        }
    }

    fn decide(&mut self, m: &Measured) -> Result<(Option<u32>, Option<u32>), AgentError> {
        if !self.params.triggers(m.omega_dv) {
            return Ok((None, None));
        }
        let s = self.params.agent_state(m);
        let a = match self.mode {
            AgentMode::Off => return Ok((None, None)),
            AgentMode::Greedy => self.agent.greedy_action(&s)?,
            // The pending return and the agent's pending pair come and go together.
            AgentMode::Learning => match self.pending {
                Some(p) => self.agent.step_discounted(p.reward, p.discount, &s)?,
                None => self.agent.start(&s)?,
            },
        };
        Ok((Some(s.index), Some(a)))
    }

    /// Chooses an action by the exploring policy without making it pending (no update follows).
    fn act_unlearned(&mut self, m: &Measured) -> Result<(Option<u32>, Option<u32>), AgentError> {
        if !self.params.triggers(m.omega_dv) {
            return Ok((None, None));
        }
        let s = self.params.agent_state(m);
        Ok((Some(s.index), Some(self.agent.select(&s)?)))
    }

    /// Adds the step's reward to the pending return.
    fn gather(&mut self, reward: f64) {
        let gamma = self.params.sarsa.gamma;
        let chain = self.params.untriggered == Untriggered::Chain;
        if let Some(p) = &mut self.pending {
            if p.steps == 0 {
                *p = PendingReturn { reward, discount: gamma, steps: 1 };
            } else if chain {
                p.reward += p.discount * reward;
                p.discount *= gamma;
                p.steps += 1;
            }
        }
    }
}

impl HeelStrikeHook for LearningController {
    fn on_heel_strike(&mut self, strike: &HeelStrike) -> Option<Pulse> {
        let m = Measured::of(strike, self.omega_star);
        let omega_dv = m.omega_dv;
        let reward = self.params.step_reward(self.last_phi_act, omega_dv);
        let outcome = self.trial.heel_strike(strike.time, omega_dv, reward);
        self.gather(reward);
        // The next, unannounced drop lands at the next heel strike: the action chosen now is
        // taken but not learned (its outcome is the drop's, which the state cannot show).
        let across_drop = outcome.chained_drop && self.params.chained_episode == ChainedEpisode::Drop;
        if across_drop {
            self.bootstrap_pending(&m);
            self.agent.begin_episode();
        }
        if outcome.segment_converged {
            // Back on the cycle between chained drops: the pending action is valued as at the end.
            self.close_at_end(TrialEnd::Converged, reward, &m, false);
            self.agent.begin_episode();
        }
        let decision =
            if across_drop && self.mode == AgentMode::Learning { self.act_unlearned(&m) } else { self.decide(&m) };
        let (state, action) = match decision {
            Ok(x) => x,
            Err(e) => {
                self.error = Some(e.to_string());
                (None, None)
            }
        };
        if action.is_some() && self.mode == AgentMode::Learning && self.agent.pending().is_some() {
            self.pending = Some(PendingReturn { reward: 0.0, discount: 1.0, steps: 0 });
        }
        if let Some(end) = outcome.end {
            self.close_at_end(end, reward, &m, action.is_some());
        }
        // The reward charges action a as a · action_step whichever actuator it drives.
        let charged = action.map_or(0.0, |a| self.params.action_value(a));
        self.last_phi_act = charged;
        // Off, the controller leaves the push-off to the walker's input.
        let pushing = self.params.actuator == Actuator::PushOff && self.mode != AgentMode::Off;
        let push = if outcome.end.is_some() { 0.0 } else { action.map_or(0.0, |a| self.params.push_off_value(a)) };
        self.next_push_off = pushing.then_some(push);
        let phi_act = if pushing { 0.0 } else { charged };
        self.trial.record_action(state, action, phi_act);
        if phi_act == 0.0 || outcome.end.is_some() {
            return None;
        }
        let until =
            if self.params.pulse_duration > 0.0 { strike.time + self.params.pulse_duration } else { f64::INFINITY };
        Some(Pulse { amplitude: phi_act, until })
    }

    fn push_off(&self) -> Option<f64> {
        self.next_push_off
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::sarsa::SarsaParams;

    #[test]
    fn discretization_edges_follow_the_paper() {
        let p = LearningParams::default();
        assert_eq!(p.n_states(), 40);
        assert_eq!(p.state_of(-5.0), 0);
        assert_eq!(p.state_of(-2.0), 0);
        assert_eq!(p.state_of(-1.95), 0);
        assert_eq!(p.state_of(0.0), 20);
        assert_eq!(p.state_of(0.1499), 21);
        assert_eq!(p.state_of(1.999), 39);
        assert_eq!(p.state_of(2.0), 39);
        assert_eq!(p.state_of(9.0), 39);
        assert_eq!(p.state_of(f64::NAN), 0);
        assert!((p.action_value(20) - 2.0).abs() < 1e-15);
        // The second feature is off by default: the duration does not change the state.
        assert_eq!(p.state_of_strike(0.0, 0.1), p.state_of_strike(0.0, 0.9));
        let d = LearningParams { duration_bins: 3, duration_min: 0.4, duration_step: 0.07, ..p };
        assert_eq!(d.n_states(), 120);
        assert_eq!(
            (d.duration_bin(0.39), d.duration_bin(0.40), d.duration_bin(0.469), d.duration_bin(0.471)),
            (0, 1, 1, 2)
        );
        assert_eq!(d.duration_bin(f64::NAN), 0);
        assert_eq!(d.state_of_strike(0.05, 0.43), 20 + 40);
        assert_eq!(d.state_of_strike(0.05, 0.5), 20 + 2 * 40);
        assert!((d.state_centre(60) - d.state_centre(20)).abs() < 1e-15);
    }

    fn strike(time: f64, q1d: f64) -> HeelStrike {
        let j = crate::physics::dynamics::Joint { q1: -0.2, q2: 0.2, q1d, q2d: 1.0 };
        crate::control::features::heel_strike_at(time, j)
    }

    #[test]
    fn reward_trigger_and_termination_rules() {
        let mut c = LearningController::new(LearningParams::default(), 1.0, AgentMode::Learning, 7).unwrap();
        c.begin_trial(TrialPlan::single(0.0), &TrialSetup { steps_before_drop: 0, ..TrialSetup::default() }, true);
        // Below the trigger: no action, reward 5 − 0 − ω_dv.
        assert!(c.on_heel_strike(&strike(0.4, 1.05)).is_none());
        assert!((c.trial_steps()[0].reward - 4.95).abs() < 1e-12);
        assert_eq!(c.trial().converged_streak(), 1);
        // Above: the agent acts (pulse of 0.1 s unless it chose φ_act = 0).
        let p = c.on_heel_strike(&strike(0.8, 1.5));
        let a = c.trial_steps()[1].action.expect("triggered");
        assert_eq!(c.trial_steps()[1].state, Some(LearningParams::default().state_of(0.5)));
        if a > 0 {
            let p = p.unwrap();
            assert!((p.until - 0.9).abs() < 1e-12 && (p.amplitude - 0.1 * f64::from(a)).abs() < 1e-12);
        }
        assert_eq!(c.trial().converged_streak(), 0);
        // Next step's reward pays for the previous action.
        c.on_heel_strike(&strike(1.2, 1.0));
        assert!((c.trial_steps()[2].reward - (5.0 - 0.1 * f64::from(a))).abs() < 1e-12);
        for k in 0..8 {
            assert!(!c.converged());
            assert_eq!(c.trial().end(), None);
            c.on_heel_strike(&strike(1.6 + f64::from(k), 1.0));
        }
        assert!(!c.converged());
        c.on_heel_strike(&strike(10.0, 1.0));
        assert!(c.converged());
        assert_eq!(c.trial().end(), Some(TrialEnd::Converged));
        c.fail_trial(20.0);
        assert_eq!(c.trial_steps().last().unwrap().reward, -100.0);
        assert_eq!(c.trial().end(), Some(TrialEnd::Fell));
    }

    /// The value given to the pending action when the walker returns to the cycle: the faithful
    /// terminal target is the reward; walking on adds γ·c/(1 − γ) = 0.9 · 50 = 45.
    /// A learner without exploration (lowest-index ties) in a trial that starts now.
    fn deterministic_learner(params: LearningParams) -> LearningController {
        let sarsa =
            SarsaParams { epsilon: 0.0, tie_break: crate::control::sarsa::TieBreak::LowestIndex, ..params.sarsa };
        let mut c = LearningController::new(LearningParams { sarsa, ..params }, 1.0, AgentMode::Learning, 7).unwrap();
        c.begin_trial(TrialPlan::single(0.0), &TrialSetup { steps_before_drop: 0, ..TrialSetup::default() }, true);
        c
    }

    #[test]
    fn convergence_is_terminal_or_worth_walking_on() {
        // Target of the converging step: r = 5 − 0 − 0.05; walking on adds γ·c/(1 − γ) = 45.
        for (value, target) in [(ConvergedValue::Terminal, 4.95), (ConvergedValue::WalkOn, 4.95 + 45.0)] {
            let params = LearningParams { converged_value: value, converge_steps: 1, ..LearningParams::default() };
            let mut c = deterministic_learner(params);
            // Triggered at ω_dv 0.5: lowest-index greedy action 0 (no pulse), pending.
            c.on_heel_strike(&strike(0.4, 1.5));
            assert_eq!(c.trial_steps()[0].action, Some(0));
            // ω_dv 0.05 < 0.1: back on the cycle (one quiet step suffices here).
            c.on_heel_strike(&strike(0.8, 1.05));
            assert_eq!(c.trial().end(), Some(TrialEnd::Converged));
            // α = 0.5 from Q = 0: Q = 0.5 · target.
            let q = c.agent().q().get(params.state_of(0.5), 0).unwrap();
            assert!((q - 0.5 * target).abs() < 1e-12, "{value:?}: Q = {q}");
        }
    }

    /// Untriggered steps chained into one semi-Markov transition: reward r1 + γ r2 + γ² r3 (r3:
    /// the step that ends at the next decision), bootstrap γ³.
    #[test]
    fn chained_untriggered_steps_discount_their_rewards() {
        let params = LearningParams { untriggered: Untriggered::Chain, ..LearningParams::default() };
        let mut c = deterministic_learner(params);
        c.on_heel_strike(&strike(0.4, 1.5)); // acts (state of 0.5), pending
        c.on_heel_strike(&strike(0.8, 0.8)); // ω_dv −0.2: untriggered, r1 = 5.2
        c.on_heel_strike(&strike(1.2, 0.9)); // ω_dv −0.1: untriggered, r2 = 5.1
        c.on_heel_strike(&strike(1.6, 1.3)); // ω_dv 0.3: decision closes the chain
        let s = params.state_of(0.5);
        let target = 5.2 + 0.9 * 5.1 + 0.81 * 4.7 + 0.729 * 0.0;
        let q = c.agent().q().get(s, 0).unwrap();
        assert!((q - 0.5 * target).abs() < 1e-12, "Q = {q}, expected {}", 0.5 * target);
    }

    /// With one episode per drop, scheduling the next chained drop closes the pending action
    /// by bootstrapping on the current (quiet) state: target r + γ·c/(1 − γ).
    #[test]
    fn a_chained_drop_starts_a_new_episode_when_asked() {
        for (episode, expected) in [(ChainedEpisode::Trial, 0.0), (ChainedEpisode::Drop, 0.5 * (4.95 + 0.9 * 50.0))] {
            let params = LearningParams { chained_episode: episode, ..LearningParams::default() };
            let mut c = deterministic_learner(params);
            let plan = TrialPlan { heights: vec![0.0, 0.0], gaps: vec![0.5] };
            c.begin_trial(plan, &TrialSetup { steps_before_drop: 0, ..TrialSetup::default() }, true);
            c.on_heel_strike(&strike(0.4, 1.5)); // the first landing; acts at ω_dv 0.5
            c.on_heel_strike(&strike(0.8, 1.05)); // quiet: r = 4.95; 0.8 s < 0.4 + 0.5
            c.on_heel_strike(&strike(1.2, 1.05)); // ≥ 0.9 s: the second drop is scheduled here
            let q = c.agent().q().get(params.state_of(0.5), 0).unwrap();
            assert!((q - expected).abs() < 1e-12, "{episode:?}: Q = {q}, expected {expected}");
        }
    }

    /// The action taken where an unannounced chained drop is scheduled is taken but not made
    /// pending: no update will blame it for the drop's outcome.
    #[test]
    fn the_action_across_a_chained_drop_is_not_learned() {
        let params = LearningParams { chained_episode: ChainedEpisode::Drop, ..LearningParams::default() };
        let mut c = deterministic_learner(params);
        let plan = TrialPlan { heights: vec![0.0, 0.0], gaps: vec![0.5] };
        c.begin_trial(plan, &TrialSetup { steps_before_drop: 0, ..TrialSetup::default() }, true);
        c.on_heel_strike(&strike(0.4, 1.05)); // the first landing, quiet
        c.on_heel_strike(&strike(0.8, 1.05));
        c.on_heel_strike(&strike(1.2, 1.5)); // the second drop is scheduled here; ω_dv 0.5 triggers
        assert!(c.trial_steps()[2].action.is_some(), "the agent acts");
        assert!(c.agent().pending().is_none(), "but nothing is pending");
        c.on_heel_strike(&strike(1.6, 1.5)); // the landing: a new episode starts here
        assert!(c.agent().pending().is_some());
        assert!(c.agent().q().values().iter().all(|q| *q == 0.0), "nothing was learned across the drop");
    }

    /// The linear agent behind the same controller: with n tilings each active weight moves by
    /// (α/n)·δ, so Q(s, a) moves by α·δ as the table's entry does: after one converging step
    /// from zero, Q = α · target whatever n (walking on: target 4.95 + 45).
    #[test]
    fn the_linear_agent_moves_q_by_alpha_delta_whatever_the_tilings() {
        for tilings in [1, 4, 16] {
            let linear = LinearParams { tilings, ..LinearParams::default() };
            let params = LearningParams {
                agent_kind: AgentKind::Linear,
                linear,
                converged_value: ConvergedValue::WalkOn,
                converge_steps: 1,
                ..LearningParams::default()
            };
            let mut c = deterministic_learner(params);
            c.on_heel_strike(&strike(0.4, 1.5));
            assert_eq!(c.trial_steps()[0].action, Some(0));
            c.on_heel_strike(&strike(0.8, 1.05));
            assert_eq!(c.trial().end(), Some(TrialEnd::Converged));
            let m = Measured::of(&strike(0.4, 1.5), 1.0);
            let mut row = vec![0.0; 21];
            c.agent().action_values(&params.agent_state(&m), &mut row).unwrap();
            assert!((row[0] - 0.5 * (4.95 + 45.0)).abs() < 1e-12, "{tilings} tilings: Q = {}", row[0]);
            assert!(row[1..].iter().all(|&q| q == 0.0));
            assert!(c.agent().q().values().is_empty(), "no table behind a linear agent");
        }
    }

    /// The linear agent's state vector is the selected features, in code order, read from the
    /// heel strike; the table's index is computed as before.
    #[test]
    fn the_agent_state_reads_the_selected_features() {
        use crate::control::features::FeatureSet;
        let linear = LinearParams {
            features: FeatureSet::of(&[Feature::InterLegAngle, Feature::OmegaDv]),
            ..LinearParams::default()
        };
        let params = LearningParams { agent_kind: AgentKind::Linear, linear, ..LearningParams::default() };
        let m = Measured::of(&strike(0.4, 1.5), 1.0);
        let s = params.agent_state(&m);
        assert_eq!(s.vector(), [0.5, 0.4]);
        assert_eq!(s.index, params.state_of(0.5));
        let table = LearningParams::default().agent_state(&m);
        assert_eq!((table.index, table.vector().len()), (params.state_of(0.5), 0));
    }
}
