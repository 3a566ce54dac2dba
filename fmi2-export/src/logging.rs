//! Logging through the importer's `fmi2CallbackLogger` or `fmi3LogMessageCallback`.
//!
//! Messages go to the logger with the importer's `componentEnvironment` and the
//! instance name (FMI 2.0) or its `instanceEnvironment` (FMI 3.0), under one of the categories of [`model_description::LOG_CATEGORIES`]
//! (the list the XML declares). Warnings, discards, errors and fatals are always passed
//! on under their status category; `logEvents` messages only when `fmi2SetDebugLogging`
//! (or `loggingOn` of `fmi2Instantiate`) enabled them. The FMI 2.0 logger is printf-like,
//! so the message is passed as the format string with every `%` doubled; FMI 3.0's takes
//! the message as it is.

use std::ffi::{CString, c_char};

use fmi_sys::{fmi2, fmi3};
use model_description::LOG_CATEGORIES;

/// A log category (the order of [`LOG_CATEGORIES`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Category {
    /// `logEvents`: state changes of the instance.
    Events,
    /// `logStatusWarning`.
    StatusWarning,
    /// `logStatusDiscard`.
    StatusDiscard,
    /// `logStatusError`.
    StatusError,
    /// `logStatusFatal`.
    StatusFatal,
    /// `logAll`: selects every category in `fmi2SetDebugLogging`.
    All,
}

impl Category {
    /// Every category.
    pub const ALL: [Category; 6] = [
        Self::Events,
        Self::StatusWarning,
        Self::StatusDiscard,
        Self::StatusError,
        Self::StatusFatal,
        Self::All,
    ];

    /// The declared name, e.g. `logEvents`.
    pub fn name(self) -> &'static str {
        LOG_CATEGORIES[self as usize].name
    }

    /// The category of a name passed to `fmi2SetDebugLogging`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    const fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// The status a call returns, as far as the layer is concerned (`fmi2Pending` is never
/// returned: no asynchronous steps).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`.
    Warning,
    /// `fmi2Discard`.
    Discard,
    /// `fmi2Error`.
    Error,
    /// `fmi2Fatal`.
    Fatal,
}

impl Status {
    /// The C value.
    pub fn to_fmi2(self) -> fmi2::fmi2Status {
        match self {
            Self::Ok => fmi2::fmi2Status_fmi2OK,
            Self::Warning => fmi2::fmi2Status_fmi2Warning,
            Self::Discard => fmi2::fmi2Status_fmi2Discard,
            Self::Error => fmi2::fmi2Status_fmi2Error,
            Self::Fatal => fmi2::fmi2Status_fmi2Fatal,
        }
    }

    /// The C value of FMI 3.0 (the same numbers as FMI 2.0's, without `fmi2Pending`).
    pub fn to_fmi3(self) -> fmi3::fmi3Status {
        match self {
            Self::Ok => fmi3::fmi3Status_fmi3OK,
            Self::Warning => fmi3::fmi3Status_fmi3Warning,
            Self::Discard => fmi3::fmi3Status_fmi3Discard,
            Self::Error => fmi3::fmi3Status_fmi3Error,
            Self::Fatal => fmi3::fmi3Status_fmi3Fatal,
        }
    }

    /// The category a message with this status is logged under.
    pub fn category(self) -> Category {
        match self {
            Self::Ok => Category::Events,
            Self::Warning => Category::StatusWarning,
            Self::Discard => Category::StatusDiscard,
            Self::Error => Category::StatusError,
            Self::Fatal => Category::StatusFatal,
        }
    }
}

/// Which categories are enabled for debug logging.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LogSettings {
    enabled: u8,
}

impl LogSettings {
    /// Everything enabled (`loggingOn = fmi2True`) or nothing.
    pub fn all(on: bool) -> Self {
        Self {
            enabled: if on { u8::MAX } else { 0 },
        }
    }

    /// Apply `fmi2SetDebugLogging(loggingOn, categories)`: no categories means all of
    /// them; `logAll` stands for every category. An unknown name changes nothing and is
    /// returned as the error.
    pub fn set(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        let mut bits = if categories.is_empty() { u8::MAX } else { 0 };
        for name in categories {
            match Category::from_name(name) {
                Some(Category::All) => bits = u8::MAX,
                Some(c) => bits |= c.bit(),
                None => {
                    let known: Vec<_> = LOG_CATEGORIES.iter().map(|c| c.name).collect();
                    return Err(format!(
                        "unknown log category `{name}` (known: {})",
                        known.join(", ")
                    ));
                }
            }
        }
        if on {
            self.enabled |= bits;
        } else {
            self.enabled &= !bits;
        }
        Ok(())
    }

    /// Whether a message of `status` in `category` reaches the logger: always for
    /// non-OK statuses, else when the category (or `logAll`) is enabled.
    pub fn passes(&self, status: Status, category: Category) -> bool {
        status != Status::Ok || self.enabled & (category.bit() | Category::All.bit()) != 0
    }
}

