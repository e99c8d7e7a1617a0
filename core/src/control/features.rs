//! The state features the learning controller can read at a heel strike: what the robot
//! measures (the stance rate, a clock, the joint encoders), named, with unit and coding range.
//!
//! Every value is read from the walker's [`HeelStrike`] record (the impact the plant has just
//! resolved, with the legs already relabelled), never recomputed, so the table agent, the
//! linear agent and any host see the same numbers. Nominal values are those of the paper preset
//! (model notes §4); the ranges are the tile coder's (its edge tiles extend to infinity, so a
//! value outside only lands in the edge tile).

use crate::physics::walker::HeelStrike;
use serde::{de, Deserialize, Deserializer, Serialize, Serializer};

crate::coded_enum! {
    /// One measured input of the agent's state.
    pub enum Feature {
        /// ω_dv = q1'⁺ − ω*_st, rad/s: the paper's input (§III).
        OmegaDv = 0 => "omega_dv": "stance rate after the heel strike minus its nominal value, rad/s",
        /// The duration of the step that ended at this heel strike, s (a clock).
        StepDuration = 1 => "step_duration": "duration of the step that just ended, s",
        /// The new stance leg's angle from the vertical just after the impact, q1⁺, rad.
        StanceAngle = 2 => "stance_angle": "new stance leg angle q1 just after the heel strike, rad",
        /// The angle between the legs at the impact, ψ = q2⁺ − q1⁺, rad: with the stance angle it
        /// reveals a step's height from the joint encoders (model notes §7).
        InterLegAngle = 3 => "inter_leg_angle": "angle between the legs q2 - q1 at the heel strike, rad",
        /// The hip rate φ_r' = q1'⁺ − q2'⁺ just after the impact, rad/s.
        HipRate = 4 => "hip_rate": "hip rate q1' - q2' just after the heel strike, rad/s",
    }
}

impl Feature {
    /// SI unit of the feature's value.
    pub const fn unit(self) -> &'static str {
        match self {
            Self::OmegaDv | Self::HipRate => "rad/s",
            Self::StepDuration => "s",
            Self::StanceAngle | Self::InterLegAngle => "rad",
        }
    }

    /// The coding range `[lo, hi]` in the feature's unit, around the paper preset's nominal
    /// values (step 0.417 s, q1⁺ −0.202 rad, ψ 0.404 rad, hip rate 0.25 rad/s). ω_dv's range is
    /// the table's grid (`state_min`, `state_max`), passed in, so that one tiling of the table's
    /// bin width is the table.
    pub fn range(self, omega_grid: (f64, f64)) -> (f64, f64) {
        match self {
            Self::OmegaDv => omega_grid,
            // A pulsed step lasts ~0.17 s, a landing after 36 mm ~0.59 s.
            Self::StepDuration => (0.1, 0.9),
            Self::StanceAngle => (-0.5, 0.0),
            Self::InterLegAngle => (0.0, 0.8),
            Self::HipRate => (-2.0, 2.0),
        }
    }
}

/// What the walker measured at one heel strike, in SI units: the values the features read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// ω_dv, rad/s.
    pub omega_dv: f64,
    /// Duration of the step that just ended, s.
    pub step_duration: f64,
    /// New stance leg angle q1⁺, rad.
    pub stance_angle: f64,
    /// Inter-leg angle q2⁺ − q1⁺, rad.
    pub inter_leg_angle: f64,
    /// Hip rate q1'⁺ − q2'⁺, rad/s.
    pub hip_rate: f64,
}

impl Measured {
    /// The measurements of `strike`, with `omega_star` the nominal stance rate ω*_st, rad/s.
    pub fn of(strike: &HeelStrike, omega_star: f64) -> Self {
        let post = &strike.post;
        Self {
            omega_dv: post.q1d - omega_star,
            step_duration: strike.step_duration,
            stance_angle: post.q1,
            inter_leg_angle: post.q2 - post.q1,
            hip_rate: post.hip_rate(),
        }
    }

    /// The value of `feature`, in its unit.
    pub fn get(&self, feature: Feature) -> f64 {
        match feature {
            Feature::OmegaDv => self.omega_dv,
            Feature::StepDuration => self.step_duration,
            Feature::StanceAngle => self.stance_angle,
            Feature::InterLegAngle => self.inter_leg_angle,
            Feature::HipRate => self.hip_rate,
        }
    }
}

