//! The SSP parameter set reader (`.ssv`), from a file as the master reads one.
#![no_main]
use std::io::Write;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut f = tempfile::Builder::new()
        .suffix(".ssv")
        .tempfile()
        .expect("a temporary file");
    f.write_all(data).expect("written");
    let _ = flexarm_master::ssd::read_parameter_set(f.path());
});
