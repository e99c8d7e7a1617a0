//! Generic tabular Sarsa(λ) with Max-Boltzmann exploration, replacing or accumulating
//! eligibility traces, and exact, versioned JSON snapshots. Knows nothing of the walker: states
//! and actions are plain indices `0..n_states` and `0..n_actions`.
//!
//! # Algorithm (one episode)
//!
//! | call | effect |
//! | --- | --- |
//! | [`SarsaAgent::begin_episode`] | `e(s,a) ← 0` for all pairs; no pending pair |
//! | [`SarsaAgent::start`]`(s)` | choose `a` in `s` (Max-Boltzmann); `(s,a)` becomes pending |
//! | [`SarsaAgent::step`]`(r, s')` | choose `a'` in `s'`; `δ ← r + γ Q(s',a') − Q(s,a)`; `e ← γλ e`; `e(s,a) ← 1` (replacing) or `e(s,a) ← e(s,a) + 1` (accumulating); `Q ← Q + α δ e`; `(s',a')` becomes pending |
//! | [`SarsaAgent::end_episode`]`(r)` | terminal transition: `δ ← r − Q(s,a)`; same trace and Q update; no pending pair |
//!
//! The trace of the current pair is set *before* the Q update, so the current pair receives the
//! full `α δ`. The per-entry update is computed as `q += (α·δ)·e` in row-major order.
//!
//! # Random draws (reproducibility)
//!
//! Only the agent's own [`Xoshiro256PlusPlus`] is used. A uniform number in `[0, 1)` is
//! `(next_u64() >> 11) · 2⁻⁵³`, and a uniform index in `0..k` is `(next_u64() · k) >> 64`
//! (128-bit product); both are exact integer/IEEE operations, and `exp` is [`libm::exp`], so a
//! run is bit-identical on every target (x86_64, wasm32, ...). One action selection
//! ([`SarsaAgent::select`]) draws, in this order:
//!
//! 1. always one uniform `u`; the agent explores iff `u < ε`;
//! 2. exploring: one uniform `v`; the action is the first `a` with `v · W < Σ_{b≤a} w_b`, where
//!    `w_b = exp((Q(s,b) − max_c Q(s,c)) / T)` and `W = Σ w_b`;
//! 3. not exploring: the greedy action; only if several actions share the maximum (exact `==`)
//!    and the tie rule is [`TieBreak::Random`], one uniform index into the tied actions (in
//!    ascending action order). No draw otherwise.
//!
//! [`SarsaAgent::greedy_action`] skips step 1 and step 2.
//!
//! # JSON formats
//!
//! Q-table (format tag [`Q_TABLE_FORMAT`], version [`Q_TABLE_VERSION`]):
//!
//! ```json
//! {"format":"biped-rl/q-table","version":1,"n_states":2,"n_actions":3,
//!  "values":[[0.0,1.5,-2.0],[0.25,0.0,1e-3]]}
//! ```
//!
//! `values` has `n_states` rows of `n_actions` finite numbers each (`values[s][a] = Q(s,a)`);
//! unknown fields are rejected.
//!
//! Agent snapshot (format tag [`AGENT_FORMAT`], version [`AGENT_VERSION`]): an object with
//! `format`, `version`, `params` (the fields of [`SarsaParams`]), `q` (a Q-table object as
//! above), `traces` (row-major array of `n_states·n_actions` numbers), `rng` (the serde form of
//! [`Xoshiro256PlusPlus`], `{"s":[u64,u64,u64,u64]}`) and `pending` (`[state, action]` or
//! `null`).
//!
//! Numbers are written in shortest round-trip form and read back with serde_json, whose
//! `float_roundtrip` feature (enabled by the workspace) makes its float parsing correctly
//! rounded, so `from_json(to_json(x))` is bit-exact. (Without that feature some 17-digit
//! numbers come back one ulp off.) [`QTable::from_json`] and [`SarsaAgent::from_json`] check the
//! `format` tag and `version` first, so a file of another format or version is reported as such
//! ([`SarsaError::Envelope`], see [`crate::util::envelope`]) rather than as a structure
//! error; malformed JSON, duplicate or unknown fields and wrong types are [`SarsaError::Json`].

use crate::util::draw::{uniform01, uniform_index};
use crate::util::envelope::EnvelopeError;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::de::DeserializeOwned;
use serde::ser::SerializeStruct;
use serde::{de, ser, Deserialize, Deserializer, Serialize, Serializer};
use std::borrow::Cow;
use thiserror::Error;

/// Format tag of the Q-table JSON file.
pub const Q_TABLE_FORMAT: &str = "biped-rl/q-table";
/// Version of the Q-table JSON format written and read by this module.
pub const Q_TABLE_VERSION: u32 = 1;
/// Format tag of the agent snapshot JSON.
pub const AGENT_FORMAT: &str = "biped-rl/sarsa-agent";
/// Version of the agent snapshot JSON format written and read by this module.
pub const AGENT_VERSION: u32 = 1;
/// Largest accepted table size, `n_states · n_actions` entries (2²⁶, i.e. 512 MiB of `f64`).
pub const MAX_TABLE_ENTRIES: u64 = 1 << 26;

/// Errors of the Sarsa agent, its Q-table and their JSON formats.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SarsaError {
    /// A parameter of [`SarsaParams`] is NaN, infinite or out of range.
    #[error("invalid Sarsa parameter `{field}` = {value}: must be {rule}")]
    InvalidParam {
        /// Name of the field of [`SarsaParams`].
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The range the value must lie in.
        rule: Cow<'static, str>,
    },
    /// The table dimensions are zero or too large, or the data does not match them.
    #[error("invalid table shape ({n_states} states x {n_actions} actions): {reason}")]
    InvalidShape {
        /// Number of states declared.
        n_states: u32,
        /// Number of actions declared.
        n_actions: u32,
        /// What is wrong.
        reason: String,
    },
    /// A state index is not below `n_states`.
    #[error("state {state} out of range (n_states = {n_states})")]
    StateOutOfRange {
        /// The rejected state.
        state: u32,
        /// Number of states of the table.
        n_states: u32,
    },
    /// An action index is not below `n_actions`.
    #[error("action {action} out of range (n_actions = {n_actions})")]
    ActionOutOfRange {
        /// The rejected action.
        action: u32,
        /// Number of actions of the table.
        n_actions: u32,
    },
    /// A Q value is NaN or infinite (JSON `null` reads as NaN).
    #[error("non-finite Q value {value} at state {state}, action {action}")]
    NonFiniteValue {
        /// State of the entry.
        state: u32,
        /// Action of the entry.
        action: u32,
        /// The rejected value.
        value: f64,
    },
    /// A reward passed to `step` or `end_episode` is NaN or infinite.
    #[error("non-finite reward {0}")]
    NonFiniteReward(f64),
    /// The TD error overflowed; the agent was left unchanged.
    #[error("non-finite TD error {0} (Q values diverged)")]
    NonFiniteTdError(f64),
    /// `step` or `end_episode` was called without a pending pair (call `start` first).
    #[error("no pending state-action pair: call start() before step() or end_episode()")]
    NoPendingPair,
    /// The JSON `format` tag or `version` is missing or not this reader's
    /// ([`EnvelopeError::WrongFormat`], [`EnvelopeError::UnsupportedVersion`]).
    #[error(transparent)]
    Envelope(EnvelopeError),
    /// An agent snapshot is internally inconsistent.
    #[error("invalid agent snapshot: {0}")]
    InvalidSnapshot(String),
    /// The text is not valid JSON (syntax error, truncated input, number out of range), or it
    /// does not have the expected fields or types; [`serde_json::Error::classify`] tells which.
    #[error("JSON error: {0}")]
    Json(#[from] serde_json::Error),
}

impl SarsaError {
    /// The offending [`SarsaParams`] field, if this is an [`SarsaError::InvalidParam`].
    pub fn field(&self) -> Option<&'static str> {
        match self {
            SarsaError::InvalidParam { field, .. } => Some(field),
            _ => None,
        }
    }
}

crate::coded_enum! {
    /// How the eligibility trace of the visited pair is updated.
    #[derive(Default)]
    pub enum TraceKind {
        /// `e(s,a) ← 1` after decay (replacing traces; suited to binary features).
        #[default]
        Replacing = 0 => "replacing": "replacing traces: the visited pair's trace is set to 1",
        /// `e(s,a) ← e(s,a) + 1` after decay (accumulating traces).
        Accumulating = 1 => "accumulating": "accumulating traces: the visited pair's trace grows by 1",
    }
}

crate::coded_enum! {
    /// How ties between greedy actions are broken.
    #[derive(Default)]
    pub enum TieBreak {
        /// Uniformly among the tied actions, with one draw from the agent's RNG.
        #[default]
        Random = 0 => "random": "a random tied action (the paper's reading)",
        /// The lowest tied action index; no draw.
        LowestIndex = 1 => "lowest_index": "the lowest tied action",
        /// A row never updated (all zero) gives action 0 (for the walker: no pulse, PD alone);
        /// other ties are broken uniformly as `Random`.
        UnvisitedZero = 2 => "unvisited_zero": "a row never updated gives action 0 (PD alone), other ties random",
    }
}

