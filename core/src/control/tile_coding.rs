//! Tile coding: a sparse binary code of a continuous state vector of 1–4 named features, for
//! linear function approximation ([`crate::control::linear_sarsa`]). Knows nothing of the walker.
//!
//! # The code
//!
//! Feature `k` has a range `[lo_k, hi_k]` cut into `tiles_k` tiles of width
//! `w_k = (hi_k − lo_k) / tiles_k`. There are `n` tilings, each a grid of such tiles shifted
//! against the others; a state activates exactly one tile per tiling, so its code is `n` feature
//! indices (binary features: φ_i = 1 for those, 0 for all others).
//!
//! **Offsets.** Tiling `i` (0-based) is shifted down by `o_ik = ((i · d_k) mod n) / n` of a tile
//! in dimension `k`, with the displacement vector `d = (1, 3, 5, 7)` (Sutton & Barto, 2nd ed.,
//! §9.5.4). Uniform offsets (`d = (1, 1, …)`) put all tilings on the diagonal, so the code
//! generalises more along the diagonal than across it; odd displacements spread the tilings
//! evenly. `n` must be a power of two: every odd `d_k` is then coprime with `n`, so in every
//! dimension the `n` tilings take the `n` distinct offsets `0, 1/n, …, (n−1)/n` of a tile and the
//! code resolves `w_k / n` (S&B recommend also `n ≥ 4·features`, which is advice, not enforced).
//!
//! **Tile of a value.** The resolution cell of `x` is `c = ⌊(x − lo) · tiles · n / (hi − lo)⌋`,
//! limited to `0 ..= tiles·n − 1`; its tile in tiling `i` is `(c + (i·d_k mod n)) div n`
//! (integer division). So values below `lo` fall in the first cell and values at or above `hi`
//! in the last: clamping to the edge tile is part of the code's definition (the edge tiles
//! extend to infinity), not a repair of bad input. Non-finite values are errors. With one
//! product, one truncation and then integer arithmetic only, the code is the same on every
//! target.
//!
//! **Indices.** A shifted tiling needs `tiles_k + 1` tiles to cover the range (`tiles_k` when
//! `n = 1`); tiling `i`'s tile `(t_0, …, t_{d−1})` has the dense index
//! `i · P + Σ_k t_k · S_k`, with `P = Π_k (tiles_k + 1)` and `S_k = Π_{j<k} (tiles_j + 1)`.
//! With `hash_size = m`, the index is instead the high word of `h · m` (a 128-bit product),
//! where `h` is the 64-bit FNV-1a ([`crate::util::hash::Fnv1a`]) of the little-endian `u64`s
//! `i, t_0, …, t_{d−1}`: a fixed table of `m` weights whatever the grid, at the price of
//! collisions. The high word is used because FNV-1a's low bits mix poorly.

use crate::util::hash::Fnv1a;
use serde::{de, Deserialize, Deserializer, Serialize, Serializer};
use thiserror::Error;

/// Largest number of features (dimensions) of a state vector.
pub const MAX_FEATURES: usize = 4;
/// Largest number of tilings.
pub const MAX_TILINGS: u32 = 64;
/// Largest number of feature indices of a coder (dense, or the hash table size), 2²⁴.
pub const MAX_TILE_INDICES: u32 = 1 << 24;
/// The displacement vector: tiling `i` is offset by `i · DISPLACEMENT[k] / n` of a tile in
/// dimension `k` (modulo one tile).
pub const DISPLACEMENT: [u64; MAX_FEATURES] = [1, 3, 5, 7];

/// One input of a tile coder: its name, range and number of tiles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TileFeature {
    /// Name of the input (e.g. `omega_dv`), non-empty and unique within a coder.
    pub name: String,
    /// Lower edge of the range, in the input's unit (e.g. rad/s).
    pub lo: f64,
    /// Upper edge of the range, in the input's unit; `hi > lo`.
    pub hi: f64,
    /// Number of tiles across `[lo, hi]` in one tiling, ≥ 1.
    pub tiles: u32,
}

