//! The stance frame: the walker's equations hold in the frame of the segment its stance foot
//! rolls on, the slope frame turned by that segment's slope σ about the slope frame's origin.
//! A point's stance-frame coordinates (x_s, y_s) are the slope frame's
//! (x cos σ − y sin σ, x sin σ + y cos σ); angles from the stance normal are the slope frame's
//! minus σ. With σ = 0 every conversion is the identity, bit for bit (no arithmetic at all).

use crate::physics::dynamics::Vec2;

/// A rotation by a segment's slope σ (rad), with its sine and cosine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Frame {
    pub(super) slope: f64,
    sin: f64,
    cos: f64,
}

impl Frame {
    pub(super) fn new(slope: f64) -> Self {
        let (sin, cos) = libm::sincos(slope);
        Self { slope, sin, cos }
    }

    /// Whether the frame is the slope frame itself.
    #[inline]
    pub(super) fn is_level(&self) -> bool {
        self.slope == 0.0
    }

    /// A stance-frame point or vector in the slope frame.
    #[inline]
    pub(super) fn slope_of(&self, p: Vec2) -> Vec2 {
        if self.is_level() {
            p
        } else {
            [self.cos * p[0] + self.sin * p[1], -self.sin * p[0] + self.cos * p[1]]
        }
    }

    /// A slope-frame point or vector in this frame.
    #[inline]
    pub(super) fn stance_of(&self, p: Vec2) -> Vec2 {
        if self.is_level() {
            p
        } else {
            [self.cos * p[0] - self.sin * p[1], self.sin * p[0] + self.cos * p[1]]
        }
    }
}
