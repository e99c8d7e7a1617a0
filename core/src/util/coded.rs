//! Coded enums: one declaration gives an enum its list of values, its stable integer codes, its
//! names (which are also its serde names) and a human description of each value.
//!
//! # The code convention
//!
//! - A value's code is its Rust discriminant, written beside it in the declaration
//!   (`Pd = 0 => "pd": "…"`), an `i32` (FMI's Integer; FMI 3.0 reads it as Int64). rustc
//!   rejects two values with one code.
//! - Codes count up by one in declaration order, from 0.
//! - An enum that an output may report as absent ("no failure yet") declares `(none = "…")` after its name:
//!   code 0 is then that absence and its values count from 1.
//! - Codes, once published (FMU variables, wasm, Python), never change; a new value takes the
//!   next free code.
//!
//! `core/tests/vocabulary.rs` checks every coded enum against these rules.
//!
//! # Why a small macro and not `strum` + `num_enum`
//!
//! Those derives give the tables, but each takes its names from its own attribute
//! (`#[strum(serialize_all = …)]` beside `#[serde(rename_all = …)]`), so a value can again carry
//! two names — the bug this module exists to remove (`Protocol::Millimetres` was "every-mm"
//! by `name()` and "millimetres" by serde). Here the one string literal becomes both `name()`
//! and `#[serde(rename)]`, and the same declaration carries the description the CLI, the web
//! page and the model descriptions show. It is 100 lines with no proc-macro dependency.

/// What every coded enum offers; implemented by [`coded_enum!`] only.
pub trait Coded: Copy + Eq + std::fmt::Debug + 'static {
    /// The type's name (the FMI `SimpleType` / `EnumerationType` name).
    const TYPE_NAME: &'static str;
    /// The name of code 0 when code 0 means "none" (see the module docs), else `None`.
    const NONE: Option<&'static str>;
    /// Every value, in code order.
    fn all() -> &'static [Self];
    /// The stable integer code.
    fn code(self) -> i32;
    /// The one name (also the serde name).
    fn name(self) -> &'static str;
    /// A short human description ("fell forward").
    fn description(self) -> &'static str;

    /// The value of a code, if any value has it.
    fn from_code(code: i64) -> Option<Self> {
        Self::all().iter().copied().find(|v| i64::from(v.code()) == code)
    }

    /// The value of a name, if any value has it (exact, case-sensitive).
    fn from_name(name: &str) -> Option<Self> {
        Self::all().iter().copied().find(|v| v.name() == name)
    }

    /// The code of an optional value: 0 for `None` (only for enums that declare `none`).
    fn code_of(value: Option<Self>) -> i32 {
        value.map_or(0, Self::code)
    }

    /// Every name, in code order, joined by `sep` (for help texts and errors).
    fn names(sep: &str) -> String {
        Self::all().iter().map(|v| v.name()).collect::<Vec<_>>().join(sep)
    }
}

