//! Messages to the importer through its `fmi2CallbackLogger`, always with `"%s"` as the format
//! so that a `%` in a message can never be read as a conversion.

use fmi_sys::fmi2 as sys;
use std::ffi::{CStr, CString};

/// The FMI 2.0 log categories an FMU of ours offers (`LogCategories` in the XML).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Warning,
    Discard,
    Error,
    Fatal,
    All,
}

impl Category {
    const ALL: [Category; 5] = [
        Category::Warning,
        Category::Discard,
        Category::Error,
        Category::Fatal,
        Category::All,
    ];

    pub fn name(self) -> &'static CStr {
        match self {
            Category::Warning => c"logStatusWarning",
            Category::Discard => c"logStatusDiscard",
            Category::Error => c"logStatusError",
            Category::Fatal => c"logStatusFatal",
            Category::All => c"logAll",
        }
    }

    fn of_status(status: sys::fmi2Status) -> Category {
        match status {
            sys::fmi2Status_fmi2Warning => Category::Warning,
            sys::fmi2Status_fmi2Discard => Category::Discard,
            sys::fmi2Status_fmi2Error => Category::Error,
            sys::fmi2Status_fmi2Fatal => Category::Fatal,
            _ => Category::All,
        }
    }

    fn index(self) -> usize {
        Category::ALL.iter().position(|c| *c == self).unwrap_or(0)
    }
}

/// The importer's logger callback and which categories it asked for.
pub struct Logger {
    callback: sys::fmi2CallbackLogger,
    environment: sys::fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: [bool; 5],
}

impl Logger {
    pub(crate) fn new(
        callback: sys::fmi2CallbackLogger,
        environment: sys::fmi2ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Self {
        Logger {
            callback,
            environment,
            instance_name,
            enabled: [logging_on; 5],
        }
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name
            .to_str()
            .unwrap_or("<non-UTF-8 instance name>")
    }

    /// `fmi2SetDebugLogging`: with no categories the switch applies to all of them.
    pub(crate) fn set_debug_logging(
        &mut self,
        on: bool,
        categories: &[&CStr],
    ) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [on; 5];
            return Ok(());
        }
        // Check all names before changing anything, so that a bad list has no effect.
        let mut picked = Vec::with_capacity(categories.len());
        for name in categories {
            match Category::ALL.iter().find(|c| c.name() == *name) {
                Some(c) => picked.push(*c),
                None => {
                    return Err(format!(
                        "unknown log category '{}'; this FMU offers logStatusWarning, \
                         logStatusDiscard, logStatusError, logStatusFatal, logAll",
                        name.to_string_lossy()
                    ))
                }
            }
        }
        for c in picked {
            self.enabled[c.index()] = on;
        }
        Ok(())
    }

    /// Sends `message` with `status`. Errors are always reported (they explain a returned
    /// fmi2Error); other messages only when their category is enabled.
    pub fn log(&self, status: sys::fmi2Status, message: &str) {
        let category = Category::of_status(status);
        let always = matches!(category, Category::Error | Category::Fatal);
        if !(always || self.enabled[category.index()] || self.enabled[Category::All.index()]) {
            return;
        }
        let Some(callback) = self.callback else {
            return;
        };
        let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
        // SAFETY: the importer promised a valid logger for the lifetime of the instance; every
        // pointer passed is a NUL-terminated string that outlives the call.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.name().as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }

    pub fn error(&self, message: &str) {
        self.log(sys::fmi2Status_fmi2Error, message);
    }

    pub fn info(&self, message: &str) {
        self.log(sys::fmi2Status_fmi2OK, message);
    }
}
