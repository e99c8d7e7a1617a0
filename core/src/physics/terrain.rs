//! Floor profile: a flat floor with step-downs (edges where the floor drops).

use crate::physics::params::ParamError;
use crate::util::spec as table;
use serde::{Deserialize, Serialize};

/// One step-down: beyond `position` the floor is `height` lower.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepDown {
    /// Position of the edge along the walk (slope frame x), m.
    pub position: f64,
    /// How much lower the floor is beyond the edge, m (≥ 0).
    pub height: f64,
}

/// A floor made of step-downs, sorted by position; the floor height at x = 0 is 0.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Terrain {
    edges: Vec<StepDown>,
}

impl Terrain {
    /// A flat floor.
    pub fn flat() -> Self {
        Self::default()
    }

    /// A floor with the given step-downs (any order); each must be finite with height ≥ 0.
    pub fn new(mut edges: Vec<StepDown>) -> Result<Self, ParamError> {
        for e in &edges {
            table::STEP_DOWN_POSITION.check(e.position)?;
            table::STEP_DOWN_HEIGHT.check(e.height)?;
        }
        edges.sort_by(|a, b| a.position.total_cmp(&b.position));
        Ok(Self { edges })
    }

    /// The step-downs, sorted by position.
    pub fn edges(&self) -> &[StepDown] {
        &self.edges
    }

    /// Adds a step-down (kept sorted).
    pub fn insert(&mut self, edge: StepDown) {
        let at = self.edges.partition_point(|e| e.position <= edge.position);
        self.edges.insert(at, edge);
    }

    /// Floor height at `x`, m (0 before the first edge; an edge belongs to the lower side).
    pub fn height_at(&self, x: f64) -> f64 {
        let mut h = 0.0;
        for e in &self.edges {
            if e.position < x {
                h -= e.height;
            } else {
                break;
            }
        }
        h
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
}
