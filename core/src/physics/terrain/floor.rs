//! The floor along the walk: sorted segments, each a straight piece with its own start, rise
//! and slope, and the lookups the walker needs (height, line, rising faces) in O(log n).

use super::{FloorError, StepDown};
use crate::physics::params::ParamError;
use crate::util::spec::{self as table, ParamSpec};
use serde::{Deserialize, Serialize};

/// One straight piece of floor, from `start` to the next segment's start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// Where the segment starts along the walk (slope-frame x), m; a point exactly at `start`
    /// still belongs to the segment before (as an edge of today's step-downs did).
    pub start: f64,
    /// Height step at `start` relative to where the floor before ends, m (> 0 a step-up, < 0 a
    /// step-down; a step-up leaves a vertical face).
    pub rise: f64,
    /// Slope relative to `walker.slope`, rad, positive downhill (the floor falls as x grows).
    pub slope: f64,
}

/// A segment's floor as a line of the slope frame: through (`x`, `y`) with `slope`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorLine {
    /// A point's x on the line (the segment's start), m.
    pub x: f64,
    /// The floor height at `x`, just beyond any step, m.
    pub y: f64,
    /// Slope relative to the slope frame, rad, positive downhill.
    pub slope: f64,
    tan: f64,
}

impl FloorLine {
    /// The floor before the first segment: height 0, level.
    pub const BASE: Self = Self { x: 0.0, y: 0.0, slope: 0.0, tan: 0.0 };

    fn new(x: f64, y: f64, slope: f64) -> Self {
        Self { x, y, slope, tan: libm::tan(slope) }
    }

    /// Height of the line at `x`, m (a level line gives `y` exactly, whatever `x`).
    #[inline]
    pub fn height_at(&self, x: f64) -> f64 {
        if self.slope == 0.0 {
            self.y
        } else {
            self.y - self.tan * (x - self.x)
        }
    }

    /// The line's unit normal (pointing up, out of the floor) in the slope frame.
    pub fn normal(&self) -> [f64; 2] {
        let (s, c) = libm::sincos(self.slope);
        [s, c]
    }
}

/// The floor: level at height 0 before the first segment, then each segment's line. The lines
/// are derived from the segments (and rebuilt, never serialized).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Terrain {
    segments: Vec<Segment>,
    lines: Vec<FloorLine>,
}

impl Terrain {
    /// A flat floor.
    pub fn flat() -> Self {
        Self::default()
    }

    /// A floor with the given step-downs (any order; equal positions add up); each must be
    /// finite with height ≥ 0. This is the configuration's (`SimConfig::terrain`) floor.
    pub fn new(mut edges: Vec<StepDown>) -> Result<Self, ParamError> {
        for e in &edges {
            table::STEP_DOWN_POSITION.check(e.position)?;
            table::STEP_DOWN_HEIGHT.check(e.height)?;
        }
        edges.sort_by(|a, b| a.position.total_cmp(&b.position));
        let mut t = Self::flat();
        for e in edges {
            t.insert(e);
        }
        Ok(t)
    }

    /// A floor of `segments`, which must be sorted by strictly increasing `start`, each field in
    /// its range (see [`crate::util::spec::SEGMENT_RISE`] etc.), at most
    /// [`table::MAX_FLOOR_SEGMENTS`] of them; the error names the first bad field.
    pub fn from_segments(segments: Vec<Segment>) -> Result<Self, FloorError> {
        if segments.len() > table::MAX_FLOOR_SEGMENTS {
            return Err(FloorError::TooManySegments { limit: table::MAX_FLOOR_SEGMENTS });
        }
        for (i, s) in segments.iter().enumerate() {
            let field = |spec: &ParamSpec, v: f64| spec.check(v).map_err(|e| FloorError::field(i, e));
            field(&table::SEGMENT_START, s.start)?;
            field(&table::SEGMENT_RISE, s.rise)?;
            field(&table::SEGMENT_SLOPE, s.slope)?;
            if i > 0 && s.start <= segments[i - 1].start {
                let rule = if s.start == segments[i - 1].start {
                    "overlaps the segment before: starts must increase strictly".to_string()
                } else {
                    format!("is before the segment before's start {}: segments must be sorted", segments[i - 1].start)
                };
                return Err(FloorError::Field { field: format!("segments[{i}].start"), value: s.start, rule });
            }
        }
        let mut t = Self { segments, lines: Vec::new() };
        t.rebuild_lines(0);
        if let Some(i) = t.lines.iter().position(|l| !l.y.is_finite()) {
            let rule = "gives a non-finite floor height (too far along a slope)".to_string();
            return Err(FloorError::Field { field: format!("segments[{i}].start"), value: t.segments[i].start, rule });
        }
        Ok(t)
    }

