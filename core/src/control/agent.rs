//! One agent interface for the learning controller: the paper's Q-table
//! ([`crate::control::sarsa::SarsaAgent`]) or the linear tile-coding agent
//! ([`crate::control::linear_sarsa::LinearSarsaAgent`]), chosen by [`AgentKind`].
//!
//! # Why an enum and not a trait
//!
//! The two agents differ only in how a state is given (a table index, or a vector of feature
//! values) and share everything else: the Max-Boltzmann draws, the episode protocol, the
//! parameters. An enum [`Agent`] keeps the controller one concrete, `Clone + PartialEq + serde`
//! type, so the simulation snapshot (JSON and postcard) carries either agent with no boxing, no
//! `typetag`-style registry and no allocation; each call is one `match` the optimiser sees
//! through. A trait object would need `Box<dyn …>`, hand-written serde and equality; a generic
//! controller would make every layer above generic. Exactly two kinds exist, both in core.
//!
//! Every heel strike is described once, as an [`AgentState`] (the table index and the feature
//! vector, both from the learning parameters), and each agent reads its half. The state is
//! `Copy` and lives on the stack: the per-step path allocates nothing for either agent.

use crate::control::features::FeatureSet;
use crate::control::linear_sarsa::{LinearSarsaAgent, LinearSarsaError, LinearWeights, MAX_WEIGHTS};
use crate::control::sarsa::{QTable, SarsaAgent, SarsaError, SarsaParams};
use crate::control::tile_coding::{TileCoder, TileCodingSpec, TileFeature, MAX_FEATURES, MAX_TILE_INDICES};
use crate::physics::params::{check, ParamError};
use crate::util::spec as table;
use serde::{Deserialize, Serialize};

crate::coded_enum! {
    /// Which agent learns the pulses.
    #[derive(Default)]
    pub enum AgentKind {
        /// Tabular Sarsa(λ) over the ω_dv grid (and the optional duration bins): the paper's.
        #[default]
        Table = 0 => "table": "tabular Sarsa(lambda) over the omega_dv grid (the paper's agent)",
        /// Sarsa(λ) with linear function approximation over tile-coded features.
        Linear = 1 => "linear": "linear Sarsa(lambda) over tile-coded features (the paper's future work)",
    }
}

/// Errors of either agent: the table's are the [`SarsaError`] inside.
pub type AgentError = LinearSarsaError;

/// Parameters of the linear agent: which features, and how they are tiled. Tile widths are in
/// each feature's unit; a feature's range `[lo, hi]` ([`crate::control::features::Feature::range`])
/// is cut into `⌈(hi − lo)/width⌉` tiles of exactly `width` (the last one reaching past `hi`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinearParams {
    /// The inputs of the state vector, 1 to 4 of the five (default ω_dv and the step duration, the best
    /// pair of the prototype, model notes §9).
    pub features: FeatureSet,
    /// Number of offset tilings, a power of two from 1 to 64 (default 8); the step size is α/n.
    pub tilings: u32,
    /// Hash the tile indices into this many weights per action (0: dense, no hashing).
    pub hash_size: u32,
    /// Tile width of ω_dv, rad/s (default 0.6: wider than the table's bin, to generalise).
    pub width_omega_dv: f64,
    /// Tile width of the step duration, s (default 0.2).
    pub width_step_duration: f64,
    /// Tile width of the stance angle, rad (default 0.1).
    pub width_stance_angle: f64,
    /// Tile width of the inter-leg angle, rad (default 0.2).
    pub width_inter_leg_angle: f64,
    /// Tile width of the hip rate, rad/s (default 0.5).
    pub width_hip_rate: f64,
    /// Starting value of Q(s, 0) (no pulse: PD alone) in every state, in reward units (default
    /// 0). A value above what a pulse earns makes "no pulse" the greedy action wherever it has
    /// not been learnt worse, the linear analogue of the table's `unvisited_zero` rule; 50 (the
    /// walk-on value c/(1 − γ)) with `initial_pulse` 20 keeps the promises about twice as often
    /// in `biped beyond` (docs/beyond.md).
    pub initial_no_pulse: f64,
    /// Starting value of Q(s, a) for every pulse a ≥ 1, in reward units (default 0; above the
    /// returns it is an optimistic start that makes every untried pulse worth a try).
    pub initial_pulse: f64,
}

impl Default for LinearParams {
    fn default() -> Self {
        use crate::control::features::Feature;
        Self {
            features: FeatureSet::of(&[Feature::OmegaDv, Feature::StepDuration]),
            tilings: 8,
            hash_size: 0,
            width_omega_dv: 0.6,
            width_step_duration: 0.2,
            width_stance_angle: 0.1,
            width_inter_leg_angle: 0.2,
            width_hip_rate: 0.5,
            initial_no_pulse: 0.0,
            initial_pulse: 0.0,
        }
    }
}

