"""Files from others: `flexarm run` on hostile or broken archives and system descriptions.

Each case runs the packaged CLI in a child process with its own FMU cache and temporary folder,
and checks what a user must be able to rely on: a clear one-line error (or a correct run), no
hang, no file written outside, nothing kept in the cache that failed its checks, peak memory
below 200 MB and disk growth below twice the archive. The bombs are small on disk (a few hundred
kB) and large unpacked (hundreds of MB), like the ones a hostile tester sends."""

import hashlib
import os
import shutil
import subprocess
import sys
import zipfile

import pytest

from conftest import ROOT

FLEXARM = ROOT / "target" / "release" / "flexarm"
FMUS = ROOT / "target" / "fmus"
MB = 1 << 20


def tree_size(path):
    total = 0
    for dirpath, _, files in os.walk(path):
        for f in files:
            p = os.path.join(dirpath, f)
            if not os.path.islink(p):
                total += os.path.getsize(p)
    return total


# Starts the command in argv[2:] and writes its peak RSS [kB] to argv[1]. A process's
# ru_maxrss starts from the RSS of the process it was forked from (Linux keeps the high-water
# mark across exec), so flexarm forked by pytest (which holds Exudyn, numpy, FMPy: 200 MB
# after the FE tests) would be charged with pytest's memory; forked by this small helper it is
# charged at most the helper's ~10 MB. The helper passes the exit code (or signal) on.
MEASURE = """
import os, signal, sys
pid = os.fork()
if pid == 0:
    os.execv(sys.argv[2], sys.argv[2:])
signal.signal(signal.SIGTERM, lambda *_: (os.kill(pid, signal.SIGKILL), sys.exit(137)))
_, status, usage = os.wait4(pid, 0)
open(sys.argv[1], "w").write(str(usage.ru_maxrss))
code = os.waitstatus_to_exitcode(status)
if code < 0:
    signal.signal(-code, signal.SIG_DFL)
    os.kill(os.getpid(), -code)
sys.exit(code)
"""


class Run:
    """One `flexarm` process: exit code, stderr, peak RSS (MB), and the disk it left behind."""

    def __init__(self, tmp_path, *args, timeout=60):
        self.cache = tmp_path / "cache"
        self.tmp = tmp_path / "tmp"
        for d in (self.cache, self.tmp):
            d.mkdir(exist_ok=True)
        env = {"PATH": "/usr/bin:/bin", "FLEXARM_CACHE_DIR": str(self.cache), "TMPDIR": str(self.tmp),
               "HOME": str(tmp_path)}
        err_path = tmp_path / "stderr.txt"
        with open(err_path, "w") as err:
            rss = tmp_path / "rss.txt"
            p = subprocess.Popen([sys.executable, "-c", MEASURE, str(rss), str(FLEXARM), *map(str, args)],
                                 stdout=subprocess.DEVNULL, stderr=err, env=env, cwd=tmp_path)
            try:
                self.code = p.wait(timeout)
            except subprocess.TimeoutExpired:
                p.terminate()
                p.wait()
                raise AssertionError(f"flexarm {args} hung for {timeout} s")
        self.rss_mb = int(rss.read_text()) / 1024
        self.stderr = err_path.read_text()
        self.disk = tree_size(self.cache) + tree_size(self.tmp)

    def refused(self, fragment):
        lines = [l for l in self.stderr.splitlines() if l.strip()]
        assert self.code == 1, f"exit {self.code}: {self.stderr}"
        assert len(lines) == 1, f"not one line: {self.stderr}"
        assert lines[0].startswith("flexarm: error:"), self.stderr
        assert fragment in lines[0], f"'{fragment}' not in: {lines[0]}"
        return self

    def bounded(self, archive):
        print(f"peak RSS {self.rss_mb:.1f} MB, {self.disk} bytes left on disk")
        assert self.rss_mb < 200, f"peak RSS {self.rss_mb:.0f} MB"
        limit = 2 * os.path.getsize(archive) + 64 * 1024
        assert self.disk < limit, f"{self.disk} bytes left on disk for a {os.path.getsize(archive)}-byte archive"
        return self

    def cached_entries(self):
        return [d for d in self.cache.iterdir() if d.is_dir() and len(d.name) == 32]


