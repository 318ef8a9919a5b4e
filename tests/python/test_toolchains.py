"""`flexarm package` on a machine without our cross toolchains (issue 44): it builds what it
can, names each platform it skips with the tool it lacks, and exits 0; `--platforms` asks for
exactly those and fails when one cannot be built.

The machine is emulated in a mount namespace (`unshare --mount`, root): the venv's bin
folder (cargo-zigbuild, zig) hidden under an empty folder, and a PATH holding only rustup's
cargo and the host C compiler, so mingw-w64 and every other cross tool is gone too."""

import os
import shutil
import subprocess
import zipfile

import pytest
from fmpy import simulate_fmu

from conftest import ROOT

FLEXARM = ROOT / "target" / "release" / "flexarm"
ARM = ROOT / "examples" / "arms" / "ThreeLinkArm.json"


def cargo_bin():
    return os.path.dirname(shutil.which("cargo"))


@pytest.fixture
def bare_machine(tmp_path):
    """Runs a command as on a machine with Rust and a C compiler only."""
    if os.geteuid() != 0 or shutil.which("unshare") is None:
        pytest.skip("needs root and unshare for a mount namespace")
    bin_dir, empty = tmp_path / "bin", tmp_path / "empty"
    bin_dir.mkdir()
    empty.mkdir()
    for tool in ("cc", "c++", "gcc", "g++", "ar", "ld", "as"):
        (bin_dir / tool).symlink_to(shutil.which(tool))
    path = f"{cargo_bin()}:{bin_dir}"
    probe = subprocess.run(["unshare", "--mount", "true"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip(f"unshare --mount refused here: {probe.stderr.decode().strip()}")

    unshare, mount, sh = shutil.which("unshare"), shutil.which("mount"), shutil.which("sh")

    def run(args, cwd):
        script = f'"{mount}" --bind "{empty}" "{ROOT / ".venv" / "bin"}" && exec "$@"'
        env = dict(os.environ, PATH=path)
        return subprocess.run([unshare, "--mount", sh, "-c", script, "sh", *map(str, args)],
                              cwd=cwd, env=env, capture_output=True, text=True)

    return run


def test_without_cross_toolchains_package_builds_linux64_and_names_what_each_skipped_platform_lacks(bare_machine, tmp_path):
    user = tmp_path / "user"
    user.mkdir()
    r = bare_machine([FLEXARM, "package", "--arm", ARM, "--out", "arms"], user)
    assert r.returncode == 0, r.stderr
    lines = r.stderr.splitlines()
    skipped = {p: next((l for l in lines if l.startswith(f"flexarm: skipped: cannot build {p}:")), None)
               for p in ("win64", "aarch64-linux", "darwin64")}
    assert skipped["win64"] and "x86_64-w64-mingw32-gcc" in skipped["win64"], r.stderr
    assert skipped["aarch64-linux"] and "cargo-zigbuild" in skipped["aarch64-linux"], r.stderr
    assert skipped["darwin64"] and "cargo-zigbuild" in skipped["darwin64"], r.stderr
    assert "so linux64 is built against this machine's glibc" in r.stderr
    for fmu, folder in ((user / "arms" / "ThreeLinkArm.fmu", "linux64"),
                        (user / "arms" / "fmi3" / "ThreeLinkArm.fmu", "x86_64-linux")):
        with zipfile.ZipFile(fmu) as z:
            platforms = {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") == 2}
        assert platforms == {folder}, (fmu, platforms)
        result = simulate_fmu(str(fmu), stop_time=0.1)
        assert abs(result["time"][-1] - 0.1) < 1e-12


def test_platforms_asked_for_by_name_must_build(bare_machine, tmp_path):
    r = bare_machine([FLEXARM, "package", "--arm", ARM, "--out", "arms", "--platforms", "linux64,win64", "--native-linux"], tmp_path)
    assert r.returncode != 0
    assert "x86_64-w64-mingw32-gcc is missing" in r.stderr, r.stderr
    assert not (tmp_path / "arms").exists()