/// The parameters of a tile coder. JSON omits an absent `hash_size`; an encoding without
/// field names (postcard: the wasm snapshot) writes every field, as it must to read them back.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TileCodingSpec {
    /// The inputs, in the order of the state vector (1 to [`MAX_FEATURES`]).
    pub features: Vec<TileFeature>,
    /// Number of tilings, a power of two from 1 to [`MAX_TILINGS`].
    pub tilings: u32,
    /// If set, indices are hashed into `0..hash_size` (1 to [`MAX_TILE_INDICES`]).
    #[serde(default)]
    pub hash_size: Option<u32>,
}

impl Serialize for TileCodingSpec {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let skip_hash = serializer.is_human_readable() && self.hash_size.is_none();
        let mut s = serializer.serialize_struct("TileCodingSpec", if skip_hash { 2 } else { 3 })?;
        s.serialize_field("features", &self.features)?;
        s.serialize_field("tilings", &self.tilings)?;
        if skip_hash {
            s.skip_field("hash_size")?;
        } else {
            s.serialize_field("hash_size", &self.hash_size)?;
        }
        s.end()
    }
}

/// Errors of a tile coder's parameters and inputs.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TileCodingError {
    /// Not 1 to [`MAX_FEATURES`] features.
    #[error("a tile coder needs 1 to {MAX_FEATURES} features, got {0}")]
    FeatureCount(usize),
    /// A feature's name is empty or used twice.
    #[error("tile feature name {0:?} is empty or repeated")]
    InvalidName(String),
    /// A feature's range or tile count is invalid.
    #[error("tile feature `{name}`: {field} = {value} is invalid: {rule}")]
    InvalidFeature {
        /// The feature's name.
        name: String,
        /// `lo`, `hi` or `tiles`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What it must be.
        rule: &'static str,
    },
    /// The number of tilings is not a power of two in range.
    #[error("tilings = {0} is invalid: must be a power of two from 1 to {MAX_TILINGS}")]
    InvalidTilings(u32),
    /// The hash table size is out of range.
    #[error("hash_size = {0} is invalid: must be from 1 to {MAX_TILE_INDICES}")]
    InvalidHashSize(u32),
    /// The dense code would be too large.
    #[error("{0} tile indices exceed the limit of {MAX_TILE_INDICES}: use fewer tiles or set hash_size")]
    TooManyTiles(u64),
    /// The state vector does not have one value per feature.
    #[error("the state has {got} values, the tile coder {expected} features")]
    StateLength {
        /// Number of features of the coder.
        expected: usize,
        /// Length of the state given.
        got: usize,
    },
    /// A state value is NaN or infinite.
    #[error("state value {value} of feature `{name}` is not finite")]
    NonFiniteState {
        /// The feature's name.
        name: String,
        /// The rejected value.
        value: f64,
    },
    /// The output buffer does not have one slot per tiling.
    #[error("the tile buffer has {got} slots, the coder has {expected} tilings")]
    BufferLength {
        /// Number of tilings.
        expected: usize,
        /// Length of the buffer given.
        got: usize,
    },
}

/// One dimension, precomputed.
#[derive(Debug, Clone, PartialEq)]
struct Dimension {
    lo: f64,
    /// Resolution cells per unit of the input: `tiles · n / (hi − lo)`.
    cells_per_unit: f64,
    /// The last resolution cell, `tiles · n − 1`.
    last_cell: u64,
    /// Index stride of this dimension within a tiling.
    stride: u64,
    displacement: u64,
}

impl Dimension {
    /// Resolution cell of `x` (finite), limited to the range.
    fn cell(&self, x: f64) -> u64 {
        let u = (x - self.lo) * self.cells_per_unit;
        if u >= self.last_cell as f64 {
            self.last_cell
        } else if u > 0.0 {
            u as u64 // truncation = floor for u > 0
        } else {
            0
        }
    }
}

/// A validated tile coder (see the module docs); serde writes and reads its [`TileCodingSpec`].
#[derive(Debug, Clone, PartialEq)]
pub struct TileCoder {
    spec: TileCodingSpec,
    dims: Vec<Dimension>,
    /// Dense indices per tiling, `Π (tiles_k + 1)` (or `Π tiles_k` for one tiling).
    per_tiling: u64,
    n_indices: u32,
}

fn invalid(name: &str, field: &'static str, value: f64, rule: &'static str) -> TileCodingError {
    TileCodingError::InvalidFeature { name: name.to_string(), field, value, rule }
}

