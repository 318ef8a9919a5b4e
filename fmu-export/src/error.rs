//! The error of a call: the status the importer gets and the message it is told. A model
//! returns one from any [`crate::FmuModel`] method; `?` on a `String` or `&str` error makes an
//! error with status Error, and [`Error::discard`] says that the call could not be done now
//! but the instance is fine (FMI's Discard, e.g. a step that would pass a limit).

use crate::log::Status;
use std::fmt;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    pub status: Status,
    pub message: String,
}

/// The result of a model's method and of every call of the ABI.
pub type Result<T = (), E = Error> = std::result::Result<T, E>;

impl Error {
    /// Status Error: the call failed (the instance may be unusable, as the standard says).
    pub fn new(message: impl Into<String>) -> Self {
        Error {
            status: Status::Error,
            message: message.into(),
        }
    }

    /// Status Discard: the call was not done; the instance is as it was.
    pub fn discard(message: impl Into<String>) -> Self {
        Error {
            status: Status::Discard,
            message: message.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

impl From<String> for Error {
    fn from(message: String) -> Self {
        Error::new(message)
    }
}

impl From<&str> for Error {
    fn from(message: &str) -> Self {
        Error::new(message)
    }
}