impl LinearParams {
    /// Checks every field against its row of the parameter table; the error names the first
    /// bad one. The relations between fields (the coder they make) are [`LinearParams::coder`]'s.
    pub fn validate(&self) -> Result<(), ParamError> {
        table::TILINGS.check_count(self.tilings)?;
        table::HASH_SIZE.check_count(self.hash_size)?;
        table::WIDTH_OMEGA_DV.check(self.width_omega_dv)?;
        table::WIDTH_STEP_DURATION.check(self.width_step_duration)?;
        table::WIDTH_STANCE_ANGLE.check(self.width_stance_angle)?;
        table::WIDTH_INTER_LEG_ANGLE.check(self.width_inter_leg_angle)?;
        table::WIDTH_HIP_RATE.check(self.width_hip_rate)?;
        table::INITIAL_NO_PULSE.check(self.initial_no_pulse)?;
        table::INITIAL_PULSE.check(self.initial_pulse)
    }

    /// The starting weights of a fresh agent over `coder` with `n_actions` actions: Q(s, 0) =
    /// [`LinearParams::initial_no_pulse`] and Q(s, a ≥ 1) = [`LinearParams::initial_pulse`] in
    /// every state ([`LinearWeights::starting_at`]); all zero with the defaults.
    pub fn initial_weights(&self, coder: TileCoder, n_actions: u32) -> Result<LinearWeights, LinearSarsaError> {
        LinearWeights::starting_at(coder, n_actions, self.initial_no_pulse, self.initial_pulse)
    }

    /// The tile width of `feature`, in its unit.
    pub fn width(&self, feature: crate::control::features::Feature) -> f64 {
        use crate::control::features::Feature;
        match feature {
            Feature::OmegaDv => self.width_omega_dv,
            Feature::StepDuration => self.width_step_duration,
            Feature::StanceAngle => self.width_stance_angle,
            Feature::InterLegAngle => self.width_inter_leg_angle,
            Feature::HipRate => self.width_hip_rate,
        }
    }

    /// The tile coder of these parameters, ω_dv over `omega_grid` (the table's grid, rad/s),
    /// with `n_actions` weights per index; the error names the parameter that makes it
    /// impossible (no feature, tilings not a power of two, too many tiles or weights).
    pub fn coder(&self, omega_grid: (f64, f64), n_actions: u32) -> Result<TileCoder, ParamError> {
        self.validate()?;
        let n = self.features.len();
        // The coder takes up to four inputs; five would make a grid too fine to learn anyway.
        check("features", n as f64, (1..=MAX_FEATURES).contains(&n), "must list 1 to 4 features")?;
        check("tilings", f64::from(self.tilings), self.tilings.is_power_of_two(), "must be a power of two")?;
        let mut features = Vec::with_capacity(n);
        for f in self.features.iter() {
            let (lo, hi) = f.range(omega_grid);
            let w = self.width(f);
            let span = (hi - lo) / w;
            // A span within rounding of a whole number of tiles is that number (4 / 0.1 = 40).
            let whole = libm::round(span);
            let tiles = if (span - whole).abs() <= 1e-9 * whole { whole } else { libm::ceil(span) };
            let name = table::find(&format!("width_{}", f.name())).map_or("features", |p| p.name);
            check(name, w, tiles >= 1.0 && tiles <= f64::from(MAX_TILE_INDICES), "gives too many tiles")?;
            features.push(TileFeature { name: f.name().into(), lo, hi: lo + tiles * w, tiles: tiles as u32 });
        }
        let hash_size = (self.hash_size > 0).then_some(self.hash_size);
        let coder = TileCoder::new(TileCodingSpec { features, tilings: self.tilings, hash_size })
            .map_err(|e| ParamError { name: "tilings", value: f64::from(self.tilings), rule: e.to_string().into() })?;
        let weights = u64::from(coder.n_indices()) * u64::from(n_actions);
        check(
            "hash_size",
            f64::from(self.hash_size),
            weights <= MAX_WEIGHTS,
            "the weights (indices x actions) must not exceed 2^26: use fewer tiles, or hash into fewer weights",
        )?;
        Ok(coder)
    }
}

/// One heel strike as each agent reads it: the table's state index and the linear agent's
/// feature vector (in the order of its [`FeatureSet`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentState {
    /// The table's state index.
    pub index: u32,
    /// Feature values, in their units; the first `len` are used.
    pub values: [f64; MAX_FEATURES],
    /// Number of features.
    pub len: usize,
}

