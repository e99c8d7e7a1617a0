//! The paper's learning controller (§III): at each heel strike it reads ω_dv, the deviation of
//! the stance rate from its nominal value, and — when ω_dv > 0.1 rad/s — adds a short pulse
//! φ_act ∈ {0, 0.1, …, 2.0} rad to the PD set-point, chosen by tabular Sarsa(λ).
//!
//! Open choices of the paper are named parameters here (defaults from the model notes):
//! discount γ = 0.9, rectangular pulse of 0.1 s from the heel strike, no action and no update
//! while ω_dv ≤ 0.1, and a pending transition is closed at the next decision (its reward is the
//! one of the step right after the action), at a failure (−100) or at convergence.

use crate::params::{check, ParamError};
use crate::sarsa::{SarsaAgent, SarsaError, SarsaParams};
use crate::walker::{HeelStrike, HeelStrikeHook, Pulse};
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
        }
    }
}

impl LearningParams {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.sarsa.validate().map_err(|e| match e {
            SarsaError::InvalidParam { field, value, rule } => ParamError { name: field, value, rule },
            _ => ParamError { name: "sarsa", value: f64::NAN, rule: "invalid Sarsa parameters" },
        })?;
        check("state_min", self.state_min, self.state_min < self.state_max, "must be finite and below state_max")?;
        check("state_max", self.state_max, true, "must be finite")?;
        check("state_step", self.state_step, self.state_step > 0.0, "must be finite and > 0")?;
        let n = (self.state_max - self.state_min) / self.state_step;
        check("state_step", self.state_step, (1.0..=10_000.0).contains(&n), "must give 1..10000 intervals")?;
        check("n_actions", f64::from(self.n_actions), (1..=1000).contains(&self.n_actions), "must be in 1..=1000")?;
        check("action_step", self.action_step, self.action_step >= 0.0, "must be finite and >= 0")?;
        check(
            "action_step",
            self.action_step,
            self.action_step * f64::from(self.n_actions - 1) <= 3.0,
            "largest action must be <= 3 rad",
        )?;
        check("trigger", self.trigger, true, "must be finite")?;
        check("pulse_duration", self.pulse_duration, self.pulse_duration <= 10.0, "must be finite and <= 10 s")?;
        check("reward_constant", self.reward_constant, true, "must be finite")?;
        check("failure_reward", self.failure_reward, true, "must be finite")?;
        check("converge_threshold", self.converge_threshold, self.converge_threshold > 0.0, "must be finite and > 0")?;
        check(
            "converge_steps",
            f64::from(self.converge_steps),
            (1..=1000).contains(&self.converge_steps),
            "must be in 1..=1000",
        )?;
        Ok(())
    }

    /// Number of ω_dv intervals (states).
    pub fn n_states(&self) -> u32 {
        libm::round((self.state_max - self.state_min) / self.state_step) as u32
    }

    /// The state interval of `omega_dv` (values outside the boundaries fall in the end intervals).
    pub fn state_of(&self, omega_dv: f64) -> u32 {
        let n = self.n_states();
        let i = libm::floor((omega_dv - self.state_min) / self.state_step);
        if i.is_nan() || i < 0.0 {
            0
        } else if i >= f64::from(n) {
            n - 1
        } else {
            i as u32
        }
    }

    /// Centre of state interval `s`, rad/s (for plots of the policy).
    pub fn state_centre(&self, s: u32) -> f64 {
        self.state_min + (f64::from(s) + 0.5) * self.state_step
    }

    /// The set-point offset of action `a`, rad.
    pub fn action_value(&self, a: u32) -> f64 {
        f64::from(a) * self.action_step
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

/// One step's record in a trial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Heel-strike time, s.
    pub time: f64,
    /// ω_dv just after this heel strike, rad/s.
    pub omega_dv: f64,
    /// Reward of the step that ended here.
    pub reward: f64,
    /// Action taken at this heel strike (None: not triggered).
    pub action: Option<u32>,
    /// φ_act applied after this heel strike, rad.
    pub phi_act: f64,
    /// State interval of ω_dv when triggered.
    pub state: Option<u32>,
}

