//! Sarsa(λ) with linear function approximation over a tile coder: `Q(s, a) = w_a · φ(s)` with
//! the binary features φ of [`crate::control::tile_coding`]. The twin of
//! [`crate::control::sarsa::SarsaAgent`]: the same parameters ([`SarsaParams`]), the same
//! Max-Boltzmann exploration and tie rule, the same episode API; states are continuous vectors
//! (one value per feature of the coder) instead of indices.
//!
//! # Algorithm (one episode)
//!
//! `F(s)` are the `n` active indices of `s` (one per tiling), `Q(s,a) = Σ_{i∈F(s)} w(i,a)`
//! (summed from `0.0` in tiling order), and the step size is `α/n`, so that a full update
//! moves `Q(s,a)` by `α δ` as in the table.
//!
//! | call | effect |
//! | --- | --- |
//! | [`LinearSarsaAgent::begin_episode`] | `e ← 0`; no pending pair |
//! | [`LinearSarsaAgent::start`]`(s)` | choose `a` in `s` (Max-Boltzmann); `(s,a)` becomes pending |
//! | [`LinearSarsaAgent::step`]`(r, s')` | choose `a'` in `s'`; `δ ← r + γ Q(s',a') − Q(s,a)`; `e ← γλ e`; for `i ∈ F(s)`: `e(i,a) ← 1` (replacing) or `e(i,a) ← e(i,a) + 1` (accumulating); `w ← w + (α/n) δ e`; `(s',a')` becomes pending |
//! | [`LinearSarsaAgent::end_episode`]`(r)` | terminal transition: `δ ← r − Q(s,a)`; same trace and weight update; no pending pair |
//!
//! With one tiling whose tiles are the table's bins this is the table's update, operation for
//! operation (a test checks it bit for bit). With hashing, two tilings of one state can share
//! an index; `Q` then counts that weight twice and an accumulating trace gets `+2` (the
//! feature's value), a replacing one `1`.
//!
//! **Sparse traces.** Only the non-zero traces are stored, as a contiguous list of
//! `(weight index, e)` in the order they were set (with a per-weight position map to find a
//! pair's trace); a trace that decays to exactly `0.0` leaves the list. Weights whose trace is
//! zero are not touched: for them `w + step·0 = w`, so the result is the dense update's. The
//! per-step cost is O(n · actions + traces in the list), whatever the table size.
//!
//! # Random draws (reproducibility)
//!
//! Exactly those of the table ([`crate::control::sarsa`], "Random draws"), over the row of
//! action values `Q(s, ·)`: one uniform for the ε test; then one uniform for the Boltzmann
//! draw, or, greedy, one index only for a random tie. [`LinearSarsaAgent::greedy_action`] skips
//! the first two. A step whose update fails draws nothing.
//!
//! # JSON formats
//!
//! Weights (format tag [`LINEAR_WEIGHTS_FORMAT`], version [`LINEAR_WEIGHTS_VERSION`]):
//!
//! ```json
//! {"format":"biped-rl/linear-weights","version":1,
//!  "coder":{"features":[{"name":"omega_dv","lo":0.0,"hi":4.0,"tiles":4}],"tilings":2},
//!  "n_actions":2,"values":[[0.0,1.5],[0.25,0.0],[0,0],[0,0],[0,0],[0,0],[0,0],[0,0],[0,0],[0,0]]}
//! ```
//!
//! `coder` is a [`TileCodingSpec`] (with `hash_size` if hashed); `values` has one row per
//! index of the coder ([`TileCoder::n_indices`]) of `n_actions` finite numbers
//! (`values[i][a] = w(i,a)`). Unknown fields are rejected.
//!
//! Agent snapshot (format tag [`LINEAR_AGENT_FORMAT`], version [`LINEAR_AGENT_VERSION`]):
//! `format`, `version`, `params` ([`SarsaParams`]), `weights` (a weights object as above),
//! `traces` (the list of `[weight index, trace]` pairs, weight index `i·n_actions + a`, traces
//! finite and > 0), `rng` (`{"s":[u64,u64,u64,u64]}`) and `pending`
//! (`{"tiles":[…n indices…],"action":a}` or `null`). Numbers round-trip bit-exactly as in
//! [`crate::control::sarsa`]; the `format` tag and `version` are checked first.

use crate::control::sarsa::{
    check_rng, check_transition, check_values, read_json, read_rows, serialize_rows, td_error, versioned_file,
    write_rows_json, Explorer, Rows, SarsaError, SarsaParams,
};
use crate::control::tile_coding::{TileCoder, TileCodingError, TileCodingSpec, MAX_TILINGS};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize, Serializer};
use thiserror::Error;

/// Format tag of the linear weight file.
pub const LINEAR_WEIGHTS_FORMAT: &str = "biped-rl/linear-weights";
/// Version of the linear weight format written and read by this module.
pub const LINEAR_WEIGHTS_VERSION: u32 = 1;
/// Format tag of the linear agent snapshot.
pub const LINEAR_AGENT_FORMAT: &str = "biped-rl/linear-sarsa-agent";
/// Version of the linear agent snapshot format written and read by this module.
pub const LINEAR_AGENT_VERSION: u32 = 1;
/// Largest number of actions (as the learning controller's `n_actions`).
pub const MAX_ACTIONS: u32 = 1000;
/// Largest number of weights, `n_indices · n_actions` (2²⁶, i.e. 512 MiB of `f64`).
pub const MAX_WEIGHTS: u64 = 1 << 26;

/// Errors of the linear Sarsa agent, its weights and their JSON formats. What it shares with
/// the table (parameters, rewards, the episode protocol, envelopes, snapshots, JSON syntax) is a
/// [`SarsaError`]; the table's shape, state and value errors become the tile coder's errors,
/// [`LinearSarsaError::InvalidShape`] and [`LinearSarsaError::NonFiniteWeight`].
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LinearSarsaError {
    /// As for the table: a parameter (or a step's `discount`), a reward, the TD error, no
    /// pending pair, an action out of range, the envelope, a snapshot's consistency, JSON.
    #[error(transparent)]
    Sarsa(#[from] SarsaError),
    /// The tile coder's parameters or a state vector are invalid.
    #[error(transparent)]
    TileCoding(#[from] TileCodingError),
    /// The number of actions is out of range or the weights do not match the shape.
    #[error("invalid weight shape ({n_indices} indices x {n_actions} actions): {reason}")]
    InvalidShape {
        /// Number of indices of the coder.
        n_indices: u32,
        /// Number of actions declared.
        n_actions: u32,
        /// What is wrong.
        reason: String,
    },
    /// A weight is NaN or infinite (JSON `null` reads as NaN).
    #[error("non-finite weight {value} at index {index}, action {action}")]
    NonFiniteWeight {
        /// Tile index of the weight.
        index: u32,
        /// Action of the weight.
        action: u32,
        /// The rejected value.
        value: f64,
    },
}

impl LinearSarsaError {
    /// The offending [`SarsaParams`] field (or `discount`), if this is a parameter error.
    pub fn field(&self) -> Option<&'static str> {
        match self {
            LinearSarsaError::Sarsa(e) => e.field(),
            _ => None,
        }
    }
}

impl From<serde_json::Error> for LinearSarsaError {
    fn from(e: serde_json::Error) -> Self {
        LinearSarsaError::Sarsa(SarsaError::Json(e))
    }
}

fn snapshot_error(reason: String) -> LinearSarsaError {
    SarsaError::InvalidSnapshot(reason).into()
}

/// The weights `w(i, a)` of a linear action-value function over a tile coder, stored
/// index-major (`values[i·n_actions + a]`, so one state's weights lie in `n` short runs);
/// always finite.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearWeights {
    coder: TileCoder,
    n_actions: u32,
    values: Vec<f64>,
}