/// Learning and exploration parameters of Sarsa(λ) (all dimensionless except `temperature`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SarsaParams {
    /// Learning rate α, in (0, 1] (default 0.5).
    pub alpha: f64,
    /// Discount factor γ per step, in [0, 1] (default 0.9).
    pub gamma: f64,
    /// Trace decay λ, in [0, 1] (default 0.5).
    pub lambda: f64,
    /// Probability ε of a Boltzmann (exploratory) draw instead of the greedy action, in [0, 1]
    /// (default 0.3).
    pub epsilon: f64,
    /// Boltzmann temperature T > 0, in units of Q (reward) (default 10).
    pub temperature: f64,
    /// Eligibility trace kind (default replacing).
    pub traces: TraceKind,
    /// Greedy tie rule (default random).
    pub tie_break: TieBreak,
}

impl Default for SarsaParams {
    fn default() -> Self {
        Self {
            alpha: 0.5,
            gamma: 0.9,
            lambda: 0.5,
            epsilon: 0.3,
            temperature: 10.0,
            traces: TraceKind::Replacing,
            tie_break: TieBreak::Random,
        }
    }
}

fn check_param(field: &'static str, value: f64, ok: bool, rule: Cow<'static, str>) -> Result<(), SarsaError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SarsaError::InvalidParam { field, value, rule })
    }
}

impl SarsaParams {
    /// Checks every field; the error names the first bad one (in declaration order).
    pub fn validate(&self) -> Result<(), SarsaError> {
        use crate::util::spec::{ALPHA, EPSILON, GAMMA, LAMBDA, TEMPERATURE};
        for (spec, value) in [
            (ALPHA, self.alpha),
            (GAMMA, self.gamma),
            (LAMBDA, self.lambda),
            (EPSILON, self.epsilon),
            (TEMPERATURE, self.temperature),
        ] {
            check_param(spec.name, value, spec.admits(value), spec.rule().into())?;
        }
        Ok(())
    }
}

/// Tabular action values `Q(s,a)`, stored row-major (`values[s·n_actions + a]`); always finite.
#[derive(Debug, Clone, PartialEq)]
pub struct QTable {
    n_states: u32,
    n_actions: u32,
    values: Vec<f64>,
}

/// Number of entries of an `n_states × n_actions` table, if the shape is acceptable.
fn table_len(n_states: u32, n_actions: u32) -> Result<usize, SarsaError> {
    let shape_err = |reason: String| SarsaError::InvalidShape { n_states, n_actions, reason };
    if n_states == 0 || n_actions == 0 {
        return Err(shape_err("need at least one state and one action".into()));
    }
    let len = u64::from(n_states) * u64::from(n_actions);
    if len > MAX_TABLE_ENTRIES {
        return Err(shape_err(format!("{len} entries exceed the limit of {MAX_TABLE_ENTRIES}")));
    }
    usize::try_from(len).map_err(|_| shape_err("too large for this platform".into()))
}

impl QTable {
    /// No table (0 × 0): what a linear agent shows where a Q-table is asked for.
    pub(crate) const EMPTY: QTable = QTable { n_states: 0, n_actions: 0, values: Vec::new() };

    /// A table of `n_states × n_actions` zeros.
    pub fn new(n_states: u32, n_actions: u32) -> Result<Self, SarsaError> {
        let len = table_len(n_states, n_actions)?;
        Ok(Self { n_states, n_actions, values: vec![0.0; len] })
    }

    /// A table from row-major values (`values[s·n_actions + a] = Q(s,a)`), all finite.
    pub fn from_values(n_states: u32, n_actions: u32, values: Vec<f64>) -> Result<Self, SarsaError> {
        check_values::<Self>(n_states, n_actions, table_len(n_states, n_actions)?, &values)?;
        Ok(Self { n_states, n_actions, values })
    }

    /// Number of states.
    pub fn n_states(&self) -> u32 {
        self.n_states
    }

    /// Number of actions per state.
    pub fn n_actions(&self) -> u32 {
        self.n_actions
    }

    /// All values, row-major (`[s·n_actions + a]`).
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The values `Q(state, ·)` of one state.
    pub fn row(&self, state: u32) -> Result<&[f64], SarsaError> {
        self.check_state(state)?;
        let n = self.n_actions as usize;
        let start = state as usize * n;
        Ok(&self.values[start..start + n])
    }

    /// `Q(state, action)`.
    pub fn get(&self, state: u32, action: u32) -> Result<f64, SarsaError> {
        let i = self.index(state, action)?;
        Ok(self.values[i])
    }

    /// Sets `Q(state, action) = value`; the value must be finite.
    pub fn set(&mut self, state: u32, action: u32, value: f64) -> Result<(), SarsaError> {
        let i = self.index(state, action)?;
        if !value.is_finite() {
            return Err(SarsaError::NonFiniteValue { state, action, value });
        }
        self.values[i] = value;
        Ok(())
    }

    /// All actions of `state` whose value equals the row maximum (exact `==`), ascending.
    pub fn greedy(&self, state: u32) -> Result<Vec<u32>, SarsaError> {
        let row = self.row(state)?;
        let max = row_max(row);
        Ok(row.iter().enumerate().filter(|&(_, &q)| q == max).map(|(a, _)| a as u32).collect())
    }

    /// The table as versioned JSON (see the module docs); fails if a value is non-finite.
    pub fn to_json(&self) -> Result<String, SarsaError> {
        write_rows_json(self)
    }

    /// Reads a table written by [`QTable::to_json`], exactly; rejects a wrong format tag or
    /// version, a shape mismatch and non-finite (`null`) values.
    pub fn from_json(text: &str) -> Result<Self, SarsaError> {
        read_json(text)
    }

    fn check_state(&self, state: u32) -> Result<(), SarsaError> {
        if state < self.n_states {
            Ok(())
        } else {
            Err(SarsaError::StateOutOfRange { state, n_states: self.n_states })
        }
    }

    fn index(&self, state: u32, action: u32) -> Result<usize, SarsaError> {
        self.check_state(state)?;
        if action >= self.n_actions {
            return Err(SarsaError::ActionOutOfRange { action, n_actions: self.n_actions });
        }
        Ok(state as usize * self.n_actions as usize + action as usize)
    }
}

/// A value written as a versioned JSON file (the Q-table, the linear weights, the two agents):
/// its envelope tags, its read form, and how a read form becomes the value. [`read_json`]
/// checks the envelope of the text first (so a foreign file is named as such), serde goes
/// through [`deserialize_file`]; both check the tags of the read form.
pub(crate) trait VersionedFile: Sized {
    /// The `format` tag.
    const FORMAT: &'static str;
    /// The `version` written and read.
    const VERSION: u32;
    /// The read form: derived serde, unknown fields rejected.
    type File: DeserializeOwned;
    /// Why a read form is no value.
    type Error: From<SarsaError> + From<serde_json::Error> + std::fmt::Display;
    /// The `format` and `version` of a read form.
    fn tags(file: &Self::File) -> (&str, u32);
    /// The value of a read form whose tags are this type's.
    fn from_file(file: Self::File) -> Result<Self, Self::Error>;
}

/// The value of a read form, its tags checked first.
fn from_tagged_file<T: VersionedFile>(file: T::File) -> Result<T, T::Error> {
    let (format, version) = T::tags(&file);
    crate::util::envelope::check_tags(format, version, T::FORMAT, T::VERSION).map_err(SarsaError::Envelope)?;
    T::from_file(file)
}

/// Reads `T` from JSON text: the envelope, then the read form, then the value.
pub(crate) fn read_json<T: VersionedFile>(text: &str) -> Result<T, T::Error> {
    check_header(text, T::FORMAT, T::VERSION)?;
    let file: T::File = serde_json::from_str(text)?;
    from_tagged_file(file)
}

/// `T`'s serde deserialization: the read form, then the value (its error as a serde error).
pub(crate) fn deserialize_file<'de, T: VersionedFile, D: Deserializer<'de>>(deserializer: D) -> Result<T, D::Error> {
    from_tagged_file(T::File::deserialize(deserializer)?).map_err(de::Error::custom)
}

/// Declares the read form of `$ty`'s versioned JSON file, named `$file`: the envelope
/// (`format`, `version`), then the fields given, unknown fields rejected; and implements
/// [`VersionedFile`] for `$ty` (the tags `$format` and `$version`, reading through the
/// inherent `$ty::from_read_form`, errors `$error`) and serde's `Deserialize` through it.
macro_rules! versioned_file {
    (
        $(#[$doc:meta])*
        $ty:ty => $file:ident($format:expr, $version:expr) -> $error:ty {
            $($field:ident: $field_ty:ty),* $(,)?
        }
    ) => {
        $(#[$doc])*
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        pub(crate) struct $file {
            format: String,
            version: u32,
            $($field: $field_ty),*
        }

        impl $crate::control::sarsa::VersionedFile for $ty {
            const FORMAT: &'static str = $format;
            const VERSION: u32 = $version;
            type File = $file;
            type Error = $error;

            fn tags(file: &$file) -> (&str, u32) {
                (&file.format, file.version)
            }

            fn from_file(file: $file) -> Result<Self, $error> {
                Self::from_read_form(file)
            }
        }

        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                $crate::control::sarsa::deserialize_file(deserializer)
            }
        }
    };
}
pub(crate) use versioned_file;

