//! The packager: FMU crates (ours from the catalogue `fmus.json`, or a user's) built for every
//! platform, described by their own built library for their resources, and written as FMI 2.0
//! and FMI 3.0 archives; the paper scenarios as self-contained `.ssp` bundles.
//!
//! - [`catalogue`]: what to package (crate + resources);
//! - [`crates`]: cargo's description of a crate, and the built library's own table;
//! - [`darwin`]: the macOS binaries, built on Linux;
//! - this module: the build routes per platform, the archives.

pub mod catalogue;
pub mod crates;
pub mod darwin;

use crate::checkout::{target_dir, version_dir, workspace_root};
use catalogue::Entry;
use crates::{describe, CrateInfo, Described};
use flexarm_master::SystemDescription;
pub use model_description::FmiVersion;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

/// A platform an FMU carries a binary for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    /// x86-64 Linux, glibc 2.17 or newer (the manylinux2014 baseline).
    Linux64,
    /// x86-64 Windows.
    Win64,
    /// macOS 10.13+ on Intel and 11.0+ on Apple silicon, cross-built on Linux ([`darwin`]).
    Darwin64,
    /// 64-bit ARM Linux (glibc 2.17 and newer): FMI 3.0's `aarch64-linux`; FMI 2.0 has no
    /// folder for it, so only the FMI 3.0 archives carry it.
    Aarch64Linux,
}

impl std::str::FromStr for Platform {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "linux64" => Ok(Platform::Linux64),
            "win64" => Ok(Platform::Win64),
            "darwin64" => Ok(Platform::Darwin64),
            "aarch64-linux" => Ok(Platform::Aarch64Linux),
            other => Err(format!(
                "unknown platform '{other}' (linux64, win64, aarch64-linux, darwin64)"
            )),
        }
    }
}

const LINUX_TARGET: &str = "x86_64-unknown-linux-gnu";
/// zig links against this glibc version's symbols, whatever the build machine has.
const LINUX_GLIBC: &str = "2.17";
const WINDOWS_TARGET: &str = "x86_64-pc-windows-gnu";
const ARM_TARGET: &str = "aarch64-unknown-linux-gnu";
const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";

impl Platform {
    /// The binaries of the library `stem` that an archive of `version` carries for this
    /// platform: (folder under `binaries/`, the built file). FMI 2.0 has no folder for
    /// aarch64-linux, and one (`darwin64`, a universal binary) for both macOS architectures.
    pub fn binaries(
        self,
        version: FmiVersion,
        stem: &str,
        native_linux: bool,
    ) -> Vec<(&'static str, PathBuf)> {
        let cross =
            |target: &str, file: String| cross_dir().join(target).join("release").join(file);
        let one = |folder, path| vec![(folder, path)];
        match (version, self) {
            (FmiVersion::Fmi2, Platform::Linux64) => {
                one("linux64", linux_library(stem, native_linux))
            }
            (FmiVersion::Fmi3, Platform::Linux64) => {
                one("x86_64-linux", linux_library(stem, native_linux))
            }
            (FmiVersion::Fmi2, Platform::Win64) => {
                one("win64", cross(WINDOWS_TARGET, format!("{stem}.dll")))
            }
            (FmiVersion::Fmi3, Platform::Win64) => one(
                "x86_64-windows",
                cross(WINDOWS_TARGET, format!("{stem}.dll")),
            ),
            (FmiVersion::Fmi2, Platform::Aarch64Linux) => Vec::new(),
            (FmiVersion::Fmi3, Platform::Aarch64Linux) => {
                one("aarch64-linux", cross(ARM_TARGET, format!("lib{stem}.so")))
            }
            (FmiVersion::Fmi2, Platform::Darwin64) => one("darwin64", darwin::universal(stem)),
            (FmiVersion::Fmi3, Platform::Darwin64) => darwin::Arch::ALL
                .iter()
                .map(|&a| (a.fmi3_folder(), darwin::library(a, stem)))
                .collect(),
        }
    }

    fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 | Platform::Aarch64Linux => "so",
            Platform::Win64 => "dll",
            Platform::Darwin64 => "dylib",
        }
    }
}

/// The linux64 `lib<stem>.so`: the glibc 2.17 build, or this machine's with `native_linux`
/// (the library the packager loads to describe an FMU).
pub fn linux_library(stem: &str, native_linux: bool) -> PathBuf {
    let dir = if native_linux {
        target_dir()
    } else {
        target_dir().join(LINUX_TARGET)
    };
    dir.join("release").join(format!("lib{stem}.so"))
}