/// A set of features, kept in code order (the order of the state vector). A bit set, so that
/// the learning parameters stay `Copy`; serde writes it as the list of names
/// (`["omega_dv","step_duration"]`) and refuses unknown or repeated names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FeatureSet(u8);

impl FeatureSet {
    /// No feature (invalid for an agent; validation refuses it).
    pub const EMPTY: Self = Self(0);

    /// The set of `features` (repeats count once).
    pub fn of(features: &[Feature]) -> Self {
        Self(features.iter().fold(0, |bits, f| bits | Self::bit(*f)))
    }

    const fn bit(f: Feature) -> u8 {
        1 << f.code()
    }

    /// Whether `f` is in the set.
    pub fn contains(self, f: Feature) -> bool {
        self.0 & Self::bit(f) != 0
    }

    /// Number of features.
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The features, in code order.
    pub fn iter(self) -> impl Iterator<Item = Feature> {
        Feature::ALL.into_iter().filter(move |f| self.contains(*f))
    }

    /// The names joined by `,` (for errors and help texts).
    pub fn names(self) -> String {
        self.iter().map(Feature::name).collect::<Vec<_>>().join(",")
    }
}

impl Serialize for FeatureSet {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // A list of known length: postcard (the wasm snapshot) needs the length up front.
        serializer.collect_seq(self.iter().collect::<Vec<_>>())
    }
}

impl<'de> Deserialize<'de> for FeatureSet {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let list = Vec::<Feature>::deserialize(deserializer)?;
        let set = Self::of(&list);
        if set.len() != list.len() {
            return Err(de::Error::custom("a feature is listed twice"));
        }
        Ok(set)
    }
}

/// A heel strike at `time` on the flat floor with the state `post` before and after (tests).
#[cfg(test)]
pub(crate) fn heel_strike_at(time: f64, post: crate::physics::dynamics::Joint) -> HeelStrike {
    HeelStrike {
        time,
        step: 1,
        pre: post,
        post,
        hip: [0.0; 2],
        contact: [0.0; 2],
        drop: 0.0,
        step_length: 0.16,
        step_duration: 0.4,
        hip_work: (0.0, 0.0),
        scuff_depth: 0.0,
        impulse: [0.0, 1.0],
        friction_needed: 0.1,
        push_off: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::dynamics::Joint;

    #[test]
    fn measurements_are_read_from_the_heel_strike_record() {
        let post = Joint { q1: -0.2, q2: 0.25, q1d: 1.5, q2d: 1.1 };
        let strike = HeelStrike { step: 3, step_duration: 0.43, ..heel_strike_at(1.0, post) };
        let m = Measured::of(&strike, 1.25);
        assert_eq!(m.omega_dv, 1.5 - 1.25);
        assert_eq!(m.step_duration, 0.43);
        assert_eq!(m.stance_angle, -0.2);
        assert_eq!(m.inter_leg_angle, 0.25 - -0.2);
        assert_eq!(m.hip_rate, 1.5 - 1.1);
        assert_eq!(Feature::ALL.map(|f| m.get(f)), [m.omega_dv, 0.43, -0.2, 0.45, 1.5 - 1.1]);
        for f in Feature::ALL {
            let (lo, hi) = f.range((-2.0, 2.0));
            assert!(lo < hi && !f.unit().is_empty(), "{f:?}");
        }
    }

    #[test]
    fn a_feature_set_is_a_list_of_names_in_code_order() {
        let set: FeatureSet = serde_json::from_str(r#"["inter_leg_angle","omega_dv"]"#).unwrap();
        assert_eq!(set.iter().collect::<Vec<_>>(), [Feature::OmegaDv, Feature::InterLegAngle]);
        assert_eq!(serde_json::to_string(&set).unwrap(), r#"["omega_dv","inter_leg_angle"]"#);
        assert_eq!(set.names(), "omega_dv,inter_leg_angle");
        assert!(serde_json::from_str::<FeatureSet>(r#"["omega_dv","omega_dv"]"#).is_err());
        let e = serde_json::from_str::<FeatureSet>(r#"["knee"]"#).unwrap_err().to_string();
        assert!(e.contains("knee"), "{e}");
        assert!(serde_json::from_str::<FeatureSet>("[]").unwrap().is_empty());
        let all = FeatureSet::of(&Feature::ALL);
        assert_eq!(all.len(), 5);
        let bytes = postcard::to_allocvec(&all).unwrap();
        assert_eq!(postcard::from_bytes::<FeatureSet>(&bytes).unwrap(), all);
    }
}
