//! The log lines an FMU sends to its importer's logger callback, captured per instance.
//!
//! The callback itself is C (`logger.c`: the FMI 2.0 logger is variadic, printf-style); it
//! formats the message and calls the function the instance's `componentEnvironment`, a
//! [`LogSink`], starts with ([`log_line`]): a pointer handed over at run time, not a
//! symbol, so that no FMU built beside the importer exports it. A line is kept in the sink
//! until the importer takes it.

use fmi_sys::fmi2 as f;
use std::ffi::{CStr, c_char, c_void};
use std::sync::Mutex;

/// One message of an FMU, as its logger callback received it (the message formatted).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogLine {
    /// The instance name the FMU gave.
    pub instance: String,
    /// The status of the message (an `fmi2Status` value).
    pub status: i32,
    /// The log category.
    pub category: String,
    /// The formatted message.
    pub message: String,
}

impl LogLine {
    /// The status as FMI names it in lower case: "ok", "warning", "discard", "error",
    /// "fatal", "pending" (the number for any other value).
    pub fn status_name(&self) -> String {
        status_name(self.status)
    }
}

/// `"ok"` … `"pending"` for an `fmi2Status` value (the number for any other).
pub fn status_name(status: i32) -> String {
    const NAMES: [&str; 6] = ["ok", "warning", "discard", "error", "fatal", "pending"];
    usize::try_from(status)
        .ok()
        .and_then(|i| NAMES.get(i))
        .map_or_else(|| status.to_string(), |s| (*s).to_owned())
}

/// What `logger.c` calls with a formatted line.
type LineFn =
    extern "C" fn(*mut c_void, *const c_char, f::fmi2Status, *const c_char, *const c_char);

/// Where the lines of an instance go; its address is the instance's
/// `componentEnvironment`, so the instance holds it (in an `Arc`) until it is freed.
/// `logger.c` reads its first field, the function to call (`repr(C)`).
#[repr(C)]
pub struct LogSink {
    log: LineFn,
    lines: Mutex<Vec<LogLine>>,
}

impl Default for LogSink {
    fn default() -> Self {
        Self {
            log: log_line,
            lines: Mutex::default(),
        }
    }
}

impl std::fmt::Debug for LogSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogSink")
            .field("lines", &self.lines)
            .finish()
    }
}

impl LogSink {
    /// The lines received since the last call, oldest first.
    pub fn take(&self) -> Vec<LogLine> {
        std::mem::take(&mut *self.lines.lock().unwrap_or_else(|p| p.into_inner()))
    }

    /// A copy of the lines waiting, oldest first.
    pub fn peek(&self) -> Vec<LogLine> {
        self.lines.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }

    /// Whether no line is waiting.
    pub fn is_empty(&self) -> bool {
        self.lines
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .is_empty()
    }

    fn push(&self, line: LogLine) {
        self.lines
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push(line);
    }
}

unsafe extern "C" {
    /// The variadic logger of `logger.c`, passed to `fmi2Instantiate`.
    pub(super) fn importer_logger_of_fmi2_export(
        env: f::fmi2ComponentEnvironment,
        instance: f::fmi2String,
        status: f::fmi2Status,
        category: f::fmi2String,
        message: f::fmi2String,
        ...
    );
}

/// Called by `logger.c` with a formatted line; `env` is the instance's [`LogSink`].
/// Never unwinds into C: a panic (none is expected) drops the line.
extern "C" fn log_line(
    env: *mut c_void,
    instance: *const c_char,
    status: f::fmi2Status,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings (FMI 2.0, 2.1.5), and the
            // message is logger.c's own NUL-terminated buffer.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let _ = std::panic::catch_unwind(|| {
        let line = LogLine {
            instance: text(instance),
            status: status as i32,
            category: text(category),
            message: text(message),
        };
        // SAFETY: `logger.c` calls this only with a non-NULL `env`, the `LogSink` this
        // importer gave the instance, held by the instance until after fmi2FreeInstance.
        unsafe { &*(env as *const LogSink) }.push(line);
    });
}