/// What `flexarm package` builds.
#[derive(Clone, Debug)]
pub struct Build {
    pub platforms: Vec<Platform>,
    /// linux64 linked against the build machine's own glibc instead of the 2.17 baseline (for
    /// machines without zig; the binaries then need that glibc or newer).
    pub native_linux: bool,
    /// `platforms` were asked for by name (`--platforms`): each must be built. Otherwise
    /// ([`Build::resolve`]) a platform whose toolchain is missing is skipped, and linux64
    /// without zig is built against this machine's glibc.
    pub exactly: bool,
}

impl Build {
    /// What can be built here: with `exactly`, the platforms asked for, or the first missing
    /// tool as the error; otherwise every platform whose toolchain is found (linux64 always,
    /// natively when zig is missing), and one line per platform skipped or changed, naming
    /// the tool it lacks.
    pub fn resolve(&self) -> Result<(Build, Vec<String>), String> {
        let mut out = Build {
            platforms: Vec::new(),
            ..self.clone()
        };
        let mut notes = Vec::new();
        for &p in &self.platforms {
            match (missing_tool(p, out.native_linux), self.exactly) {
                (None, _) => out.platforms.push(p),
                (Some(why), true) => return Err(why),
                (Some(why), false) if p == Platform::Linux64 => {
                    out.native_linux = true;
                    out.platforms.push(p);
                    notes.push(format!(
                        "{why}\n  so linux64 is built against this machine's glibc (the binaries \
                         need it or newer)"
                    ));
                }
                (Some(why), false) => notes.push(format!("skipped: {why}")),
            }
        }
        Ok((out, notes))
    }
}

/// The tool `p`'s build route lacks on this machine (its message), if any.
fn missing_tool(p: Platform, native_linux: bool) -> Option<String> {
    match p {
        Platform::Linux64 if native_linux => None,
        Platform::Linux64 => cargo_zigbuild(LINUX64_ZIG, LINUX64_OTHERWISE).err(),
        Platform::Win64 => win64_tools().err(),
        Platform::Aarch64Linux => aarch64_tools().err(),
        Platform::Darwin64 => darwin::tools().err(),
    }
}

impl Default for Build {
    fn default() -> Self {
        Build {
            platforms: vec![
                Platform::Linux64,
                Platform::Win64,
                Platform::Aarch64Linux,
                Platform::Darwin64,
            ],
            native_linux: false,
            exactly: false,
        }
    }
}

/// The separate target folder of the Windows build-std route: its compiler is not the one
/// that builds the rest of the workspace.
fn cross_dir() -> PathBuf {
    target_dir().join("cross")
}

/// What one cargo invocation builds: packages of one workspace.
struct Selection {
    /// `<workspace>/Cargo.toml`.
    manifest: String,
    packages: Vec<String>,
    /// The packages' library stems (`CrateInfo::library`).
    libraries: Vec<String>,
}

impl Selection {
    /// The arguments that build every package at once: `--manifest-path M -p A -p B ...`.
    fn args(&self) -> Vec<String> {
        let mut a = vec!["--manifest-path".to_string(), self.manifest.clone()];
        for p in &self.packages {
            a.extend(["-p".to_string(), p.clone()]);
        }
        a
    }
}

/// The selections that build `crates`, one per workspace.
fn selections(crates: &[&CrateInfo]) -> Vec<Selection> {
    let mut roots: Vec<&PathBuf> = crates.iter().map(|c| &c.workspace_root).collect();
    roots.sort();
    roots.dedup();
    roots
        .into_iter()
        .map(|root| {
            let of_root = || crates.iter().filter(|c| &c.workspace_root == root);
            let sorted = |mut v: Vec<String>| {
                v.sort_unstable();
                v.dedup();
                v
            };
            Selection {
                manifest: root.join("Cargo.toml").to_string_lossy().into_owned(),
                packages: sorted(of_root().map(|c| c.package.clone()).collect()),
                libraries: sorted(of_root().map(|c| c.library.clone()).collect()),
            }
        })
        .collect()
}

/// A program on PATH (or at an absolute path), if it exists.
fn find_program(name: &str) -> Option<PathBuf> {
    let p = Path::new(name);
    if p.is_absolute() {
        return p.exists().then(|| p.to_path_buf());
    }
    std::env::split_paths(&std::env::var_os("PATH")?)
        .map(|d| d.join(name))
        .find(|c| c.is_file())
}

/// The newest folder matching `<root>/<version>/<rest>` (headers of an installed compiler).
fn newest_include(root: &str, rest: &str) -> Option<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(root)
        .ok()?
        .filter_map(|e| e.ok())
        .map(|e| e.path().join(rest))
        .filter(|p| p.is_dir())
        .collect();
    found.sort();
    found.pop()
}

