//! The archive layer: a `.fmu` / `.ssp` of any bytes is listed and unpacked within small limits
//! (central directory, names, sizes, ratios) or refused; nothing is written outside the folder.
#![no_main]
use flexarm_master::archive::{entry_names, unpack, Limits};
use std::io::Write;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("x.fmu");
    std::fs::File::create(&path)
        .and_then(|mut f| f.write_all(data))
        .expect("written");
    let _ = entry_names(&path);
    let dest = dir.path().join("out");
    std::fs::create_dir(&dest).expect("a folder");
    let limits = Limits {
        max_total: 1 << 20,
        max_entry: 1 << 19,
        max_entries: 64,
        ..flexarm_master::archive::Limits::default()
    };
    let _ = unpack(&path, &dest, "an .fmu", &limits);
    // Whatever was written is inside `dest`, and no link.
    for entry in walk(&dest) {
        let meta = std::fs::symlink_metadata(&entry).expect("listed");
        assert!(
            !meta.file_type().is_symlink(),
            "a link was unpacked: {}",
            entry.display()
        );
        assert!(entry.starts_with(&dest));
    }
    let outside: Vec<_> = std::fs::read_dir(dir.path())
        .expect("listed")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .filter(|n| n != "x.fmu" && n != "out")
        .collect();
    assert!(outside.is_empty(), "written beside the folder: {outside:?}");
});

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() && !p.is_symlink() {
                out.extend(walk(&p));
            }
            out.push(p);
        }
    }
    out
}