/// Declares a coded enum (see the [module docs](self) for the convention):
///
/// ```
/// biped_core::coded_enum! {
///     /// How a door stands.
///     #[derive(Default)]
///     pub enum Door (none = "unknown") {
///         /// Shut.
///         #[default]
///         Shut = 1 => "shut": "the door is shut",
///         /// Open.
///         Open = 2 => "open": "the door is open",
///     }
/// }
/// use biped_core::util::coded::Coded;
/// assert_eq!(Door::from_name("open"), Some(Door::Open));
/// assert_eq!(Door::code_of(None), 0);
/// ```
///
/// The enum gets `Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize` (the caller's
/// crate needs `serde`), inherent `ALL`, `code`, `name`, `description`, `from_code`, `from_name`
/// (so callers need not import [`Coded`]), and the [`Coded`] impl.
#[macro_export]
macro_rules! coded_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $ty:ident $((none = $none:literal))? {
            $(
                $(#[$vmeta:meta])*
                $variant:ident = $code:literal => $name:literal : $description:literal
            ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, ::serde::Serialize, ::serde::Deserialize)]
        #[repr(i32)]
        $vis enum $ty {
            $(
                $(#[$vmeta])*
                #[serde(rename = $name)]
                $variant = $code,
            )+
        }

        impl $ty {
            /// Every value, in code order.
            pub const ALL: [Self; [$(stringify!($variant)),+].len()] = [$(Self::$variant),+];

            /// The stable integer code (see `biped_core::util::coded`).
            pub const fn code(self) -> i32 {
                self as i32
            }

            /// The one name, also the serde name.
            pub const fn name(self) -> &'static str {
                match self {
                    $(Self::$variant => $name,)+
                }
            }

            /// A short human description.
            pub const fn description(self) -> &'static str {
                match self {
                    $(Self::$variant => $description,)+
                }
            }

            /// The value of a code.
            pub fn from_code(code: i64) -> Option<Self> {
                <Self as $crate::util::coded::Coded>::from_code(code)
            }

            /// The value of a name.
            pub fn from_name(name: &str) -> Option<Self> {
                <Self as $crate::util::coded::Coded>::from_name(name)
            }

            /// The code of an optional value (0: none).
            pub fn code_of(value: Option<Self>) -> i32 {
                value.map_or(0, Self::code)
            }
        }

        impl $crate::util::coded::Coded for $ty {
            const TYPE_NAME: &'static str = stringify!($ty);
            const NONE: Option<&'static str> = $crate::coded_enum!(@none $($none)?);

            fn all() -> &'static [Self] {
                &Self::ALL
            }

            fn code(self) -> i32 {
                self as i32
            }

            fn name(self) -> &'static str {
                $ty::name(self)
            }

            fn description(self) -> &'static str {
                $ty::description(self)
            }
        }
    };
    (@none) => { None };
    (@none $none:literal) => { Some($none) };
}

/// What breaks the convention of the [module docs](self) in `T`'s declaration, one line per
/// problem (empty: none): codes consecutive from 0 (from 1 with a `none`), every code and name
/// found again by `from_code` / `from_name`, names unique, non-empty and equal to the serde
/// names in both directions, no value taking the `none` name, and no value at codes outside.
pub fn vocabulary_problems<T>() -> Vec<String>
where
    T: Coded + serde::Serialize + serde::de::DeserializeOwned,
{
    let mut problems = Vec::new();
    let first = i32::from(T::NONE.is_some());
    for (i, &v) in T::all().iter().enumerate() {
        let expected = first + i32::try_from(i).unwrap_or(i32::MAX);
        if v.code() != expected {
            problems.push(format!("{}::{v:?} has code {}, the convention gives {expected}", T::TYPE_NAME, v.code()));
        }
        if T::from_code(i64::from(v.code())) != Some(v) || T::from_name(v.name()) != Some(v) {
            problems.push(format!("{}::{v:?} does not come back from its code or name", T::TYPE_NAME));
        }
        if v.name().is_empty() || v.description().is_empty() || Some(v.name()) == T::NONE {
            problems.push(format!("{}::{v:?} has an empty or reserved name or description", T::TYPE_NAME));
        }
        match serde_json::to_value(v) {
            Ok(serde_json::Value::String(s)) if s == v.name() => {}
            other => problems.push(format!("{}::{v:?} serializes to {other:?}, not {:?}", T::TYPE_NAME, v.name())),
        }
        if serde_json::from_value::<T>(serde_json::Value::String(v.name().into())).ok() != Some(v) {
            problems.push(format!("{}::{v:?} does not deserialize from {:?}", T::TYPE_NAME, v.name()));
        }
    }
    let count = i64::try_from(T::all().len()).unwrap_or(i64::MAX);
    for outside in [i64::from(first) - 1, i64::from(first) + count] {
        if T::from_code(outside).is_some() {
            problems.push(format!("{}: code {outside} is taken", T::TYPE_NAME));
        }
    }
    problems
}