fn run_cargo(mut cmd: Command, what: &str) -> Result<(), String> {
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run the {what} build: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!(
            "the {what} build of the FMU libraries failed ({status})"
        ))
    }
}

/// How a platform's binaries are linked to export only the FMI functions and the describe
/// hook (`fmu_export::is_fmu_export`): rustc exports every `#[no_mangle]` of every crate.
#[derive(Clone, Copy)]
enum Exports<'a> {
    /// ELF: a version script of the FMI names. zig's linker takes it in place of rustc's,
    /// rust-lld merges both (rustc's exact names then win over a wildcard): it also names
    /// `fmu_export::FOREIGN_EXPORTS` local.
    VersionScript,
    /// PE: rustc's linker wrapped (`mingw_linker`), its `.def` export list cut to FMI names.
    Wrapped,
    /// Mach-O: this linker wrapper (`darwin::linker`) cuts rustc's exported-symbols list, then
    /// runs `ld64.lld`.
    MachO(&'a Path),
}

fn link_dir() -> Result<PathBuf, String> {
    let dir = target_dir().join("link");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok(dir)
}

fn write_if_changed(path: &Path, text: &str) -> Result<(), String> {
    if std::fs::read_to_string(path).ok().as_deref() != Some(text) {
        std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

/// FNV-1a of `text`: a file name that changes with its contents.
fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

/// The rustc arguments of `exports`.
fn export_args(exports: Exports) -> Result<Vec<String>, String> {
    Ok(match exports {
        Exports::VersionScript => {
            let globals: String = fmu_export::FMU_EXPORT_PREFIXES
                .iter()
                .map(|p| format!("{p}*; "))
                .collect();
            let text = format!(
                "{{\n  global: {globals}\n  local: {}; *;\n}};\n",
                fmu_export::FOREIGN_EXPORTS.join("; ")
            );
            // The text in the name: cargo relinks when the arguments change, not the file.
            let map = link_dir()?.join(format!("fmi-exports-{:016x}.map", fnv(&text)));
            write_if_changed(&map, &text)?;
            vec![
                "-C".into(),
                format!("link-arg=-Wl,--version-script={}", map.display()),
            ]
        }
        Exports::Wrapped => Vec::new(),
        Exports::MachO(linker) => vec![
            "-C".into(),
            format!("linker={}", linker.display()),
            // rustc then speaks ld64's options, to lld (`-flavor darwin`).
            "-C".into(),
            "linker-flavor=ld64.lld".into(),
        ],
    })
}

/// The win64 linker: `gcc` after cutting rustc's `.def` export list (GNU ld's
/// `--exclude-symbols` does not reach names a `.def` lists) to the FMI names.
fn mingw_linker(gcc: &Path) -> Result<PathBuf, String> {
    let pattern = fmu_export::FMU_EXPORT_PREFIXES.join("|");
    let script = format!(
        "#!/bin/sh\n# Written by flexarm package: links with {gcc}, exporting only the FMI functions\n\
         # and the describe hook (rustc's .def lists every #[no_mangle] of every crate).\n\
         set -e\nfor a in \"$@\"; do\n  case \"$a\" in\n    *.def)\n      f=\"${{a#-Wl,}}\"\n      \
         awk '/^EXPORTS/ {{ e = 1; print; next }} e && $1 !~ /^\"?({pattern})/ {{ next }} {{ print }}' \"$f\" > \"$f.fmi\"\n      \
         mv \"$f.fmi\" \"$f\" ;;\n  esac\ndone\nexec {gcc} \"$@\"\n",
        gcc = gcc.display()
    );
    write_script("win64-linker", &script)
}

/// Writes the linker wrapper `script` as `target/link/<stem>-<hash of the text>.sh`,
/// executable (the text in the name: cargo relinks when the arguments change, not the file).
fn write_script(stem: &str, script: &str) -> Result<PathBuf, String> {
    let path = link_dir()?.join(format!("{stem}-{:016x}.sh", fnv(script)));
    write_if_changed(&path, script)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755))
            .map_err(|e| format!("cannot make {} executable: {e}", path.display()))?;
    }
    Ok(path)
}

/// Runs `make()` + `rustc --manifest-path M -p <package> -- <export args>` once per package
/// of `select`: `cargo rustc` passes link arguments to that package's cdylib only (its
/// dependencies are built as `cargo build` would).
fn run_rustc(
    make: impl Fn() -> Command,
    select: &Selection,
    exports: Exports,
    what: &str,
) -> Result<(), String> {
    let args = export_args(exports)?;
    for p in &select.packages {
        let mut cmd = make();
        cmd.args(["--manifest-path", &select.manifest, "-p", p])
            .arg("--")
            .args(&args);
        run_cargo(cmd, what)?;
    }
    Ok(())
}

