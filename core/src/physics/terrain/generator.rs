//! Random rough floors from named distributions, seeded: the same seed gives the same floor
//! bit for bit on every target (the project's one portable generator, Xoshiro256++, and
//! [`crate::util::draw::uniform01`]; a draw is `low + (high − low)·u`, exact IEEE arithmetic).
//!
//! Draw order, per segment from the first: its length, its rise, its slope (three `next_u64`).
//! A distribution with `low == high` still draws, so changing one range never shifts the others.

use super::{FloorError, Segment, Terrain};
use crate::util::draw::uniform01;
use crate::util::spec::{self as table, ParamSpec, MAX_FLOOR_SEGMENTS};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// A uniform distribution on [`low`, `high`] (the unit is its use's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Uniform {
    /// Lower end.
    pub low: f64,
    /// Upper end (≥ `low`).
    pub high: f64,
}

impl Uniform {
    /// The symmetric range ±`half`.
    pub fn symmetric(half: f64) -> Self {
        Self { low: -half, high: half }
    }

    fn draw(&self, rng: &mut Xoshiro256PlusPlus) -> f64 {
        self.low + (self.high - self.low) * uniform01(rng)
    }

    fn check(&self, name: &str, spec: &ParamSpec) -> Result<(), FloorError> {
        for (end, v) in [("low", self.low), ("high", self.high)] {
            spec.check(v).map_err(|e| FloorError::Field {
                field: format!("{name}.{end}"),
                value: v,
                rule: e.rule.into_owned(),
            })?;
        }
        if self.high < self.low {
            let rule = format!("must be ≥ {name}.low = {}", self.low);
            return Err(FloorError::Field { field: format!("{name}.high"), value: self.high, rule });
        }
        Ok(())
    }
}

/// The distributions of a rough floor: from `start` over `length` metres, segments whose
/// lengths, rises and slopes are drawn independently.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughFloor {
    /// Where the first segment starts, m (the floor before it is level at height 0).
    pub start: f64,
    /// How far the segments reach beyond `start`, m.
    pub length: f64,
    /// Segment lengths, m (`low` > 0).
    pub segment_length: Uniform,
    /// Step at each segment's start, m (e.g. ±h).
    pub rise: Uniform,
    /// Each segment's slope relative to `walker.slope`, rad (e.g. ±s).
    pub slope: Uniform,
}

impl RoughFloor {
    /// Steps uniform in ±`h` m every `a`–`b` m, slopes uniform in ±`s` rad, over `length` m from
    /// `start`.
    pub fn new(start: f64, length: f64, h: f64, (a, b): (f64, f64), s: f64) -> Self {
        Self {
            start,
            length,
            segment_length: Uniform { low: a, high: b },
            rise: Uniform::symmetric(h),
            slope: Uniform::symmetric(s),
        }
    }

    /// Checks the ranges, and that the floor stays within [`MAX_FLOOR_SEGMENTS`].
    pub fn validate(&self) -> Result<(), FloorError> {
        let finite = |field: &str, v: f64, ok: bool, rule: &str| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(FloorError::Field { field: field.into(), value: v, rule: rule.into() })
            }
        };
        finite("start", self.start, true, "must be finite")?;
        finite("length", self.length, self.length >= 0.0, "must be finite and ≥ 0 m")?;
        finite("segment_length.low", self.segment_length.low, self.segment_length.low > 0.0, "must be > 0 m")?;
        self.segment_length.check("segment_length", &table::SEGMENT_START)?;
        self.rise.check("rise", &table::SEGMENT_RISE)?;
        self.slope.check("slope", &table::SEGMENT_SLOPE)?;
        if self.length / self.segment_length.low > MAX_FLOOR_SEGMENTS as f64 {
            return Err(FloorError::TooManySegments { limit: MAX_FLOOR_SEGMENTS });
        }
        Ok(())
    }

    /// The floor drawn with `seed` (see the module docs for the draw order).
    pub fn generate(&self, seed: u64) -> Result<Terrain, FloorError> {
        self.validate()?;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let end = self.start + self.length;
        let mut segments = Vec::new();
        let mut x = self.start;
        while x < end {
            let len = self.segment_length.draw(&mut rng);
            let rise = self.rise.draw(&mut rng);
            let slope = self.slope.draw(&mut rng);
            segments.push(Segment { start: x, rise, slope });
            // Far along the walk a length may be below x's resolution (x + len == x): the count,
            // not the distance, then bounds the loop.
            if segments.len() > MAX_FLOOR_SEGMENTS {
                return Err(FloorError::TooManySegments { limit: MAX_FLOOR_SEGMENTS });
            }
            x += len;
        }
        Terrain::from_segments(segments)
    }
}
