"""The macOS binaries, checked structurally: they are built on Linux (docs/platforms.md) and
nothing here can run them. FMI 2.0's `darwin64` is one universal (x86_64 + arm64) dylib, FMI
3.0's `x86_64-darwin` and `aarch64-darwin` the same two slices, thin. Load commands and symbols
are read with LLVM's tools (Debian's llvm), the arm64 code signature re-hashed here."""

import hashlib
import re
import struct
import subprocess
import zipfile

import pytest
from fmpy import read_model_description

from conftest import ALL, fmu_path, llvm_tool

ARCHS = {"x86_64": ("x86_64-darwin", "10.13"), "arm64": ("aarch64-darwin", "11.0")}
LIBSYSTEM = "/usr/lib/libSystem.B.dylib"


def tool(name, *args):
    return subprocess.run([llvm_tool(name), *map(str, args)], capture_output=True, text=True, check=True).stdout


def private_headers(lib, arch):
    """The Mach header of `lib`'s `arch` slice as (file type, flags), and each load command as
    {"cmd": ..., field: value}: one `llvm-objdump --macho --private-headers`."""
    text = tool("llvm-objdump", "--macho", "--private-headers", f"--arch={arch}", lib)
    header, *blocks = re.split(r"^Load command \d+$", text, flags=re.M)
    fields = header.strip().splitlines()[-1].split()
    commands = []
    for block in blocks:
        command = {}
        for line in block.splitlines():
            parts = line.split(None, 1)
            if len(parts) == 2 and parts[0] not in command:
                command[parts[0]] = parts[1]
        commands.append(command)
    return (fields[4], set(fields[7:])), commands


def binaries(name, tmp_path):
    """(the FMI 2.0 universal dylib, {arch: the FMI 3.0 thin dylib}) of FMU `name`."""
    with zipfile.ZipFile(fmu_path(name)) as z2, zipfile.ZipFile(fmu_path(name, 3)) as z3:
        ident = read_model_description(fmu_path(name)).coSimulation.modelIdentifier
        universal = tmp_path / "darwin64.dylib"
        universal.write_bytes(z2.read(f"binaries/darwin64/{ident}.dylib"))
        thin = {}
        for arch, (folder, _) in ARCHS.items():
            thin[arch] = tmp_path / f"{folder}.dylib"
            thin[arch].write_bytes(z3.read(f"binaries/{folder}/{ident}.dylib"))
    return universal, thin


@pytest.mark.parametrize("name", ALL)
def test_darwin64_is_universal_and_fmi3_carries_its_slices(name, tmp_path):
    universal, thin = binaries(name, tmp_path)
    assert tool("llvm-lipo", "-archs", universal).split() == ["x86_64", "arm64"]
    for arch, lib in thin.items():
        assert tool("llvm-lipo", "-archs", lib).split() == [arch]
        # The same bytes: one build per architecture, in both archives.
        slice_ = tmp_path / f"slice-{arch}"
        tool("llvm-lipo", universal, "-thin", arch, "-output", slice_)
        assert slice_.read_bytes() == lib.read_bytes(), arch


@pytest.mark.parametrize("name", ALL)
def test_darwin_load_commands(name, tmp_path):
    """A dylib with a relative install name, linked to libSystem only (no rpath, no absolute
    build path), for macOS 10.13+ on x86_64 and 11.0+ on arm64."""
    universal, _ = binaries(name, tmp_path)
    for arch, (_, minos) in ARCHS.items():
        (filetype, flags), commands = private_headers(universal, arch)
        kinds = [c["cmd"] for c in commands]
        ident = next(c for c in commands if c["cmd"] == "LC_ID_DYLIB")["name"].split(" (offset")[0]
        assert re.fullmatch(r"@rpath/lib\w+\.dylib", ident), (arch, ident)
        linked = {c["name"].split(" (offset")[0] for c in commands if c["cmd"] == "LC_LOAD_DYLIB"}
        assert linked == {LIBSYSTEM}, (arch, linked)
        assert "LC_RPATH" not in kinds and "LC_LOAD_WEAK_DYLIB" not in kinds, (arch, kinds)
        # ld64 writes LC_VERSION_MIN_MACOSX below 10.14, LC_BUILD_VERSION from 10.14 on.
        version = [c for c in commands if c["cmd"] in ("LC_BUILD_VERSION", "LC_VERSION_MIN_MACOSX")]
        assert len(version) == 1, (arch, kinds)
        v = version[0]
        assert v.get("minos", v.get("version")) == minos, (arch, v)
        if v["cmd"] == "LC_BUILD_VERSION":
            assert v["platform"] == "macos", (arch, v)
        # Every undefined symbol bound to its library (two-level namespace), none left open.
        assert filetype == "DYLIB" and {"TWOLEVEL", "NOUNDEFS"} <= flags, (arch, filetype, flags)


def code_directory(data):
    """The CodeDirectory of a thin Mach-O's embedded signature: (flags, identifier, page size,
    code limit, hash type, the code slots' hashes)."""
    magic, _, _, _, ncmds, _, _, _ = struct.unpack_from("<IiiIIIII", data, 0)
    assert magic == 0xFEEDFACF, hex(magic)
    at = 32
    for _ in range(ncmds):
        cmd, size = struct.unpack_from("<II", data, at)
        if cmd == 0x1D:  # LC_CODE_SIGNATURE
            offset, _ = struct.unpack_from("<II", data, at + 8)
            break
        at += size
    else:
        raise AssertionError("no LC_CODE_SIGNATURE")
    blob_magic, _, count = struct.unpack_from(">III", data, offset)
    assert blob_magic == 0xFADE0CC0, hex(blob_magic)  # CSMAGIC_EMBEDDED_SIGNATURE
    for i in range(count):
        slot, blob = struct.unpack_from(">II", data, offset + 12 + 8 * i)
        if slot == 0:  # CSSLOT_CODEDIRECTORY
            cd = offset + blob
            break
    else:
        raise AssertionError("no CodeDirectory")
    (cd_magic, _, _, flags, hash_offset, ident_offset, _, n_code, code_limit, hash_size, hash_type, _,
     page_log2) = struct.unpack_from(">IIIIIIIIIBBBB", data, cd)
    assert cd_magic == 0xFADE0C02, hex(cd_magic)  # CSMAGIC_CODEDIRECTORY
    ident = data[cd + ident_offset:data.index(b"\0", cd + ident_offset)].decode()
    hashes = [data[cd + hash_offset + k * hash_size:cd + hash_offset + (k + 1) * hash_size] for k in range(n_code)]
    return flags, ident, 1 << page_log2, code_limit, hash_type, hashes


@pytest.mark.parametrize("name", ALL)
def test_arm64_slice_carries_a_valid_ad_hoc_signature(name, tmp_path):
    """Apple silicon loads only signed code: every page of the arm64 slice must hash to its
    CodeDirectory slot (ad hoc: no certificate, which is what a linker signs)."""
    _, thin = binaries(name, tmp_path)
    data = thin["arm64"].read_bytes()
    flags, ident, page, limit, hash_type, hashes = code_directory(data)
    assert flags & 0x2, f"not ad hoc: flags {flags:#x}"  # CS_ADHOC
    assert hash_type == 2, hash_type  # SHA-256
    assert ident.startswith("lib") and ident.endswith(".dylib"), ident
    assert len(hashes) == -(-limit // page)
    for k, h in enumerate(hashes):
        assert hashlib.sha256(data[k * page:min((k + 1) * page, limit)]).digest() == h, f"page {k}"