/// The host's own cargo, building for the host: `shipped` binaries linked to export only the
/// FMI names, the others (describing a library) as `cargo build` links them.
fn build_native(select: &Selection, what: &str, shipped: bool) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let make = |sub: &str| {
        let mut cmd = Command::new(&cargo);
        cmd.current_dir(workspace_root())
            .args([sub, "--release", "--lib", "--target-dir"])
            .arg(target_dir());
        cmd
    };
    if shipped {
        run_rustc(|| make("rustc"), select, Exports::VersionScript, what)
    } else {
        let mut cmd = make("build");
        cmd.args(select.args());
        run_cargo(cmd, what)
    }
}

/// bindgen (in fmi-sys) parses the FMI headers with libclang; under zigbuild it needs clang's
/// own headers and the target's C headers spelled out.
fn bindgen_headers(cmd: &mut Command, target: &str, c_headers: &[&str]) {
    let clang = std::fs::read_dir("/usr/lib")
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("llvm-"))
        .filter_map(|e| newest_include(&e.path().join("lib/clang").to_string_lossy(), "include"))
        .max();
    let args: Vec<String> = clang
        .map(|i| format!("-I{}", i.display()))
        .into_iter()
        .chain(c_headers.iter().map(|h| format!("-I{h}")))
        .collect();
    cmd.env(format!("BINDGEN_EXTRA_CLANG_ARGS_{target}"), args.join(" "));
}

/// cargo-zigbuild (installed with zig into `.venv` by tools/setup.sh), and the venv's `bin`.
fn cargo_zigbuild(platform: &str, otherwise: &str) -> Result<(PathBuf, PathBuf), String> {
    let venv = workspace_root().join(".venv").join("bin");
    let zigbuild = find_program("cargo-zigbuild")
        .or_else(|| find_program(&venv.join("cargo-zigbuild").to_string_lossy()))
        .ok_or(format!(
            "cannot build {platform}: cargo-zigbuild is not installed (tools/setup.sh installs \
             it and zig into .venv); {otherwise}"
        ))?;
    Ok((zigbuild, venv))
}

const LINUX64_ZIG: &str = "linux64 for glibc 2.17";
const LINUX64_OTHERWISE: &str = "or build against this machine's glibc with --native-linux";

/// linux64: cargo-zigbuild with the glibc 2.17 baseline (zig from the `ziglang` wheel; both
/// installed into `.venv` by tools/setup.sh), or the host's cargo with `native_linux`.
fn build_linux64(select: &Selection, native: bool) -> Result<(), String> {
    let root = workspace_root();
    if native {
        return build_native(select, "linux64 (native glibc)", true);
    }
    let (zigbuild, venv) = cargo_zigbuild(LINUX64_ZIG, LINUX64_OTHERWISE)?;
    // cargo-zigbuild finds zig as `python -m ziglang`: the venv's python first.
    let path = std::env::join_paths(std::iter::once(venv).chain(std::env::split_paths(
        &std::env::var_os("PATH").unwrap_or_default(),
    )))
    .map_err(|e| format!("PATH: {e}"))?;
    let make = || {
        let mut cmd = Command::new(&zigbuild);
        cmd.current_dir(&root)
            .env("PATH", &path)
            .args(["rustc", "--release", "--lib", "--target"])
            .arg(format!("{LINUX_TARGET}.{LINUX_GLIBC}"))
            .arg("--target-dir")
            .arg(target_dir());
        bindgen_headers(
            &mut cmd,
            LINUX_TARGET,
            &["/usr/include/x86_64-linux-gnu", "/usr/include"],
        );
        cmd
    };
    run_rustc(
        make,
        select,
        Exports::VersionScript,
        "linux64 (glibc 2.17, cargo-zigbuild)",
    )
}