/// The learning controller: Sarsa(λ) on ω_dv, acting through set-point pulses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearningController {
    /// Parameters.
    pub params: LearningParams,
    /// Nominal stance rate just after the heel strike ω*_st, rad/s.
    pub omega_star: f64,
    /// Behaviour.
    pub mode: AgentMode,
    /// The agent (Q-table, traces, RNG).
    pub agent: SarsaAgent,
    /// φ_act of the previous step (enters the reward), rad.
    pub last_phi_act: f64,
    /// Consecutive steps with |ω_dv| below the threshold.
    pub converged_steps: u32,
    /// The steps of the current trial.
    pub trial_steps: Vec<StepRecord>,
    /// A Sarsa error inside the hook (reported by the caller; the controller stops acting).
    pub error: Option<String>,
}

impl LearningController {
    /// A controller with a fresh Q-table (all zeros) and an RNG seeded by `seed`.
    pub fn new(params: LearningParams, omega_star: f64, mode: AgentMode, seed: u64) -> Result<Self, ParamError> {
        params.validate()?;
        check("omega_star", omega_star, true, "must be finite")?;
        let agent = SarsaAgent::new(params.n_states(), params.n_actions, params.sarsa, seed)
            .map_err(|_| ParamError { name: "learning", value: f64::NAN, rule: "cannot build the Q-table" })?;
        Ok(Self {
            params,
            omega_star,
            mode,
            agent,
            last_phi_act: 0.0,
            converged_steps: 0,
            trial_steps: Vec::new(),
            error: None,
        })
    }

    /// Starts a trial: clears traces and the trial's record.
    pub fn begin_trial(&mut self) {
        self.agent.begin_episode();
        self.last_phi_act = 0.0;
        self.converged_steps = 0;
        self.trial_steps.clear();
    }

    /// Whether the trial has converged (enough consecutive steps near the limit cycle).
    pub fn converged(&self) -> bool {
        self.converged_steps >= self.params.converge_steps
    }

    /// Ends the trial with a failure: the −100 reward closes the pending transition.
    pub fn fail_trial(&mut self, time: f64) {
        let r = self.params.failure_reward;
        self.trial_steps.push(StepRecord {
            time,
            omega_dv: f64::NAN,
            reward: r,
            action: None,
            phi_act: 0.0,
            state: None,
        });
        self.close_pending(r);
    }

    /// Ends the trial without failure (converged or step cap): closes the pending transition
    /// with the reward of the step that followed its action.
    pub fn finish_trial(&mut self) {
        if self.agent.pending().is_some() {
            let last = self.trial_steps.last().map_or(0.0, |s| s.reward);
            let r = self.pending_reward(last);
            self.close_pending(r);
        }
    }

    /// Mean reward per step of the current trial (paper eq. 6).
    pub fn average_reward(&self) -> f64 {
        if self.trial_steps.is_empty() {
            return 0.0;
        }
        self.trial_steps.iter().map(|s| s.reward).sum::<f64>() / self.trial_steps.len() as f64
    }

    fn close_pending(&mut self, reward: f64) {
        if self.mode == AgentMode::Learning && self.agent.pending().is_some() {
            if let Err(e) = self.agent.end_episode(reward) {
                self.error = Some(e.to_string());
            }
        }
    }

    /// The greedy policy: φ_act (rad) per state interval.
    pub fn greedy_policy(&self) -> Vec<f64> {
        (0..self.params.n_states())
            .map(|s| {
                let best = self.agent.q().greedy(s).ok().and_then(|g| g.first().copied()).unwrap_or(0);
                self.params.action_value(best)
            })
            .collect()
    }

