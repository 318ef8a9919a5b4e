//! `--isolate`: every FMU instance in a host process of its own, so that an FMU that crashes,
//! aborts or hangs ends the run with an error naming it instead of taking the master down
//! (docs/robustness.md). The host is this master's own code (`flexarm fmu-host`): it loads the
//! FMU and makes the calls the master sends over a Unix socket; the master never loads the
//! FMU's library itself.

mod host;
#[cfg(unix)]
mod remote;
mod wire;

pub use host::serve;
#[cfg(unix)]
pub(crate) use remote::Remote;

use std::ffi::OsString;
use std::path::PathBuf;
use std::time::Duration;

/// How to start a host process, and how long one FMU call may take there.
#[derive(Clone, Debug)]
pub struct Host {
    /// The program and its arguments: the `flexarm` binary and `fmu-host`.
    pub program: PathBuf,
    pub args: Vec<OsString>,
    /// A call that has not returned after this long ends the host and the run (`None`: wait).
    pub call_timeout: Option<Duration>,
}

impl Host {
    /// `program args...` as the host, refused where isolation is not available.
    pub fn new(
        program: PathBuf,
        args: Vec<OsString>,
        call_timeout: Option<Duration>,
    ) -> crate::Result<Host> {
        if cfg!(not(unix)) {
            return Err("--isolate needs a Unix system (Linux, macOS)".into());
        }
        Ok(Host {
            program,
            args,
            call_timeout,
        })
    }
}

/// Makes `theirs` the child's descriptor [`host::FD`] (and, on Linux, has the child killed
/// when the master dies, so that no host outlives its master).
#[cfg(unix)]
fn pass_descriptor(cmd: &mut std::process::Command, theirs: &std::os::unix::net::UnixStream) {
    use std::os::fd::AsRawFd;
    use std::os::unix::process::CommandExt;
    let fd = theirs.as_raw_fd();
    // SAFETY: the closure runs in the child between fork and exec and calls only
    // async-signal-safe functions (dup2, fcntl, prctl) on descriptors it owns.
    unsafe {
        cmd.pre_exec(move || {
            if fd == host::FD {
                // dup2 onto itself would keep close-on-exec set.
                let flags = libc::fcntl(fd, libc::F_GETFD);
                if flags < 0 || libc::fcntl(fd, libc::F_SETFD, flags & !libc::FD_CLOEXEC) < 0 {
                    return Err(std::io::Error::last_os_error());
                }
            } else if libc::dup2(fd, host::FD) < 0 {
                return Err(std::io::Error::last_os_error());
            }
            #[cfg(target_os = "linux")]
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            Ok(())
        })
    };
}
