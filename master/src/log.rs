//! Collects what FMUs log (through fmi-sys's logger callback, which forwards to the `log`
//! crate with the instance name as target), so that an error report can show the failing
//! instance's own messages.

use std::collections::{HashMap, VecDeque};
use std::sync::{Mutex, Once};

const KEEP: usize = 50;

#[derive(Clone, Debug)]
pub struct Message {
    pub level: log::Level,
    pub text: String,
}

static MESSAGES: Mutex<Option<HashMap<String, VecDeque<Message>>>> = Mutex::new(None);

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
            .entry(record.target().to_string())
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

/// Takes the messages logged so far by `instance`.
pub fn drain(instance: &str) -> Vec<Message> {
    let mut guard = MESSAGES.lock().unwrap_or_else(|p| p.into_inner());
    guard
        .as_mut()
        .and_then(|m| m.remove(instance))
        .map(Vec::from)
        .unwrap_or_default()
}
