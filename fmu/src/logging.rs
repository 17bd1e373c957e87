//! What is logged to the importer, under which category, and what is switched on.
//!
//! - The messages go to a [`LogSink`]: the importer's `fmi2CallbackLogger`
//!   (`ffi::ImporterLogger`, which calls it as `logger(env, instanceName, status, category,
//!   "%s", text)`, so a `%` in the text is never read as a conversion).
//! - `category` is never NULL and always one of [`CATEGORIES`], which the generated
//!   modelDescription.xml declares in `<LogCategories>`.
//! - `instanceName` is the FMU's own copy of the name passed to `fmi2Instantiate`.
//! - What is sent: messages with status Error or Fatal always (the standard has the logger called
//!   before such a status is returned); Warning and Discard unless their category was switched off
//!   with `fmi2SetDebugLogging`; debug messages (status OK, category `logEvents`) only with debug
//!   logging on (`loggingOn` of `fmi2Instantiate`, then `fmi2SetDebugLogging`).

use crate::status::Status;
use std::ffi::{CStr, CString};

/// Where the messages that pass the filter go.
pub trait LogSink: std::fmt::Debug {
    /// One message: the text has no NUL byte inside and no trailing newline.
    fn send(&self, instance_name: &CStr, status: Status, category: &CStr, message: &CStr);
}

/// A declared log category.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// Life-cycle events: instantiation, robot loaded, reset, terminate (debug messages).
    Events,
    StatusWarning,
    StatusDiscard,
    StatusError,
    StatusFatal,
    /// Not a category of its own: enabling it enables every category.
    All,
}

/// Name and description of every category, in the order of `<LogCategories>`.
pub const CATEGORIES: [(Category, &CStr, &str); 6] = [
    (
        Category::Events,
        c"logEvents",
        "Life-cycle events: instantiation, robot loaded, reset, terminate",
    ),
    (
        Category::StatusWarning,
        c"logStatusWarning",
        "Messages of calls that return fmi2Warning",
    ),
    (
        Category::StatusDiscard,
        c"logStatusDiscard",
        "Messages of calls that return fmi2Discard",
    ),
    (
        Category::StatusError,
        c"logStatusError",
        "Why a call returned fmi2Error (always reported)",
    ),
    (
        Category::StatusFatal,
        c"logStatusFatal",
        "Why a call returned fmi2Fatal (always reported)",
    ),
    (Category::All, c"logAll", "All of the above"),
];

impl Category {
    fn index(self) -> usize {
        CATEGORIES
            .iter()
            .position(|(c, _, _)| *c == self)
            .unwrap_or(0)
    }

    pub fn c_name(self) -> &'static CStr {
        CATEGORIES[self.index()].1
    }

    pub fn from_name(name: &[u8]) -> Option<Category> {
        CATEGORIES
            .iter()
            .find(|(_, n, _)| n.to_bytes() == name)
            .map(|(c, _, _)| *c)
    }

    /// The category a message of this status is logged under (debug messages: `logEvents`).
    pub fn of_status(status: Status) -> Category {
        match status {
            Status::Ok => Category::Events,
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Error => Category::StatusError,
            Status::Fatal => Category::StatusFatal,
        }
    }
}

/// The importer's logger and what is switched on.
#[derive(Debug)]
pub struct Logger {
    /// None: nothing is ever logged (the importer passed no logger).
    sink: Option<Box<dyn LogSink>>,
    instance_name: CString,
    debug_logging: bool,
    enabled: [bool; CATEGORIES.len()],
}

impl Logger {
    pub fn new(sink: Option<Box<dyn LogSink>>, instance_name: CString, logging_on: bool) -> Self {
        Logger {
            sink,
            instance_name,
            debug_logging: logging_on,
            enabled: [true; CATEGORIES.len()],
        }
    }

    pub fn instance_name(&self) -> &CStr {
        &self.instance_name
    }

    /// `fmi2SetDebugLogging`: with no categories, debug logging and every category follow
    /// `logging_on`; otherwise only the named ones do (and `logging_on` also switches debug logging
    /// on). Unknown category names are ignored (the others still apply); the returned list names
    /// them, for the caller's warning.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&CStr]) -> Vec<String> {
        let mut unknown = Vec::new();
        let mut any_known = false;
        let mut all = categories.is_empty();
        let mut enabled = self.enabled;
        for name in categories {
            match Category::from_name(name.to_bytes()) {
                Some(Category::All) => {
                    all = true;
                    any_known = true;
                }
                Some(c) => {
                    enabled[c.index()] = logging_on;
                    any_known = true;
                }
                None => unknown.push(name.to_string_lossy().into_owned()),
            }
        }
        if all {
            enabled = [logging_on; CATEGORIES.len()];
        }
        if all || any_known {
            self.enabled = enabled;
            if logging_on || categories.is_empty() {
                self.debug_logging = logging_on;
            }
        }
        unknown
    }

    /// The declared category names, for messages.
    pub fn declared_categories() -> String {
        let known: Vec<_> = CATEGORIES
            .iter()
            .map(|(_, n, _)| n.to_string_lossy())
            .collect();
        known.join(", ")
    }

    fn wants(&self, status: Status, category: Category) -> bool {
        match status {
            Status::Error | Status::Fatal => true,
            Status::Warning | Status::Discard => self.enabled[category.index()],
            Status::Ok => self.debug_logging && self.enabled[category.index()],
        }
    }

    /// Send `message` (no trailing newline) with `status` under the category that status implies.
    pub fn log(&self, status: Status, message: &str) {
        self.log_in(status, Category::of_status(status), message);
    }

    pub fn log_in(&self, status: Status, category: Category, message: &str) {
        let Some(sink) = &self.sink else {
            return;
        };
        if !self.wants(status, category) {
            return;
        }
        // An interior NUL would truncate the text; replace it rather than drop the message.
        let text = CString::new(message.replace('\0', "\u{FFFD}")).unwrap_or_default();
        sink.send(&self.instance_name, status, category.c_name(), &text);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn categories_resolve_by_name() {
        assert_eq!(
            Category::from_name(b"logStatusError"),
            Some(Category::StatusError)
        );
        assert_eq!(Category::from_name(b"logAll"), Some(Category::All));
        assert_eq!(Category::from_name(b"nope"), None);
        for (c, name, _) in CATEGORIES {
            assert_eq!(c.c_name(), name);
        }
    }

    #[test]
    fn debug_logging_gates_only_debug_messages() {
        let mut log = Logger::new(None, c"x".to_owned(), false);
        assert!(!log.wants(Status::Ok, Category::Events));
        assert!(log.wants(Status::Error, Category::StatusError));
        assert!(log.wants(Status::Warning, Category::StatusWarning));
        assert!(log.set_debug_logging(true, &[c"logEvents"]).is_empty());
        assert!(log.wants(Status::Ok, Category::Events));
        assert!(log
            .set_debug_logging(false, &[c"logStatusWarning"])
            .is_empty());
        assert!(!log.wants(Status::Warning, Category::StatusWarning));
        assert!(
            log.wants(Status::Error, Category::StatusError),
            "errors are always reported"
        );
        assert!(log.set_debug_logging(false, &[]).is_empty());
        assert!(!log.wants(Status::Ok, Category::Events));
        // An unknown name is reported and ignored; the known ones still apply.
        assert_eq!(
            log.set_debug_logging(true, &[c"logBogus", c"logEvents"]),
            ["logBogus"]
        );
        assert!(log.wants(Status::Ok, Category::Events));
    }
}
