//! The SSP system structure description reader: any text gives a description or an error.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let base = std::env::temp_dir();
        if let Ok(desc) = flexarm_master::SystemDescription::parse(text, &base) {
            // Written back, the description reads again.
            let again = desc.to_xml();
            if let Err(e) = flexarm_master::SystemDescription::parse(&again, &base) {
                panic!("a description read from the fuzz input does not read back: {e}\n{again}");
            }
        }
    }
});