/// Number of weights of `coder` × `n_actions`, if acceptable.
fn weights_len(coder: &TileCoder, n_actions: u32) -> Result<usize, LinearSarsaError> {
    let n_indices = coder.n_indices();
    let shape_err = |reason: String| LinearSarsaError::InvalidShape { n_indices, n_actions, reason };
    if n_actions == 0 || n_actions > MAX_ACTIONS {
        return Err(shape_err(format!("need 1 to {MAX_ACTIONS} actions")));
    }
    let len = u64::from(n_indices) * u64::from(n_actions);
    if len > MAX_WEIGHTS {
        return Err(shape_err(format!("{len} weights exceed the limit of {MAX_WEIGHTS}")));
    }
    usize::try_from(len).map_err(|_| shape_err("too large for this platform".into()))
}

impl LinearWeights {
    /// All-zero weights for `coder` and `n_actions` actions.
    pub fn new(coder: TileCoder, n_actions: u32) -> Result<Self, LinearSarsaError> {
        let len = weights_len(&coder, n_actions)?;
        Ok(Self { coder, n_actions, values: vec![0.0; len] })
    }

    /// Weights whose every state starts at `Q(s, 0) = no_pulse` and `Q(s, a) = pulse` for
    /// `a ≥ 1` (reward units): each weight of action 0 is `no_pulse / n`, each other one
    /// `pulse / n`, for `n` tilings (with hashing, a state whose tilings share an index counts
    /// it twice). `(0, 0)` is [`LinearWeights::new`], bit for bit; non-finite values are refused.
    pub fn starting_at(coder: TileCoder, n_actions: u32, no_pulse: f64, pulse: f64) -> Result<Self, LinearSarsaError> {
        let len = weights_len(&coder, n_actions)?;
        let n = coder.tilings() as f64;
        let (w0, w1) = (no_pulse / n, pulse / n);
        let values = (0..len).map(|k| if k % n_actions as usize == 0 { w0 } else { w1 }).collect();
        Self::from_values(coder, n_actions, values)
    }

    /// Weights from index-major values (`values[i·n_actions + a]`), all finite.
    pub fn from_values(coder: TileCoder, n_actions: u32, values: Vec<f64>) -> Result<Self, LinearSarsaError> {
        check_values::<Self>(coder.n_indices(), n_actions, weights_len(&coder, n_actions)?, &values)?;
        Ok(Self { coder, n_actions, values })
    }

    /// The tile coder.
    pub fn coder(&self) -> &TileCoder {
        &self.coder
    }

    /// Number of actions.
    pub fn n_actions(&self) -> u32 {
        self.n_actions
    }

    /// All weights, index-major (`[i·n_actions + a]`).
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Writes `Q(s, a)` for every action into `out` (length `n_actions`), given the active
    /// indices `tiles` of `s` (from the coder; each below `n_indices`).
    fn action_values(&self, tiles: &[u32], out: &mut [f64]) {
        let n = self.n_actions as usize;
        out.fill(0.0);
        for &t in tiles {
            let start = t as usize * n;
            for (q, w) in out.iter_mut().zip(&self.values[start..start + n]) {
                *q += w;
            }
        }
    }

    /// `Q(s, action)` from the active indices of `s`.
    fn value(&self, tiles: &[u32], action: u32) -> f64 {
        let n = self.n_actions as usize;
        tiles.iter().fold(0.0, |q, &t| q + self.values[t as usize * n + action as usize])
    }

    /// `Q(state, ·)` for a state vector (one value per feature), into `out` (length `n_actions`).
    pub fn action_values_of(&self, state: &[f64], out: &mut [f64]) -> Result<(), LinearSarsaError> {
        if out.len() != self.n_actions as usize {
            return Err(LinearSarsaError::InvalidShape {
                n_indices: self.coder.n_indices(),
                n_actions: self.n_actions,
                reason: format!("output buffer of {} values", out.len()),
            });
        }
        let mut buffer = [0; MAX_TILINGS as usize];
        let tiles = self.tiles_of(state, &mut buffer)?;
        self.action_values(tiles, out);
        Ok(())
    }

    /// The active indices of `state`, in the front of `buffer` (no allocation).
    fn tiles_of<'b>(
        &self,
        state: &[f64],
        buffer: &'b mut [u32; MAX_TILINGS as usize],
    ) -> Result<&'b [u32], TileCodingError> {
        let tiles = &mut buffer[..self.coder.tilings()];
        self.coder.active_tiles(state, tiles)?;
        Ok(tiles)
    }

    /// The greedy value max_a Q(state, a) (the maximum of the row [`LinearWeights::action_values_of`] gives).
    fn state_value(&self, state: &[f64]) -> Result<f64, LinearSarsaError> {
        let mut buffer = [0; MAX_TILINGS as usize];
        let tiles = self.tiles_of(state, &mut buffer)?;
        Ok((0..self.n_actions).map(|a| self.value(tiles, a)).fold(f64::NEG_INFINITY, f64::max))
    }

    /// The weights as versioned JSON (see the module docs); fails if a weight is non-finite.
    pub fn to_json(&self) -> Result<String, LinearSarsaError> {
        write_rows_json(self)
    }

    /// Reads weights written by [`LinearWeights::to_json`], exactly; rejects a wrong format tag
    /// or version, an invalid coder, a shape mismatch and non-finite (`null`) values.
    pub fn from_json(text: &str) -> Result<Self, LinearSarsaError> {
        read_json(text)
    }
}

versioned_file! {
    /// Serialized form of [`LinearWeights`] as read (`null` entries are reported as
    /// non-finite); it is written by [`serialize_rows`].
    LinearWeights => WeightsFile(LINEAR_WEIGHTS_FORMAT, LINEAR_WEIGHTS_VERSION) -> LinearSarsaError {
        coder: TileCodingSpec,
        n_actions: u32,
        values: Vec<Vec<Option<f64>>>,
    }
}

impl LinearWeights {
    /// The weights of a read file whose tags are checked.
    fn from_read_form(file: WeightsFile) -> Result<Self, LinearSarsaError> {
        let coder = TileCoder::new(file.coder)?;
        let n_actions = file.n_actions;
        weights_len(&coder, n_actions)?;
        let values = read_rows::<Self>(file.values, coder.n_indices(), n_actions)?;
        Ok(Self { coder, n_actions, values })
    }
}

impl Rows for LinearWeights {
    const HEAD: &'static str = "coder";
    type Head = TileCodingSpec;

    fn parts(&self) -> (&TileCodingSpec, u32, &[f64]) {
        (self.coder.spec(), self.n_actions, &self.values)
    }

    fn shape_error(n_indices: u32, n_actions: u32, reason: String) -> LinearSarsaError {
        LinearSarsaError::InvalidShape { n_indices, n_actions, reason }
    }

    fn non_finite(index: u32, action: u32, value: f64) -> LinearSarsaError {
        LinearSarsaError::NonFiniteWeight { index, action, value }
    }
}

impl Serialize for LinearWeights {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serialize_rows(self, serializer)
    }
}

/// Buffers reused by every step (not part of the agent's state: equality and snapshots ignore
/// them), so that a step allocates nothing.
#[derive(Debug, Clone)]
struct Scratch {
    tiles: Vec<u32>,
    values: Vec<f64>,
}

/// A linear Sarsa(λ) learner over a tile coder, with Max-Boltzmann exploration; serde
/// snapshots are exact.
#[derive(Debug, Clone)]
pub struct LinearSarsaAgent {
    explorer: Explorer,
    weights: LinearWeights,
    /// The non-zero traces `(weight index, e)`, in the order they were set (contiguous, so a
    /// step's decay and update run over a short dense list).
    active: Vec<(u32, f64)>,
    /// Per weight, 1 + its position in `active`, or 0 if its trace is zero.
    slot: Vec<u32>,
    /// Active indices of the pending state (zeros when nothing is pending).
    pending_tiles: Vec<u32>,
    pending_action: Option<u32>,
    scratch: Scratch,
}

/// Equal trace lists, bit for bit (`slot` follows from the list).
fn same_traces(a: &[(u32, f64)], b: &[(u32, f64)]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.0 == y.0 && x.1.to_bits() == y.1.to_bits())
}