/// `message` as a printf format string that prints `message`: `%` doubled, NUL bytes
/// (impossible in a C string) shown as `\0`.
pub fn escape(message: &str) -> CString {
    c_string(&message.replace('%', "%%"))
}

/// `s` as a C string, NUL bytes shown as `\0`.
fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).unwrap_or_default() // no NUL left
}

/// The importer's logging callback and the environment pointer it is called with.
#[derive(Debug)]
enum Sink {
    Fmi2(fmi2::fmi2CallbackLogger, fmi2::fmi2ComponentEnvironment),
    Fmi3(fmi3::fmi3LogMessageCallback, fmi3::fmi3InstanceEnvironment),
}

/// The importer's logger, bound to one instance.
#[derive(Debug)]
pub(crate) struct Logger {
    sink: Sink,
    instance_name: CString,
    /// The debug-logging settings.
    pub settings: LogSettings,
}

impl Logger {
    pub(crate) fn new(
        functions: &fmi2::fmi2CallbackFunctions,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Self {
            sink: Sink::Fmi2(functions.logger, functions.componentEnvironment),
            instance_name: c_string(instance_name),
            settings: LogSettings::all(logging_on),
        }
    }

    /// The logger of an FMI 3.0 instance.
    pub(crate) fn new3(
        callback: fmi3::fmi3LogMessageCallback,
        environment: fmi3::fmi3InstanceEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Self {
            sink: Sink::Fmi3(callback, environment),
            instance_name: c_string(instance_name),
            settings: LogSettings::all(logging_on),
        }
    }

    /// The instance name the logger reports.
    #[cfg(feature = "fault-injection")]
    pub(crate) fn instance_name(&self) -> &std::ffi::CStr {
        &self.instance_name
    }

    /// Pass `message` to the logger if the settings let it through.
    pub(crate) fn log(&self, status: Status, category: Category, message: &str) {
        if !self.settings.passes(status, category) {
            return;
        }
        let category = c_string(category.name());
        match self.sink {
            Sink::Fmi2(Some(callback), environment) => {
                let message = escape(message);
                // SAFETY: the importer's logger, called as the standard specifies, with
                // valid NUL-terminated strings that outlive the call and no variadic
                // arguments (the message contains no conversion: every `%` is doubled).
                unsafe {
                    callback(
                        environment,
                        self.instance_name.as_ptr(),
                        status.to_fmi2(),
                        category.as_ptr(),
                        message.as_ptr().cast::<c_char>(),
                    );
                }
            }
            Sink::Fmi3(Some(callback), environment) => {
                let message = c_string(message);
                // SAFETY: the importer's logger, called as the standard specifies, with
                // valid NUL-terminated strings that outlive the call.
                unsafe {
                    callback(
                        environment,
                        status.to_fmi3(),
                        category.as_ptr(),
                        message.as_ptr(),
                    );
                }
            }
            Sink::Fmi2(None, _) | Sink::Fmi3(None, _) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn categories_follow_the_declared_list() {
        assert_eq!(Category::ALL.len(), LOG_CATEGORIES.len());
        for (c, declared) in Category::ALL.iter().zip(LOG_CATEGORIES) {
            assert_eq!(c.name(), declared.name);
            assert_eq!(Category::from_name(declared.name), Some(*c));
        }
        assert_eq!(Category::from_name("logNothing"), None);
        assert_eq!(Status::Discard.category().name(), "logStatusDiscard");
    }

    #[test]
    fn status_messages_always_pass() {
        let off = LogSettings::all(false);
        assert!(!off.passes(Status::Ok, Category::Events));
        for s in [
            Status::Warning,
            Status::Discard,
            Status::Error,
            Status::Fatal,
        ] {
            assert!(off.passes(s, s.category()));
        }
        assert!(LogSettings::all(true).passes(Status::Ok, Category::Events));
    }

    #[test]
    fn set_debug_logging_semantics() {
        let mut s = LogSettings::all(false);
        s.set(true, &["logEvents"]).unwrap();
        assert!(s.passes(Status::Ok, Category::Events));
        s.set(false, &[]).unwrap();
        assert!(!s.passes(Status::Ok, Category::Events));
        s.set(true, &[]).unwrap();
        assert!(s.passes(Status::Ok, Category::Events));
        s.set(false, &["logAll"]).unwrap();
        assert!(!s.passes(Status::Ok, Category::Events));
        s.set(true, &["logAll"]).unwrap();
        assert!(s.passes(Status::Ok, Category::Events));
        let before = s;
        let err = s.set(false, &["logEvents", "logBogus"]).unwrap_err();
        assert!(err.contains("unknown log category `logBogus`"), "{err}");
        assert_eq!(s, before, "an invalid call changes nothing");
    }

    #[test]
    fn escaping_for_printf() {
        assert_eq!(escape("100% done, %s").to_bytes(), b"100%% done, %%s");
        assert_eq!(escape("a\0b").to_bytes(), b"a\\0b");
    }
}
