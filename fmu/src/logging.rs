//! Log categories (declared in `LogCategories`) and the per-instance logger that forwards
//! messages to the host's `fmi2CallbackLogger` (FMI 2.0) or `fmi3LogMessageCallback` (FMI 3.0).

use fmi_sys::fmi2::{
    fmi2CallbackFunctions, fmi2Status, fmi2Status_fmi2Discard, fmi2Status_fmi2Error, fmi2Status_fmi2Fatal,
    fmi2Status_fmi2OK, fmi2Status_fmi2Warning,
};
use fmi_sys::fmi3::{fmi3InstanceEnvironment, fmi3LogMessageCallback, fmi3Status};
use std::ffi::{CStr, CString};

/// A log category.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum Category {
    /// Calls that returned fmi2Warning.
    StatusWarning,
    /// Calls that returned fmi2Discard (e.g. a fall with stop_on_fall).
    StatusDiscard,
    /// Calls that returned fmi2Error (illegal call order, bad arguments, invalid parameters).
    StatusError,
    /// Calls that returned fmi2Fatal (an internal panic).
    StatusFatal,
    /// Heel strikes, falls, trial ends, step-downs scheduled.
    Events,
    /// Every FMI function call with its arguments.
    Calls,
    /// All of the above.
    All,
}

/// A category's name and description as declared in the model description.
#[derive(Debug, Clone, Copy)]
pub struct CategoryInfo {
    /// Which category.
    pub category: Category,
    /// Name in `LogCategories`.
    pub name: &'static str,
    /// `CStr` of the name, passed to the logger.
    pub c_name: &'static CStr,
    /// Description in `LogCategories`.
    pub description: &'static str,
    /// Whether it reports a call's status (on unless disabled by name) rather than debug output.
    pub status: bool,
}

/// Every category, in `Category` order.
pub static CATEGORIES: [CategoryInfo; 7] = [
    CategoryInfo {
        category: Category::StatusWarning,
        name: "logStatusWarning",
        c_name: c"logStatusWarning",
        description: "Calls that return fmi2Warning (always reported unless disabled by name)",
        status: true,
    },
    CategoryInfo {
        category: Category::StatusDiscard,
        name: "logStatusDiscard",
        c_name: c"logStatusDiscard",
        description: "Calls that return fmi2Discard, e.g. a fall with stop_on_fall (always reported unless disabled by name)",
        status: true,
    },
    CategoryInfo {
        category: Category::StatusError,
        name: "logStatusError",
        c_name: c"logStatusError",
        description: "Calls that return fmi2Error: illegal call order, bad arguments, invalid parameters (always reported unless disabled by name)",
        status: true,
    },
    CategoryInfo {
        category: Category::StatusFatal,
        name: "logStatusFatal",
        c_name: c"logStatusFatal",
        description: "Calls that return fmi2Fatal: an internal panic (always reported unless disabled by name)",
        status: true,
    },
    CategoryInfo {
        category: Category::Events,
        name: "logEvents",
        c_name: c"logEvents",
        description: "Heel strikes, falls, trial ends and scheduled step-downs (debug logging)",
        status: false,
    },
    CategoryInfo {
        category: Category::Calls,
        name: "logCalls",
        c_name: c"logCalls",
        description: "Every FMI function call with its arguments (debug logging)",
        status: false,
    },
    CategoryInfo {
        category: Category::All,
        name: "logAll",
        c_name: c"logAll",
        description: "All debug categories",
        status: false,
    },
];

/// The category that reports a call returning `status`.
pub fn status_category(status: fmi2Status) -> Category {
    if status == fmi2Status_fmi2Warning {
        Category::StatusWarning
    } else if status == fmi2Status_fmi2Discard {
        Category::StatusDiscard
    } else if status == fmi2Status_fmi2Fatal {
        Category::StatusFatal
    } else {
        Category::StatusError
    }
}