impl PartialEq for LinearSarsaAgent {
    fn eq(&self, other: &Self) -> bool {
        self.explorer == other.explorer
            && self.weights == other.weights
            && same_traces(&self.active, &other.active)
            && self.pending_tiles == other.pending_tiles
            && self.pending_action == other.pending_action
    }
}

impl LinearSarsaAgent {
    /// An agent with `w ≡ 0` over `coder`, zero traces and its RNG seeded by
    /// `seed_from_u64(seed)`.
    pub fn new(coder: TileCoder, n_actions: u32, params: SarsaParams, seed: u64) -> Result<Self, LinearSarsaError> {
        Self::with_weights(LinearWeights::new(coder, n_actions)?, params, seed)
    }

    /// An agent starting from given weights (e.g. read with [`LinearWeights::from_json`]).
    pub fn with_weights(weights: LinearWeights, params: SarsaParams, seed: u64) -> Result<Self, LinearSarsaError> {
        Ok(Self::assemble(Explorer::new(params, seed)?, weights))
    }

    /// An agent with no traces and nothing pending.
    fn assemble(explorer: Explorer, weights: LinearWeights) -> Self {
        let n = weights.coder.tilings();
        let scratch = Scratch { tiles: vec![0; n], values: vec![0.0; weights.n_actions as usize] };
        Self {
            explorer,
            active: Vec::new(),
            slot: vec![0; weights.values.len()],
            pending_tiles: vec![0; n],
            pending_action: None,
            scratch,
            weights,
        }
    }

    /// The parameters in use.
    pub fn params(&self) -> &SarsaParams {
        &self.explorer.params
    }

    /// Replaces all parameters (validated first; traces and weights are kept).
    pub fn set_params(&mut self, params: SarsaParams) -> Result<(), LinearSarsaError> {
        Ok(self.explorer.set_params(params)?)
    }

    /// Sets the exploration probability ε ∈ [0, 1] (e.g. for a decay schedule).
    pub fn set_epsilon(&mut self, epsilon: f64) -> Result<(), LinearSarsaError> {
        Ok(self.explorer.set_epsilon(epsilon)?)
    }

    /// The weights.
    pub fn weights(&self) -> &LinearWeights {
        &self.weights
    }

    /// The step size α/n (n tilings).
    pub fn step_size(&self) -> f64 {
        self.explorer.params.alpha / self.weights.coder.tilings() as f64
    }

    /// Eligibility traces as a dense copy, index-major like [`LinearWeights::values`] (for
    /// inspection; the agent keeps only the non-zero ones, see [`LinearSarsaAgent::active_traces`]).
    pub fn traces(&self) -> Vec<f64> {
        let mut dense = vec![0.0; self.slot.len()];
        for &(i, e) in &self.active {
            dense[i as usize] = e;
        }
        dense
    }

    /// The non-zero traces `(weight index, e)`, in the order they were set this episode.
    pub fn active_traces(&self) -> &[(u32, f64)] {
        &self.active
    }

    /// The pending pair of the running episode, if any: its state's active indices and action.
    pub fn pending(&self) -> Option<(&[u32], u32)> {
        self.pending_action.map(|a| (self.pending_tiles.as_slice(), a))
    }

    /// Codes `state` into the scratch tiles and computes its action values into the scratch row.
    fn load_row(&mut self, state: &[f64]) -> Result<(), LinearSarsaError> {
        self.weights.coder.active_tiles(state, &mut self.scratch.tiles)?;
        self.weights.action_values(&self.scratch.tiles, &mut self.scratch.values);
        Ok(())
    }

    /// Max-Boltzmann action for `state` (draw order in the module docs); learns nothing.
    pub fn select(&mut self, state: &[f64]) -> Result<u32, LinearSarsaError> {
        self.load_row(state)?;
        Ok(self.explorer.select(&self.scratch.values))
    }

    /// Greedy action for `state` without exploration; draws from the RNG only for a random tie.
    pub fn greedy_action(&mut self, state: &[f64]) -> Result<u32, LinearSarsaError> {
        self.load_row(state)?;
        Ok(self.explorer.greedy(&self.scratch.values))
    }

    /// The greedy value max_a Q(state, a).
    pub fn state_value(&self, state: &[f64]) -> Result<f64, LinearSarsaError> {
        self.weights.state_value(state)
    }

    /// Starts an episode's bookkeeping: clears all traces and the pending pair.
    pub fn begin_episode(&mut self) {
        for &(i, _) in &self.active {
            self.slot[i as usize] = 0;
        }
        self.active.clear();
        self.pending_tiles.fill(0);
        self.pending_action = None;
    }

    /// Chooses the first action in `state` and makes `(state, action)` pending.
    pub fn start(&mut self, state: &[f64]) -> Result<u32, LinearSarsaError> {
        let action = self.select(state)?;
        self.pending_tiles.copy_from_slice(&self.scratch.tiles);
        self.pending_action = Some(action);
        Ok(action)
    }

    /// Non-terminal transition: reward `r` then `next_state`; returns the next action `a'`
    /// (now pending) after the Sarsa(λ) update. On error the agent is unchanged.
    pub fn step(&mut self, reward: f64, next_state: &[f64]) -> Result<u32, LinearSarsaError> {
        self.step_discounted(reward, self.explorer.params.gamma, next_state)
    }

    /// A semi-Markov transition: `reward` is the discounted sum of the rewards since the pending
    /// action and `discount` = γⁿ for the n steps it spanned (n = 1 gives
    /// [`LinearSarsaAgent::step`]). Traces decay by `discount`·λ. Returns the next action (now
    /// pending); on error the agent is unchanged.
    pub fn step_discounted(&mut self, reward: f64, discount: f64, next_state: &[f64]) -> Result<u32, LinearSarsaError> {
        let action = self.pending_action.ok_or(SarsaError::NoPendingPair)?;
        check_transition(reward, 0.0, discount)?;
        self.load_row(next_state)?;
        let (next_action, rng) = self.explorer.peek(&self.scratch.values);
        let next_q = self.scratch.values[next_action as usize];
        let delta = td_error(reward, discount * next_q, self.weights.value(&self.pending_tiles, action))?;
        self.explorer.rng = rng;
        self.update(action, delta, discount);
        self.pending_tiles.copy_from_slice(&self.scratch.tiles);
        self.pending_action = Some(next_action);
        Ok(next_action)
    }

    /// Terminal transition with reward `r` (no bootstrap); clears the pending pair. On error
    /// the agent is unchanged.
    pub fn end_episode(&mut self, reward: f64) -> Result<(), LinearSarsaError> {
        self.close_with(reward, 0.0, self.explorer.params.gamma)
    }

    /// Closes the pending pair towards `reward + tail`, where `tail` is the discounted value
    /// of what follows (0 for a true termination, e.g. γⁿ·V for a truncation) and `discount`
    /// = γⁿ sets the trace decay. Clears the pending pair; on error the agent is unchanged.
    pub fn close_with(&mut self, reward: f64, tail: f64, discount: f64) -> Result<(), LinearSarsaError> {
        let action = self.pending_action.ok_or(SarsaError::NoPendingPair)?;
        check_transition(reward, tail, discount)?;
        // `reward + 0.0` is exact, so a terminal close equals the plain `r − Q` update.
        let delta = td_error(reward, tail, self.weights.value(&self.pending_tiles, action))?;
        self.update(action, delta, discount);
        self.pending_tiles.fill(0);
        self.pending_action = None;
        Ok(())
    }