impl TileCoder {
    /// A coder from its parameters, all checked.
    pub fn new(spec: TileCodingSpec) -> Result<Self, TileCodingError> {
        let n_features = spec.features.len();
        if !(1..=MAX_FEATURES).contains(&n_features) {
            return Err(TileCodingError::FeatureCount(n_features));
        }
        let n = spec.tilings;
        if !(n.is_power_of_two() && n <= MAX_TILINGS) {
            return Err(TileCodingError::InvalidTilings(n));
        }
        let extra = u64::from(n > 1);
        let mut dims = Vec::with_capacity(n_features);
        let mut per_tiling: u64 = 1;
        for (k, f) in spec.features.iter().enumerate() {
            if f.name.is_empty() || spec.features[..k].iter().any(|g| g.name == f.name) {
                return Err(TileCodingError::InvalidName(f.name.clone()));
            }
            if !f.lo.is_finite() {
                return Err(invalid(&f.name, "lo", f.lo, "must be finite"));
            }
            if !(f.hi.is_finite() && f.hi > f.lo) {
                return Err(invalid(&f.name, "hi", f.hi, "must be finite and > lo"));
            }
            if f.tiles == 0 || f.tiles > MAX_TILE_INDICES {
                return Err(invalid(&f.name, "tiles", f64::from(f.tiles), "must be from 1 to 2^24"));
            }
            let cells = u64::from(f.tiles) * u64::from(n);
            let cells_per_unit = cells as f64 / (f.hi - f.lo);
            if !(cells_per_unit.is_finite() && cells_per_unit > 0.0) {
                return Err(invalid(&f.name, "hi", f.hi, "hi − lo must be a finite, representable width"));
            }
            dims.push(Dimension {
                lo: f.lo,
                cells_per_unit,
                last_cell: cells - 1,
                stride: per_tiling,
                displacement: DISPLACEMENT[k],
            });
            // At most 2^24 + 1 per factor and four factors: no u64 overflow before the check.
            per_tiling = per_tiling.saturating_mul(u64::from(f.tiles) + extra);
        }
        let n_indices = match spec.hash_size {
            Some(m) if m == 0 || m > MAX_TILE_INDICES => return Err(TileCodingError::InvalidHashSize(m)),
            Some(m) => m,
            None => {
                let dense = per_tiling.saturating_mul(u64::from(n));
                if dense > u64::from(MAX_TILE_INDICES) {
                    return Err(TileCodingError::TooManyTiles(dense));
                }
                dense as u32
            }
        };
        Ok(Self { spec, dims, per_tiling, n_indices })
    }

    /// The parameters.
    pub fn spec(&self) -> &TileCodingSpec {
        &self.spec
    }

    /// Number of tilings, i.e. of active indices per state.
    pub fn tilings(&self) -> usize {
        self.spec.tilings as usize
    }

    /// Number of features (length of a state vector).
    pub fn n_features(&self) -> usize {
        self.dims.len()
    }

    /// Number of distinct indices (the length of a weight vector per action).
    pub fn n_indices(&self) -> u32 {
        self.n_indices
    }

    /// Writes the active index of each tiling for `state` (one value per feature, in its unit)
    /// into `out` (one slot per tiling), allocating nothing. On error `out` is unchanged.
    pub fn active_tiles(&self, state: &[f64], out: &mut [u32]) -> Result<(), TileCodingError> {
        if state.len() != self.dims.len() {
            return Err(TileCodingError::StateLength { expected: self.dims.len(), got: state.len() });
        }
        if out.len() != self.tilings() {
            return Err(TileCodingError::BufferLength { expected: self.tilings(), got: out.len() });
        }
        if let Some(k) = state.iter().position(|x| !x.is_finite()) {
            return Err(TileCodingError::NonFiniteState { name: self.spec.features[k].name.clone(), value: state[k] });
        }
        let n = u64::from(self.spec.tilings);
        let mut cells = [0u64; MAX_FEATURES];
        for ((cell, dim), &x) in cells.iter_mut().zip(&self.dims).zip(state) {
            *cell = dim.cell(x);
        }
        for (i, slot) in out.iter_mut().enumerate() {
            let i = i as u64;
            let tile = |k: usize| (cells[k] + (i * self.dims[k].displacement) % n) / n;
            *slot = match self.spec.hash_size {
                None => {
                    let within: u64 = (0..self.dims.len()).map(|k| tile(k) * self.dims[k].stride).sum();
                    (i * self.per_tiling + within) as u32
                }
                Some(m) => {
                    let mut h = Fnv1a::new();
                    h.u64(i);
                    for k in 0..self.dims.len() {
                        h.u64(tile(k));
                    }
                    ((u128::from(h.finish()) * u128::from(m)) >> 64) as u32
                }
            };
        }
        Ok(())
    }
}

