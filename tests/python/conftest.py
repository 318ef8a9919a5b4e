"""Shared fixtures: the packaged FMUs in target/fmus (made by `flexarm package`)."""

import pathlib
import re
import shutil
import subprocess
import sys
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmus"
# The shipped FMUs, from where the product takes them: one arm per preset of fmu-plant, one
# controller per law (each law's preset is fmu-controller/presets/<kind>.json; the list of
# laws, `laws!` in fmu-controller/src/lib.rs, has a test that the two agree).
PLANTS = sorted(p.stem for p in (ROOT / "fmu-plant" / "presets").glob("*.json"))
CONTROLLERS = sorted(p.stem for p in (ROOT / "fmu-controller" / "presets").glob("*.json"))
ALL = PLANTS + CONTROLLERS


def fmu_path(name, fmi=2):
    """The packaged FMI 2.0 archive of `name`, or with `fmi=3` its FMI 3.0 archive."""
    path = (FMU_DIR if fmi == 2 else FMU_DIR / "fmi3") / f"{name}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo run --release -p flexarm-tools -- package` first")
    return path


@pytest.fixture(params=PLANTS)
def plant(request):
    """Path of each packaged plant FMU in turn."""
    return fmu_path(request.param)


@pytest.fixture(params=ALL)
def any_fmu(request):
    """Path of every packaged FMU in turn."""
    return fmu_path(request.param)


def model_exchange(name, instance="me", start=None, fmi=2):
    """`name`'s packaged FMU as Model Exchange in FMPy, `start` (name -> value) set before
    initialization, the event iteration done and in continuous-time mode. Returns the model
    description, the FMU and the value references by name."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Model
    from fmpy.fmi3 import FMU3Model

    path = fmu_path(name, fmi)
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    kw = dict(unzipDirectory=extract(path), modelIdentifier=md.modelExchange.modelIdentifier,
              instanceName=instance)
    fmu = FMU3Model(guid=md.instantiationToken, **kw) if fmi == 3 else FMU2Model(guid=md.guid, **kw)
    fmu.instantiate()
    if fmi == 2:
        fmu.setupExperiment(startTime=0.0)
    if start:
        refs, values = [vr[k] for k in start], list(start.values())
        fmu.setFloat64(refs, values) if fmi == 3 else fmu.setReal(refs, values)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    while (fmu.updateDiscreteStates() if fmi == 3 else fmu.newDiscreteStates())[0]:
        pass
    fmu.enterContinuousTimeMode()
    return md, fmu, vr


def fmi3_counts(path, booleans=None):
    """An FMI 3.0 archive's count functions against its XML: instantiated as Model Exchange in
    FMPy, `booleans` (name -> value) set before initialisation, returns
    ((fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators) in initialisation mode,
    the same in continuous-time mode, the XML's (ContinuousStateDerivatives, EventIndicators))."""
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Model

    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Model(guid=md.instantiationToken, unzipDirectory=extract(str(path)),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="counts")
    fmu.instantiate()
    if booleans:
        fmu.setBoolean([vr[k] for k in booleans], list(booleans.values()))
    fmu.enterInitializationMode()
    early = (fmu.getNumberOfContinuousStates(), fmu.getNumberOfEventIndicators())
    fmu.exitInitializationMode()
    while fmu.updateDiscreteStates()[0]:
        pass
    fmu.enterContinuousTimeMode()
    late = (fmu.getNumberOfContinuousStates(), fmu.getNumberOfEventIndicators())
    fmu.terminate()
    fmu.freeInstance()
    xml = (len(md.derivatives), len(md.eventIndicators))
    return early, late, xml


def c_fmu(directory, model, version=2):
    """The hand-written C FMU tests/c/<model> compiled (every warning an error) into the unpacked
    FMI `version` FMU folder `directory`/<model><version>: its model description and its binary
    in the version's platform folder."""
    src = ROOT / "tests" / "c" / model
    xml, folder = ("modelDescription.xml", "linux64") if version == 2 else \
        (next(n for n in ("modelDescription3.xml", "modelDescription.xml") if (src / n).exists()), "x86_64-linux")
    d = directory / f"{model}{version}"
    (d / "binaries" / folder).mkdir(parents=True)
    (d / "resources").mkdir()
    shutil.copy(src / xml, d / "modelDescription.xml")
    subprocess.run(["gcc", "-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-Werror", "-o",
                    str(d / "binaries" / folder / f"{model}.so"), str(src / f"{model.lower()}.c"), "-lm"],
                   check=True)
    return d


def run(args, **kw):
    """Runs a command in a separate process and returns the CompletedProcess."""
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=600, **kw)