    /// Decays the listed traces by γⁿλ (`discount` = γⁿ), dropping those that reach zero; sets
    /// the pending pair's traces; then `w += ((α/n)·δ)·e` over the listed traces.
    fn update(&mut self, action: u32, delta: f64, discount: f64) {
        let decay = discount * self.explorer.params.lambda;
        let mut kept = 0;
        for k in 0..self.active.len() {
            let (i, e) = self.active[k];
            let e = e * decay;
            if e == 0.0 {
                self.slot[i as usize] = 0;
            } else {
                self.active[kept] = (i, e);
                if kept != k {
                    self.slot[i as usize] = kept as u32 + 1;
                }
                kept += 1;
            }
        }
        self.active.truncate(kept);
        let n_actions = self.weights.n_actions as usize;
        for &t in &self.pending_tiles {
            let i = t as usize * n_actions + action as usize;
            match self.slot[i] {
                0 => {
                    self.active.push((i as u32, 1.0));
                    self.slot[i] = self.active.len() as u32;
                }
                position => self.explorer.params.traces.bump(&mut self.active[position as usize - 1].1),
            }
        }
        let step = self.step_size() * delta;
        for &(i, e) in &self.active {
            self.weights.values[i as usize] += step * e;
        }
    }

    /// The whole agent (params, weights, traces, RNG state, pending pair) as versioned JSON.
    pub fn to_json(&self) -> Result<String, LinearSarsaError> {
        Ok(serde_json::to_string(self)?)
    }

    /// Restores an agent written by [`LinearSarsaAgent::to_json`], bit-exactly.
    pub fn from_json(text: &str) -> Result<Self, LinearSarsaError> {
        read_json(text)
    }
}

/// The pending pair as written in a snapshot.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PendingFile {
    tiles: Vec<u32>,
    action: u32,
}

/// Serialized form of [`LinearSarsaAgent`] as written.
#[derive(Serialize)]
struct AgentFileOut<'a> {
    format: &'static str,
    version: u32,
    params: &'a SarsaParams,
    weights: &'a LinearWeights,
    traces: &'a [(u32, f64)],
    rng: &'a Xoshiro256PlusPlus,
    pending: Option<PendingFile>,
}

versioned_file! {
    /// Serialized form of [`LinearSarsaAgent`] as read.
    LinearSarsaAgent => AgentFile(LINEAR_AGENT_FORMAT, LINEAR_AGENT_VERSION) -> LinearSarsaError {
        params: SarsaParams,
        weights: LinearWeights,
        traces: Vec<(u32, f64)>,
        rng: Xoshiro256PlusPlus,
        pending: Option<PendingFile>,
    }
}

impl LinearSarsaAgent {
    /// The agent of a read snapshot whose tags are checked.
    fn from_read_form(file: AgentFile) -> Result<Self, LinearSarsaError> {
        file.params.validate()?;
        check_rng(&file.rng)?;
        let mut agent = Self::assemble(Explorer { params: file.params, rng: file.rng }, file.weights);
        for (i, e) in file.traces {
            let Some(slot) = agent.slot.get_mut(i as usize) else {
                return Err(snapshot_error(format!(
                    "trace index {i} out of range ({} weights)",
                    agent.weights.values.len()
                )));
            };
            if !(e.is_finite() && e > 0.0) {
                return Err(snapshot_error(format!("trace {i} = {e} is not finite and > 0")));
            }
            if *slot != 0 {
                return Err(snapshot_error(format!("trace index {i} listed twice")));
            }
            agent.active.push((i, e));
            *slot = agent.active.len() as u32;
        }
        if let Some(p) = file.pending {
            if p.tiles.len() != agent.pending_tiles.len() {
                return Err(snapshot_error(format!(
                    "{} pending tiles for {} tilings",
                    p.tiles.len(),
                    agent.pending_tiles.len()
                )));
            }
            let n_indices = agent.weights.coder.n_indices();
            if let Some(t) = p.tiles.iter().find(|&&t| t >= n_indices) {
                return Err(snapshot_error(format!("pending tile {t} >= {n_indices} indices")));
            }
            if p.action >= agent.weights.n_actions {
                return Err(
                    SarsaError::ActionOutOfRange { action: p.action, n_actions: agent.weights.n_actions }.into()
                );
            }
            agent.pending_tiles = p.tiles;
            agent.pending_action = Some(p.action);
        }
        Ok(agent)
    }
}