/// A matrix of finite numbers in rows of `n_actions` (the Q-table, the linear weights), whose
/// file is `format`, `version`, the field that sets the number of rows ([`Rows::HEAD`]),
/// `n_actions` and `values` (the rows), in this order.
pub(crate) trait Rows: VersionedFile {
    /// The key of the field that sets the number of rows (`n_states`, `coder`).
    const HEAD: &'static str;
    /// That field's type.
    type Head: Serialize + ?Sized;
    /// That field, the row length (number of actions) and the entries, row-major.
    fn parts(&self) -> (&Self::Head, u32, &[f64]);
    /// The error of a shape that does not fit.
    fn shape_error(n_rows: u32, n_cols: u32, reason: String) -> Self::Error;
    /// The error of a NaN or infinite entry at `(row, col)`.
    fn non_finite(row: u32, col: u32, value: f64) -> Self::Error;

    /// Fails at the first NaN or infinite entry.
    fn check_finite(&self) -> Result<(), Self::Error> {
        let (_, n_cols, entries) = self.parts();
        all_finite::<Self>(entries, n_cols)
    }
}

/// Fails at the first NaN or infinite entry of row-major `values` of `n_cols` columns.
fn all_finite<M: Rows>(values: &[f64], n_cols: u32) -> Result<(), M::Error> {
    let n = n_cols as usize;
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(M::non_finite((i / n) as u32, (i % n) as u32, values[i])),
    }
}

/// Checks `len` row-major `values` of `n_rows × n_cols`: their number, then that all are finite.
pub(crate) fn check_values<M: Rows>(n_rows: u32, n_cols: u32, len: usize, values: &[f64]) -> Result<(), M::Error> {
    if values.len() != len {
        return Err(M::shape_error(n_rows, n_cols, format!("{} values given, expected {len}", values.len())));
    }
    all_finite::<M>(values, n_cols)
}

/// The written form of a [`Rows`] matrix (the JSON of the module docs; the same fields, in the
/// same order, for a binary encoding); fails if an entry is non-finite.
pub(crate) fn serialize_rows<M: Rows, S: Serializer>(matrix: &M, serializer: S) -> Result<S::Ok, S::Error> {
    matrix.check_finite().map_err(ser::Error::custom)?;
    let (head, n_cols, entries) = matrix.parts();
    let mut file = serializer.serialize_struct("RowsFile", 5)?;
    file.serialize_field("format", M::FORMAT)?;
    file.serialize_field("version", &M::VERSION)?;
    file.serialize_field(M::HEAD, head)?;
    file.serialize_field("n_actions", &n_cols)?;
    file.serialize_field("values", &to_rows(entries, n_cols))?;
    file.end()
}

/// A [`Rows`] matrix as JSON text; a non-finite entry is that error (not a serde error).
pub(crate) fn write_rows_json<M: Rows + Serialize>(matrix: &M) -> Result<String, M::Error> {
    matrix.check_finite()?;
    Ok(serde_json::to_string(matrix)?)
}

/// Row-major `values` as the rows of `n_cols` numbers that the JSON formats write.
fn to_rows(values: &[f64], n_cols: u32) -> Vec<Vec<Option<f64>>> {
    values.chunks(n_cols as usize).map(|row| row.iter().copied().map(Some).collect()).collect()
}

/// The row-major values of the JSON rows of an `M`, checked to be `n_rows × n_cols` finite
/// numbers (`null` reads as NaN).
pub(crate) fn read_rows<M: Rows>(rows: Vec<Vec<Option<f64>>>, n_rows: u32, n_cols: u32) -> Result<Vec<f64>, M::Error> {
    let shape_err = |reason: String| M::shape_error(n_rows, n_cols, reason);
    if rows.len() != n_rows as usize {
        return Err(shape_err(format!("values has {} rows, expected {n_rows}", rows.len())));
    }
    let mut values = Vec::with_capacity(rows.len() * n_cols as usize);
    for (r, row) in rows.into_iter().enumerate() {
        if row.len() != n_cols as usize {
            return Err(shape_err(format!("row {r} has {} entries, expected {n_cols}", row.len())));
        }
        for (c, v) in row.into_iter().enumerate() {
            let v = v.unwrap_or(f64::NAN);
            if !v.is_finite() {
                return Err(M::non_finite(r as u32, c as u32, v));
            }
            values.push(v);
        }
    }
    Ok(values)
}

versioned_file! {
    /// Serialized form of [`QTable`] as read (`null` entries are reported as non-finite); it is
    /// written by [`serialize_rows`].
    QTable => QTableFile(Q_TABLE_FORMAT, Q_TABLE_VERSION) -> SarsaError {
        n_states: u32,
        n_actions: u32,
        values: Vec<Vec<Option<f64>>>,
    }
}

impl QTable {
    /// The table of a read file whose tags are checked.
    fn from_read_form(file: QTableFile) -> Result<Self, SarsaError> {
        let (n_states, n_actions) = (file.n_states, file.n_actions);
        table_len(n_states, n_actions)?;
        let values = read_rows::<Self>(file.values, n_states, n_actions)?;
        Ok(Self { n_states, n_actions, values })
    }
}

impl Rows for QTable {
    const HEAD: &'static str = "n_states";
    type Head = u32;

    fn parts(&self) -> (&u32, u32, &[f64]) {
        (&self.n_states, self.n_actions, &self.values)
    }

    fn shape_error(n_states: u32, n_actions: u32, reason: String) -> SarsaError {
        SarsaError::InvalidShape { n_states, n_actions, reason }
    }

    fn non_finite(state: u32, action: u32, value: f64) -> SarsaError {
        SarsaError::NonFiniteValue { state, action, value }
    }
}

impl Serialize for QTable {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serialize_rows(self, serializer)
    }
}

/// Checks a transition's inputs: `reward` and `tail` finite, `discount` = γⁿ in [0, 1].
pub(crate) fn check_transition(reward: f64, tail: f64, discount: f64) -> Result<(), SarsaError> {
    if !(reward.is_finite() && tail.is_finite()) {
        return Err(SarsaError::NonFiniteReward(reward + tail));
    }
    if !(discount.is_finite() && (0.0..=1.0).contains(&discount)) {
        return Err(SarsaError::InvalidParam { field: "discount", value: discount, rule: "in [0, 1]".into() });
    }
    Ok(())
}

/// Rejects the all-zero generator state of a snapshot (it would draw only zeros).
pub(crate) fn check_rng(rng: &Xoshiro256PlusPlus) -> Result<(), SarsaError> {
    let mut probe = rng.clone();
    if (0..4).all(|_| probe.next_u64() == 0) {
        return Err(SarsaError::InvalidSnapshot("all-zero RNG state".into()));
    }
    Ok(())
}

/// Checks the versioned envelope of `text` (see [`crate::util::envelope`]).
pub(crate) fn check_header(text: &str, format: &'static str, version: u32) -> Result<(), SarsaError> {
    crate::util::envelope::check(text, format, version).map_err(|e| match e {
        EnvelopeError::Json(e) => SarsaError::Json(e),
        e => SarsaError::Envelope(e),
    })
}

/// Largest value of a non-empty row of finite numbers.
fn row_max(row: &[f64]) -> f64 {
    row.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Greedy action of a row; ties per `tie_break` (one index draw only for a random tie).
fn greedy_in_row(row: &[f64], tie_break: TieBreak, rng: &mut Xoshiro256PlusPlus) -> u32 {
    let max = row_max(row);
    let mut ties = row.iter().enumerate().filter(|&(_, &q)| q == max);
    let first = ties.next().map_or(0, |(a, _)| a);
    let n_ties = 1 + ties.count();
    if n_ties == 1 || tie_break == TieBreak::LowestIndex {
        return first as u32;
    }
    if tie_break == TieBreak::UnvisitedZero && n_ties == row.len() && max == 0.0 {
        return 0;
    }
    let pick = uniform_index(rng, n_ties);
    row.iter().enumerate().filter(|&(_, &q)| q == max).nth(pick).map_or(first, |(a, _)| a) as u32
}

/// Boltzmann draw `p(a) ∝ exp(Q(s,a)/T)` over a row, with one uniform draw.
fn boltzmann_in_row(row: &[f64], temperature: f64, rng: &mut Xoshiro256PlusPlus) -> u32 {
    let max = row_max(row);
    let weight = |q: f64| libm::exp((q - max) / temperature);
    let total: f64 = row.iter().map(|&q| weight(q)).sum();
    let target = uniform01(rng) * total;
    let mut cumulative = 0.0;
    let mut last_positive = 0;
    for (a, &q) in row.iter().enumerate() {
        let w = weight(q);
        if w > 0.0 {
            last_positive = a;
        }
        cumulative += w;
        if target < cumulative {
            return a as u32;
        }
    }
    // Only reached if rounding put `target` at `total`.
    last_positive as u32
}

/// Max-Boltzmann selection over a row, with the draw order of the module docs.
fn select_in_row(row: &[f64], params: &SarsaParams, rng: &mut Xoshiro256PlusPlus) -> u32 {
    if uniform01(rng) < params.epsilon {
        boltzmann_in_row(row, params.temperature, rng)
    } else {
        greedy_in_row(row, params.tie_break, rng)
    }
}

/// What both Sarsa agents (the table and [`crate::control::linear_sarsa::LinearSarsaAgent`])
/// keep beside their action values: the parameters and the generator of the Max-Boltzmann
/// draws, which act on a row `Q(s, ·)` however the agent computes it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Explorer {
    /// The parameters in use (valid).
    pub(crate) params: SarsaParams,
    /// The agent's own generator.
    pub(crate) rng: Xoshiro256PlusPlus,
}

