//! Collects what FMUs log (through the master's logger callbacks, `logger.rs`, which forward to
//! the `log` crate with the instance name as target), so that an error report can show the
//! failing instance's own messages.
//!
//! Messages are kept per thread and instance name: an FMU logs from the thread that called it,
//! so two systems run in two threads (tests, a library user's pool) each keep their own even
//! when their instances share a name.

use std::collections::{HashMap, VecDeque};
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
        if record.level() == log::Level::Warn {
            // A warning comes with a call that succeeded: nothing else would show it.
            eprintln!(
                "flexarm: warning from {}: {}",
                record.target(),
                record.args()
            );
        }
        let mut guard = MESSAGES.lock().unwrap_or_else(|p| p.into_inner());
        let queue = guard
            .get_or_insert_with(HashMap::new)
            .entry(key(record.target()))
            .or_default();
        if queue.len() == KEEP {
            queue.pop_front();
        }
        queue.push_back(Message {
            level: record.level(),
            text: record.args().to_string(),
        });
    }
    fn flush(&self) {}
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
