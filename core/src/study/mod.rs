//! Research code: the paper's experiments and analyses (stability maps, learning curves,
//! tolerances, the endurance run) and the learning study beyond them: variants of the paper's
//! open learning choices, training protocols and presets, judged by what the paper promises
//! (greedy trials without falls, every step-down from 1 to 40 mm overcome, the test scenario
//! walked), and the policy the products ship. The CLI and the build tasks use it; the adapters
//! do not.

pub mod analysis;
pub mod beyond;
pub mod endurance;
pub mod experiments;
pub mod pulse;
pub mod shipping;
pub mod terrain;
pub mod variants;

pub use pulse::{keeps_promises, promises_of, pulse_bound, KnownPromises, PulseBound, PulseCheck};
pub use shipping::{ship_by_promises, ship_from, shipped_policy, shipped_variant, ShippedPolicy};
pub use variants::{
    evaluate, experiment, judge, recommend, study_variants, variant, Protocol, StudyVariant, VariantResult,
    PROMISE_HEIGHT,
};
