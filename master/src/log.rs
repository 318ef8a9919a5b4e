//! Collects what FMUs log (through the master's logger callbacks, `logger.rs`, which forward to
//! the `log` crate with the instance name as target), so that an error report can show the
//! failing instance's own messages.
//!
//! Messages are kept per thread and instance name: an FMU logs from the thread that called it,
//! so two systems run in two threads (tests, a library user's pool) each keep their own even
//! when their instances share a name.

use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, Once};
use std::thread::ThreadId;

/// Where a message is kept: the calling thread and the instance's name.
type Key = (ThreadId, String);

fn key(instance: &str) -> Key {
    (std::thread::current().id(), instance.to_string())
}

const KEEP: usize = 50;

#[derive(Clone, Debug)]
pub struct Message {
    pub level: log::Level,
    pub text: String,
}

static MESSAGES: Mutex<Option<HashMap<Key, VecDeque<Message>>>> = Mutex::new(None);

struct Collector;

impl log::Log for Collector {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        if record.module_path() != Some("logger") {
            return; // only the FMUs' messages
        }
        keep(record.target(), record.level(), record.args().to_string());
    }
    fn flush(&self) {}
}

/// Whether a warning is printed on stderr when it is logged (not in an FMU host process: the
/// master prints what its hosts forward).
static ECHO: AtomicBool = AtomicBool::new(true);

/// Files `text` under `instance` (at most [`KEEP`] messages each), a warning printed as well.
pub(crate) fn keep(instance: &str, level: log::Level, text: String) {
    if level == log::Level::Warn && ECHO.load(Ordering::Relaxed) {
        // A warning comes with a call that succeeded: nothing else would show it.
        eprintln!("flexarm: warning from {instance}: {text}");
    }
    let mut guard = MESSAGES.lock().unwrap_or_else(|p| p.into_inner());
    let queue = guard
        .get_or_insert_with(HashMap::new)
        .entry(key(instance))
        .or_default();
    if queue.len() == KEEP {
        queue.pop_front();
    }
    queue.push_back(Message { level, text });
}

/// Warnings are kept but not printed (an FMU host: its master prints them).
pub(crate) fn quiet_warnings() {
    ECHO.store(false, Ordering::Relaxed);
}

/// Installs the collector (once per process).
pub fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if log::set_logger(&Collector).is_ok() {
            log::set_max_level(log::LevelFilter::Trace);
        }
    });
}

/// The warnings `instance` logged since its log was last cleared (a run's own: every run
/// clears the logs of its instances when it starts), oldest first.
pub fn warnings(instance: &str) -> Vec<String> {
    let guard = MESSAGES.lock().unwrap_or_else(|p| p.into_inner());
    guard
        .as_ref()
        .and_then(|m| m.get(&key(instance)))
        .map(|q| {
            q.iter()
                .filter(|m| m.level == log::Level::Warn)
                .map(|m| m.text.clone())
                .collect()
        })
        .unwrap_or_default()
}

/// Forgets what `instance` logged: a new instance or a new run starts with a log of its own
/// (the FMI 2.0 logger names the instance, so runs that reuse a name would share one).
pub fn clear(instance: &str) {
    drain(instance);
}

/// Takes the messages logged so far by `instance`.
pub fn drain(instance: &str) -> Vec<Message> {
    let mut guard = MESSAGES.lock().unwrap_or_else(|p| p.into_inner());
    guard
        .as_mut()
        .and_then(|m| m.remove(&key(instance)))
        .map(Vec::from)
        .unwrap_or_default()
}
