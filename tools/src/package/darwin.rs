//! macOS binaries, built on Linux without an Apple SDK: Debian's Rust compiles std for each
//! Apple target (`-Z build-std`), cargo-zigbuild supplies the C compiler (zig's Darwin
//! headers, for fmi-sys's logger and bindgen), and LLVM's Mach-O linker (`ld64.lld`) links
//! against zig's `libSystem` text stub. zig's own Mach-O linker is not used: it ignores
//! `-exported_symbols_list`, so every Rust symbol would be exported.
//!
//! FMI 2.0 has one folder (`darwin64`) for both architectures, so its binary is universal
//! (`llvm-lipo`); FMI 3.0 has one folder per architecture.

use super::{
    bindgen_headers, cross_dir, find_program, fnv, link_dir, run_rustc, write_if_changed,
    write_script, Exports, Selection, ZigBuildStd,
};
use std::path::{Path, PathBuf};
use std::process::Command;

/// One architecture of the macOS build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arch {
    X86_64,
    Arm64,
}

impl Arch {
    pub const ALL: [Arch; 2] = [Arch::X86_64, Arch::Arm64];

    pub fn target(self) -> &'static str {
        match self {
            Arch::X86_64 => "x86_64-apple-darwin",
            Arch::Arm64 => "aarch64-apple-darwin",
        }
    }

    /// The oldest macOS the binary loads on: 10.13 (High Sierra) on Intel, 11.0 (the first
    /// release for Apple silicon) on arm64.
    pub fn deployment_target(self) -> &'static str {
        match self {
            Arch::X86_64 => "10.13",
            Arch::Arm64 => "11.0",
        }
    }

    /// FMI 3.0's platform tuple.
    pub fn fmi3_folder(self) -> &'static str {
        match self {
            Arch::X86_64 => "x86_64-darwin",
            Arch::Arm64 => "aarch64-darwin",
        }
    }
}

/// Where cargo writes `lib<stem>.dylib` for `arch`.
pub fn library(arch: Arch, stem: &str) -> PathBuf {
    cross_dir()
        .join(arch.target())
        .join("release")
        .join(format!("lib{stem}.dylib"))
}

/// The universal (x86_64 + arm64) `lib<stem>.dylib` of FMI 2.0's `darwin64` folder.
pub fn universal(stem: &str) -> PathBuf {
    cross_dir()
        .join("universal-apple-darwin")
        .join("release")
        .join(format!("lib{stem}.dylib"))
}

/// The newest `/usr/bin/<name>-<llvm version>` (Debian installs LLVM tools versioned), or
/// `<name>` on PATH.
fn llvm_tool(name: &str) -> Option<PathBuf> {
    let prefix = format!("{name}-");
    let mut versioned: Vec<(u32, PathBuf)> = std::fs::read_dir("/usr/bin")
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let file = e.file_name().to_string_lossy().into_owned();
            let v: u32 = file.strip_prefix(&prefix)?.parse().ok()?;
            Some((v, e.path()))
        })
        .collect();
    versioned.sort();
    versioned
        .pop()
        .map(|(_, p)| p)
        .or_else(|| find_program(name))
}

/// zig's library folder (from the `ziglang` wheel in `.venv`): its Darwin headers and stubs.
fn zig_lib(venv_bin: &Path) -> Option<PathBuf> {
    let lib = venv_bin.parent()?.join("lib");
    std::fs::read_dir(lib)
        .ok()?
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("site-packages/ziglang/lib"))
        .find(|p| p.join("libc/darwin/libSystem.tbd").is_file())
}

/// zig's `libSystem.tbd` with its target lists in the names `ld64.lld` reads. zig merges
/// arm64 into arm64e (the same symbols; arm64e only adds pointer authentication) and adds
/// `arm64e.x1`, which LLVM does not know: each `arm64e-<platform>` gains `arm64-<platform>`,
/// `arm64e.x1-*` goes. Symbols and libraries are kept as zig ships them.
pub fn lld_text_stub(zig_tbd: &str) -> String {
    let mut out = String::with_capacity(zig_tbd.len());
    let mut rest = zig_tbd;
    while let Some(at) = rest.find("targets:") {
        let (before, from) = rest.split_at(at);
        out.push_str(before);
        let (Some(open), Some(close)) = (from.find('['), from.find(']')) else {
            out.push_str(from);
            return out;
        };
        let mut targets: Vec<String> = Vec::new();
        for t in from[open + 1..close].split(',').map(str::trim) {
            if t.is_empty() || t.starts_with("arm64e.x1-") {
                continue;
            }
            let arm64 = t.strip_prefix("arm64e-").map(|p| format!("arm64-{p}"));
            for name in arm64.into_iter().chain([t.to_string()]) {
                if !targets.contains(&name) {
                    targets.push(name);
                }
            }
        }
        out.push_str(&format!("targets: [ {} ]", targets.join(", ")));
        rest = &from[close + 1..];
    }
    out.push_str(rest);
    out
}