    fn decide(&mut self, omega_dv: f64, reward: f64) -> Result<(Option<u32>, Option<u32>), SarsaError> {
        if omega_dv <= self.params.trigger {
            return Ok((None, None));
        }
        let s = self.params.state_of(omega_dv);
        let a = match self.mode {
            AgentMode::Off => return Ok((None, None)),
            AgentMode::Greedy => self.agent.greedy_action(s)?,
            AgentMode::Learning if self.agent.pending().is_some() => {
                let r = self.pending_reward(reward);
                self.agent.step(r, s)?
            }
            AgentMode::Learning => self.agent.start(s)?,
        };
        Ok((Some(s), Some(a)))
    }

    /// The pending transition's reward: that of the step right after its action, or `current`
    /// when that step is the one just finished.
    fn pending_reward(&self, current: f64) -> f64 {
        let last_action = self.trial_steps.iter().rposition(|s| s.action.is_some());
        match last_action {
            Some(i) if i + 1 < self.trial_steps.len() => self.trial_steps[i + 1].reward,
            _ => current,
        }
    }
}

impl HeelStrikeHook for LearningController {
    fn on_heel_strike(&mut self, strike: &HeelStrike) -> Option<Pulse> {
        let omega_dv = strike.post.q1d - self.omega_star;
        let reward = self.params.reward_constant - self.last_phi_act - omega_dv;
        if omega_dv.abs() < self.params.converge_threshold {
            self.converged_steps += 1;
        } else {
            self.converged_steps = 0;
        }
        let (state, action) = match self.decide(omega_dv, reward) {
            Ok(x) => x,
            Err(e) => {
                self.error = Some(e.to_string());
                (None, None)
            }
        };
        let phi_act = action.map_or(0.0, |a| self.params.action_value(a));
        self.trial_steps.push(StepRecord { time: strike.time, omega_dv, reward, action, phi_act, state });
        self.last_phi_act = phi_act;
        if phi_act == 0.0 {
            return None;
        }
        let until =
            if self.params.pulse_duration > 0.0 { strike.time + self.params.pulse_duration } else { f64::INFINITY };
        Some(Pulse { amplitude: phi_act, until })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    }

    fn strike(time: f64, q1d: f64) -> HeelStrike {
        let j = crate::dynamics::Joint { q1: -0.2, q2: 0.2, q1d, q2d: 1.0 };
        HeelStrike {
            time,
            step: 1,
            pre: j,
            post: j,
            hip: [0.0; 2],
            contact: [0.0; 2],
            drop: 0.0,
            step_length: 0.16,
            step_duration: 0.4,
            hip_work: (0.0, 0.0),
            scuff_depth: 0.0,
            impulse: [0.0, 1.0],
            friction_needed: 0.1,
        }
    }

    #[test]
    fn reward_trigger_and_termination_rules() {
        let mut c = LearningController::new(LearningParams::default(), 1.0, AgentMode::Learning, 7).unwrap();
        c.begin_trial();
        // Below the trigger: no action, reward 5 − 0 − ω_dv.
        assert!(c.on_heel_strike(&strike(0.4, 1.05)).is_none());
        assert!((c.trial_steps[0].reward - 4.95).abs() < 1e-12);
        assert_eq!(c.converged_steps, 1);
        // Above: the agent acts (pulse of 0.1 s unless it chose φ_act = 0).
        let p = c.on_heel_strike(&strike(0.8, 1.5));
        let a = c.trial_steps[1].action.expect("triggered");
        assert_eq!(c.trial_steps[1].state, Some(LearningParams::default().state_of(0.5)));
        if a > 0 {
            let p = p.unwrap();
            assert!((p.until - 0.9).abs() < 1e-12 && (p.amplitude - 0.1 * f64::from(a)).abs() < 1e-12);
        }
        assert_eq!(c.converged_steps, 0);
        // Next step's reward pays for the previous action.
        c.on_heel_strike(&strike(1.2, 1.0));
        assert!((c.trial_steps[2].reward - (5.0 - 0.1 * f64::from(a))).abs() < 1e-12);
        for k in 0..9 {
            assert!(!c.converged());
            c.on_heel_strike(&strike(1.6 + f64::from(k), 1.0));
        }
        assert!(c.converged());
        c.fail_trial(20.0);
        assert_eq!(c.trial_steps.last().unwrap().reward, -100.0);
    }
}