/// Where the messages go: the host's FMI 2.0 callbacks or its FMI 3.0 log-message callback.
#[derive(Debug, Clone, Copy)]
enum Sink {
    Fmi2(fmi2CallbackFunctions),
    Fmi3 { environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback },
}

/// The host's logger with this instance's filter.
#[derive(Debug)]
pub struct Logger {
    sink: Sink,
    instance_name: CString,
    /// Debug logging on (`loggingOn` of fmi2Instantiate / fmi2SetDebugLogging).
    pub logging_on: bool,
    enabled: [bool; CATEGORIES.len()],
}

impl Logger {
    /// A logger over the host's callbacks; debug categories follow `logging_on`, status categories are on.
    pub fn new(callbacks: fmi2CallbackFunctions, instance_name: &str, logging_on: bool) -> Self {
        Self::with_sink(Sink::Fmi2(callbacks), instance_name, logging_on)
    }

    /// A logger over an FMI 3.0 host's `logMessage` callback and its `instanceEnvironment`.
    pub fn new_fmi3(
        environment: fmi3InstanceEnvironment,
        log_message: fmi3LogMessageCallback,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Self::with_sink(Sink::Fmi3 { environment, log_message }, instance_name, logging_on)
    }

    fn with_sink(sink: Sink, instance_name: &str, logging_on: bool) -> Self {
        let mut l =
            Self { sink, instance_name: to_cstring(instance_name), logging_on, enabled: [false; CATEGORIES.len()] };
        l.set_all(logging_on);
        l
    }

    fn set_all(&mut self, on: bool) {
        for c in &CATEGORIES {
            self.enabled[c.category as usize] = c.status || on;
        }
    }

    /// The instance name.
    pub fn instance_name(&self) -> &CStr {
        &self.instance_name
    }

    /// Applies fmi2SetDebugLogging: with no categories, debug logging on/off for all debug
    /// categories; with categories (all must be known), those are switched to `on` and, when
    /// `on`, the other debug categories are switched off ("only these"). Status categories stay
    /// on unless named with `on` false.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        let mut idx = Vec::with_capacity(categories.len());
        for name in categories {
            match CATEGORIES.iter().find(|c| c.name == *name) {
                Some(c) => idx.push(c.category as usize),
                None => {
                    let known: Vec<&str> = CATEGORIES.iter().map(|c| c.name).collect();
                    return Err(format!("unknown log category `{name}` (known: {})", known.join(", ")));
                }
            }
        }
        self.logging_on = on;
        if idx.is_empty() {
            self.set_all(on);
            return Ok(());
        }
        if on {
            for c in &CATEGORIES {
                if !c.status {
                    self.enabled[c.category as usize] = false;
                }
            }
        }
        for i in idx {
            self.enabled[i] = on;
        }
        Ok(())
    }

    /// Whether a message of `category` would be passed to the host.
    pub fn enabled(&self, category: Category) -> bool {
        let has_callback = match self.sink {
            Sink::Fmi2(cb) => cb.logger.is_some(),
            Sink::Fmi3 { log_message, .. } => log_message.is_some(),
        };
        if !has_callback {
            return false;
        }
        let info = &CATEGORIES[category as usize];
        if info.status {
            self.enabled[category as usize]
        } else {
            self.logging_on && (self.enabled[category as usize] || self.enabled[Category::All as usize])
        }
    }

    /// Sends `msg` to the host (if the category is enabled). FMI 2.0: the text is passed through
    /// "%s" with every `#` doubled (§2.1.5 reserves `#` for variable references such as `#r12#`).
    /// FMI 3.0: the text is passed as it is, worded with FMI 3.0 names ([`crate::fmi3::names`]).
    pub fn log(&self, status: fmi2Status, category: Category, msg: &str) {
        if !self.enabled(category) {
            return;
        }
        let category_name = CATEGORIES[category as usize].c_name;
        match self.sink {
            Sink::Fmi2(callbacks) => {
                let Some(logger) = callbacks.logger else { return };
                let text = to_cstring(&fmi2_log_text(msg));
                // SAFETY: `logger` is the host's fmi2CallbackLogger (checked non-NULL above). Every
                // string argument is a valid NUL-terminated C string that outlives the call, the format
                // is the literal "%s" and exactly one `const char*` vararg follows it, as the standard's
                // printf-style contract requires.
                unsafe {
                    logger(
                        callbacks.componentEnvironment,
                        self.instance_name.as_ptr(),
                        status,
                        category_name.as_ptr(),
                        c"%s".as_ptr(),
                        text.as_ptr(),
                    );
                }
            }
            Sink::Fmi3 { environment, log_message } => {
                let Some(log_message) = log_message else { return };
                let text = to_cstring(&crate::fmi3::names::fmi3_wording(msg));
                // SAFETY: `log_message` is the host's fmi3LogMessageCallback (checked non-NULL), called
                // with the instanceEnvironment the host gave at instantiation, a status code of the
                // standard (FMI 2.0 and 3.0 share the codes 0–4) and two valid NUL-terminated strings
                // that outlive the call.
                unsafe { log_message(environment, status as fmi3Status, category_name.as_ptr(), text.as_ptr()) }
            }
        }
    }

    /// Logs a debug message built lazily (only formatted if the category is enabled).
    pub fn debug(&self, category: Category, msg: impl FnOnce() -> String) {
        if self.enabled(category) {
            self.log(fmi2Status_fmi2OK, category, &msg());
        }
    }

    /// Reports a failed call: the status's category (logStatusError, ...).
    pub fn status(&self, status: fmi2Status, msg: &str) {
        self.log(status, status_category(status), msg);
    }
}