FMPY = [sys.executable, "-m", "fmpy"]
# The C importer of tests/c (FMI 2.0 and 3.0 Co-Simulation; strict: any status but OK ends it).
IMPORTER = ROOT / "tests" / "c" / "importer" / "importer.c"


# What an FMU's binary may export: the FMI functions and the packager's describe hook
# (fmu_export::is_fmu_export); rustc would also export every #[no_mangle] of every dependency.
FMU_EXPORT = re.compile(r"(fmi2|fmi3|fmu_export_)\w+")


def llvm_tool(name):
    """Debian's newest versioned LLVM tool (`/usr/bin/llvm-nm-22`), else `name` on PATH."""
    versioned = sorted(((int(p.name.rsplit("-", 1)[1]), p) for p in pathlib.Path("/usr/bin").glob(f"{name}-*")
                        if p.name.rsplit("-", 1)[1].isdigit()), key=lambda v: v[0])
    return str(versioned[-1][1]) if versioned else name


def exports(lib):
    """The names a shared library exports, read from its export table (ELF .dynsym, PE export
    directory, Mach-O external symbols of every architecture) with the platform's own
    binutils, or LLVM's for Mach-O."""
    if lib.suffix == ".dylib":
        out = subprocess.run([llvm_tool("llvm-nm"), "--arch=all", "--defined-only", "--extern-only", "-j", lib],
                             capture_output=True, text=True, check=True).stdout
        # Mach-O spells a C name with a leading underscore; a name without one is stray.
        names = [n for n in out.splitlines() if n and not n.endswith(":")]
        return {n[1:] if n.startswith("_") else n for n in names}
    if lib.suffix == ".dll":
        dump = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", lib], capture_output=True, text=True,
                              check=True).stdout
        table = dump.split("[Ordinal/Name Pointer] Table")[1].split("\n\n")[0]
        return set(re.findall(r"\[\s*\d+\]\s+(\S+)", table))
    nm = "aarch64-linux-gnu-nm" if "aarch64" in str(lib.parent) else "nm"
    out = subprocess.run([nm, "-D", "--defined-only", lib], capture_output=True, text=True, check=True).stdout
    return {line.split()[-1] for line in out.splitlines() if line.split()[1:2] not in (["w"], ["v"])}


def unpack(name, into, fmi=2):
    d = pathlib.Path(into) / (name if fmi == 2 else f"{name}-fmi3")
    with zipfile.ZipFile(fmu_path(name, fmi)) as z:
        z.extractall(d)
    return d


def windows_path(p):
    """Wine maps the Unix root to drive Z:."""
    return "Z:" + str(p).replace("/", "\\")


class Unpacked:
    """An unpacked FMU: its variables and, per platform, library path and resource URI."""

    def __init__(self, name, tmp_path, fmi=2):
        from fmpy import read_model_description

        self.fmi = fmi
        self.dir = unpack(name, tmp_path, fmi)
        self.md = read_model_description(str(self.dir))
        self.ident = self.md.coSimulation.modelIdentifier
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}

    def inputs(self):
        return {v.name for v in self.md.modelVariables if v.causality == "input"}

    def fmu_line(self, instance, platform, command="fmu"):
        if self.fmi == 3:
            # FMI 3.0: platform tuples, and a resource path (with its trailing separator).
            if platform == "linux64":
                lib = self.dir / "binaries" / "x86_64-linux" / f"{self.ident}.so"
                res = str(self.dir / "resources") + "/"
            else:
                lib = windows_path(self.dir / "binaries" / "x86_64-windows" / f"{self.ident}.dll")
                res = windows_path(self.dir / "resources") + "\\"
            command = {"fmu": "fmu3", "robust": "robust3"}[command]
            return f"{command} {instance} {lib} {self.md.guid} {res}"
        if platform == "linux64":
            lib = self.dir / "binaries" / "linux64" / f"{self.ident}.so"
            uri = "file://" + str(self.dir / "resources")
        else:
            lib = windows_path(self.dir / "binaries" / "win64" / f"{self.ident}.dll")
            # A drive-letter URI, as Windows importers pass it.
            uri = "file:///Z:" + str(self.dir / "resources")
        return f"{command} {instance} {lib} {self.md.guid} {uri}"
