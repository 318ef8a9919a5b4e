// FMI 2.0's logger is a variadic C function, which stable Rust cannot define: a few lines of C
// (as the master's own master/src/logger.c) count the messages.
fn main() {
    println!("cargo:rerun-if-changed=src/logger.c");
    cc::Build::new().file("src/logger.c").compile("fuzz_logger");
}