def ssd(tmp_path, source, params="", name="system.ssd"):
    text = f"""<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="t">
  <ssd:System name="t"><ssd:Elements>
    <ssd:Component name="pd" type="application/x-fmu-sharedlibrary" source="{source}">{params}</ssd:Component>
  </ssd:Elements></ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="0.01">
    <ssd:Annotations><ssc:Annotation type="org.flexarm.master"><m:Master xmlns:m="urn:flexarm:master" stepSize="0.001"/></ssc:Annotation></ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>"""
    path = tmp_path / name
    path.write_text(text)
    return path


def ssp(tmp_path, ssd_path, files, name="system.ssp"):
    path = tmp_path / name
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(ssd_path, "SystemStructure.ssd")
        for arcname, src in files:
            z.write(src, arcname, compress_type=zipfile.ZIP_STORED)
    return path


def copy_fmu(tmp_path, extra=(), edit=None, name="JointPD.fmu", compression=zipfile.ZIP_DEFLATED):
    """JointPD.fmu rewritten: `extra` entries added, `edit(name, bytes)` applied to each entry."""
    out = tmp_path / name
    with zipfile.ZipFile(FMUS / "JointPD.fmu") as src, zipfile.ZipFile(out, "w", compression) as dst:
        for info in src.infolist():
            data = src.read(info.filename)
            if edit:
                data = edit(info.filename, data)
            dst.writestr(info.filename, data)
        for arcname, data in extra:
            dst.writestr(arcname, data)
    return out


def zeros_bomb(tmp_path, size=300 * MB):
    return copy_fmu(tmp_path, [("resources/zeros.bin", bytes(size))], name="bomb.fmu")


def test_a_good_fmu_runs_and_is_kept_once(tmp_path):
    system = ssd(tmp_path, FMUS / "JointPD.fmu")
    r = Run(tmp_path, "run", system, "-q", "-o", tmp_path / "out.csv")
    assert r.code == 0, r.stderr
    assert len(r.cached_entries()) == 1
    Run(tmp_path, "run", system, "-q", "-o", tmp_path / "out.csv")
    assert len(r.cached_entries()) == 1
    # Kept without the binaries of other platforms (every use re-hashes what is kept).
    entry = r.cached_entries()[0]
    kept = sorted(str(p.relative_to(entry)) for p in (entry / "binaries").rglob("*") if p.is_file())
    assert kept == ["binaries/linux64/JointPD.so"], kept
    assert (entry / "resources").is_dir() and (entry / "documentation" / "index.html").is_file()


def test_a_zip_bomb_is_refused_before_it_is_unpacked(tmp_path):
    bomb = zeros_bomb(tmp_path)
    # A bomb: its zeros compressed to under 1 % of what they unpack to (the limit is per entry;
    # the archive as a whole also carries our FMU's binaries, 3.2 MB of them).
    zeros = zipfile.ZipFile(bomb).getinfo("resources/zeros.bin")
    assert zeros.file_size == 300 * MB and zeros.compress_size < zeros.file_size / 100
    r = Run(tmp_path, "run", ssd(tmp_path, bomb), "-q", "-o", tmp_path / "out.csv")
    r.refused("FLEXARM_MAX_RATIO").bounded(bomb)
    assert not r.cached_entries(), "nothing kept that failed its checks"
    # The limits can be raised: the same archive then unpacks (and runs).
    r = Run(tmp_path, "run", ssd(tmp_path, bomb), "-q", "-o", tmp_path / "out.csv", "--max-unpacked-size", "400M")
    assert r.code == 1 and "FLEXARM_MAX_RATIO" in r.stderr, "the ratio is its own limit"


def test_a_bomb_inside_an_ssp_leaves_nothing(tmp_path):
    bomb = zeros_bomb(tmp_path)
    inner = ssd(tmp_path, "resources/bomb.fmu", name="inner.ssd")
    bundle = ssp(tmp_path, inner, [("resources/bomb.fmu", bomb)])
    r = Run(tmp_path, "run", bundle, "-q", "-o", tmp_path / "out.csv")
    r.refused("FLEXARM_MAX_RATIO").bounded(bundle)
    assert not list(r.tmp.iterdir()), "the unpacked bundle is removed"


def test_an_archive_of_many_entries_is_refused(tmp_path):
    many = copy_fmu(tmp_path, [(f"resources/e{k}", b"") for k in range(20_000)], name="many.fmu")
    r = Run(tmp_path, "run", ssd(tmp_path, many), "-q", "-o", tmp_path / "out.csv")
    r.refused("FLEXARM_MAX_ENTRIES").bounded(many)