impl Explorer {
    /// Validated `params` and a generator seeded by `seed_from_u64(seed)`.
    pub(crate) fn new(params: SarsaParams, seed: u64) -> Result<Self, SarsaError> {
        params.validate()?;
        Ok(Self { params, rng: Xoshiro256PlusPlus::seed_from_u64(seed) })
    }

    /// Replaces all parameters (validated first; a rejected set changes nothing).
    pub(crate) fn set_params(&mut self, params: SarsaParams) -> Result<(), SarsaError> {
        params.validate()?;
        self.params = params;
        Ok(())
    }

    /// Sets the exploration probability ε ∈ [0, 1] alone.
    pub(crate) fn set_epsilon(&mut self, epsilon: f64) -> Result<(), SarsaError> {
        self.set_params(SarsaParams { epsilon, ..self.params })
    }

    /// Max-Boltzmann action over a row of action values (draw order in the module docs).
    pub(crate) fn select(&mut self, row: &[f64]) -> u32 {
        select_in_row(row, &self.params, &mut self.rng)
    }

    /// Greedy action over a row; draws only for a random tie.
    pub(crate) fn greedy(&mut self, row: &[f64]) -> u32 {
        greedy_in_row(row, self.params.tie_break, &mut self.rng)
    }

    /// The action [`Explorer::select`] would take and the generator after its draws, this one
    /// left as it is: a step commits the generator only once its update cannot fail.
    pub(crate) fn peek(&self, row: &[f64]) -> (u32, Xoshiro256PlusPlus) {
        let mut rng = self.rng.clone();
        (select_in_row(row, &self.params, &mut rng), rng)
    }
}

/// The TD error `δ = reward + bootstrap − q` of a transition (`bootstrap` = γⁿ·Q(s',a'), or the
/// tail of a close), if finite: a non-finite δ leaves the agent unchanged.
pub(crate) fn td_error(reward: f64, bootstrap: f64, q: f64) -> Result<f64, SarsaError> {
    let delta = reward + bootstrap - q;
    if delta.is_finite() {
        Ok(delta)
    } else {
        Err(SarsaError::NonFiniteTdError(delta))
    }
}

impl TraceKind {
    /// The visited pair's trace after decay: set to 1 (replacing) or raised by 1 (accumulating).
    pub(crate) fn bump(self, trace: &mut f64) {
        match self {
            TraceKind::Replacing => *trace = 1.0,
            TraceKind::Accumulating => *trace += 1.0,
        }
    }
}

/// A tabular Sarsa(λ) learner with Max-Boltzmann exploration; serde snapshots are exact.
#[derive(Debug, Clone, PartialEq)]
pub struct SarsaAgent {
    explorer: Explorer,
    q: QTable,
    traces: Vec<f64>,
    pending: Option<(u32, u32)>,
}

impl SarsaAgent {
    /// An agent with `Q ≡ 0`, zero traces and its RNG seeded by `seed_from_u64(seed)`.
    pub fn new(n_states: u32, n_actions: u32, params: SarsaParams, seed: u64) -> Result<Self, SarsaError> {
        Self::with_q_table(QTable::new(n_states, n_actions)?, params, seed)
    }

    /// An agent starting from a given Q-table (e.g. one read with [`QTable::from_json`]).
    pub fn with_q_table(q: QTable, params: SarsaParams, seed: u64) -> Result<Self, SarsaError> {
        let explorer = Explorer::new(params, seed)?;
        let traces = vec![0.0; q.values.len()];
        Ok(Self { explorer, q, traces, pending: None })
    }

    /// The parameters in use.
    pub fn params(&self) -> &SarsaParams {
        &self.explorer.params
    }

    /// Replaces all parameters (validated first; traces and Q are kept).
    pub fn set_params(&mut self, params: SarsaParams) -> Result<(), SarsaError> {
        self.explorer.set_params(params)
    }

    /// Sets the exploration probability ε ∈ [0, 1] (e.g. for a decay schedule).
    pub fn set_epsilon(&mut self, epsilon: f64) -> Result<(), SarsaError> {
        self.explorer.set_epsilon(epsilon)
    }

    /// The action values.
    pub fn q(&self) -> &QTable {
        &self.q
    }

    /// Eligibility traces, row-major like [`QTable::values`].
    pub fn traces(&self) -> &[f64] {
        &self.traces
    }

    /// The pending `(state, action)` pair of the running episode, if any.
    pub fn pending(&self) -> Option<(u32, u32)> {
        self.pending
    }

    /// Max-Boltzmann action for `state` (draw order in the module docs); learns nothing.
    pub fn select(&mut self, state: u32) -> Result<u32, SarsaError> {
        let row = self.q.row(state)?;
        Ok(self.explorer.select(row))
    }

    /// Greedy action for `state` without exploration; draws from the RNG only for a random tie.
    pub fn greedy_action(&mut self, state: u32) -> Result<u32, SarsaError> {
        let row = self.q.row(state)?;
        Ok(self.explorer.greedy(row))
    }

    /// Starts an episode's bookkeeping: clears all traces and the pending pair.
    pub fn begin_episode(&mut self) {
        self.traces.fill(0.0);
        self.pending = None;
    }

    /// Chooses the first action in `state` and makes `(state, action)` pending.
    pub fn start(&mut self, state: u32) -> Result<u32, SarsaError> {
        let action = self.select(state)?;
        self.pending = Some((state, action));
        Ok(action)
    }

    /// Non-terminal transition: reward `r` then `next_state`; returns the next action `a'`
    /// (now pending) after the Sarsa(λ) update. On error the agent is unchanged.
    pub fn step(&mut self, reward: f64, next_state: u32) -> Result<u32, SarsaError> {
        self.step_discounted(reward, self.explorer.params.gamma, next_state)
    }

    /// A semi-Markov transition: `reward` is the discounted sum of the rewards since the pending
    /// action and `discount` = γⁿ for the n steps it spanned (n = 1 gives [`SarsaAgent::step`]).
    /// Traces decay by `discount`·λ. Returns the next action (now pending); on error the agent
    /// is unchanged.
    pub fn step_discounted(&mut self, reward: f64, discount: f64, next_state: u32) -> Result<u32, SarsaError> {
        let (state, action) = self.pending.ok_or(SarsaError::NoPendingPair)?;
        check_transition(reward, 0.0, discount)?;
        let row = self.q.row(next_state)?;
        let (next_action, rng) = self.explorer.peek(row);
        let next_q = row[next_action as usize];
        let current = self.q.index(state, action)?;
        let delta = td_error(reward, discount * next_q, self.q.values[current])?;
        self.explorer.rng = rng;
        self.update(current, delta, discount);
        self.pending = Some((next_state, next_action));
        Ok(next_action)
    }

    /// Terminal transition with reward `r` (no bootstrap); clears the pending pair. On error
    /// the agent is unchanged.
    pub fn end_episode(&mut self, reward: f64) -> Result<(), SarsaError> {
        self.close_with(reward, 0.0, self.explorer.params.gamma)
    }

    /// Closes the pending pair towards `reward + tail`, where `tail` is the discounted value
    /// of what follows (0 for a true termination, e.g. γⁿ·V for a truncation or a return to a
    /// gait of known value) and `discount` = γⁿ sets the trace decay. Clears the pending pair;
    /// on error the agent is unchanged.
    pub fn close_with(&mut self, reward: f64, tail: f64, discount: f64) -> Result<(), SarsaError> {
        let (state, action) = self.pending.ok_or(SarsaError::NoPendingPair)?;
        check_transition(reward, tail, discount)?;
        let current = self.q.index(state, action)?;
        // `reward + 0.0` is exact, so a terminal close equals the plain `r − Q` update.
        let delta = td_error(reward, tail, self.q.values[current])?;
        self.update(current, delta, discount);
        self.pending = None;
        Ok(())
    }

    /// The greedy value max_a Q(state, a).
    pub fn state_value(&self, state: u32) -> Result<f64, SarsaError> {
        self.q.row(state).map(row_max)
    }

    /// Decays all traces by γⁿλ (`discount` = γⁿ), bumps the current pair's trace, then `Q += (α·δ)·e`.
    fn update(&mut self, current: usize, delta: f64, discount: f64) {
        let params = &self.explorer.params;
        let decay = discount * params.lambda;
        for e in &mut self.traces {
            *e *= decay;
        }
        params.traces.bump(&mut self.traces[current]);
        let step = params.alpha * delta;
        for (q, e) in self.q.values.iter_mut().zip(&self.traces) {
            *q += step * e;
        }
    }