    /// The segments, sorted by start.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The steps as step-downs (position, how much lower beyond it; < 0 for a step-up), sorted:
    /// the view of the floor that predates segments (slopes are not shown).
    pub fn edges(&self) -> Vec<StepDown> {
        self.segments.iter().map(|s| StepDown { position: s.start, height: -s.rise }).collect()
    }

    /// Adds a step-down at `edge.position` (a new segment that continues the slope there; at an
    /// existing start the rises add up).
    pub fn insert(&mut self, edge: StepDown) {
        let at = self.segments.partition_point(|s| s.start < edge.position);
        if self.segments.get(at).is_some_and(|s| s.start == edge.position) {
            self.segments[at].rise += -edge.height;
        } else {
            let slope = self.line_before(at).slope;
            self.segments.insert(at, Segment { start: edge.position, rise: -edge.height, slope });
            self.lines.insert(at, FloorLine::BASE);
        }
        self.rebuild_lines(at);
    }

    /// Recomputes the lines from segment `from` on (each starts where the one before ends,
    /// plus its rise; accumulated in order, so level step-downs sum exactly as they always did).
    fn rebuild_lines(&mut self, from: usize) {
        self.lines.resize(self.segments.len(), FloorLine::BASE);
        for i in from..self.segments.len() {
            let s = self.segments[i];
            let end = self.line_before(i).height_at(s.start);
            self.lines[i] = FloorLine::new(s.start, end + s.rise, s.slope);
        }
    }

    /// Index of the segment under `x` (`None` before the first), by binary search.
    #[inline]
    pub fn segment_at(&self, x: f64) -> Option<usize> {
        self.segments.partition_point(|s| s.start < x).checked_sub(1)
    }

    /// The floor line under `x`.
    #[inline]
    pub fn line_at(&self, x: f64) -> FloorLine {
        self.segment_at(x).map_or(FloorLine::BASE, |i| self.lines[i])
    }

    /// The line of segment `i` (the base line for `i` past the end is never asked for).
    pub fn line(&self, i: usize) -> FloorLine {
        self.lines.get(i).copied().unwrap_or(FloorLine::BASE)
    }

    /// The line of the segment before segment `i` (the base line for the first).
    pub fn line_before(&self, i: usize) -> FloorLine {
        i.checked_sub(1).map_or(FloorLine::BASE, |j| self.lines[j])
    }

    /// Floor height at `x`, m (0 before the first segment).
    #[inline]
    pub fn height_at(&self, x: f64) -> f64 {
        self.line_at(x).height_at(x)
    }

    /// The segments whose start a point moving forward from `xa` to `xb` passes and whose
    /// rise is > 0 (a face standing in the way), in order.
    pub fn rising_faces(&self, xa: f64, xb: f64) -> impl Iterator<Item = usize> + '_ {
        let lo = self.segments.partition_point(|s| s.start < xa);
        let hi = if xb > xa { self.segments.partition_point(|s| s.start < xb) } else { lo };
        (lo..hi).filter(|&i| self.segments[i].rise > 0.0)
    }

    /// Whether any segment is sloped (the walker then needs its general contact geometry).
    pub fn has_slopes(&self) -> bool {
        self.segments.iter().any(|s| s.slope != 0.0)
    }

    /// The largest |slope| of any segment, rad.
    pub fn max_abs_slope(&self) -> f64 {
        self.segments.iter().fold(0.0, |m: f64, s| m.max(s.slope.abs()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heights_accumulate_past_each_edge() {
        let t = Terrain::new(vec![StepDown { position: 2.0, height: 0.02 }, StepDown { position: 1.0, height: 0.01 }])
            .unwrap();
        assert_eq!(t.height_at(0.5), 0.0);
        assert_eq!(t.height_at(1.0), 0.0, "an edge belongs to the floor before it");
        assert_eq!(t.height_at(1.5), -0.01);
        assert!((t.height_at(2.5) + 0.03).abs() < 1e-15);
    }

    #[test]
    fn bad_step_downs_are_rejected_by_name() {
        let e = Terrain::new(vec![StepDown { position: f64::NAN, height: 0.01 }]).unwrap_err();
        assert_eq!(e.name, "step_down.position");
        let e = Terrain::new(vec![StepDown { position: 1.0, height: -0.01 }]).unwrap_err();
        assert_eq!(e.name, "step_down.height");
    }

    #[test]
    fn a_ramp_falls_by_its_slope_and_a_step_inserted_on_it_keeps_the_slope() {
        let mut t = Terrain::from_segments(vec![Segment { start: 0.0, rise: 0.0, slope: 0.1 }]).unwrap();
        let tan = libm::tan(0.1);
        assert!((t.height_at(1.0) + tan).abs() < 1e-15);
        t.insert(StepDown { position: 0.5, height: 0.01 });
        assert_eq!(t.segments()[1].slope, 0.1);
        assert!((t.height_at(1.0) + tan + 0.01).abs() < 1e-15);
        assert_eq!(t.edges()[1], StepDown { position: 0.5, height: 0.01 });
    }
}