impl AgentState {
    /// The feature vector.
    pub fn vector(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

/// The learning controller's agent: the table or the linear one (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Agent {
    /// The Q-table.
    Table(SarsaAgent),
    /// Linear Sarsa(λ) over a tile coder.
    Linear(LinearSarsaAgent),
}

/// The Q-table a linear agent shows where a table is asked for: none (0 × 0), which no learning
/// parameters accept as a policy.
static NO_TABLE: QTable = QTable::EMPTY;

impl Agent {
    /// Which kind it is.
    pub fn kind(&self) -> AgentKind {
        match self {
            Self::Table(_) => AgentKind::Table,
            Self::Linear(_) => AgentKind::Linear,
        }
    }

    /// The Sarsa(λ) parameters in use (ε may differ from the configuration's after a schedule).
    pub fn params(&self) -> &SarsaParams {
        match self {
            Self::Table(a) => a.params(),
            Self::Linear(a) => a.params(),
        }
    }

    /// The table agent, if it is one.
    pub fn table(&self) -> Option<&SarsaAgent> {
        match self {
            Self::Table(a) => Some(a),
            Self::Linear(_) => None,
        }
    }

    /// The linear agent, if it is one.
    pub fn linear(&self) -> Option<&LinearSarsaAgent> {
        match self {
            Self::Linear(a) => Some(a),
            Self::Table(_) => None,
        }
    }

    /// The table agent's Q-table; a linear agent has none and shows the empty 0 × 0 table.
    pub fn q(&self) -> &QTable {
        self.table().map_or(&NO_TABLE, SarsaAgent::q)
    }

    /// The linear agent's weights, if it is one.
    pub fn weights(&self) -> Option<&LinearWeights> {
        self.linear().map(LinearSarsaAgent::weights)
    }

    /// The action of the pending pair of the running episode, if any.
    pub fn pending(&self) -> Option<u32> {
        match self {
            Self::Table(a) => a.pending().map(|(_, action)| action),
            Self::Linear(a) => a.pending().map(|(_, action)| action),
        }
    }

    /// Sets the exploration probability ε ∈ [0, 1]; a rejected value changes nothing.
    pub fn set_epsilon(&mut self, epsilon: f64) -> Result<(), SarsaError> {
        let params = SarsaParams { epsilon, ..*self.params() };
        params.validate()?;
        match self {
            Self::Table(a) => a.set_params(params),
            // Validated above, so the linear agent's own check (the same) passes.
            Self::Linear(a) => a.set_params(params).map_err(|e| SarsaError::InvalidSnapshot(e.to_string())),
        }
    }

    /// Clears the traces and the pending pair (a new episode).
    pub fn begin_episode(&mut self) {
        match self {
            Self::Table(a) => a.begin_episode(),
            Self::Linear(a) => a.begin_episode(),
        }
    }

    /// Max-Boltzmann action in `s`, learning nothing.
    pub fn select(&mut self, s: &AgentState) -> Result<u32, AgentError> {
        match self {
            Self::Table(a) => Ok(a.select(s.index)?),
            Self::Linear(a) => a.select(s.vector()),
        }
    }

    /// The greedy action in `s` (a draw only for a random tie).
    pub fn greedy_action(&mut self, s: &AgentState) -> Result<u32, AgentError> {
        match self {
            Self::Table(a) => Ok(a.greedy_action(s.index)?),
            Self::Linear(a) => a.greedy_action(s.vector()),
        }
    }

    /// Chooses the first action of an episode in `s` and makes the pair pending.
    pub fn start(&mut self, s: &AgentState) -> Result<u32, AgentError> {
        match self {
            Self::Table(a) => Ok(a.start(s.index)?),
            Self::Linear(a) => a.start(s.vector()),
        }
    }

    /// A semi-Markov transition to `s` (reward Σ γʲ r_j, `discount` γⁿ); returns the next
    /// action, now pending. On error the agent is unchanged.
    pub fn step_discounted(&mut self, reward: f64, discount: f64, s: &AgentState) -> Result<u32, AgentError> {
        match self {
            Self::Table(a) => Ok(a.step_discounted(reward, discount, s.index)?),
            Self::Linear(a) => a.step_discounted(reward, discount, s.vector()),
        }
    }

    /// Closes the pending pair towards `reward + tail` (trace decay by `discount`).
    pub fn close_with(&mut self, reward: f64, tail: f64, discount: f64) -> Result<(), AgentError> {
        match self {
            Self::Table(a) => Ok(a.close_with(reward, tail, discount)?),
            Self::Linear(a) => a.close_with(reward, tail, discount),
        }
    }

    /// The greedy value max_a Q(s, a).
    pub fn state_value(&self, s: &AgentState) -> Result<f64, AgentError> {
        match self {
            Self::Table(a) => Ok(a.state_value(s.index)?),
            Self::Linear(a) => a.state_value(s.vector()),
        }
    }

