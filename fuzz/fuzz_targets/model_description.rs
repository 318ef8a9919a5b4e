//! The tolerant modelDescription.xml reader (FMI 2.0 and 3.0): any text gives a model or an
//! error, never a panic or a hang.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(info) = model_description::read::ModelInfo::parse(text) {
            // What the master asks of a model it read.
            let _ = info.states();
            for v in &info.variables {
                let _ = info.variable(&v.name);
            }
        }
    }
});