impl Serialize for TileCoder {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.spec.serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for TileCoder {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        TileCoder::new(TileCodingSpec::deserialize(deserializer)?).map_err(de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feature(name: &str, lo: f64, hi: f64, tiles: u32) -> TileFeature {
        TileFeature { name: name.into(), lo, hi, tiles }
    }

    fn coder(features: Vec<TileFeature>, tilings: u32, hash_size: Option<u32>) -> TileCoder {
        TileCoder::new(TileCodingSpec { features, tilings, hash_size }).unwrap()
    }

    fn tiles_of(c: &TileCoder, state: &[f64]) -> Vec<u32> {
        let mut out = vec![u32::MAX; c.tilings()];
        c.active_tiles(state, &mut out).unwrap();
        out
    }

    #[test]
    fn one_dimension_two_tilings_by_hand() {
        // [0, 1], 2 tiles of 0.5, 2 tilings: 4 resolution cells of 0.25. Tiling 0 has tiles
        // [0, 0.5), [0.5, 1]; tiling 1 is shifted down by half a tile: [−0.25, 0.25),
        // [0.25, 0.75), [0.75, 1.25) — 3 tiles, indices 3, 4, 5.
        let c = coder(vec![feature("x", 0.0, 1.0, 2)], 2, None);
        assert_eq!(c.n_indices(), 6);
        assert_eq!(tiles_of(&c, &[0.1]), [0, 3]);
        assert_eq!(tiles_of(&c, &[0.3]), [0, 4]);
        assert_eq!(tiles_of(&c, &[0.6]), [1, 4]);
        assert_eq!(tiles_of(&c, &[0.9]), [1, 5]);
        // Cell edges: 0.25 starts cell 1, 0.5 cell 2, 0.75 cell 3.
        assert_eq!(tiles_of(&c, &[0.25]), [0, 4]);
        assert_eq!(tiles_of(&c, &[0.5]), [1, 4]);
        assert_eq!(tiles_of(&c, &[0.75]), [1, 5]);
        // Edges: below lo is the first cell, hi and above the last.
        assert_eq!(tiles_of(&c, &[0.0]), [0, 3]);
        assert_eq!(tiles_of(&c, &[-5.0]), [0, 3]);
        assert_eq!(tiles_of(&c, &[1.0]), [1, 5]);
        assert_eq!(tiles_of(&c, &[1e300]), [1, 5]);
    }

    #[test]
    fn one_tiling_is_plain_binning() {
        let c = coder(vec![feature("omega", -1.0, 3.0, 16)], 1, None);
        assert_eq!(c.n_indices(), 16);
        for bin in 0..16u32 {
            let centre = -1.0 + 0.25 * (f64::from(bin) + 0.5);
            assert_eq!(tiles_of(&c, &[centre]), [bin]);
        }
    }

    #[test]
    fn offsets_follow_the_displacement_vector() {
        // 2-D, 8 tilings, 1 tile per dimension over [0, 8): the tile of cell c in tiling i is
        // (c + (i·d mod 8)) div 8, so the lowest cell that reaches tile 1 is 8 − (i·d mod 8).
        let c = coder(vec![feature("a", 0.0, 8.0, 1), feature("b", 0.0, 8.0, 1)], 8, None);
        assert_eq!(c.n_indices(), 8 * 4);
        for i in 0..8u64 {
            for (k, d) in [(0, 1u64), (1, 3)] {
                let shift = (i * d) % 8;
                let first_in_tile_1 = (8 - shift) % 8;
                for cell in 0..8u64 {
                    let mut state = [0.5, 0.5];
                    state[k] = cell as f64 + 0.5;
                    let index = tiles_of(&c, &state)[i as usize];
                    let within = u64::from(index) - i * 4;
                    let t = if k == 0 { within % 2 } else { within / 2 };
                    let expected = u64::from(shift != 0 && cell >= first_in_tile_1);
                    assert_eq!(t, expected, "tiling {i}, dim {k}, cell {cell}");
                }
            }
        }
        // The offsets of each dimension are a permutation of 0..8 (n a power of two, d odd).
        for d in [1u64, 3, 5, 7] {
            let mut offsets: Vec<u64> = (0..8).map(|i| (i * d) % 8).collect();
            offsets.sort_unstable();
            assert_eq!(offsets, (0..8).collect::<Vec<_>>());
        }
    }

    #[test]
    fn nearby_states_share_most_tiles() {
        // Generalisation: the number of shared tiles falls with distance, one per resolution cell.
        let c = coder(vec![feature("x", 0.0, 4.0, 4)], 8, None);
        let base = tiles_of(&c, &[1.01]);
        for cells_apart in 0..=8u32 {
            let other = tiles_of(&c, &[1.01 + 0.125 * f64::from(cells_apart)]);
            let shared = base.iter().zip(&other).filter(|(a, b)| a == b).count();
            assert_eq!(shared, 8 - cells_apart as usize, "{cells_apart} cells apart");
        }
    }

    #[test]
    fn every_dense_index_is_in_range_and_distinct_across_tilings() {
        let c = coder(vec![feature("a", -1.0, 1.0, 3), feature("b", 0.0, 0.6, 5), feature("c", 0.0, 1.0, 2)], 4, None);
        assert_eq!(c.n_indices(), 4 * 4 * 6 * 3);
        let mut seen = vec![false; c.n_indices() as usize];
        for step in 0..2000 {
            let t = f64::from(step) / 2000.0;
            let state = [-1.2 + 2.4 * t, 0.6 * ((t * 7.0) % 1.0), (t * 13.0) % 1.0];
            let tiles = tiles_of(&c, &state);
            for (i, &index) in tiles.iter().enumerate() {
                assert!(index < c.n_indices());
                assert_eq!(index as usize / (4 * 6 * 3), i, "tiling {i} owns its block");
                seen[index as usize] = true;
            }
        }
        assert!(seen.iter().filter(|&&s| s).count() > seen.len() / 2);
    }

    #[test]
    fn hashing_is_the_documented_fnv1a_in_range_and_deterministic() {
        let features = vec![feature("a", 0.0, 1.0, 10), feature("b", -2.0, 2.0, 10)];
        let hashed = coder(features.clone(), 4, Some(97));
        let dense = coder(features, 4, None);
        assert_eq!(hashed.n_indices(), 97);
        for step in 0..500 {
            let t = f64::from(step) / 500.0;
            let state = [t * 1.2 - 0.1, 4.0 * ((t * 3.7) % 1.0) - 2.0];
            let h = tiles_of(&hashed, &state);
            assert_eq!(h, tiles_of(&hashed.clone(), &state), "deterministic");
            for (i, (&index, &dense_index)) in h.iter().zip(&tiles_of(&dense, &state)).enumerate() {
                assert!(index < 97);
                // Recover the tile coordinates from the dense index and hash them as documented.
                let within = u64::from(dense_index) - i as u64 * 11 * 11;
                let mut fnv = Fnv1a::new();
                for word in [i as u64, within % 11, within / 11] {
                    fnv.u64(word);
                }
                assert_eq!(u128::from(index), (u128::from(fnv.finish()) * 97) >> 64);
            }
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        let spec = |features: Vec<TileFeature>, tilings: u32, hash_size: Option<u32>| {
            TileCoder::new(TileCodingSpec { features, tilings, hash_size }).unwrap_err()
        };
        let x = |lo: f64, hi: f64, tiles: u32| vec![feature("x", lo, hi, tiles)];
        let field_of = |e: TileCodingError| match e {
            TileCodingError::InvalidFeature { field, .. } => field,
            e => panic!("{e}"),
        };
        assert_eq!(field_of(spec(x(f64::NAN, 1.0, 2), 1, None)), "lo");
        assert_eq!(field_of(spec(x(f64::NEG_INFINITY, 1.0, 2), 1, None)), "lo");
        assert_eq!(field_of(spec(x(0.0, f64::NAN, 2), 1, None)), "hi");
        assert_eq!(field_of(spec(x(1.0, 1.0, 2), 1, None)), "hi");
        assert_eq!(field_of(spec(x(2.0, 1.0, 2), 1, None)), "hi");
        assert_eq!(field_of(spec(x(-1e308, 1e308, 2), 1, None)), "hi");
        assert_eq!(field_of(spec(x(0.0, 1.0, 0), 1, None)), "tiles");
        let e = spec(x(0.0, 1.0, 0), 1, None);
        assert!(e.to_string().contains("`x`") && e.to_string().contains("tiles"), "{e}");
        assert_eq!(spec(vec![], 1, None), TileCodingError::FeatureCount(0));
        let five = (0..5).map(|k| feature(&format!("f{k}"), 0.0, 1.0, 2)).collect();
        assert_eq!(spec(five, 1, None), TileCodingError::FeatureCount(5));
        let twice = vec![feature("x", 0.0, 1.0, 2), feature("x", 0.0, 1.0, 2)];
        assert!(matches!(spec(twice, 1, None), TileCodingError::InvalidName(_)));
        assert!(matches!(spec(vec![feature("", 0.0, 1.0, 2)], 1, None), TileCodingError::InvalidName(_)));
        for tilings in [0, 3, 6, 128] {
            assert_eq!(spec(x(0.0, 1.0, 2), tilings, None), TileCodingError::InvalidTilings(tilings));
        }
        assert_eq!(spec(x(0.0, 1.0, 2), 2, Some(0)), TileCodingError::InvalidHashSize(0));
        let big = (0..3).map(|k| feature(&format!("f{k}"), 0.0, 1.0, 1000)).collect::<Vec<_>>();
        assert!(matches!(spec(big.clone(), 8, None), TileCodingError::TooManyTiles(_)));
        // The same grid hashed is fine.
        assert_eq!(coder(big, 8, Some(4096)).n_indices(), 4096);
    }

    #[test]
    fn bad_states_and_buffers_are_errors_and_write_nothing() {
        let c = coder(vec![feature("omega", 0.0, 1.0, 4), feature("duration", 0.0, 1.0, 4)], 2, None);
        let mut out = [7u32; 2];
        assert_eq!(c.active_tiles(&[0.5], &mut out), Err(TileCodingError::StateLength { expected: 2, got: 1 }));
        let e = c.active_tiles(&[0.5, f64::NAN], &mut out).unwrap_err();
        assert!(matches!(e, TileCodingError::NonFiniteState { ref name, .. } if name == "duration"), "{e}");
        assert!(c.active_tiles(&[f64::INFINITY, 0.5], &mut out).is_err());
        assert_eq!(out, [7, 7]);
        assert_eq!(
            c.active_tiles(&[0.5, 0.5], &mut [0u32; 3]),
            Err(TileCodingError::BufferLength { expected: 2, got: 3 })
        );
    }

    #[test]
    fn serde_writes_the_spec_and_checks_it_on_read() {
        let c = coder(vec![feature("omega_dv", -0.5, 4.3, 8)], 8, Some(1000));
        let text = serde_json::to_string(&c).unwrap();
        assert_eq!(
            text,
            r#"{"features":[{"name":"omega_dv","lo":-0.5,"hi":4.3,"tiles":8}],"tilings":8,"hash_size":1000}"#
        );
        let back: TileCoder = serde_json::from_str(&text).unwrap();
        assert_eq!(back, c);
        assert!(serde_json::from_str::<TileCoder>(&text.replace("\"tilings\":8", "\"tilings\":7")).is_err());
        assert!(serde_json::from_str::<TileCoder>(&text.replace("\"tiles\":8", "\"tiles\":8,\"x\":1")).is_err());
        let dense: TileCoder = serde_json::from_str(&text.replace(",\"hash_size\":1000", "")).unwrap();
        assert_eq!(dense.n_indices(), 8 * 9);
    }

    #[test]
    fn a_spec_round_trips_through_postcard_with_and_without_hashing() {
        for hash_size in [None, Some(1000)] {
            let spec = TileCodingSpec { features: vec![feature("x", 0.0, 1.0, 4)], tilings: 2, hash_size };
            let bytes = postcard::to_allocvec(&spec).unwrap();
            assert_eq!(postcard::from_bytes::<TileCodingSpec>(&bytes).unwrap(), spec);
            let json = serde_json::to_string(&spec).unwrap();
            assert_eq!(json.contains("hash_size"), hash_size.is_some(), "{json}");
            assert_eq!(serde_json::from_str::<TileCodingSpec>(&json).unwrap(), spec);
        }
    }
}
