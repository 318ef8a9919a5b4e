// The FMI 2.0 logger callback is variadic: master/src/logger.c formats the message (the cc
// crate compiles it; fmi-sys already builds with cc, so no new crate).
fn main() {
    println!("cargo:rerun-if-changed=src/logger.c");
    cc::Build::new()
        .file("src/logger.c")
        .compile("flexarm_logger");
}