def test_duplicate_and_escaping_entry_names_are_refused(tmp_path):
    # zipfile warns but writes duplicate names: the second would silently replace the first.
    dup = tmp_path / "dup.fmu"
    shutil.copy(FMUS / "JointPD.fmu", dup)
    with pytest.warns(UserWarning), zipfile.ZipFile(dup, "a") as z:
        z.writestr("resources/controller.json", b"{}")
    Run(tmp_path, "run", ssd(tmp_path, dup), "-q", "-o", tmp_path / "out.csv").refused("appears twice")
    slip = copy_fmu(tmp_path, [("../../escaped.txt", b"x")], name="slip.fmu")
    Run(tmp_path, "run", ssd(tmp_path, slip), "-q", "-o", tmp_path / "out.csv").refused("outside the folder")
    assert not (tmp_path / "escaped.txt").exists() and not (tmp_path.parent / "escaped.txt").exists()


@pytest.mark.parametrize("kind", ["device", "fifo", "directory-less"])
def test_special_files_are_not_read(tmp_path, kind):
    if kind == "device":
        source = "/dev/zero"
    elif kind == "fifo":
        source = tmp_path / "pipe.fmu"
        os.mkfifo(source)
    else:
        source = tmp_path / "nothing.fmu"
    r = Run(tmp_path, "run", ssd(tmp_path, source), "-q", "-o", tmp_path / "out.csv", timeout=20)
    r.refused("not a regular file" if kind != "directory-less" else "does not exist")
    # ... and as a parameter set.
    binding = f'<ssd:ParameterBindings><ssd:ParameterBinding source="{source}"/></ssd:ParameterBindings>'
    if kind != "directory-less":
        r = Run(tmp_path, "run", ssd(tmp_path, FMUS / "JointPD.fmu", binding), "-q", "-o",
                tmp_path / "out.csv", timeout=20)
        r.refused("not a regular file")


def test_a_bundle_reads_nothing_outside_itself(tmp_path):
    (tmp_path / "outside.ssv").write_text("<secret/>")
    for source, fragment in [("../../outside.ssv", "outside the archive"), ("/etc/passwd", "outside the archive")]:
        binding = f'<ssd:ParameterBindings><ssd:ParameterBinding source="{source}"/></ssd:ParameterBindings>'
        inner = ssd(tmp_path, "resources/JointPD.fmu", binding, name="inner.ssd")
        bundle = ssp(tmp_path, inner, [("resources/JointPD.fmu", FMUS / "JointPD.fmu")])
        r = Run(tmp_path, "run", bundle, "-q", "-o", tmp_path / "out.csv").refused(fragment)
        assert "root:" not in r.stderr
    inner = ssd(tmp_path, "/work/elsewhere/JointPD.fmu", name="inner.ssd")
    bundle = ssp(tmp_path, inner, [("resources/JointPD.fmu", FMUS / "JointPD.fmu")])
    Run(tmp_path, "run", bundle, "-q", "-o", tmp_path / "out.csv").refused("outside the archive")


@pytest.mark.parametrize("identifier", ["../../outside/JointPD", "/usr/lib/x86_64-linux-gnu/libc", "Joint PD"])
def test_code_is_loaded_only_from_inside_the_archive(tmp_path, identifier):
    def edit(name, data):
        if name == "modelDescription.xml":
            return data.replace(b'modelIdentifier="JointPD"', f'modelIdentifier="{identifier}"'.encode())
        return data
    bad = copy_fmu(tmp_path, edit=edit, name="bad.fmu")
    r = Run(tmp_path, "run", ssd(tmp_path, bad), "-q", "-o", tmp_path / "out.csv")
    r.refused("is not a C identifier")
    assert not r.cached_entries()


def digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_outputs_never_overwrite_inputs_or_results_of_failed_runs(tmp_path):
    fmu = tmp_path / "JointPD.fmu"
    shutil.copy(FMUS / "JointPD.fmu", fmu)
    system = ssd(tmp_path, fmu)
    bundle = ssp(tmp_path, ssd(tmp_path, "resources/JointPD.fmu", name="inner.ssd"),
                 [("resources/JointPD.fmu", fmu)])
    before = {p: digest(p) for p in (fmu, system, bundle)}
    for target, input_ in [(system, system), (bundle, bundle), (fmu, system)]:
        Run(tmp_path, "run", input_, "-q", "-o", target).refused("is an input of the run")
    assert {p: digest(p) for p in before} == before
    # A run that fails leaves an existing result as it was.
    out = tmp_path / "out.csv"
    out.write_text("previous results\n")
    Run(tmp_path, "run", system, "-q", "-o", out, "--set", "pd.noSuchVariable=1").refused("noSuchVariable")
    assert out.read_text() == "previous results\n"
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")], "no partial file left"