    /// The whole agent (params, Q, traces, RNG state, pending pair) as versioned JSON.
    pub fn to_json(&self) -> Result<String, SarsaError> {
        Ok(serde_json::to_string(self)?)
    }

    /// Restores an agent written by [`SarsaAgent::to_json`], bit-exactly.
    pub fn from_json(text: &str) -> Result<Self, SarsaError> {
        read_json(text)
    }
}

/// Serialized form of [`SarsaAgent`] as written.
#[derive(Serialize)]
struct AgentFileOut<'a> {
    format: &'static str,
    version: u32,
    params: &'a SarsaParams,
    q: &'a QTable,
    traces: &'a [f64],
    rng: &'a Xoshiro256PlusPlus,
    pending: Option<(u32, u32)>,
}

versioned_file! {
    /// Serialized form of [`SarsaAgent`] as read.
    SarsaAgent => AgentFile(AGENT_FORMAT, AGENT_VERSION) -> SarsaError {
        params: SarsaParams,
        q: QTable,
        traces: Vec<f64>,
        rng: Xoshiro256PlusPlus,
        pending: Option<(u32, u32)>,
    }
}

impl SarsaAgent {
    /// The agent of a read snapshot whose tags are checked.
    fn from_read_form(file: AgentFile) -> Result<Self, SarsaError> {
        file.params.validate()?;
        if file.traces.len() != file.q.values.len() {
            return Err(SarsaError::InvalidSnapshot(format!(
                "{} traces for {} Q entries",
                file.traces.len(),
                file.q.values.len()
            )));
        }
        if let Some(i) = file.traces.iter().position(|e| !e.is_finite() || *e < 0.0) {
            return Err(SarsaError::InvalidSnapshot(format!("trace {i} = {} is not finite and >= 0", file.traces[i])));
        }
        if let Some((state, action)) = file.pending {
            file.q.index(state, action)?;
        }
        check_rng(&file.rng)?;
        let explorer = Explorer { params: file.params, rng: file.rng };
        Ok(Self { explorer, q: file.q, traces: file.traces, pending: file.pending })
    }
}

impl Serialize for SarsaAgent {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        AgentFileOut {
            format: AGENT_FORMAT,
            version: AGENT_VERSION,
            params: &self.explorer.params,
            q: &self.q,
            traces: &self.traces,
            rng: &self.explorer.rng,
            pending: self.pending,
        }
        .serialize(serializer)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    const TOL: f64 = 1e-12;

    fn assert_close(actual: f64, expected: f64, what: &str) {
        assert!((actual - expected).abs() <= TOL, "{what}: got {actual}, expected {expected}");
    }

    /// Each entry within 1e-12 of the expected one (absolute).
    pub(crate) fn assert_all_close(actual: &[f64], expected: &[f64], what: &str) {
        assert_eq!(actual.len(), expected.len(), "{what}: length");
        for (i, (&a, &e)) in actual.iter().zip(expected).enumerate() {
            assert_close(a, e, &format!("{what}[{i}]"));
        }
    }

    /// α 0.5, γ 0.9, λ 0.5, greedy only, lowest-index ties: fully deterministic.
    pub(crate) fn paper_params(traces: TraceKind) -> SarsaParams {
        SarsaParams {
            alpha: 0.5,
            gamma: 0.9,
            lambda: 0.5,
            epsilon: 0.0,
            temperature: 1.0,
            traces,
            tie_break: TieBreak::LowestIndex,
        }
    }

    #[test]
    fn defaults_are_the_papers_and_valid() {
        let p = SarsaParams::default();
        assert_eq!((p.alpha, p.gamma, p.lambda, p.epsilon, p.temperature), (0.5, 0.9, 0.5, 0.3, 10.0));
        assert_eq!(p.traces, TraceKind::Replacing);
        assert_eq!(p.tie_break, TieBreak::Random);
        p.validate().unwrap();
    }

    #[test]
    fn two_steps_and_a_terminal_step_by_hand() {
        // Q (rows = states 0..3, columns = actions 0..2):
        //   s0: [1.0, 0.0]   greedy 0
        //   s1: [0.0, 2.0]   greedy 1
        //   s2: [0.5, 0.0]   greedy 0
        let q = QTable::from_values(3, 2, vec![1.0, 0.0, 0.0, 2.0, 0.5, 0.0]).unwrap();
        let mut agent = SarsaAgent::with_q_table(q, paper_params(TraceKind::Replacing), 1).unwrap();
        agent.begin_episode();
        assert_eq!(agent.start(0).unwrap(), 0);
        assert_eq!(agent.pending(), Some((0, 0)));

        // step(r=1, s'=1): a' = 1. δ = 1 + 0.9·2 − 1 = 1.8.
        // e(0,0) = 1.  Q(0,0) = 1 + 0.5·1.8·1 = 1.9.
        assert_eq!(agent.step(1.0, 1).unwrap(), 1);
        assert_eq!(agent.pending(), Some((1, 1)));
        assert_all_close(agent.traces(), &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], "e after step 1");
        assert_all_close(agent.q().values(), &[1.9, 0.0, 0.0, 2.0, 0.5, 0.0], "Q after step 1");

        // step(r=0, s'=2): a' = 0 (Q(2,·) = [0.5, 0]). δ = 0 + 0.9·0.5 − 2 = −1.55.
        // e ← 0.45·e: e(0,0) = 0.45; then e(1,1) = 1.
        // Q(0,0) = 1.9 + 0.5·(−1.55)·0.45 = 1.9 − 0.34875 = 1.55125.
        // Q(1,1) = 2 + 0.5·(−1.55)·1 = 1.225.
        assert_eq!(agent.step(0.0, 2).unwrap(), 0);
        assert_eq!(agent.pending(), Some((2, 0)));
        assert_all_close(agent.traces(), &[0.45, 0.0, 0.0, 1.0, 0.0, 0.0], "e after step 2");
        assert_all_close(agent.q().values(), &[1.55125, 0.0, 0.0, 1.225, 0.5, 0.0], "Q after step 2");

        // end_episode(r=2): δ = 2 − Q(2,0) = 1.5; α·δ = 0.75.
        // e(0,0) = 0.45² = 0.2025, e(1,1) = 0.45, e(2,0) = 1.
        // Q(0,0) = 1.55125 + 0.75·0.2025 = 1.703125.
        // Q(1,1) = 1.225 + 0.75·0.45 = 1.5625.
        // Q(2,0) = 0.5 + 0.75·1 = 1.25.
        agent.end_episode(2.0).unwrap();
        assert_eq!(agent.pending(), None);
        assert_all_close(agent.traces(), &[0.2025, 0.0, 0.0, 0.45, 1.0, 0.0], "e after terminal step");
        assert_all_close(agent.q().values(), &[1.703125, 0.0, 0.0, 1.5625, 1.25, 0.0], "Q after terminal step");