/// win64: a rustup-installed `x86_64-pc-windows-gnu` target if there is one; else Debian's
/// Rust (`rustc-web`, `cargo-web`, `rust-web-src`) compiling std for the target
/// (`-Z build-std`); both link with mingw-w64.
/// win64's tools: the mingw-w64 linker, and whether a rustup target (else Debian's Rust with
/// its std sources) compiles for Windows.
fn win64_tools() -> Result<(PathBuf, bool), String> {
    let gcc = find_program(MINGW_GCC).ok_or(
        "cannot build win64: the mingw-w64 linker x86_64-w64-mingw32-gcc is missing \
         (Debian: gcc-mingw-w64-x86-64; tools/setup.sh installs it); or package linux64 only \
         with --platforms linux64",
    )?;
    let rustup_target = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .is_ok_and(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .any(|l| l.trim() == WINDOWS_TARGET)
        });
    let debian_std = Path::new("/usr/lib/rustlib/src/rust/library").is_dir()
        && Path::new("/usr/bin/rustc").exists()
        && Path::new("/usr/bin/cargo").exists();
    if !rustup_target && !debian_std {
        return Err(
            "cannot build win64: neither a rustup target x86_64-pc-windows-gnu nor \
                    Debian's rustc-web + cargo-web + rust-web-src is installed (tools/setup.sh \
                    installs the latter); or package linux64 only with --platforms linux64"
                .into(),
        );
    }
    Ok((gcc, rustup_target))
}

fn build_win64(select: &Selection) -> Result<(), String> {
    let root = workspace_root();
    let (gcc, rustup_target) = win64_tools()?;
    let linker = mingw_linker(&gcc)?;
    let make = || {
        let mut cmd = if rustup_target {
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let mut c = Command::new(cargo);
            c.args(["rustc", "--release", "--lib", "--target", WINDOWS_TARGET]);
            c
        } else {
            let mut c = Command::new("/usr/bin/cargo");
            // RUSTC_BOOTSTRAP: -Z build-std on a stable compiler, for this build only.
            c.env("RUSTC", "/usr/bin/rustc")
                .env("RUSTC_BOOTSTRAP", "1")
                .env_remove("RUSTUP_TOOLCHAIN")
                .args(["rustc", "--release", "--lib", "--target", WINDOWS_TARGET])
                .args(["-Z", "build-std=std,panic_unwind"]);
            c
        };
        cmd.current_dir(&root)
            .arg("--target-dir")
            .arg(cross_dir())
            .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", &linker);
        // bindgen needs the mingw headers (mm_malloc.h) for the Windows target.
        if let Some(inc) = newest_include("/usr/lib/gcc/x86_64-w64-mingw32", "include") {
            cmd.env(
                format!("BINDGEN_EXTRA_CLANG_ARGS_{WINDOWS_TARGET}"),
                format!("-I{}", inc.display()),
            );
        }
        cmd
    };
    run_rustc(make, select, Exports::Wrapped, "win64")
}

/// aarch64-linux's tools: the build-std route and the target's C headers.
fn aarch64_tools() -> Result<(ZigBuildStd, &'static Path), String> {
    let route = ZigBuildStd::find(
        "aarch64-linux",
        "or leave the platform out with --platforms linux64,win64",
    )?;
    let headers = Path::new("/usr/aarch64-linux-gnu/include");
    if !headers.is_dir() {
        return Err(
            "cannot build aarch64-linux: the target's C headers are missing \
                    (Debian: gcc-aarch64-linux-gnu; tools/setup.sh installs it)"
                .into(),
        );
    }
    Ok((route, headers))
}

/// aarch64-linux: Debian's Rust compiling std for the target (`-Z build-std`, as for win64),
/// linked by cargo-zigbuild against the glibc 2.17 symbols (zig from the venv), with the
/// target's C headers from Debian's cross compiler for bindgen.
fn build_aarch64(select: &Selection) -> Result<(), String> {
    let (route, headers) = aarch64_tools()?;
    let make = || {
        let mut cmd = route.command(&format!("{ARM_TARGET}.{LINUX_GLIBC}"));
        bindgen_headers(&mut cmd, ARM_TARGET, &[&headers.to_string_lossy()]);
        cmd
    };
    run_rustc(
        make,
        select,
        Exports::VersionScript,
        "aarch64-linux (glibc 2.17, build-std, cargo-zigbuild)",
    )
}

/// The route of aarch64-linux and darwin64: cargo-zigbuild (the C compiler and, for ELF, the
/// linker) driving Debian's Rust, which compiles std for the target (`-Z build-std`).
struct ZigBuildStd {
    zigbuild: PathBuf,
    /// The venv first (cargo-zigbuild finds zig as `python -m ziglang`), then Debian's cargo
    /// and rustc before any other: cargo-zigbuild runs `cargo`.
    path: std::ffi::OsString,
    /// The venv's `bin`.
    venv: PathBuf,
}