/// The text of an FMI 2.0 log message: a literal `#` is written `##` (FMI 2.0 §2.1.5: `#` starts
/// a variable reference such as `#r12#`, which this FMU never uses).
pub fn fmi2_log_text(msg: &str) -> std::borrow::Cow<'_, str> {
    if msg.contains('#') {
        msg.replace('#', "##").into()
    } else {
        msg.into()
    }
}

/// Whether `text` is a conformant FMI 2.0 log message: every `#` is part of `##` or of a variable
/// reference `#<r|i|b|s><digits>#`.
pub fn is_conformant_fmi2_log_text(text: &str) -> bool {
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'#' {
            i += 1;
            continue;
        }
        if b.get(i + 1) == Some(&b'#') {
            i += 2;
            continue;
        }
        let kind_ok = matches!(b.get(i + 1), Some(b'r' | b'i' | b'b' | b's'));
        let digits = b[(i + 2).min(b.len())..].iter().take_while(|c| c.is_ascii_digit()).count();
        if !kind_ok || digits == 0 || b.get(i + 2 + digits) != Some(&b'#') {
            return false;
        }
        i += 3 + digits;
    }
    true
}

/// A C string of `s` (interior NUL bytes become U+FFFD, so the text stays valid UTF-8).
pub fn to_cstring(s: &str) -> CString {
    CString::new(s).unwrap_or_else(|_| CString::new(s.replace('\0', "\u{FFFD}")).unwrap_or_default())
}

/// The status code `fmi2Error` (re-exported for brevity).
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashes_are_doubled_and_the_checker_rejects_a_lone_hash() {
        assert_eq!(fmi2_log_text("heel strike #1"), "heel strike ##1");
        assert_eq!(fmi2_log_text("no hash"), "no hash");
        for ok in ["a ## b", "value #r12# is", "", "##", "#i0# and #s3#"] {
            assert!(is_conformant_fmi2_log_text(ok), "{ok}");
        }
        for bad in ["heel strike #1", "#", "#r#", "#x12#", "#r12", "a # b"] {
            assert!(!is_conformant_fmi2_log_text(bad), "{bad}");
            assert!(is_conformant_fmi2_log_text(&fmi2_log_text(bad)), "{bad}");
        }
    }
}
