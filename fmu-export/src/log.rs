//! Messages to the importer through its logger callback: FMI 2.0's `fmi2CallbackLogger`,
//! always with `"%s"` as the format so that a `%` in a message can never be read as a
//! conversion, or FMI 3.0's `fmi3LogMessageCallback` (no format at all).

use fmi_sys::{fmi2, fmi3};
use std::ffi::{CStr, CString};

/// The status of a call, the same five in FMI 2.0 and 3.0 (`fmi2Pending` is never used:
/// every step is synchronous).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

impl Status {
    /// The status code, the same number in FMI 2.0 and FMI 3.0.
    pub fn code(self) -> u32 {
        self.fmi2()
    }

    pub fn fmi2(self) -> fmi2::fmi2Status {
        match self {
            Status::Ok => fmi2::fmi2Status_fmi2OK,
            Status::Warning => fmi2::fmi2Status_fmi2Warning,
            Status::Discard => fmi2::fmi2Status_fmi2Discard,
            Status::Error => fmi2::fmi2Status_fmi2Error,
            Status::Fatal => fmi2::fmi2Status_fmi2Fatal,
        }
    }

    pub fn fmi3(self) -> fmi3::fmi3Status {
        match self {
            Status::Ok => fmi3::fmi3Status_fmi3OK,
            Status::Warning => fmi3::fmi3Status_fmi3Warning,
            Status::Discard => fmi3::fmi3Status_fmi3Discard,
            Status::Error => fmi3::fmi3Status_fmi3Error,
            Status::Fatal => fmi3::fmi3Status_fmi3Fatal,
        }
    }
}

/// The importer's callback, of the FMI version the instance was created through.
#[derive(Clone, Copy)]
pub(crate) enum Callback {
    Fmi2(fmi2::fmi2CallbackLogger, fmi2::fmi2ComponentEnvironment),
    Fmi3(fmi3::fmi3LogMessageCallback, fmi3::fmi3InstanceEnvironment),
}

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

    fn of_status(status: Status) -> Category {
        match status {
            Status::Warning => Category::Warning,
            Status::Discard => Category::Discard,
            Status::Error => Category::Error,
            Status::Fatal => Category::Fatal,
            Status::Ok => Category::All,
        }
    }

    fn index(self) -> usize {
        Category::ALL.iter().position(|c| *c == self).unwrap_or(0)
    }
}

/// The importer's logger callback and which categories it asked for.
pub struct Logger {
    callback: Callback,
    instance_name: CString,
    enabled: [bool; 5],
}

impl Logger {
    pub(crate) fn new(callback: Callback, instance_name: CString, logging_on: bool) -> Self {
        Logger {
            callback,
            instance_name,
            enabled: [logging_on; 5],
        }
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name
            .to_str()
            .unwrap_or("<non-UTF-8 instance name>")
    }

    /// `fmi2SetDebugLogging` / `fmi3SetDebugLogging`: with no categories the switch applies to all of them.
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

    /// Sends `message` with `status`. Errors and warnings are always reported (they explain a
    /// returned error or warning status); other messages only when their category is enabled.
    pub fn log(&self, status: Status, message: &str) {
        let category = Category::of_status(status);
        let always = matches!(
            category,
            Category::Error | Category::Fatal | Category::Warning
        );
        if !(always || self.enabled[category.index()] || self.enabled[Category::All.index()]) {
            return;
        }
        let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
        // SAFETY: the importer promised a valid logger for the lifetime of the instance; every
        // pointer passed is a NUL-terminated string that outlives the call.
        unsafe {
            match self.callback {
                Callback::Fmi2(Some(f), env) => f(
                    env,
                    self.instance_name.as_ptr(),
                    status.fmi2(),
                    category.name().as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                ),
                Callback::Fmi3(Some(f), env) => {
                    f(env, status.fmi3(), category.name().as_ptr(), text.as_ptr())
                }
                Callback::Fmi2(None, _) | Callback::Fmi3(None, _) => {}
            }
        }
    }

    pub fn error(&self, message: &str) {
        self.log(Status::Error, message);
    }

    pub fn info(&self, message: &str) {
        self.log(Status::Ok, message);
    }
}

#[cfg(test)]
impl Logger {
    /// A logger without an importer's callback (the crate's own unit tests).
    pub(crate) fn silent(name: &str) -> Self {
        Logger::new(
            Callback::Fmi2(None, std::ptr::null_mut()),
            CString::new(name).expect("no NUL"),
            false,
        )
    }
}