/// A minimal "SDK" for `-syslibroot`: `usr/lib/lib{System,c,m,pthread,dl}.tbd` (in Apple's
/// SDK the last four point at libSystem too), written into `target/link/` once per stub.
fn sdk_root(zig_lib: &Path) -> Result<PathBuf, String> {
    let tbd = zig_lib.join("libc/darwin/libSystem.tbd");
    let text = std::fs::read_to_string(&tbd)
        .map_err(|e| format!("cannot read zig's {}: {e}", tbd.display()))?;
    let stub = lld_text_stub(&text);
    let root = link_dir()?.join(format!("darwin-sdk-{:016x}", fnv(&stub)));
    let lib = root.join("usr/lib");
    std::fs::create_dir_all(&lib).map_err(|e| format!("cannot create {}: {e}", lib.display()))?;
    for name in ["System", "c", "m", "pthread", "dl"] {
        write_if_changed(&lib.join(format!("lib{name}.tbd")), &stub)?;
    }
    Ok(root)
}

/// The Mach-O linker: `ld64.lld` after cutting rustc's `-exported_symbols_list` file to the FMI
/// names, with the install name `@rpath/<file>` (the default is the absolute build path).
fn linker(lld: &Path) -> Result<PathBuf, String> {
    let pattern = fmu_export::FMU_EXPORT_PREFIXES.join("|");
    let script = format!(
        "#!/bin/sh\n# Written by flexarm package: links with {lld}, exporting only the FMI functions\n\
         # and the describe hook (rustc's list names every #[no_mangle] of every crate).\n\
         set -e\nnext=\"\"; out=\"\"\nfor a in \"$@\"; do\n  case \"$next\" in\n    \
         list) grep -E '^_({pattern})' \"$a\" > \"$a.fmi\" || true; mv \"$a.fmi\" \"$a\" ;;\n    \
         out) out=\"$a\" ;;\n  esac\n  next=\"\"\n  case \"$a\" in\n    \
         -exported_symbols_list) next=list ;;\n    -o) next=out ;;\n  esac\ndone\n\
         exec {lld} \"$@\" -install_name \"@rpath/${{out##*/}}\"\n",
        lld = lld.display()
    );
    write_script("darwin-linker", &script)
}

const OTHERWISE: &str = "or leave the platform out with --platforms linux64,win64,aarch64-linux";

/// The darwin64 route's tools: the build-std route, LLVM's Mach-O linker and lipo, zig's
/// Darwin stubs.
pub(super) struct Tools {
    route: ZigBuildStd,
    lld: PathBuf,
    lipo: PathBuf,
    zig: PathBuf,
}

/// The darwin64 route's tools, or the first one missing.
pub(super) fn tools() -> Result<Tools, String> {
    let missing = |what: &str| format!("cannot build darwin64: {what}; {OTHERWISE}");
    let route = ZigBuildStd::find("darwin64", OTHERWISE)?;
    let lld = llvm_tool("ld64.lld").ok_or_else(|| {
        missing(
            "LLVM's Mach-O linker ld64.lld is missing (Debian: lld-22; tools/setup.sh installs it)",
        )
    })?;
    let lipo = llvm_tool("llvm-lipo").ok_or_else(|| {
        missing("llvm-lipo is missing (Debian: llvm-22; tools/setup.sh installs it)")
    })?;
    let zig = zig_lib(&route.venv).ok_or_else(|| {
        missing("zig's Darwin stubs are missing (the ziglang wheel; tools/setup.sh installs it)")
    })?;
    Ok(Tools {
        route,
        lld,
        lipo,
        zig,
    })
}

/// Builds `select` for both Apple architectures and joins each library into a universal one.
pub(super) fn build(select: &Selection) -> Result<(), String> {
    let Tools {
        route,
        lld,
        lipo,
        zig,
    } = tools()?;
    let sdk = sdk_root(&zig)?;
    let linker = linker(&lld)?;
    let headers = zig.join("libc/include/any-darwin-any");
    for arch in Arch::ALL {
        let make = || {
            let mut cmd = route.command(arch.target());
            cmd.env("SDKROOT", &sdk)
                .env("MACOSX_DEPLOYMENT_TARGET", arch.deployment_target());
            bindgen_headers(&mut cmd, arch.target(), &[&headers.to_string_lossy()]);
            cmd
        };
        let what = format!(
            "{} (macOS {}+, build-std, ld64.lld)",
            arch.target(),
            arch.deployment_target()
        );
        run_rustc(make, select, Exports::MachO(&linker), &what)?;
    }
    for stem in &select.libraries {
        let out = universal(stem);
        if let Some(dir) = out.parent() {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        }
        let status = Command::new(&lipo)
            .arg("-create")
            .args(Arch::ALL.map(|a| library(a, stem)))
            .arg("-output")
            .arg(&out)
            .status()
            .map_err(|e| format!("cannot run {}: {e}", lipo.display()))?;
        if !status.success() {
            return Err(format!(
                "{} -create {} failed ({status})",
                lipo.display(),
                out.display()
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_stub_names_arm64_and_drops_what_lld_does_not_know() {
        let zig = "targets:         [ x86_64-macos, x86_64-maccatalyst, arm64e-macos, \n    \
                   arm64e.x1-macos ]\ninstall-name: '/usr/lib/libSystem.B.dylib'\n  - targets: \
                   [ arm64-macos, arm64e-macos ]\n    symbols: [ _abort ]\n";
        let stub = lld_text_stub(zig);
        assert_eq!(
            stub,
            "targets: [ x86_64-macos, x86_64-maccatalyst, arm64-macos, arm64e-macos ]\n\
             install-name: '/usr/lib/libSystem.B.dylib'\n  - targets: [ arm64-macos, \
             arm64e-macos ]\n    symbols: [ _abort ]\n"
        );
    }
}
