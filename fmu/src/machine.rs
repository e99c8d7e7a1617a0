//! The Co-Simulation state machine both versions share: the instance's states and the shape of
//! a version's table saying in which states each function may be called (bit masks, as the
//! Reference FMUs do). The tables themselves are [`crate::fmi2::machine`] and [`crate::fmi3::machine`].

biped_core::coded_enum! {
    /// State of an FMU instance (FMI 2.0 Co-Simulation state machine); its name is the one in log
    /// messages and the documentation.
    pub enum State {
        /// After fmi2Instantiate or fmi2Reset: parameters may be set.
        Instantiated = 0 => "Instantiated": "after instantiation or reset: parameters may be set",
        /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
        InitializationMode = 1 => "InitializationMode": "between entering and leaving initialization mode",
        /// Ready for fmi2DoStep.
        StepComplete = 2 => "StepComplete": "ready for the next step",
        /// fmi2DoStep returned fmi2Discard (a fall with stop_on_fall): values can be read, no more steps.
        StepFailed = 3 => "StepFailed": "a step was discarded: values can be read, no more steps",
        /// A step was cancelled (never reached: this FMU has no asynchronous steps).
        StepCanceled = 4 => "StepCanceled": "a step was cancelled (never reached)",
        /// After fmi2Terminate.
        Terminated = 5 => "Terminated": "after termination",
        /// A model computation failed (fmi2Error from fmi2DoStep): only reading, reset, free, state set.
        Error = 6 => "Error": "a model computation failed: only reading, reset, free, state set",
        /// An internal panic: only fmi2FreeInstance.
        Fatal = 7 => "Fatal": "an internal panic: only freeing the instance",
    }
}

impl State {
    /// The state's bit in an allowed-states mask.
    pub const fn bit(self) -> u16 {
        1 << self as u16
    }
}

/// The states' bits, for both versions' tables.
pub(crate) mod bits {
    use super::State;

    pub const INST: u16 = State::Instantiated.bit();
    pub const INIT: u16 = State::InitializationMode.bit();
    pub const DONE: u16 = State::StepComplete.bit();
    pub const FAIL: u16 = State::StepFailed.bit();
    pub const CANC: u16 = State::StepCanceled.bit();
    pub const TERM: u16 = State::Terminated.bit();
    pub const ERR: u16 = State::Error.bit();
    pub const FATAL: u16 = State::Fatal.bit();
    /// States in which values can be written (which variables: see `Instance::set_*`).
    pub const WRITABLE: u16 = INST | INIT | DONE;
}

/// One row of a call table ([`crate::fmi2::machine::CALL_TABLE`] or
/// [`crate::fmi3::machine::CALL_TABLE`], which depend on this module, not the other way round).
#[derive(Debug, Clone, Copy)]
pub struct CallRule<C> {
    /// The function.
    pub call: C,
    /// Its C name.
    pub name: &'static str,
    /// States in which it may be called (bit mask of [`State::bit`]).
    pub allowed: u16,
    /// Why a call in another state is illegal (shown in the log).
    pub note: &'static str,
}

/// A row of a call table: `call_rule!("fmi2", DoStep, mask, note)` names the function `fmi2DoStep`.
macro_rules! call_rule {
    ($prefix:literal, $call:ident, $mask:expr, $note:expr) => {
        $crate::machine::CallRule {
            call: Call::$call,
            name: concat!($prefix, stringify!($call)),
            allowed: $mask,
            note: $note,
        }
    };
}
pub(crate) use call_rule;

/// A version's functions and THE table of their allowed states, written as groups
/// `mask, note => Function, ...;`: it declares the enum `Call` in the table's order and
/// `CALL_TABLE`, so that `CALL_TABLE[call as usize]` is the row of `call` by construction.
macro_rules! call_table {
    ($(#[$meta:meta])* $prefix:literal; $($mask:expr, $note:expr => $($call:ident),+;)+) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[allow(missing_docs)]
        pub enum Call {
            $($($call,)+)+
        }

        /// THE table of allowed states, one row per function in the order of [`Call`].
        pub static CALL_TABLE: [$crate::machine::CallRule<Call>; [$($(stringify!($call)),+),+].len()] =
            [$($($crate::machine::call_rule!($prefix, $call, $mask, $note)),+),+];
    };
}
pub(crate) use call_table;

/// The functions of one FMI version and its table of allowed states (the exported functions'
/// guard asks it; the documentation lists it).
pub trait CallTable: Copy + 'static {
    /// The table's row of this function.
    fn rule(self) -> &'static CallRule<Self>;

    /// The version's name of an instance state (in messages and the documentation).
    fn state_name(state: State) -> &'static str;

    /// The C name of the function.
    fn name(self) -> &'static str {
        self.rule().name
    }

    /// Whether the function may be called in `state`.
    fn allowed(self, state: State) -> bool {
        self.rule().allowed & state.bit() != 0
    }

    /// The log message for a call in `state` where it is not allowed; `None` where it is.
    fn refusal(self, state: State) -> Option<String> {
        let r = self.rule();
        (!self.allowed(state)).then(|| illegal_message(r.name, r.allowed, r.note, state, Self::state_name))
    }
}

/// Names (given by `name`) of the states in `mask`.
pub fn names_of(mask: u16, name: fn(State) -> &'static str) -> Vec<&'static str> {
    State::ALL.iter().filter(|s| mask & s.bit() != 0).map(|s| name(*s)).collect()
}

/// The log message for an illegal call of `function` in `state`: where it may be called
/// (`allowed`, states named by `name`) and why (`note`). Shared by the FMI 2.0 and 3.0 tables.
pub fn illegal_message(
    function: &str,
    allowed: u16,
    note: &str,
    state: State,
    name: fn(State) -> &'static str,
) -> String {
    let allowed = names_of(allowed, name);
    let where_ = if allowed.is_empty() { "in no state".to_string() } else { format!("in {}", allowed.join(", ")) };
    let note = if note.is_empty() { String::new() } else { format!("; {note}") };
    format!("{function} is not allowed in state {}: it may only be called {where_}{note}", name(state))
}

/// The rows of `table` as (function, states it is allowed in, note), for the documentation.
pub fn table_rows<C: CallTable>(
    table: &[CallRule<C>],
) -> impl Iterator<Item = (&'static str, String, &'static str)> + '_ {
    table.iter().map(|r| {
        let states = names_of(r.allowed, C::state_name);
        let states = if states.is_empty() { "never".to_string() } else { states.join(", ") };
        (r.name, states, r.note)
    })
}

/// Checks that `table` is indexed by its calls (each row sits at `call as usize`).
#[cfg(test)]
pub(crate) fn assert_indexed<C: CallTable>(table: &'static [CallRule<C>]) {
    for r in table {
        assert!(std::ptr::eq(r.call.rule(), r), "{} is not at its own index", r.name);
    }
}

#[cfg(test)]
mod tests {
    use super::State;

    /// The FMU's states keep the coded-enum convention of the core's vocabulary (codes from 0,
    /// names round-trip); their codes are what FMU states store.
    #[test]
    fn the_states_keep_the_vocabulary_convention() {
        let problems = biped_core::util::coded::vocabulary_problems::<State>();
        assert!(problems.is_empty(), "{problems:#?}");
    }
}