impl ZigBuildStd {
    /// The route's parts for building `platform`, or what is missing (and `otherwise`, what
    /// the user can do instead).
    fn find(platform: &str, otherwise: &str) -> Result<ZigBuildStd, String> {
        let (zigbuild, venv) = cargo_zigbuild(platform, otherwise)?;
        if !(Path::new("/usr/lib/rustlib/src/rust/library").is_dir()
            && Path::new("/usr/bin/cargo").exists())
        {
            return Err(format!(
                "cannot build {platform}: Debian's rustc-web, cargo-web and rust-web-src are \
                 missing (tools/setup.sh installs them); {otherwise}"
            ));
        }
        let path =
            std::env::join_paths([venv.clone(), PathBuf::from("/usr/bin")].into_iter().chain(
                std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default()),
            ))
            .map_err(|e| format!("PATH: {e}"))?;
        Ok(ZigBuildStd {
            zigbuild,
            path,
            venv,
        })
    }

    /// `cargo-zigbuild rustc --release --lib --target <target>` with std compiled for it, into
    /// the cross folder.
    fn command(&self, target: &str) -> Command {
        let mut cmd = Command::new(&self.zigbuild);
        cmd.current_dir(workspace_root())
            .env("PATH", &self.path)
            .env("CARGO", "/usr/bin/cargo")
            .env("RUSTC", "/usr/bin/rustc")
            .env("RUSTC_BOOTSTRAP", "1")
            .env_remove("RUSTUP_TOOLCHAIN")
            .args(["rustc", "--release", "--lib", "--target", target])
            .args(["-Z", "build-std=std,panic_unwind", "--target-dir"])
            .arg(cross_dir());
        cmd
    }
}

/// Builds the release shared libraries of `crates` for every platform of `build`.
pub fn build_crates(crates: &[&CrateInfo], build: &Build) -> Result<(), String> {
    for select in selections(crates) {
        build_selected(&select, build)?;
    }
    Ok(())
}

/// Builds the packages of `select` (ours, or a user's crate in its own workspace) for every
/// platform of `build`, into this workspace's target folders.
fn build_selected(packages: &Selection, build: &Build) -> Result<(), String> {
    for p in &build.platforms {
        match p {
            Platform::Linux64 => build_linux64(packages, build.native_linux)?,
            Platform::Win64 => build_win64(packages)?,
            Platform::Aarch64Linux => build_aarch64(packages)?,
            Platform::Darwin64 => darwin::build(packages)?,
        }
    }
    Ok(())
}

/// The contents of one `.fmu` besides its binaries.
pub struct Archive<'a> {
    pub id: &'a str,
    /// File stem of the shared library (`lib<stem>.so`, `<stem>.dll`).
    pub library: &'a str,
    pub xml: String,
    pub html: String,
    pub resources: &'a [(String, Vec<u8>)],
}

