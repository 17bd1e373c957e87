//! The importer's `fmi2CallbackLogger`, copied out of the `fmi2CallbackFunctions` passed to
//! `fmi2Instantiate`, as the [`LogSink`] of the instance's logger.

use super::types::{fmi2CallbackFunctions, fmi2CallbackLogger, fmi2ComponentEnvironment};
use crate::logging::LogSink;
use crate::status::Status;
use std::ffi::CStr;

#[derive(Debug)]
pub struct ImporterLogger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
}

impl ImporterLogger {
    /// The logger of `callbacks` (which only needs to live for this call); None if there is none.
    pub fn from_callbacks(callbacks: Option<&fmi2CallbackFunctions>) -> Option<Box<dyn LogSink>> {
        let callbacks = callbacks?;
        callbacks.logger?;
        Some(Box::new(ImporterLogger {
            callback: callbacks.logger,
            environment: callbacks.componentEnvironment,
        }))
    }
}

impl LogSink for ImporterLogger {
    fn send(&self, instance_name: &CStr, status: Status, category: &CStr, message: &CStr) {
        let Some(callback) = self.callback else {
            return;
        };
        // SAFETY: the importer's logger, called with NUL-terminated strings and a "%s" format
        // whose one argument is a C string.
        unsafe {
            callback(
                self.environment,
                instance_name.as_ptr(),
                status.code(),
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}
