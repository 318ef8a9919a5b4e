//! The logger callbacks the master gives FMUs (FMI 2.0 and 3.0): every message is filed
//! under the instance name this master gave (the callback's environment), at a level from its
//! status, for [`crate::log`] to collect. Whatever a third-party FMU passes (NULL strings, an
//! invalid status, a message that is not UTF-8, a huge one) is taken without a panic: a
//! panic here would cross the C ABI and abort the process.

use fmi_sys::fmi2 as sys;
use fmi_sys::fmi3 as sys3;
use std::ffi::{c_char, c_int, c_void, CStr};

extern "C" {
    /// `master/src/logger.c`: formats the message (a printf format in FMI 2.0) and calls
    /// [`flexarm_fmi2_log`].
    pub(crate) fn flexarm_fmi2_logger(
        environment: sys::fmi2ComponentEnvironment,
        instance: sys::fmi2String,
        status: sys::fmi2Status,
        category: sys::fmi2String,
        message: sys::fmi2String,
        ...
    );
}

/// FMI 2.0's `logger` callback.
pub(crate) use flexarm_fmi2_logger as fmi2;

/// A C string, or `None` for NULL.
///
/// # Safety
/// `s` is NULL or NUL-terminated.
unsafe fn text(s: *const c_char) -> Option<String> {
    // SAFETY: the caller's.
    (!s.is_null()).then(|| unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
}

/// Files `message` under the instance named by `environment` (this master's CString), or,
/// without one, the name the FMU passed.
fn record(environment: *mut c_void, fallback: Option<String>, level: log::Level, message: String) {
    let name = if environment.is_null() {
        fallback.unwrap_or_else(|| "<unknown instance>".into())
    } else {
        // SAFETY: every environment this master passes is an instance's name, a CString
        // that outlives the instance.
        unsafe { text(environment as *const c_char) }.unwrap_or_default()
    };
    log::logger().log(
        &log::Record::builder()
            .args(format_args!("{message}"))
            .level(level)
            .target(&name)
            .module_path(Some("logger"))
            .build(),
    );
}

/// The level of an FMI status (both versions number OK..Fatal the same), and a note for a
/// value that is none of them.
fn level(status: i64, pending: bool) -> (log::Level, Option<String>) {
    match status {
        0 => (log::Level::Info, None),
        1 => (log::Level::Warn, None),
        2 => (log::Level::Trace, None), // Discard
        3 | 4 => (log::Level::Error, None),
        5 if pending => (
            log::Level::Error,
            Some("(logged with status fmi2Pending, which the logger does not take) ".into()),
        ),
        s => (
            log::Level::Error,
            Some(format!("(logged with an invalid status {s}) ")),
        ),
    }
}

/// Called by `logger.c` with the formatted message.
#[no_mangle]
extern "C" fn flexarm_fmi2_log(
    environment: *mut c_void,
    instance: *const c_char,
    status: c_int,
    _category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        let (level, note) = level(i64::from(status), true);
        // SAFETY: NULL or NUL-terminated, as FMI 2.0 requires; NULL is taken.
        let (name, text) = unsafe { (text(instance), text(message)) };
        let message = note.unwrap_or_default() + &text.unwrap_or_default();
        record(environment, name, level, message);
    });
}

/// FMI 3.0's `logMessage` callback (not variadic: the message comes formatted).
pub(crate) unsafe extern "C" fn fmi3(
    environment: sys3::fmi3InstanceEnvironment,
    status: sys3::fmi3Status,
    _category: sys3::fmi3String,
    message: sys3::fmi3String,
) {
    let _ = std::panic::catch_unwind(|| {
        let (level, note) = level(i64::from(status), false);
        // SAFETY: NULL or NUL-terminated; NULL is taken.
        let text = unsafe { text(message) }.unwrap_or_default();
        record(environment, None, level, note.unwrap_or_default() + &text);
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CString;

    /// What a faulty FMU may pass reaches the log, and nothing panics.
    #[test]
    fn bad_arguments_are_logged_not_fatal() {
        crate::log::install();
        let env = CString::new("faulty").unwrap();
        let e = env.as_ptr() as *mut c_void;
        // SAFETY: valid C strings, or NULL where the test means NULL; the format's arguments
        // match it.
        unsafe {
            flexarm_fmi2_logger(
                e,
                c"other".as_ptr(),
                42,
                std::ptr::null(),
                c"%d and %s".as_ptr(),
                7 as c_int,
                c"x".as_ptr(),
            );
            flexarm_fmi2_logger(e, std::ptr::null(), 1, std::ptr::null(), std::ptr::null());
            flexarm_fmi2_logger(
                std::ptr::null_mut(),
                std::ptr::null(),
                3,
                std::ptr::null(),
                c"nameless".as_ptr(),
            );
            let long = CString::new("y".repeat(5000)).unwrap();
            flexarm_fmi2_logger(
                e,
                c"faulty".as_ptr(),
                0,
                c"c".as_ptr(),
                c"%s".as_ptr(),
                long.as_ptr(),
            );
            fmi3(e, 9, std::ptr::null(), std::ptr::null());
        }
        let got = crate::log::drain("faulty");
        let texts: Vec<&str> = got.iter().map(|m| m.text.as_str()).collect();
        assert_eq!(texts[0], "(logged with an invalid status 42) 7 and x");
        assert_eq!(got[0].level, log::Level::Error);
        assert_eq!((texts[1], got[1].level), ("", log::Level::Warn));
        assert_eq!(texts[2].len(), 5000);
        assert_eq!(texts[3], "(logged with an invalid status 9) ");
        let nameless = crate::log::drain("<unknown instance>");
        assert_eq!(nameless[0].text, "nameless");
    }
}