impl Serialize for LinearSarsaAgent {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        AgentFileOut {
            format: LINEAR_AGENT_FORMAT,
            version: LINEAR_AGENT_VERSION,
            params: &self.explorer.params,
            weights: &self.weights,
            traces: &self.active,
            rng: &self.explorer.rng,
            pending: self.pending_action.map(|action| PendingFile { tiles: self.pending_tiles.clone(), action }),
        }
        .serialize(serializer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::sarsa::tests::{
        assert_all_close, drive as drive_table, paper_params as greedy_params, same_bits,
    };
    use crate::control::sarsa::{SarsaAgent, TieBreak, TraceKind};
    use crate::control::tile_coding::TileFeature;
    use crate::util::draw::{uniform01, uniform_index};
    use crate::util::envelope::EnvelopeError;
    use rand::SeedableRng;

    fn coder(ranges: &[(f64, f64, u32)], tilings: u32, hash_size: Option<u32>) -> TileCoder {
        let features = ranges
            .iter()
            .enumerate()
            .map(|(k, &(lo, hi, tiles))| TileFeature { name: format!("f{k}"), lo, hi, tiles })
            .collect();
        TileCoder::new(TileCodingSpec { features, tilings, hash_size }).unwrap()
    }

    /// Runs start(0.1) → step(1, 0.9) → step(0, 0.3) → end(2) over [0, 1] with 2 tiles and 2
    /// tilings (indices: 0.1 → {0, 3}, 0.9 → {1, 5}, 0.3 → {0, 4}; see the tile coder's test).
    /// Weights (index, action): w(0,0) = 1, w(1,1) = 2, all others 0; α/n = 0.25.
    fn hand_episode(kind: TraceKind) -> LinearSarsaAgent {
        let mut values = vec![0.0; 12];
        values[0] = 1.0;
        values[3] = 2.0;
        let weights = LinearWeights::from_values(coder(&[(0.0, 1.0, 2)], 2, None), 2, values).unwrap();
        let mut agent = LinearSarsaAgent::with_weights(weights, greedy_params(kind), 1).unwrap();
        assert_eq!(agent.step_size(), 0.25);
        agent.begin_episode();
        // Q(0.1, ·) = [w(0,0) + w(3,0), w(0,1) + w(3,1)] = [1, 0]: a = 0.
        assert_eq!(agent.start(&[0.1]).unwrap(), 0);
        assert_eq!(agent.pending(), Some((&[0u32, 3][..], 0)));

        // step(r=1, 0.9): Q(0.9, ·) = [0, 2], a' = 1. δ = 1 + 0.9·2 − 1 = 1.8; (α/n)·δ = 0.45.
        // e(0,0) = e(3,0) = 1; w(0,0) = 1.45, w(3,0) = 0.45.
        assert_eq!(agent.step(1.0, &[0.9]).unwrap(), 1);
        let mut e = vec![0.0; 12];
        (e[0], e[6]) = (1.0, 1.0);
        let mut w = vec![0.0; 12];
        (w[0], w[3], w[6]) = (1.45, 2.0, 0.45);
        assert_all_close(&agent.traces(), &e, "e after step 1");
        assert_all_close(agent.weights().values(), &w, "w after step 1");

        // step(r=0, 0.3): Q(0.3, ·) = [w(0,0) + w(4,0), 0] = [1.45, 0], a' = 0.
        // δ = 0 + 0.9·1.45 − Q(0.9, 1) = 1.305 − 2 = −0.695; (α/n)·δ = −0.17375.
        // e ← 0.45·e: e(0,0) = e(3,0) = 0.45; then e(1,1) = e(5,1) = 1.
        // w(0,0) = 1.45 − 0.17375·0.45 = 1.3718125, w(3,0) = 0.45 − 0.0781875 = 0.3718125,
        // w(1,1) = 2 − 0.17375 = 1.82625, w(5,1) = −0.17375.
        assert_eq!(agent.step(0.0, &[0.3]).unwrap(), 0);
        (e[0], e[6], e[3], e[11]) = (0.45, 0.45, 1.0, 1.0);
        (w[0], w[6], w[3], w[11]) = (1.3718125, 0.3718125, 1.82625, -0.17375);
        assert_all_close(&agent.traces(), &e, "e after step 2");
        assert_all_close(agent.weights().values(), &w, "w after step 2");

        // end(r=2): δ = 2 − (w(0,0) + w(4,0)) = 2 − 1.3718125 = 0.6281875; (α/n)·δ = 0.157046875.
        // Decay: e(0,0) = e(3,0) = 0.2025, e(1,1) = e(5,1) = 0.45; then F(0.3) = {0, 4} with a = 0.
        agent.end_episode(2.0).unwrap();
        assert_eq!(agent.pending(), None);
        agent
    }

    #[test]
    fn two_steps_and_a_terminal_step_by_hand() {
        // Replacing: e(0,0) = 1, e(4,0) = 1.
        // w(0,0) = 1.3718125 + 0.157046875 = 1.528859375, w(4,0) = 0.157046875,
        // w(3,0) = 0.3718125 + 0.157046875·0.2025 = 0.4036144921875,
        // w(1,1) = 1.82625 + 0.157046875·0.45 = 1.89692109375, w(5,1) = −0.10307890625.
        let agent = hand_episode(TraceKind::Replacing);
        let mut e = vec![0.0; 12];
        (e[0], e[6], e[3], e[11], e[8]) = (1.0, 0.2025, 0.45, 0.45, 1.0);
        let mut w = vec![0.0; 12];
        (w[0], w[6], w[3], w[11], w[8]) = (1.528859375, 0.4036144921875, 1.89692109375, -0.10307890625, 0.157046875);
        assert_all_close(&agent.traces(), &e, "e after terminal step");
        assert_all_close(agent.weights().values(), &w, "w after terminal step");

        // Accumulating: e(0,0) = 0.2025 + 1 = 1.2025, so
        // w(0,0) = 1.3718125 + 0.157046875·1.2025 = 1.5606613671875; the rest as replacing.
        let agent = hand_episode(TraceKind::Accumulating);
        e[0] = 1.2025;
        w[0] = 1.5606613671875;
        assert_all_close(&agent.traces(), &e, "accumulating e");
        assert_all_close(agent.weights().values(), &w, "accumulating w");

        // A new episode clears the traces and keeps the weights.
        let mut agent = agent;
        agent.begin_episode();
        assert!(agent.traces().iter().all(|&e| e == 0.0));
        assert_all_close(agent.weights().values(), &w, "w kept");
        assert_eq!(agent.state_value(&[0.1]).unwrap(), w[0] + w[6]);
    }

    #[test]
    fn starting_values_are_split_over_the_tilings() {
        let c = || coder(&[(0.0, 1.0, 2)], 2, None);
        // (0, 0) is the zero start, bit for bit.
        assert_eq!(LinearWeights::starting_at(c(), 3, 0.0, 0.0).unwrap(), LinearWeights::new(c(), 3).unwrap());
        // Q(s, 0) = 10 and Q(s, a ≥ 1) = 4 over 2 tilings: weights 5 and 2, index-major.
        let w = LinearWeights::starting_at(c(), 3, 10.0, 4.0).unwrap();
        assert_eq!(&w.values()[..6], &[5.0, 2.0, 2.0, 5.0, 2.0, 2.0]);
        assert!(w.values().chunks(3).all(|r| r == [5.0, 2.0, 2.0]));
        let mut q = [0.0; 3];
        w.action_values_of(&[0.7], &mut q).unwrap();
        assert_eq!(q, [10.0, 4.0, 4.0]);
        let bad = LinearWeights::starting_at(c(), 3, f64::NAN, 0.0).unwrap_err();
        assert!(matches!(bad, LinearSarsaError::NonFiniteWeight { index: 0, action: 0, .. }), "{bad}");

        // The start is learnt away where it is tried: start(0.1) takes the greedy no pulse
        // (Q = [10, 4, 4]); end(2): δ = 2 − 10 = −8, (α/n)·δ = −2 on F(0.1) = {0, 3}, action 0,
        // so w(0,0) = w(3,0) = 3. Q(0.1, ·) = [6, 4, 4]; Q(0.3, 0) = w(0,0) + w(4,0) = 3 + 5 = 8;
        // Q(0.9, ·) = [10, 4, 4], untouched.
        let params = greedy_params(TraceKind::Replacing);
        let mut agent = LinearSarsaAgent::with_weights(w, params, 1).unwrap();
        agent.begin_episode();
        assert_eq!(agent.start(&[0.1]).unwrap(), 0);
        agent.end_episode(2.0).unwrap();
        let row = |a: &LinearSarsaAgent, x: f64| {
            let mut q = [0.0; 3];
            a.weights().action_values_of(&[x], &mut q).unwrap();
            q
        };
        assert_eq!(row(&agent, 0.1), [6.0, 4.0, 4.0]);
        assert_eq!(row(&agent, 0.3)[0], 8.0);
        assert_eq!(row(&agent, 0.9), [10.0, 4.0, 4.0]);
        assert_eq!(agent.greedy_action(&[0.1]).unwrap(), 0);
    }

    /// Drives an agent through `n` transitions of a random environment (deterministic in `env`);
    /// states from `state_of`, one per uniformly drawn index in `0..n_states`.
    fn drive<F: FnMut(usize) -> Vec<f64>>(
        agent: &mut LinearSarsaAgent,
        env: &mut Xoshiro256PlusPlus,
        n: usize,
        n_states: usize,
        mut state_of: F,
    ) -> Vec<u32> {
        let mut actions = Vec::with_capacity(n);
        for _ in 0..n {
            if agent.pending().is_none() {
                agent.begin_episode();
                actions.push(agent.start(&state_of(uniform_index(env, n_states))).unwrap());
                continue;
            }
            let reward = uniform01(env) * 2.0 - 0.5;
            if uniform01(env) < 0.05 {
                agent.end_episode(reward).unwrap();
            } else {
                let next = state_of(uniform_index(env, n_states));
                actions.push(agent.step(reward, &next).unwrap());
            }
        }
        actions
    }

    /// A random state in a box slightly larger than `[0, 1]^d` (so the edges are exercised).
    fn random_state(rng: &mut Xoshiro256PlusPlus, d: usize) -> Vec<f64> {
        (0..d).map(|_| uniform01(rng) * 1.4 - 0.2).collect()
    }

    #[test]
    fn one_tiling_of_the_bins_is_the_table_bit_for_bit() {
        // 16 bins of 0.25 over [−1, 3] and each state at a bin centre: the linear agent must
        // take the table's actions and hold its Q values exactly (same draws, same arithmetic).
        for kind in [TraceKind::Replacing, TraceKind::Accumulating] {
            let params = SarsaParams {
                epsilon: 0.4,
                temperature: 0.5,
                traces: kind,
                tie_break: TieBreak::Random,
                ..SarsaParams::default()
            };
            let mut table = SarsaAgent::new(16, 5, params, 31).unwrap();
            let mut linear = LinearSarsaAgent::new(coder(&[(-1.0, 3.0, 16)], 1, None), 5, params, 31).unwrap();
            let mut env_t = Xoshiro256PlusPlus::seed_from_u64(8);
            let mut env_l = env_t.clone();
            let a_t = drive_table(&mut table, &mut env_t, 3_000);
            let a_l = drive(&mut linear, &mut env_l, 3_000, 16, |s| vec![-1.0 + 0.25 * (s as f64 + 0.5)]);
            assert_eq!(a_t, a_l, "{kind:?}");
            assert!(same_bits(table.q().values(), linear.weights().values()), "{kind:?}");
            assert!(same_bits(table.traces(), &linear.traces()), "{kind:?}");
            let learned = table.q().values().iter().filter(|&&q| q != 0.0).count();
            assert!(learned > 16, "{learned} of 80 values learned");
        }
    }

    #[test]
    fn same_seed_same_weights_bit_for_bit_different_seed_different() {
        let params = SarsaParams { epsilon: 0.5, temperature: 0.3, ..SarsaParams::default() };
        let run = |seed: u64| {
            let c = coder(&[(0.0, 1.0, 4), (0.0, 1.0, 3)], 8, None);
            let mut agent = LinearSarsaAgent::new(c, 4, params, seed).unwrap();
            let mut env = Xoshiro256PlusPlus::seed_from_u64(99);
            let mut states = Xoshiro256PlusPlus::seed_from_u64(100);
            let actions = drive(&mut agent, &mut env, 2_000, 1, |_| random_state(&mut states, 2));
            (actions, agent)
        };
        let (a1, agent1) = run(1);
        let (a2, agent2) = run(1);
        let (b, agent_b) = run(2);
        assert_eq!(a1, a2);
        assert!(same_bits(agent1.weights().values(), agent2.weights().values()));
        assert_eq!(agent1, agent2);
        assert_ne!(a1, b);
        assert!(!same_bits(agent1.weights().values(), agent_b.weights().values()));
    }

    /// A chain of positions 0..=10 (x = p/10); action 1 moves right, 0 left (not below 0);
    /// reaching 10 ends the episode with reward 1, every other step gives 0; episodes are cut
    /// after 60 steps towards γ·V(s').
    fn chain_episode(agent: &mut LinearSarsaAgent, learn: bool) -> usize {
        let x = |p: i32| [f64::from(p) / 10.0];
        let mut p = 0;
        agent.begin_episode();
        let mut a = if learn { agent.start(&x(p)).unwrap() } else { agent.greedy_action(&x(p)).unwrap() };
        for step in 1..=60 {
            p = if a == 1 { p + 1 } else { (p - 1).max(0) };
            if p == 10 {
                if learn {
                    agent.end_episode(1.0).unwrap();
                }
                return step;
            }
            a = if learn { agent.step(0.0, &x(p)).unwrap() } else { agent.greedy_action(&x(p)).unwrap() };
        }
        if learn {
            let tail = agent.params().gamma * agent.state_value(&x(p)).unwrap();
            agent.close_with(0.0, tail, agent.params().gamma).unwrap();
        }
        usize::MAX
    }

    #[test]
    fn learns_to_walk_a_chain() {
        let params = SarsaParams { alpha: 0.5, gamma: 0.9, lambda: 0.7, epsilon: 0.3, ..SarsaParams::default() };
        let mut agent = LinearSarsaAgent::new(coder(&[(0.0, 1.0, 4)], 8, None), 2, params, 3).unwrap();
        for _ in 0..100 {
            chain_episode(&mut agent, true);
        }
        assert_eq!(chain_episode(&mut agent, false), 10, "the greedy policy walks straight to the goal");
        for p in 0..10 {
            let x = [f64::from(p) / 10.0];
            let mut q = [0.0; 2];
            agent.weights().action_values_of(&x, &mut q).unwrap();
            assert!(q[1] > q[0], "position {p}: Q = {q:?}");
        }
    }

    #[test]
    fn traces_that_reach_zero_leave_the_list() {
        // λ = 0: each step keeps only the pending pair's traces, n of them (no hashing).
        let params = SarsaParams { lambda: 0.0, epsilon: 0.5, ..SarsaParams::default() };
        let mut agent = LinearSarsaAgent::new(coder(&[(0.0, 1.0, 4), (0.0, 1.0, 4)], 4, None), 3, params, 5).unwrap();
        let mut states = Xoshiro256PlusPlus::seed_from_u64(6);
        agent.begin_episode();
        agent.start(&random_state(&mut states, 2)).unwrap();
        for _ in 0..50 {
            agent.step(0.5, &random_state(&mut states, 2)).unwrap();
            assert_eq!(agent.active.len(), 4);
            assert_eq!(agent.traces().iter().filter(|&&e| e != 0.0).count(), 4);
        }
        // Hashed into 3 slots, 4 tilings must share: accumulating gives the shared slot 2 (its
        // feature value) and the list holds each slot once.
        let accumulating = SarsaParams { traces: TraceKind::Accumulating, ..params };
        let mut agent = LinearSarsaAgent::new(coder(&[(0.0, 1.0, 4)], 4, Some(3)), 1, accumulating, 5).unwrap();
        agent.begin_episode();
        agent.start(&[0.5]).unwrap();
        let tiles = agent.pending().unwrap().0.to_vec();
        agent.end_episode(1.0).unwrap();
        for slot in 0..3u32 {
            let count = tiles.iter().filter(|&&t| t == slot).count();
            assert_eq!(agent.traces()[slot as usize], count as f64);
        }
        let mut listed: Vec<u32> = agent.active.iter().map(|&(i, _)| i).collect();
        listed.sort_unstable();
        listed.dedup();
        assert_eq!(listed.len(), agent.active.len());
    }

    /// FNV-1a over the bit patterns of `values`.
    fn fingerprint(values: &[f64]) -> u64 {
        let mut h = crate::util::hash::Fnv1a::new();
        values.iter().for_each(|&v| h.f64(v));
        h.finish()
    }

    #[test]
    fn golden_run_is_pinned() {
        // Pinned from this implementation on x86_64: if this changes, old seeds no longer
        // reproduce old runs (a change of the tile arithmetic, the hash, the draw order or the
        // update). The FMU and wasm determinism checks of issue 25 can compare against it.
        let params = SarsaParams { epsilon: 0.5, temperature: 0.5, ..SarsaParams::default() };
        let run = |hash_size: Option<u32>| {
            let c = coder(&[(-0.5, 4.3, 6), (0.1, 0.9, 3)], 8, hash_size);
            let mut agent = LinearSarsaAgent::new(c, 5, params, 2024).unwrap();
            let mut env = Xoshiro256PlusPlus::seed_from_u64(1);
            let mut states = Xoshiro256PlusPlus::seed_from_u64(3);
            let actions = drive(&mut agent, &mut env, 5_000, 1, |_| random_state(&mut states, 2));
            (fingerprint(agent.weights().values()), actions[actions.len() - 16..].to_vec())
        };
        let (dense, dense_actions) = run(None);
        let (hashed, hashed_actions) = run(Some(101));
        assert_eq!((dense, hashed), GOLDEN_WEIGHT_FINGERPRINTS, "{dense:#018x} {hashed:#018x}");
        assert_eq!((dense_actions, hashed_actions), (GOLDEN_ACTIONS.to_vec(), GOLDEN_HASHED_ACTIONS.to_vec()));
    }
    const GOLDEN_WEIGHT_FINGERPRINTS: (u64, u64) = (0x420a_2e2f_1361_dd1b, 0xc751_f009_69ef_8e5d);
    const GOLDEN_ACTIONS: [u32; 16] = [4, 1, 1, 0, 3, 4, 4, 4, 3, 1, 4, 4, 3, 0, 3, 0];
    const GOLDEN_HASHED_ACTIONS: [u32; 16] = [1, 1, 1, 1, 1, 1, 1, 1, 3, 1, 0, 1, 3, 1, 3, 4];

    fn trained_agent() -> (LinearSarsaAgent, Xoshiro256PlusPlus, Xoshiro256PlusPlus) {
        let params =
            SarsaParams { epsilon: 0.7, temperature: 0.3, traces: TraceKind::Accumulating, ..SarsaParams::default() };
        let mut agent =
            LinearSarsaAgent::new(coder(&[(0.0, 1.0, 3), (0.0, 1.0, 2)], 4, Some(40)), 3, params, 77).unwrap();
        agent.set_epsilon(0.4 * 0.999_f64.powi(17)).unwrap(); // a 17-digit ε
        let mut env = Xoshiro256PlusPlus::seed_from_u64(5);
        let mut states = Xoshiro256PlusPlus::seed_from_u64(6);
        drive(&mut agent, &mut env, 500, 1, |_| random_state(&mut states, 2));
        if agent.pending().is_none() {
            agent.begin_episode();
            agent.start(&[0.3, 0.6]).unwrap();
        }
        (agent, env, states)
    }

    #[test]
    fn weights_json_round_trip_is_exact() {
        let (agent, _, _) = trained_agent();
        let weights = agent.weights();
        let text = weights.to_json().unwrap();
        assert!(text.starts_with(r#"{"format":"biped-rl/linear-weights","version":1,"coder":{"features":[{"name":"f0","lo":0.0,"hi":1.0,"tiles":3},"#), "{}", &text[..120]);
        let back = LinearWeights::from_json(&text).unwrap();
        assert_eq!(&back, weights);
        assert!(same_bits(back.values(), weights.values()));
        assert_eq!(back.to_json().unwrap(), text);
        // Awkward values survive too.
        let awkward =
            vec![-0.0, 5e-324, f64::MAX, f64::MIN_POSITIVE, 0.1 + 0.2, 1.0 / 3.0, -1.8095776946415842, 1e-300];
        let w = LinearWeights::from_values(coder(&[(0.0, 1.0, 4)], 1, None), 2, awkward).unwrap();
        let back = LinearWeights::from_json(&w.to_json().unwrap()).unwrap();
        assert!(same_bits(back.values(), w.values()));
    }

    #[test]
    fn weights_json_rejects_bad_files() {
        let good = r#"{"format":"biped-rl/linear-weights","version":1,"coder":{"features":[{"name":"x","lo":0.0,"hi":1.0,"tiles":2}],"tilings":1},"n_actions":2,"values":[[1.0,2.0],[3.0,4.0]]}"#;
        assert_eq!(LinearWeights::from_json(good).unwrap().values(), &[1.0, 2.0, 3.0, 4.0]);
        let bad = |text: &str| LinearWeights::from_json(text).unwrap_err();
        let e = bad(&good.replace("\"version\":1", "\"version\":2"));
        assert!(
            matches!(e, LinearSarsaError::Sarsa(SarsaError::Envelope(EnvelopeError::UnsupportedVersion { .. }))),
            "{e}"
        );
        let e = bad(&good.replace("linear-weights", "q-table"));
        assert!(matches!(e, LinearSarsaError::Sarsa(SarsaError::Envelope(EnvelopeError::WrongFormat { .. }))), "{e}");
        let e = bad(&good.replace("\"tiles\":2", "\"tiles\":3"));
        assert!(matches!(e, LinearSarsaError::InvalidShape { ref reason, .. } if reason.contains("rows")), "{e}");
        let e = bad(&good.replace("[3.0,4.0]", "[3.0]"));
        assert!(matches!(e, LinearSarsaError::InvalidShape { ref reason, .. } if reason.contains("row 1")), "{e}");
        let e = bad(&good.replace("\"n_actions\":2", "\"n_actions\":0"));
        assert!(matches!(e, LinearSarsaError::InvalidShape { .. }), "{e}");
        let e = bad(&good.replace("\"hi\":1.0", "\"hi\":0.0"));
        assert!(matches!(e, LinearSarsaError::TileCoding(TileCodingError::InvalidFeature { field: "hi", .. })), "{e}");
        let e = bad(&good.replace("\"tilings\":1", "\"tilings\":3"));
        assert!(matches!(e, LinearSarsaError::TileCoding(TileCodingError::InvalidTilings(3))), "{e}");
        let e = bad(&good.replace("4.0", "null"));
        assert!(matches!(e, LinearSarsaError::NonFiniteWeight { index: 1, action: 1, value } if value.is_nan()), "{e}");
        let e = bad(&good.replace("4.0", "1e999"));
        assert!(matches!(e, LinearSarsaError::Sarsa(SarsaError::Json(ref j)) if j.is_syntax()), "{e}");
        let e = bad(&good.replace("\"n_actions\"", "\"extra\":1,\"n_actions\""));
        assert!(matches!(e, LinearSarsaError::Sarsa(SarsaError::Json(ref j)) if j.is_data()), "{e}");
        let e = bad(&good[..good.len() - 1]);
        assert!(matches!(e, LinearSarsaError::Sarsa(SarsaError::Json(ref j)) if j.is_eof()), "{e}");
        assert!(matches!(bad("garbage"), LinearSarsaError::Sarsa(SarsaError::Json(_))));
        assert!(matches!(bad("[1,2]"), LinearSarsaError::Sarsa(SarsaError::Json(_))));

        let mut w = LinearWeights::from_json(good).unwrap();
        w.values[2] = f64::INFINITY;
        assert!(matches!(w.to_json(), Err(LinearSarsaError::NonFiniteWeight { index: 1, action: 0, .. })));
        let c = || coder(&[(0.0, 1.0, 2)], 1, None);
        assert!(LinearWeights::from_values(c(), 2, vec![0.0; 3]).is_err());
        assert!(LinearWeights::from_values(c(), 2, vec![0.0, 0.0, f64::NAN, 0.0]).is_err());
        assert!(LinearWeights::new(c(), MAX_ACTIONS + 1).is_err());
    }

    #[test]
    fn agent_snapshot_mid_episode_continues_bit_for_bit() {
        let (mut agent, mut env, mut states) = trained_agent();
        assert!(agent.pending().is_some(), "snapshot is mid-episode");
        assert!(agent.traces().iter().any(|&e| e > 0.0 && e < 1.0));
        let text = agent.to_json().unwrap();
        assert!(text.starts_with(r#"{"format":"biped-rl/linear-sarsa-agent","version":1,"params":{"#));
        let mut restored = LinearSarsaAgent::from_json(&text).unwrap();
        assert_eq!(restored, agent);
        assert_eq!(restored.to_json().unwrap(), text);
        let via_value: LinearSarsaAgent = serde_json::from_value(serde_json::to_value(&agent).unwrap()).unwrap();
        assert_eq!(via_value, agent);

        let (mut env_copy, mut states_copy) = (env.clone(), states.clone());
        let a = drive(&mut agent, &mut env, 2_000, 1, |_| random_state(&mut states, 2));
        let b = drive(&mut restored, &mut env_copy, 2_000, 1, |_| random_state(&mut states_copy, 2));
        assert_eq!(a, b);
        assert!(same_bits(agent.weights().values(), restored.weights().values()));
        assert_eq!(agent, restored);
    }

    #[test]
    fn agent_snapshot_rejects_inconsistent_files() {
        let mut agent = LinearSarsaAgent::new(coder(&[(0.0, 1.0, 2)], 2, None), 2, SarsaParams::default(), 1).unwrap();
        agent.begin_episode();
        agent.start(&[0.1]).unwrap();
        agent.step(1.0, &[0.9]).unwrap();
        let text = agent.to_json().unwrap();
        let traces_at = text.find("\"traces\":[[").unwrap() + "\"traces\":[[".len();
        let first_index: String = text[traces_at..].chars().take_while(char::is_ascii_digit).collect();
        let bad = |t: String| LinearSarsaError::from_json_text(&t);

        let e = bad(text.replace("\"version\":1,\"params\"", "\"version\":9,\"params\""));
        assert!(
            matches!(e, LinearSarsaError::Sarsa(SarsaError::Envelope(EnvelopeError::UnsupportedVersion { .. }))),
            "{e}"
        );
        let e = bad(text.replace("linear-sarsa-agent", "sarsa-agent"));
        assert!(matches!(e, LinearSarsaError::Sarsa(SarsaError::Envelope(EnvelopeError::WrongFormat { .. }))), "{e}");
        let e = bad(text.replace("\"alpha\":0.5", "\"alpha\":2.0"));
        assert_eq!(e.field(), Some("alpha"), "{e}");
        let e = bad(text.replacen(&format!("\"traces\":[[{first_index},"), "\"traces\":[[99,", 1));
        assert!(
            matches!(e, LinearSarsaError::Sarsa(SarsaError::InvalidSnapshot(ref m)) if m.contains("out of range")),
            "{e}"
        );
        let e = bad(text.replacen(&format!("\"traces\":[[{first_index},"), "\"traces\":[[0,-1.0],[0,", 1));
        assert!(matches!(e, LinearSarsaError::Sarsa(SarsaError::InvalidSnapshot(_))), "{e}");
        let e = bad(text.replacen(
            &format!("\"traces\":[[{first_index},"),
            &format!("\"traces\":[[{first_index},1.0],[{first_index},"),
            1,
        ));
        assert!(matches!(e, LinearSarsaError::Sarsa(SarsaError::InvalidSnapshot(ref m)) if m.contains("twice")), "{e}");
        let pending_at = text.find("\"pending\":").unwrap();
        let with_pending = |p: &str| format!("{}\"pending\":{p}}}", &text[..pending_at]);
        assert!(LinearSarsaAgent::from_json(&with_pending(
            &serde_json::to_string(
                &serde_json::json!({"tiles": agent.pending().unwrap().0, "action": agent.pending().unwrap().1})
            )
            .unwrap()
        ))
        .is_ok());
        let e = bad(with_pending(r#"{"tiles":[0],"action":0}"#));
        assert!(
            matches!(e, LinearSarsaError::Sarsa(SarsaError::InvalidSnapshot(ref m)) if m.contains("pending tiles")),
            "{e}"
        );
        let e = bad(with_pending(r#"{"tiles":[0,6],"action":0}"#));
        assert!(
            matches!(e, LinearSarsaError::Sarsa(SarsaError::InvalidSnapshot(ref m)) if m.contains("pending tile 6")),
            "{e}"
        );
        let e = bad(with_pending(r#"{"tiles":[0,3],"action":2}"#));
        assert!(matches!(e, LinearSarsaError::Sarsa(SarsaError::ActionOutOfRange { action: 2, n_actions: 2 })), "{e}");
        let rng_start = text.find("\"rng\":").unwrap();
        let rng_end = rng_start + text[rng_start..].find('}').unwrap() + 1;
        let e = bad(format!("{}\"rng\":{{\"s\":[0,0,0,0]}}{}", &text[..rng_start], &text[rng_end..]));
        assert!(matches!(e, LinearSarsaError::Sarsa(SarsaError::InvalidSnapshot(ref m)) if m.contains("RNG")), "{e}");
        assert!(serde_json::from_str::<LinearSarsaAgent>(&text.replace("\"alpha\":0.5", "\"alpha\":2.0")).is_err());
    }

    impl LinearSarsaError {
        fn from_json_text(text: &str) -> Self {
            LinearSarsaAgent::from_json(text).unwrap_err()
        }
    }

    #[test]
    fn episode_api_misuse_is_an_error_and_changes_nothing() {
        let mut agent =
            LinearSarsaAgent::new(coder(&[(0.0, 1.0, 4), (0.0, 1.0, 4)], 2, None), 3, SarsaParams::default(), 4)
                .unwrap();
        assert!(matches!(agent.step(1.0, &[0.0, 0.0]), Err(LinearSarsaError::Sarsa(SarsaError::NoPendingPair))));
        assert!(matches!(agent.end_episode(1.0), Err(LinearSarsaError::Sarsa(SarsaError::NoPendingPair))));
        assert!(matches!(agent.start(&[0.5]), Err(LinearSarsaError::TileCoding(TileCodingError::StateLength { .. }))));
        agent.begin_episode();
        agent.start(&[0.2, 0.7]).unwrap();
        agent.step(1.0, &[0.3, 0.1]).unwrap();
        let snapshot = agent.clone();
        assert!(matches!(agent.step(1.0, &[0.3, f64::NAN]), Err(LinearSarsaError::TileCoding(_))));
        assert!(matches!(
            agent.step(f64::NAN, &[0.3, 0.2]),
            Err(LinearSarsaError::Sarsa(SarsaError::NonFiniteReward(_)))
        ));
        assert_eq!(agent.step_discounted(0.0, 1.5, &[0.3, 0.2]).unwrap_err().field(), Some("discount"));
        assert_eq!(agent.close_with(0.0, 0.0, f64::NAN).unwrap_err().field(), Some("discount"));
        assert!(matches!(
            agent.close_with(0.0, f64::INFINITY, 0.9),
            Err(LinearSarsaError::Sarsa(SarsaError::NonFiniteReward(_)))
        ));
        assert!(agent.select(&[f64::INFINITY, 0.0]).is_err());
        assert!(agent.greedy_action(&[]).is_err());
        assert!(agent.state_value(&[0.0, 0.0, 0.0]).is_err());
        let mut row = [0.0; 3];
        agent.weights().action_values_of(&[0.3, 0.2], &mut row).unwrap();
        assert_eq!(agent.state_value(&[0.3, 0.2]).unwrap(), row.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        assert!(matches!(
            agent.weights().action_values_of(&[0.3, 0.2], &mut [0.0; 2]),
            Err(LinearSarsaError::InvalidShape { .. })
        ));
        assert_eq!(agent, snapshot, "failed calls leave the agent unchanged");
        let mut huge = agent.clone();
        huge.weights.values.fill(f64::MAX);
        let before = huge.clone();
        assert!(matches!(
            huge.step(-f64::MAX, &[0.3, 0.2]),
            Err(LinearSarsaError::Sarsa(SarsaError::NonFiniteTdError(_)))
        ));
        assert_eq!(huge, before, "failed step leaves the agent unchanged");
        assert_eq!(agent.set_epsilon(1.5).unwrap_err().field(), Some("epsilon"));
        assert_eq!(agent.params().epsilon, 0.3, "rejected ε not applied");
        let bad = SarsaParams { alpha: 0.0, ..SarsaParams::default() };
        assert_eq!(
            LinearSarsaAgent::new(coder(&[(0.0, 1.0, 2)], 1, None), 2, bad, 0).unwrap_err().field(),
            Some("alpha")
        );
    }

    /// Agent time per heel strike (one `step`) for a two-input coder of 8 tilings and the
    /// paper's 21 actions, beside the recommended table (16 bins); states spread over the whole
    /// range or kept near a gait cycle. A timing print, not an assertion:
    /// `cargo test --release -p biped-core --lib step_timing -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn step_timing() {
        let (episodes, steps) = (2_000usize, 100usize);
        for (label, width) in [("spread", 1.0), ("near a cycle", 0.15)] {
            let mut states = Xoshiro256PlusPlus::seed_from_u64(2);
            let inputs: Vec<[f64; 2]> = (0..4096)
                .map(|_| {
                    [
                        1.3 + (uniform01(&mut states) - 0.5) * 4.8 * width,
                        0.5 + (uniform01(&mut states) - 0.5) * 0.8 * width,
                    ]
                })
                .collect();
            let state_at = |k: usize, j: usize| inputs[(k * 7 + j * 13) % 4096];
            let c = coder(&[(-0.5, 4.3, 8), (0.1, 0.9, 4)], 8, None);
            let mut agent = LinearSarsaAgent::new(c, 21, SarsaParams::default(), 1).unwrap();
            let (mut checksum, mut listed) = (0u64, 0usize);
            let start = std::time::Instant::now();
            for k in 0..episodes {
                agent.begin_episode();
                checksum += u64::from(agent.start(&state_at(k, 0)).unwrap());
                for j in 1..=steps {
                    checksum += u64::from(agent.step(0.1, &state_at(k, j)).unwrap());
                    listed += agent.active.len();
                }
                agent.end_episode(-1.0).unwrap();
            }
            let linear = start.elapsed().as_secs_f64() / (episodes * (steps + 2)) as f64;
            let bin = |x: f64| ((x + 1.0) / 0.25).clamp(0.0, 15.0) as u32;
            let mut table = SarsaAgent::new(16, 21, SarsaParams::default(), 1).unwrap();
            let start = std::time::Instant::now();
            for k in 0..episodes {
                table.begin_episode();
                checksum += u64::from(table.start(bin(state_at(k, 0)[0])).unwrap());
                for j in 1..=steps {
                    checksum += u64::from(table.step(0.1, bin(state_at(k, j)[0])).unwrap());
                }
                table.end_episode(-1.0).unwrap();
            }
            let tabular = start.elapsed().as_secs_f64() / (episodes * (steps + 2)) as f64;
            println!(
                "{label}: linear {:.3} µs per step ({} weights, {:.0} traces listed on average), table {:.3} µs (checksum {checksum})",
                linear * 1e6,
                agent.weights().values().len(),
                listed as f64 / (episodes * steps) as f64,
                tabular * 1e6
            );
        }
    }
}