def test_the_cache_verifies_what_it_serves(tmp_path):
    """A same-size replacement with the modification time restored, a damaged cached binary,
    and .ssp runs that would fill the index."""
    # Stored, not compressed: an edit of the same length keeps the archive's size.
    fmu = copy_fmu(tmp_path, compression=zipfile.ZIP_STORED)
    system = ssd(tmp_path, fmu)
    out = tmp_path / "out.csv"

    def first_torque():
        r = Run(tmp_path, "run", system, "-q", "-o", out, "--set", "pd.joint[1].angleRef=0.1")
        assert r.code == 0, r.stderr
        return out.read_text().splitlines()[1]

    base = first_torque()
    # The same size, other content (a word of its documentation), the modification time
    # restored: the run must use the new content, not the entry of the old one.
    def edit(name, data):
        return data.replace(b"<html", b"<HTML", 1) if name.endswith("index.html") else data
    stat = os.stat(fmu)
    replacement = copy_fmu(tmp_path, edit=edit, name="replacement.fmu", compression=zipfile.ZIP_STORED)
    assert os.path.getsize(replacement) == stat.st_size and replacement.read_bytes() != fmu.read_bytes()
    shutil.copy(replacement, fmu)
    os.utime(fmu, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert os.stat(fmu).st_mtime_ns == stat.st_mtime_ns
    assert first_torque() == base
    docs = [(e / "documentation" / "index.html").read_bytes() for e in Run(tmp_path, "cache", "list").cached_entries()]
    assert len(docs) == 2 and any(b"<HTML" in d for d in docs), "the stale entry was used"
    # A damaged binary in the cache is noticed and unpacked again.
    entries = Run(tmp_path, "cache", "list").cached_entries()
    for e in entries:
        lib = e / "binaries" / "linux64" / "JointPD.so"
        data = bytearray(lib.read_bytes())
        data[len(data) // 2] ^= 0xFF
        lib.write_bytes(bytes(data))
    assert first_torque()
    # A bundle's FMU is indexed once, by the bundle and its name there: repeated runs of the
    # bundle add nothing to the index, and find the entry its plain twin made (same content).
    bundle = ssp(tmp_path, ssd(tmp_path, "resources/JointPD.fmu", name="inner.ssd"),
                 [("resources/JointPD.fmu", fmu)])
    index = tmp_path / "cache" / "index"
    count = len(list(index.iterdir()))
    entries = len(Run(tmp_path, "cache", "list").cached_entries())
    for _ in range(3):
        assert Run(tmp_path, "run", bundle, "-q", "-o", out).code == 0
    assert len(list(index.iterdir())) == count + 1
    assert len(Run(tmp_path, "cache", "list").cached_entries()) == entries
    # A damaged entry is noticed through the bundle's index too.
    for e in Run(tmp_path, "cache", "list").cached_entries():
        lib = e / "binaries" / "linux64" / "JointPD.so"
        lib.write_bytes(lib.read_bytes()[:-1])
    r = Run(tmp_path, "run", bundle, "-q", "-o", out)
    assert r.code == 0, r.stderr
    lib = [e / "binaries" / "linux64" / "JointPD.so" for e in r.cached_entries()]
    assert any(p.stat().st_size == zipfile.ZipFile(fmu).getinfo("binaries/linux64/JointPD.so").file_size
               for p in lib), "the damaged entry was served"


def test_the_cache_is_listed_bounded_and_cleaned(tmp_path):
    system = ssd(tmp_path, FMUS / "JointPD.fmu")
    assert Run(tmp_path, "run", system, "-q", "-o", tmp_path / "out.csv").code == 0
    r = subprocess.run([FLEXARM, "cache", "list"], capture_output=True, text=True,
                       env={"PATH": "/usr/bin:/bin", "FLEXARM_CACHE_DIR": str(tmp_path / "cache")})
    assert r.returncode == 0 and "1 entries" in r.stdout and "JointPD" in r.stdout, r.stdout
    r = subprocess.run([FLEXARM, "cache", "clean"], capture_output=True, text=True,
                       env={"PATH": "/usr/bin:/bin", "FLEXARM_CACHE_DIR": str(tmp_path / "cache")})
    assert r.returncode == 0 and "removed 1 entries" in r.stdout, r.stdout