        // A new episode clears the traces and keeps Q.
        agent.begin_episode();
        assert!(agent.traces().iter().all(|&e| e == 0.0));
        assert_close(agent.q().get(0, 0).unwrap(), 1.703125, "Q kept");
    }

    /// Runs 0 → 1 → 0 → terminal on a 2-state, 1-action table (pair (0,0) is revisited).
    fn revisit_episode(kind: TraceKind) -> SarsaAgent {
        let mut agent = SarsaAgent::new(2, 1, paper_params(kind), 1).unwrap();
        agent.begin_episode();
        agent.start(0).unwrap();
        agent.step(1.0, 1).unwrap();
        agent.step(0.0, 0).unwrap();
        agent.end_episode(1.0).unwrap();
        agent
    }

    #[test]
    fn replacing_and_accumulating_traces_differ_on_revisit() {
        // Both kinds until the revisit (Q ≡ 0 at start):
        // step(r=1, s'=1): δ = 1 + 0.9·0 − 0 = 1; e = [1, 0]; Q = [0.5, 0].
        // step(r=0, s'=0): δ = 0 + 0.9·0.5 − 0 = 0.45; e = [0.45, 1];
        //   Q(0) = 0.5 + 0.5·0.45·0.45 = 0.60125, Q(1) = 0 + 0.5·0.45·1 = 0.225.
        // end(r=1): δ = 1 − 0.60125 = 0.39875, α·δ = 0.199375; decay: e = [0.2025, 0.45].
        //   Replacing:    e(0) = 1       → Q(0) = 0.60125 + 0.199375·1      = 0.800625
        //   Accumulating: e(0) = 1.2025  → Q(0) = 0.60125 + 0.199375·1.2025 = 0.8409984375
        //   Both:         Q(1) = 0.225 + 0.199375·0.45 = 0.31471875
        let replacing = revisit_episode(TraceKind::Replacing);
        assert_all_close(replacing.traces(), &[1.0, 0.45], "replacing e");
        assert_all_close(replacing.q().values(), &[0.800625, 0.31471875], "replacing Q");

        let accumulating = revisit_episode(TraceKind::Accumulating);
        assert_all_close(accumulating.traces(), &[1.2025, 0.45], "accumulating e");
        assert_all_close(accumulating.q().values(), &[0.8409984375, 0.31471875], "accumulating Q");
    }

    /// Counts over `n` selections in state 0 of a 1-state agent with the given row.
    fn frequencies(row: &[f64], params: SarsaParams, seed: u64, n: usize) -> Vec<usize> {
        let q = QTable::from_values(1, row.len() as u32, row.to_vec()).unwrap();
        let mut agent = SarsaAgent::with_q_table(q, params, seed).unwrap();
        let mut counts = vec![0; row.len()];
        for _ in 0..n {
            counts[agent.select(0).unwrap() as usize] += 1;
        }
        counts
    }

    fn assert_binomial(counts: &[usize], probs: &[f64], n: usize) {
        for (a, (&c, &p)) in counts.iter().zip(probs).enumerate() {
            let mean = n as f64 * p;
            let sigma = (n as f64 * p * (1.0 - p)).sqrt();
            assert!((c as f64 - mean).abs() <= 4.0 * sigma, "action {a}: {c} draws, expected {mean:.1} ± 4·{sigma:.1}");
        }
    }

    #[test]
    fn boltzmann_frequencies_match_analytic_probabilities() {
        // ε = 1, T = 1, Q = [0, 1, 2]: p = [1, e, e²] / (1 + e + e²)
        //   = [1, 2.718281828, 7.389056099] / 11.107337927 = [0.090031, 0.244728, 0.665241].
        let params = SarsaParams { epsilon: 1.0, temperature: 1.0, ..SarsaParams::default() };
        let n = 20_000;
        let z = 1.0 + 1f64.exp() + 2f64.exp();
        let probs = [1.0 / z, 1f64.exp() / z, 2f64.exp() / z];
        assert_close(probs[0], 0.090_030_573_170_380_46, "p0");
        for seed in [1, 2, 3] {
            let counts = frequencies(&[0.0, 1.0, 2.0], params, seed, n);
            assert_binomial(&counts, &probs, n);
        }
    }

    #[test]
    fn max_boltzmann_mixes_greedy_and_boltzmann() {
        // ε = 0.3, T = 1, Q = [0, 1, 2]: P(a) = 0.7·[a = 2] + 0.3·p_B(a)
        //   = [0.027009, 0.073418, 0.7 + 0.199572 = 0.899572].
        let params = SarsaParams { epsilon: 0.3, temperature: 1.0, ..SarsaParams::default() };
        let n = 20_000;
        let z = 1.0 + 1f64.exp() + 2f64.exp();
        let probs = [0.3 / z, 0.3 * 1f64.exp() / z, 0.7 + 0.3 * 2f64.exp() / z];
        let counts = frequencies(&[0.0, 1.0, 2.0], params, 7, n);
        assert_binomial(&counts, &probs, n);
    }

    #[test]
    fn high_temperature_is_nearly_uniform_and_stable_for_large_q() {
        // Q values far beyond exp's range still work (the max is subtracted first):
        // Q = [1000, 1000 + ln 3]·T with T = 1 → p = [1/4, 3/4].
        let params = SarsaParams { epsilon: 1.0, temperature: 1.0, ..SarsaParams::default() };
        let n = 20_000;
        let counts = frequencies(&[1000.0, 1000.0 + 3f64.ln()], params, 11, n);
        assert_binomial(&counts, &[0.25, 0.75], n);
    }

    #[test]
    fn epsilon_zero_is_always_greedy() {
        let params = SarsaParams {
            epsilon: 0.0,
            temperature: 1e6, // would be nearly uniform if it were ever used
            ..SarsaParams::default()
        };
        let counts = frequencies(&[0.0, 3.0, 1.0, 2.9], params, 5, 5_000);
        assert_eq!(counts, vec![0, 5_000, 0, 0]);
    }

    #[test]
    fn tie_breaking_lowest_index_and_random() {
        let row = [1.0, 1.0, 0.0, 1.0];
        let q = QTable::from_values(1, 4, row.to_vec()).unwrap();
        assert_eq!(q.greedy(0).unwrap(), vec![0, 1, 3]);

        let lowest = SarsaParams { epsilon: 0.0, tie_break: TieBreak::LowestIndex, ..SarsaParams::default() };
        let mut agent = SarsaAgent::with_q_table(q.clone(), lowest, 3).unwrap();
        let rng_before = agent.explorer.rng.clone();
        for _ in 0..100 {
            assert_eq!(agent.greedy_action(0).unwrap(), 0);
        }
        assert_eq!(agent.explorer.rng, rng_before, "lowest-index ties draw nothing");
        assert_eq!(frequencies(&row, lowest, 3, 1_000), vec![1_000, 0, 0, 0]);

        // Random: each tied action with p = 1/3, the non-maximal one never.
        let random = SarsaParams { tie_break: TieBreak::Random, ..lowest };
        let n = 6_000;
        let third = 1.0 / 3.0;
        let counts = frequencies(&row, random, 3, n);
        assert_eq!(counts[2], 0);
        assert_binomial(&counts, &[third, third, 0.0, third], n);

        let mut agent = SarsaAgent::with_q_table(q, random, 3).unwrap();
        let mut greedy_counts = [0usize; 4];
        for _ in 0..n {
            greedy_counts[agent.greedy_action(0).unwrap() as usize] += 1;
        }
        assert_eq!(greedy_counts[2], 0);
        assert_binomial(&greedy_counts, &[third, third, 0.0, third], n);
    }

    #[test]
    fn draw_counts_follow_the_documented_order() {
        let draws_of = |row: &[f64], params: SarsaParams, greedy_only: bool| -> usize {
            let q = QTable::from_values(1, row.len() as u32, row.to_vec()).unwrap();
            let mut agent = SarsaAgent::with_q_table(q, params, 9).unwrap();
            let mut reference = agent.explorer.rng.clone();
            if greedy_only {
                agent.greedy_action(0).unwrap();
            } else {
                agent.select(0).unwrap();
            }
            (0..4)
                .find(|_| {
                    let same = reference == agent.explorer.rng;
                    reference.next_u64();
                    same
                })
                .expect("at most 3 draws")
        };
        let greedy = SarsaParams { epsilon: 0.0, ..SarsaParams::default() };
        let explore = SarsaParams { epsilon: 1.0, ..SarsaParams::default() };
        let lowest = SarsaParams { tie_break: TieBreak::LowestIndex, ..greedy };
        assert_eq!(draws_of(&[0.0, 1.0], greedy, false), 1, "ε draw only");
        assert_eq!(draws_of(&[1.0, 1.0], greedy, false), 2, "ε draw + tie draw");
        assert_eq!(draws_of(&[1.0, 1.0], lowest, false), 1, "ε draw, no tie draw");
        assert_eq!(draws_of(&[1.0, 1.0], explore, false), 2, "ε draw + Boltzmann draw");
        assert_eq!(draws_of(&[0.0, 1.0], greedy, true), 0, "unique greedy: no draw");
        assert_eq!(draws_of(&[1.0, 1.0], greedy, true), 1, "greedy tie: one draw");
    }

    /// FNV-1a over the bit patterns of `values`.
    fn fingerprint(values: &[f64]) -> u64 {
        values.iter().fold(0xcbf2_9ce4_8422_2325, |h, v| {
            v.to_bits().to_le_bytes().iter().fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
        })
    }

    /// 16 selections and a 5,000-transition training run from fixed seeds.
    fn golden_run() -> (u64, Vec<u32>, u64) {
        let first_draw = Xoshiro256PlusPlus::seed_from_u64(2024).next_u64();
        let params = SarsaParams { epsilon: 0.5, temperature: 1.0, ..SarsaParams::default() };
        let q = QTable::from_values(1, 4, vec![0.3, 0.5, 0.5, 0.0]).unwrap();
        let mut agent = SarsaAgent::with_q_table(q, params, 2024).unwrap();
        let seq = (0..16).map(|_| agent.select(0).unwrap()).collect();
        let mut agent = SarsaAgent::new(20, 4, params, 2024).unwrap();
        let mut env = Xoshiro256PlusPlus::seed_from_u64(1);
        drive(&mut agent, &mut env, 5_000);
        (first_draw, seq, fingerprint(agent.q().values()))
    }

    #[test]
    fn golden_run_is_pinned() {
        // Pinned from this implementation on x86_64 (and checked equal on wasm32): if this
        // changes, old seeds no longer reproduce old runs (e.g. a rand_xoshiro upgrade that
        // changes seed_from_u64, or a change of the draw order or update arithmetic).
        let (first_draw, seq, q_print) = golden_run();
        assert_eq!(first_draw, GOLDEN_FIRST_DRAW);
        assert_eq!(seq, GOLDEN_ACTIONS);
        assert_eq!(q_print, GOLDEN_Q_FINGERPRINT, "{q_print:#018x}");
    }
    const GOLDEN_FIRST_DRAW: u64 = 9_674_054_429_496_410_833;
    const GOLDEN_ACTIONS: [u32; 16] = [1, 1, 2, 2, 1, 2, 1, 3, 1, 2, 1, 1, 1, 1, 2, 2];
    const GOLDEN_Q_FINGERPRINT: u64 = 0x8b03_c45b_b5c7_47e2;

    fn random_table(n_states: u32, n_actions: u32, seed: u64) -> QTable {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut values: Vec<f64> = (0..n_states * n_actions).map(|_| (uniform01(&mut rng) - 0.5) * 200.0).collect();
        // Awkward values too: signed zero, subnormal, extremes, 17-digit decimals.
        values[0] = -0.0;
        values[1] = 5e-324;
        values[2] = f64::MAX;
        values[3] = f64::MIN_POSITIVE;
        values[4] = 0.1 + 0.2;
        values[5] = 1.0 / 3.0;
        values[6] = -1.8095776946415842;
        values[7] = 1e-300;
        QTable::from_values(n_states, n_actions, values).unwrap()
    }

    /// Equal slices, bit for bit.
    pub(crate) fn same_bits(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    #[test]
    fn q_table_json_round_trip_is_exact() {
        let q = random_table(50, 7, 42);
        let text = q.to_json().unwrap();
        assert!(
            text.starts_with(r#"{"format":"biped-rl/q-table","version":1,"n_states":50,"n_actions":7,"values":[["#),
            "{}",
            &text[..80]
        );
        let back = QTable::from_json(&text).unwrap();
        assert_eq!((back.n_states(), back.n_actions()), (50, 7));
        assert!(same_bits(q.values(), back.values()));
        assert_eq!(back.to_json().unwrap(), text);

        // Whitespace, key order and integer literals are fine.
        let hand = r#" { "values" : [ [1, -2.5e0], [0, 3] ], "n_actions": 2,
                         "n_states": 2, "version": 1, "format": "biped-rl/q-table" } "#;
        let t = QTable::from_json(hand).unwrap();
        assert_eq!(t.values(), &[1.0, -2.5, 0.0, 3.0]);
        assert_eq!(t.row(1).unwrap(), &[0.0, 3.0]);
    }

    #[test]
    fn q_table_json_rejects_bad_files() {
        let good =
            r#"{"format":"biped-rl/q-table","version":1,"n_states":2,"n_actions":2,"values":[[1.0,2.0],[3.0,4.0]]}"#;
        QTable::from_json(good).unwrap();
        let bad = |text: &str| QTable::from_json(text).unwrap_err();

        let e = bad(&good.replace("version\":1", "version\":2"));
        assert!(
            matches!(e, SarsaError::Envelope(EnvelopeError::UnsupportedVersion { ref found, .. }) if found == "2"),
            "{e}"
        );
        let e = bad(&good.replace("\"version\":1,", ""));
        assert!(matches!(e, SarsaError::Envelope(EnvelopeError::UnsupportedVersion { .. })), "{e}");
        let e = bad(&good.replace("q-table", "policy"));
        assert!(matches!(e, SarsaError::Envelope(EnvelopeError::WrongFormat { .. })), "{e}");
        let e = bad(&good.replace("\"n_states\":2", "\"n_states\":3"));
        assert!(matches!(e, SarsaError::InvalidShape { .. }), "{e}");
        let e = bad(&good.replace("[3.0,4.0]", "[3.0]"));
        assert!(matches!(e, SarsaError::InvalidShape { ref reason, .. } if reason.contains("row 1")), "{e}");
        let e = bad(&good.replace("\"n_states\":2", "\"n_states\":0"));
        assert!(matches!(e, SarsaError::InvalidShape { .. }), "{e}");
        // NaN is written by serde_json as null; it is rejected with its position.
        let e = bad(&good.replace("4.0", "null"));
        assert!(matches!(e, SarsaError::NonFiniteValue { state: 1, action: 1, value } if value.is_nan()), "{e}");
        let e = bad(&good.replace("4.0", "NaN"));
        assert!(matches!(e, SarsaError::Json(ref j) if j.is_syntax()), "{e}");
        let e = bad(&good.replace("4.0", "1e999"));
        assert!(matches!(e, SarsaError::Json(ref j) if j.is_syntax()), "{e}");
        let e = bad(&good.replace("}", ",\"extra\":1}"));
        assert!(matches!(e, SarsaError::Json(ref j) if j.is_data()), "{e}");
        let e = bad(&good.replace("\"n_actions\":2", "\"n_actions\":2,\"n_actions\":2"));
        assert!(matches!(e, SarsaError::Json(ref j) if j.is_data()), "{e}");
        let e = bad(&good.replace("\"version\":1", "\"version\":1,\"version\":1"));
        assert!(matches!(e, SarsaError::Json(ref j) if j.is_data()), "{e}");
        let e = bad(&good[..good.len() - 1]);
        assert!(matches!(e, SarsaError::Json(ref j) if j.is_eof()), "{e}");

        // Values that cannot be written are refused at the source.
        let mut q = QTable::new(2, 2).unwrap();
        assert!(matches!(q.set(0, 1, f64::NAN), Err(SarsaError::NonFiniteValue { state: 0, action: 1, .. })));
        assert!(QTable::from_values(1, 2, vec![0.0, f64::INFINITY]).is_err());
        assert!(QTable::from_values(1, 2, vec![0.0]).is_err());
        q.values[3] = f64::NAN;
        assert!(matches!(q.to_json(), Err(SarsaError::NonFiniteValue { state: 1, action: 1, .. })));
    }

    #[test]
    fn q_table_accessors_check_ranges() {
        let mut q = QTable::new(2, 3).unwrap();
        q.set(1, 2, -4.5).unwrap();
        assert_eq!(q.get(1, 2).unwrap(), -4.5);
        assert_eq!(q.values(), &[0.0, 0.0, 0.0, 0.0, 0.0, -4.5]);
        assert!(matches!(q.get(2, 0), Err(SarsaError::StateOutOfRange { state: 2, n_states: 2 })));
        assert!(matches!(q.get(0, 3), Err(SarsaError::ActionOutOfRange { action: 3, n_actions: 3 })));
        assert!(q.greedy(5).is_err());
        assert!(QTable::new(0, 3).is_err());
        assert!(QTable::new(3, 0).is_err());
        assert!(QTable::new(u32::MAX, u32::MAX).is_err());
    }

    #[test]
    fn q_table_json_17_digit_value_round_trips_bit_exactly() {
        // 17 significant digits; serde_json without `float_roundtrip` reads it one ulp off.
        let x = -1.809_577_694_641_584_2_f64;
        assert_eq!(x.to_bits(), 0xbffc_f407_bda0_e828);
        let q = QTable::from_values(1, 2, vec![x, 0.1 + 0.2]).unwrap();
        let text = q.to_json().unwrap();
        assert!(text.contains("-1.8095776946415842"), "{text}");
        let back = QTable::from_json(&text).unwrap();
        assert_eq!(back.get(0, 0).unwrap().to_bits(), x.to_bits());
        assert!(same_bits(back.values(), q.values()));
        assert_eq!(serde_json::from_str::<f64>("-1.8095776946415842").unwrap().to_bits(), x.to_bits());
    }

    #[test]
    fn q_table_json_syntax_errors_are_json_errors() {
        let good = r#"{"format":"biped-rl/q-table","version":1,"n_states":1,"n_actions":2,"values":[[1.0,2.0]]}"#;
        for bad in [
            String::new(),
            good.replace("1.0", "01"),
            good.replace("1.0", "1."),
            good.replace("1.0", ".5"),
            good.replace("1.0", "+1"),
            good.replace("1.0", "1e"),
            good.replace("2.0]", "2.0,]"),
            good.replace("\"format\"", "format"),
            good.replace("q-table", "q\\x-table"),
            format!("{good} 2"),
            format!("{good}}}"),
        ] {
            let e = QTable::from_json(&bad).unwrap_err();
            assert!(matches!(e, SarsaError::Json(ref j) if j.is_syntax() || j.is_eof()), "{bad:?}: {e}");
        }
        // A syntax error after the header is still a syntax error, not a header error.
        let e = QTable::from_json(&good.replace("[[1.0", "[[tru")).unwrap_err();
        assert!(matches!(e, SarsaError::Json(ref j) if j.is_syntax()), "{e}");
        // Not an object.
        let e = QTable::from_json(r#"["biped-rl/q-table",1,1,2,[[1.0,2.0]]]"#).unwrap_err();
        assert!(matches!(e, SarsaError::Json(ref j) if j.is_data()), "{e}");
        // Nesting beyond serde_json's recursion limit is refused.
        let deep = format!("{{\"format\":{}{}}}", "[".repeat(200), "]".repeat(200));
        assert!(matches!(QTable::from_json(&deep), Err(SarsaError::Json(_))));
        // A header of the wrong type is reported as such.
        let e = QTable::from_json(&good.replace("\"version\":1", "\"version\":\"1\"")).unwrap_err();
        assert!(
            matches!(e, SarsaError::Envelope(EnvelopeError::UnsupportedVersion { ref found, .. }) if found == "\"1\""),
            "{e}"
        );
        let e = QTable::from_json(&good.replace("\"biped-rl/q-table\"", "7")).unwrap_err();
        assert!(matches!(e, SarsaError::Envelope(EnvelopeError::WrongFormat { ref found, .. }) if found == "7"), "{e}");
    }

    /// Drives an agent through `n` transitions of a random environment (deterministic in `env`).
    pub(crate) fn drive(agent: &mut SarsaAgent, env: &mut Xoshiro256PlusPlus, n: usize) -> Vec<u32> {
        let n_states = agent.q().n_states() as usize;
        let mut actions = Vec::with_capacity(n);
        for _ in 0..n {
            if agent.pending().is_none() {
                agent.begin_episode();
                actions.push(agent.start(uniform_index(env, n_states) as u32).unwrap());
                continue;
            }
            let reward = uniform01(env) * 2.0 - 0.5;
            if uniform01(env) < 0.05 {
                agent.end_episode(reward).unwrap();
            } else {
                let next = uniform_index(env, n_states) as u32;
                actions.push(agent.step(reward, next).unwrap());
            }
        }
        actions
    }

    #[test]
    fn agent_snapshot_mid_episode_continues_bit_for_bit() {
        let params =
            SarsaParams { epsilon: 0.7, temperature: 0.3, traces: TraceKind::Accumulating, ..SarsaParams::default() };
        let mut agent = SarsaAgent::new(12, 3, params, 77).unwrap();
        agent.set_epsilon(0.4 * 0.999_f64.powi(17)).unwrap(); // a 17-digit ε
        let mut env = Xoshiro256PlusPlus::seed_from_u64(5);
        drive(&mut agent, &mut env, 500);
        if agent.pending().is_none() {
            agent.begin_episode();
            agent.start(3).unwrap();
        }
        assert!(agent.pending().is_some(), "snapshot is mid-episode");
        assert!(agent.traces().iter().any(|&e| e > 0.0 && e < 1.0));

        let text = agent.to_json().unwrap();
        assert!(text.starts_with(r#"{"format":"biped-rl/sarsa-agent","version":1,"params":{"#));
        let mut restored = SarsaAgent::from_json(&text).unwrap();
        assert_eq!(restored, agent);
        assert_eq!(restored.to_json().unwrap(), text);
        // Generic serde (no decimal text) is exact too.
        let via_value: SarsaAgent = serde_json::from_value(serde_json::to_value(&agent).unwrap()).unwrap();
        assert_eq!(via_value, agent);

        let mut env_copy = env.clone();
        let a = drive(&mut agent, &mut env, 2_000);
        let b = drive(&mut restored, &mut env_copy, 2_000);
        assert_eq!(a, b);
        assert!(same_bits(agent.q().values(), restored.q().values()));
        assert!(same_bits(agent.traces(), restored.traces()));
        assert_eq!(agent.explorer.rng, restored.explorer.rng);
        assert_eq!(agent.pending(), restored.pending());
    }

    #[test]
    fn agent_snapshot_rejects_inconsistent_files() {
        let mut agent = SarsaAgent::new(2, 2, SarsaParams::default(), 1).unwrap();
        agent.begin_episode();
        agent.start(1).unwrap();
        let text = agent.to_json().unwrap();
        let bad = |t: String| SarsaAgent::from_json(&t).unwrap_err();

        let e = bad(text.replace("\"version\":1", "\"version\":9"));
        assert!(matches!(e, SarsaError::Envelope(EnvelopeError::UnsupportedVersion { .. })), "{e}");
        let e = bad(text.replace("sarsa-agent", "q-table"));
        assert!(matches!(e, SarsaError::Envelope(EnvelopeError::WrongFormat { .. })), "{e}");
        let e = bad(text.replace("\"traces\":[0.0,0.0,", "\"traces\":[0.0,"));
        assert!(matches!(e, SarsaError::InvalidSnapshot(_)), "{e}");
        let e = bad(text.replace("\"alpha\":0.5", "\"alpha\":2.0"));
        assert_eq!(e.field(), Some("alpha"), "{e}");
        let pending = format!("\"pending\":[1,{}]", agent.pending().unwrap().1);
        let e = bad(text.replace(&pending, "\"pending\":[2,0]"));
        assert!(matches!(e, SarsaError::StateOutOfRange { .. }), "{e}");
        let rng_start = text.find("\"rng\":").unwrap();
        let rng_end = rng_start + text[rng_start..].find('}').unwrap() + 1;
        let zero_rng = format!("{}\"rng\":{{\"s\":[0,0,0,0]}}{}", &text[..rng_start], &text[rng_end..]);
        let e = bad(zero_rng);
        assert!(matches!(e, SarsaError::InvalidSnapshot(_)), "{e}");
        // The generic serde path reports the same problems as a serde error.
        let t = text.replace("\"alpha\":0.5", "\"alpha\":2.0");
        assert!(serde_json::from_str::<SarsaAgent>(&t).is_err());
    }

    #[test]
    fn same_seed_same_actions_different_seed_different() {
        let params = SarsaParams { epsilon: 1.0, temperature: 100.0, ..SarsaParams::default() };
        let run = |seed: u64| {
            let mut agent = SarsaAgent::new(5, 3, params, seed).unwrap();
            let mut env = Xoshiro256PlusPlus::seed_from_u64(99);
            (drive(&mut agent, &mut env, 300), agent.q().values().to_vec())
        };
        let (a1, q1) = run(1);
        let (a2, q2) = run(1);
        let (b, _) = run(2);
        assert_eq!(a1, a2);
        assert!(same_bits(&q1, &q2));
        assert_ne!(a1, b);
    }

    #[test]
    fn invalid_params_are_rejected_naming_the_field() {
        let base = SarsaParams::default();
        let cases: [(&str, SarsaParams); 14] = [
            ("alpha", SarsaParams { alpha: 0.0, ..base }),
            ("alpha", SarsaParams { alpha: 1.5, ..base }),
            ("alpha", SarsaParams { alpha: f64::NAN, ..base }),
            ("gamma", SarsaParams { gamma: -0.1, ..base }),
            ("gamma", SarsaParams { gamma: 1.01, ..base }),
            ("gamma", SarsaParams { gamma: f64::INFINITY, ..base }),
            ("lambda", SarsaParams { lambda: f64::NAN, ..base }),
            ("lambda", SarsaParams { lambda: 2.0, ..base }),
            ("epsilon", SarsaParams { epsilon: -1e-9, ..base }),
            ("epsilon", SarsaParams { epsilon: f64::NEG_INFINITY, ..base }),
            ("temperature", SarsaParams { temperature: 0.0, ..base }),
            ("temperature", SarsaParams { temperature: -1.0, ..base }),
            ("temperature", SarsaParams { temperature: f64::INFINITY, ..base }),
            ("temperature", SarsaParams { temperature: f64::NAN, ..base }),
        ];
        for (field, params) in cases {
            let e = params.validate().unwrap_err();
            assert_eq!(e.field(), Some(field), "{e}");
            assert!(e.to_string().contains(&format!("`{field}`")), "{e}");
            let e = SarsaAgent::new(2, 2, params, 0).unwrap_err();
            assert_eq!(e.field(), Some(field));
        }
        // Boundary values are accepted.
        SarsaParams { alpha: 1.0, gamma: 0.0, lambda: 1.0, epsilon: 1.0, temperature: 1e-9, ..base }
            .validate()
            .unwrap();

        let mut agent = SarsaAgent::new(2, 2, base, 0).unwrap();
        assert_eq!(agent.set_epsilon(1.5).unwrap_err().field(), Some("epsilon"));
        assert_eq!(agent.params().epsilon, 0.3, "rejected ε not applied");
        agent.set_epsilon(0.0).unwrap();
        assert_eq!(agent.params().epsilon, 0.0);
    }

    #[test]
    fn episode_api_misuse_is_an_error_and_changes_nothing() {
        let mut agent = SarsaAgent::new(3, 2, SarsaParams::default(), 4).unwrap();
        assert!(matches!(agent.step(1.0, 0), Err(SarsaError::NoPendingPair)));
        assert!(matches!(agent.end_episode(1.0), Err(SarsaError::NoPendingPair)));
        assert!(matches!(agent.start(3), Err(SarsaError::StateOutOfRange { state: 3, .. })));
        agent.begin_episode();
        agent.start(0).unwrap();
        assert!(matches!(agent.step(1.0, 7), Err(SarsaError::StateOutOfRange { .. })));
        assert!(matches!(agent.step(f64::NAN, 1), Err(SarsaError::NonFiniteReward(_))));
        assert!(matches!(agent.end_episode(f64::INFINITY), Err(SarsaError::NonFiniteReward(_))));
        let mut huge = agent.clone();
        huge.q.values.fill(f64::MAX);
        let snapshot = huge.clone();
        assert!(matches!(huge.step(-f64::MAX, 1), Err(SarsaError::NonFiniteTdError(_))));
        assert_eq!(huge, snapshot, "failed step leaves the agent unchanged");
        assert!(agent.select(9).is_err());
        assert!(agent.greedy_action(9).is_err());
    }

    #[test]
    fn params_serde_defaults_and_names() {
        let p: SarsaParams =
            serde_json::from_str(r#"{"epsilon":0.1,"traces":"accumulating","tie_break":"lowest_index"}"#).unwrap();
        assert_eq!(p.epsilon, 0.1);
        assert_eq!(p.alpha, 0.5);
        assert_eq!(p.traces, TraceKind::Accumulating);
        assert_eq!(p.tie_break, TieBreak::LowestIndex);
        assert!(serde_json::from_str::<SarsaParams>(r#"{"alfa":0.1}"#).is_err());
    }
}