/// Writes one archive into `version_dir(version, out)` with the library built for every platform.
pub fn write_archive(
    a: &Archive,
    out: &Path,
    build: &Build,
    version: FmiVersion,
) -> Result<PathBuf, String> {
    let id = a.id;
    let out = &version_dir(version, out);
    let mut binaries = Vec::new();
    for p in &build.platforms {
        for (folder, lib) in p.binaries(version, a.library, build.native_linux) {
            let bytes = std::fs::read(&lib)
                .map_err(|e| format!("cannot read {} (build it first): {e}", lib.display()))?;
            binaries.push((format!("binaries/{folder}/{id}.{}", p.extension()), bytes));
        }
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join(format!("{id}.fmu"));
    let file = File::create(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut zip = ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let mut add = |name: &str, bytes: &[u8]| -> Result<(), String> {
        zip.start_file(name, opts)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        zip.write_all(bytes)
            .map_err(|e| format!("{}: {e}", path.display()))
    };
    add("modelDescription.xml", a.xml.as_bytes())?;
    for (name, bytes) in &binaries {
        add(name, bytes)?;
    }
    for (name, bytes) in a.resources {
        add(&format!("resources/{name}"), bytes)?;
    }
    add("documentation/index.html", a.html.as_bytes())?;
    zip.finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// One FMU to package: what to package, its crate, and its built library's description.
pub struct Fmu {
    pub entry: Entry,
    pub crate_info: CrateInfo,
    pub described: Described,
}

impl Fmu {
    pub fn model_identifier(&self) -> &str {
        self.described.model_identifier()
    }
}

/// The crates of `entries`, asked of cargo once per crate folder.
fn crate_infos(entries: &[Entry]) -> Result<Vec<CrateInfo>, String> {
    let mut known: Vec<(PathBuf, CrateInfo)> = Vec::new();
    entries
        .iter()
        .map(|e| {
            if let Some((_, c)) = known.iter().find(|(d, _)| d == &e.crate_dir) {
                return Ok(c.clone());
            }
            let c = CrateInfo::of(&e.crate_dir)?;
            known.push((e.crate_dir.clone(), c.clone()));
            Ok(c)
        })
        .collect()
}

/// Builds (unless `no_build`) the crates of `entries` and describes each FMU with the library
/// `host(crate)` (this machine's build: every platform's binary is built from the same source).
fn built(
    entries: &[Entry],
    build: impl FnOnce(&[&CrateInfo]) -> Result<(), String>,
    host: impl Fn(&CrateInfo) -> PathBuf,
) -> Result<Vec<Fmu>, String> {
    let infos = crate_infos(entries)?;
    build(&infos.iter().collect::<Vec<_>>())?;
    entries
        .iter()
        .zip(infos)
        .map(|(entry, crate_info)| {
            let staged = entry.stage()?;
            let described = describe(&host(&crate_info), Some(staged.path()))?;
            Ok(Fmu {
                entry: entry.clone(),
                crate_info,
                described,
            })
        })
        .collect()
}

/// The FMUs of `entries`, built for what of `build` this machine can build
/// ([`Build::resolve`], each platform skipped said on stderr) and described, with that build.
pub fn build_and_describe(
    entries: &[Entry],
    build: &Build,
    no_build: bool,
) -> Result<(Vec<Fmu>, Build), String> {
    let build = if no_build {
        build.clone()
    } else {
        let (resolved, notes) = build.resolve()?;
        for n in notes {
            eprintln!("flexarm: {n}");
        }
        resolved
    };
    let fmus = built(
        entries,
        |crates| {
            if no_build {
                Ok(())
            } else {
                build_crates(crates, &build)
            }
        },
        |c| linux_library(&c.library, build.native_linux),
    )?;
    Ok((fmus, build))
}

/// The FMUs of `entries` described by this machine's native build (`flexarm xml`: no cross
/// toolchain needed).
pub fn describe_native(entries: &[Entry]) -> Result<Vec<Fmu>, String> {
    built(
        entries,
        |crates| {
            for select in selections(crates) {
                build_native(&select, "native", false)?;
            }
            Ok(())
        },
        |c| linux_library(&c.library, true),
    )
}

/// Writes `<out>/<id>.fmu` (FMI 2.0) and `<out>/fmi3/<id>.fmu` (FMI 3.0) of every FMU.
pub fn write_fmus(fmus: &[Fmu], out: &Path, build: &Build) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    for fmu in fmus {
        let resources = fmu.entry.read_resources()?;
        for version in FmiVersion::ALL {
            let d = &fmu.described;
            let archive = Archive {
                id: fmu.model_identifier(),
                library: &fmu.crate_info.library,
                xml: match version {
                    FmiVersion::Fmi2 => d.xml2.clone(),
                    FmiVersion::Fmi3 => d.xml3.clone(),
                },
                html: d.html.clone(),
                resources: &resources,
            };
            written.push(write_archive(&archive, out, build, version)?);
        }
    }
    Ok(written)
}

/// `flexarm package-crate DIR`: any crate whose `cdylib` uses `fmu_export::export_fmu!`, its
/// `resources/` folder included, the same way as ours.
pub fn package_crate(dir: &Path, out: &Path, build: &Build) -> Result<Vec<PathBuf>, String> {
    let (fmus, build) = build_and_describe(&[catalogue::of_crate(dir)?], build, false)?;
    write_fmus(&fmus, out, &build)
}

/// `flexarm package --arm FILE [--id ID]`: an arm of the user's own, the plant's crate with
/// `FILE` as its `resources/arm.json` (its `modelIdentifier` replaced by `id` when given),
/// checked before anything is built.
pub fn package_arm(
    file: &Path,
    id: Option<&str>,
    out: &Path,
    build: &Build,
    no_build: bool,
) -> Result<Vec<PathBuf>, String> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| format!("cannot read the arm configuration {}: {e}", file.display()))?;
    let at = |e: String| format!("{}: {e}", file.display());
    let staged = flexarm_master::temp::TempDir::new("flexarm-arm-")?;
    let text = match id {
        None => text,
        Some(id) => {
            // Only the identifier changes: the rest of the file goes in as the user wrote it.
            let mut v: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| at(format!("invalid arm configuration: {e}")))?;
            match v.get_mut("modelIdentifier") {
                Some(m) => *m = serde_json::Value::String(id.to_string()),
                None => return Err(at("invalid arm configuration: no modelIdentifier".into())),
            }
            serde_json::to_string_pretty(&v).map_err(|e| at(e.to_string()))?
        }
    };
    let config = fmu_plant::config::ArmConfig::from_json(&text).map_err(at)?;
    config.check().map_err(at)?;
    let to = staged.path().join(fmu_plant::config::RESOURCE_FILE);
    std::fs::write(&to, &text).map_err(|e| format!("cannot write {}: {e}", to.display()))?;
    let entry = Entry {
        crate_dir: workspace_root().join("fmu-plant/fmu"),
        resources: vec![(fmu_plant::config::RESOURCE_FILE.to_string(), to)],
    };
    let (fmus, build) = build_and_describe(&[entry], build, no_build)?;
    write_fmus(&fmus, out, &build)
}