    /// Q(s, a) for every action into `out` (one slot per action).
    pub fn action_values(&self, s: &AgentState, out: &mut [f64]) -> Result<(), AgentError> {
        match self {
            Self::Table(a) => {
                let row = a.q().row(s.index)?;
                if row.len() != out.len() {
                    let reason = format!("output buffer of {} values", out.len());
                    return Err(SarsaError::InvalidShape {
                        n_states: a.q().n_states(),
                        n_actions: a.q().n_actions(),
                        reason,
                    }
                    .into());
                }
                out.copy_from_slice(row);
                Ok(())
            }
            Self::Linear(a) => a.weights().action_values_of(s.vector(), out),
        }
    }

    /// The whole agent as its versioned JSON snapshot (the table's or the linear one's format).
    pub fn to_json(&self) -> Result<String, AgentError> {
        match self {
            Self::Table(a) => Ok(a.to_json()?),
            Self::Linear(a) => a.to_json(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::features::Feature;
    use crate::control::tile_coding::MAX_TILINGS;

    #[test]
    fn the_table_rows_bound_what_the_coder_accepts() {
        assert_eq!(table::TILINGS.max.map(table::Bound::value), Some(f64::from(MAX_TILINGS)));
        assert_eq!(table::HASH_SIZE.max.map(table::Bound::value), Some(f64::from(MAX_TILE_INDICES)));
        for f in Feature::ALL {
            let row = table::find(&format!("width_{}", f.name())).expect("a width row per feature");
            assert_eq!(row.unit, f.unit(), "{f:?}");
        }
    }

    #[test]
    fn initial_values_start_every_state_and_default_to_zero() {
        use crate::control::learning::LearningParams;
        let p = LinearParams { features: FeatureSet::of(&[Feature::OmegaDv]), ..LinearParams::default() };
        let coder = p.coder((-2.0, 2.0), 21).unwrap();
        assert_eq!(p.initial_weights(coder.clone(), 21).unwrap(), LinearWeights::new(coder, 21).unwrap());
        // A fresh linear agent of the learning parameters: Q(s, 0) = 50, Q(s, a ≥ 1) = −1
        // everywhere (8 tilings: weights 6.25 and −0.125, sums exact).
        let linear = LinearParams { initial_no_pulse: 50.0, initial_pulse: -1.0, ..p };
        let l = LearningParams { agent_kind: AgentKind::Linear, linear, ..LearningParams::default() };
        let agent = l.new_agent(3).unwrap();
        let w = agent.weights().unwrap();
        assert!(w.values().chunks(l.n_actions as usize).all(|r| r[0] == 6.25 && r[1..].iter().all(|&x| x == -0.125)));
        for omega in [-1.9, 0.0, 0.3, 1.7] {
            let mut s = AgentState { index: 0, values: [0.0; MAX_FEATURES], len: 1 };
            s.values[0] = omega;
            let mut q = vec![0.0; l.n_actions as usize];
            agent.action_values(&s, &mut q).unwrap();
            assert_eq!(q[0], 50.0, "{omega}");
            assert!(q[1..].iter().all(|&x| x == -1.0), "{omega}");
        }
        for bad in [f64::NAN, 1000.5, -2000.0] {
            let e = LinearParams { initial_no_pulse: bad, ..p }.validate().unwrap_err();
            assert_eq!(e.name, "initial_no_pulse");
            let e = LinearParams { initial_pulse: bad, ..p }.validate().unwrap_err();
            assert_eq!(e.name, "initial_pulse");
        }
    }

    #[test]
    fn tiles_have_exactly_the_width_asked_for() {
        let p = LinearParams {
            features: FeatureSet::of(&[Feature::OmegaDv, Feature::StepDuration]),
            width_omega_dv: 0.6,
            width_step_duration: 0.2,
            ..LinearParams::default()
        };
        let coder = p.coder((-2.0, 2.0), 21).unwrap();
        let f = &coder.spec().features;
        // ⌈4 / 0.6⌉ = 7 tiles reaching to 2.2; 0.8 / 0.2 is 4 tiles within rounding.
        assert_eq!((f[0].name.as_str(), f[0].tiles, f[0].lo), ("omega_dv", 7, -2.0));
        assert!((f[0].hi - 2.2).abs() < 1e-12);
        assert_eq!((f[1].name.as_str(), f[1].tiles), ("step_duration", 4));
        assert!((f[1].hi - 0.9).abs() < 1e-12);
        assert_eq!(coder.tilings(), 8);
        // The paper's bins: 4 / 0.1 is 40 tiles, not 41.
        let p = LinearParams { features: FeatureSet::of(&[Feature::OmegaDv]), width_omega_dv: 0.1, ..p };
        assert_eq!(p.coder((-2.0, 2.0), 21).unwrap().spec().features[0].tiles, 40);
    }
}
