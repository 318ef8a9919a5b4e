//! The master's errors. What a caller may act on is a variant of its own (an FMU call's
//! status, a model description that cannot be read, a failed integration); the rest is a
//! message about the system or the options, with the context it happened in. The CLI prints
//! any of them as one line (`Display`), as a user reads them.

use model_description::read::ReadError;
use std::fmt;
use std::path::PathBuf;

/// A status an FMU returned that is not OK or Warning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Discard,
    Error,
    Fatal,
    Pending,
    /// A number that is no status of the standard.
    Unknown(u32),
}

impl Status {
    /// The status of an FMI 2.0 or 3.0 return value (the numbers are the same; 3.0 has no
    /// Pending), `None` for OK and Warning.
    pub fn from_code(code: u32) -> Option<Status> {
        match code {
            0 | 1 => None,
            2 => Some(Status::Discard),
            3 => Some(Status::Error),
            4 => Some(Status::Fatal),
            5 => Some(Status::Pending),
            other => Some(Status::Unknown(other)),
        }
    }

    /// The status's number in FMI 2.0 and 3.0.
    pub fn code(self) -> u32 {
        match self {
            Status::Discard => 2,
            Status::Error => 3,
            Status::Fatal => 4,
            Status::Pending => 5,
            Status::Unknown(n) => n,
        }
    }

    fn name(self) -> String {
        match self {
            Status::Discard => "Discard".into(),
            Status::Error => "Error".into(),
            Status::Fatal => "Fatal".into(),
            Status::Pending => "Pending".into(),
            Status::Unknown(n) => format!(" an unknown status ({n})"),
        }
    }
}

#[derive(Debug)]
pub enum Error {
    /// An FMI function returned `status`; `log` is the instance's recent log, formatted.
    Call {
        function: String,
        instance: String,
        status: Status,
        prefix: &'static str,
        log: String,
    },
    /// A model description that cannot be read.
    ModelDescription { path: PathBuf, source: ReadError },
    /// A file that cannot be read or written.
    Io {
        what: String,
        source: std::io::Error,
    },
    /// The integration of a system under continuous coupling failed.
    Integration(Box<ode::Error<Error>>),
    /// Something about the system, the files or the options, said in a sentence.
    Invalid(String),
    /// `source` happened while doing `context` (a component, a time, a phase).
    Context { context: String, source: Box<Error> },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// This error, said to have happened while doing `context`.
    pub fn context(self, context: impl Into<String>) -> Error {
        Error::Context {
            context: context.into(),
            source: Box::new(self),
        }
    }

    /// The innermost error (what an FMU said, before the context around it).
    pub fn root(&self) -> &Error {
        match self {
            Error::Context { source, .. } => source.root(),
            e => e,
        }
    }

    /// The status of the FMU call this error comes from, if it comes from one.
    pub fn status(&self) -> Option<Status> {
        match self.root() {
            Error::Call { status, .. } => Some(*status),
            _ => None,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Error::Call {
                function,
                instance,
                status,
                prefix,
                log,
            } => write!(
                f,
                "{function} of {instance} returned {prefix}{}{log}",
                status.name()
            ),
            Error::ModelDescription { path, source } => write!(f, "{}: {source}", path.display()),
            Error::Io { what, source } => write!(f, "{what}: {source}"),
            Error::Integration(e) => e.fmt(f),
            Error::Invalid(m) => f.write_str(m),
            Error::Context { context, source } => write!(f, "{context}: {source}"),
        }
    }
}

impl std::error::Error for Error {}

impl From<String> for Error {
    fn from(m: String) -> Self {
        Error::Invalid(m)
    }
}

impl From<&str> for Error {
    fn from(m: &str) -> Self {
        Error::Invalid(m.to_string())
    }
}

impl From<ode::Error<Error>> for Error {
    fn from(e: ode::Error<Error>) -> Self {
        match e {
            // The right-hand side's own error (an FMU call) is the error.
            ode::Error::Rhs(e) => e,
            e => Error::Integration(Box::new(e)),
        }
    }
}

/// Adds context to the error of a result.
pub trait Context<T> {
    fn context(self, context: impl FnOnce() -> String) -> Result<T>;
}

impl<T, E: Into<Error>> Context<T> for std::result::Result<T, E> {
    fn context(self, context: impl FnOnce() -> String) -> Result<T> {
        self.map_err(|e| e.into().context(context()))
    }
}

/// For callers whose errors are messages (the CLI's commands): the one line a user reads.
impl From<Error> for String {
    fn from(e: Error) -> String {
        e.to_string()
    }
}