/// Builds (unless `no_build`) and writes every shipped FMU into `out`, and every paper
/// scenario as a self-contained `.ssp` into the sibling folder `ssp/`; returns the files
/// written.
pub fn package_all(out: &Path, build: &Build, no_build: bool) -> Result<Vec<PathBuf>, String> {
    let (fmus, build) = build_and_describe(&catalogue::shipped()?, build, no_build)?;
    let mut written = write_fmus(&fmus, out, &build)?;
    let ssp_dir = out.with_file_name("ssp");
    for s in crate::scenarios::all() {
        written.push(write_ssp(s.name, &s.system, out, &ssp_dir)?);
    }
    Ok(written)
}

/// An identifier (letters, digits, `_`, not starting with a digit): OMSimulator refuses other
/// system names, e.g. `deluca-fig5`.
pub fn identifier(name: &str) -> String {
    let mut id: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if !id.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        id.insert(0, '_');
    }
    id
}

/// Writes `<out>/<name>.ssp`: a self-contained SSP archive of `system` with
/// `SystemStructure.ssd` at its root and every FMU it uses, copied from `fmus`, under
/// `resources/`, with each component's parameters as `resources/<component>.ssv`; system and
/// component names made identifiers. Other tools (libcosim, OMSimulator) run it as it is.
pub fn write_ssp(
    name: &str,
    system: &SystemDescription,
    fmus: &Path,
    out: &Path,
) -> Result<PathBuf, String> {
    let mut ssd = system.clone();
    ssd.name = identifier(&system.name);
    let mut files: Vec<String> = Vec::new();
    let renamed: Vec<(String, String)> = ssd
        .components
        .iter()
        .map(|c| (c.name.clone(), identifier(&c.name)))
        .collect();
    for c in &mut ssd.components {
        let file = Path::new(&c.source)
            .file_name()
            .ok_or(format!("component '{}' has no FMU file name", c.name))?
            .to_string_lossy()
            .into_owned();
        c.source = format!("resources/{file}");
        c.name = identifier(&c.name);
        if !files.contains(&file) {
            files.push(file);
        }
    }
    let rename = |n: &mut String| {
        if let Some((_, new)) = renamed.iter().find(|(old, _)| old == n) {
            *n = new.clone();
        }
    };
    for c in &mut ssd.connections {
        rename(&mut c.start_element);
        rename(&mut c.end_element);
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join(format!("{name}.ssp"));
    let file = File::create(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut zip = ZipWriter::new(file);
    // FMUs are zip archives already: stored, not compressed again.
    let stored = SimpleFileOptions::default().compression_method(CompressionMethod::Stored);
    let deflated = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    // Each component's parameters travel as an SSP parameter set of its own,
    // resources/<component>.ssv, bound by source: a user swaps a set without editing the .ssd
    // (`flexarm run --parameters`, libcosim, OMSimulator).
    // Every set is named after the scenario: Ecos applies bindings by set name.
    let sets = ssd.parameter_sets(name);
    let set_of = |component: &str| {
        sets.iter()
            .any(|(c, _)| c == component)
            .then(|| format!("resources/{component}.ssv"))
    };
    zip.start_file("SystemStructure.ssd", deflated)
        .map_err(|e| err(&e))?;
    zip.write_all(ssd.to_xml_bound(&set_of).as_bytes())
        .map_err(|e| err(&e))?;
    for (component, text) in &sets {
        zip.start_file(format!("resources/{component}.ssv"), deflated)
            .map_err(|e| err(&e))?;
        zip.write_all(text.as_bytes()).map_err(|e| err(&e))?;
    }
    for f in &files {
        let src = fmus.join(f);
        let bytes = std::fs::read(&src).map_err(|e| {
            format!(
                "cannot read {} (package the FMUs first): {e}",
                src.display()
            )
        })?;
        zip.start_file(format!("resources/{f}"), stored)
            .map_err(|e| err(&e))?;
        zip.write_all(&bytes).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    Ok(path)
}
