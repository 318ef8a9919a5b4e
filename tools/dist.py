#!/usr/bin/env python3
"""Writes the release files from what `flexarm package` built (target/fmus, target/ssp):

- dist/flexarm-fmus-<version>.zip, laid out like the Reference-FMUs release archive:
  2.0/<Model>.fmu, 3.0/<Model>.fmu, ssp/<scenario>.ssp, README.md (each model and scenario
  described from its own modelDescription.xml / SystemStructure.ssd) and the licences;
- dist/flexarm-<version>-py3-none-any.whl, the pure-Python `flexarm` package
  (python/fmus/) with the same files as package data.

Both are written byte for byte the same for the same inputs (fixed timestamps, sorted
entries). The wheel is written here with the standard library (PEP 427: the package, its data
files, METADATA from python/fmus/pyproject.toml, WHEEL, RECORD with sha256): it holds no
compiled Python code, so no build backend is needed and none is pinned. docs/release.md says
how a maintainer publishes both.

    tools/dist.py [--out DIR] [--fmus DIR] [--ssp DIR]     (paths from the current directory)
"""

import argparse
import base64
import hashlib
import sys
import tomllib
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LICENCES = ["LICENSE-APACHE", "LICENSE-MIT"]
EPOCH = (1980, 1, 1, 0, 0, 0)
SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"


def fail(message):
    print(f"dist: {message}", file=sys.stderr)
    sys.exit(1)


def workspace_version():
    cargo = tomllib.loads((ROOT / "Cargo.toml").read_text())
    return cargo["workspace"]["package"]["version"]


class Archive:
    """A zip archive written deterministically: every entry dated 1980-01-01, mode 0644."""

    def __init__(self, path):
        self.path = path
        self.zip = zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED)
        self.written = []  # (name, bytes) in order, for RECORD

    def add(self, name, data):
        info = zipfile.ZipInfo(name, date_time=EPOCH)
        info.external_attr = 0o644 << 16
        info.compress_type = zipfile.ZIP_DEFLATED
        self.zip.writestr(info, data)
        self.written.append((name, data))

    def close(self):
        self.zip.close()


# --- what the README says of each model and scenario, read from the files themselves ----------

def model_description(fmu):
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
        folders = sorted({n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") >= 2})
    return root, folders


def variables(root, causality):
    """(name, unit) of the variables of a causality, FMI 2.0's or 3.0's model description."""
    out = []
    mv = root.find("ModelVariables")
    for v in mv:
        if v.get("causality") != causality:
            continue
        real = v.find("Real")
        unit = (real.get("unit") if real is not None else None) or v.get("unit") or ""
        out.append((v.get("name"), unit))
    return out


def describe_model(name, fmi2, fmi3):
    root, folders2 = model_description(fmi2)
    root3, folders3 = model_description(fmi3)
    interfaces = [i for i, tag in (("Co-Simulation", "CoSimulation"), ("Model Exchange", "ModelExchange"))
                  if root.find(tag) is not None]
    shown = lambda vs: ", ".join(f"`{n}`" + (f" [{u}]" if u else "") for n, u in vs) or "none"
    params = variables(root, "parameter")
    x = root.find("DefaultExperiment")
    stop = x.get("stopTime") if x is not None else None
    lines = [
        f"### {name}",
        "",
        root.get("description", "").strip() or "(no description)",
        "",
        f"- interfaces: {', '.join(interfaces)}; FMI 2.0 platforms {', '.join(folders2)}; "
        f"FMI 3.0 platforms {', '.join(folders3)}",
        f"- inputs: {shown(variables(root, 'input'))}",
        f"- outputs: {shown(variables(root, 'output'))}",
        f"- {len(params)} parameters (the model description lists each with its unit and start)",
        f"- FMPy: `fmpy simulate 2.0/{name}.fmu" + (f" --stop-time {stop}" if stop else "") + "` "
        f"(or `3.0/{name}.fmu`)",
        "",
    ]
    return lines


def describe_scenario(ssp):
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    x = root.find(f"{SSD}DefaultExperiment")
    master = next((e for e in x.iter() if e.tag.endswith("}Master")), None)
    step = master.get("stepSize") if master is not None else "?"
    comps = [c.get("name") for c in root.iter(f"{SSD}Component")]
    return (f"| `ssp/{ssp.name}` | {root.get('description', '')} | {', '.join(comps)} | "
            f"{x.get('stopTime')} | {step} |")


def readme(version, models, fmus, bundles):
    lines = [
        f"# flexarm FMUs {version}",
        "",
        "FMUs of lightweight robot arms with flexible links and of the controllers that drive them "
        "(Khorrami & Zheng; De Luca & Siciliano), each for FMI 2.0 (`2.0/`) and FMI 3.0 (`3.0/`), "
        "Co-Simulation and, where listed, Model Exchange; and the papers' scenarios as "
        "self-contained SSP 1.0 bundles (`ssp/`, their FMUs inside). "
        "Licence: MIT OR Apache-2.0 (LICENSE-MIT, LICENSE-APACHE).",
        "",
        "## Models",
        "",
    ]
    for m in models:
        lines += describe_model(m, fmus / f"{m}.fmu", fmus / "fmi3" / f"{m}.fmu")
    lines += [
        "## Scenarios",
        "",
        "| bundle | what | components | stop time [s] | step [s] |",
        "|---|---|---|---|---|",
    ]
    lines += [describe_scenario(b) for b in bundles]
    lines += [
        "",
        "## Running them",
        "",
        "- FMPy: `fmpy simulate 2.0/DeLucaSicilianoArm.fmu --stop-time 2`; a closed loop: "
        "`fmpy.simulate_fmu` per FMU, wired by a script, or the bundles in an SSP master.",
        "- OMSimulator: `OMSimulator --stopTime=12 ssp/deluca-fig4.ssp` (give the stop time: its "
        "command line uses 1 s otherwise).",
        "- libcosim (libcosimpy): load a bundle with `CosimExecution.from_ssp_file(\"ssp/deluca-fig4.ssp\")` "
        "and step it at the step above.",
        "- Ecos (ecospy): `EcosSimulation(ssp_path=\"ssp/deluca-fig4.ssp\", step_size=0.001)"
        ".init(parameter_set=\"deluca-fig4\")`; every parameter set of a bundle carries the "
        "scenario's name, and without it Ecos applies none.",
        "- Python: `pip install flexarm-<version>-py3-none-any.whl`, then `flexarm.fmu(name, fmi=2|3)`, "
        "`flexarm.bundle(scenario)`, `flexarm.models()`, `flexarm.scenarios()` give the paths.",
        "",
    ]
    return "\n".join(lines)


# --- the wheel ---------------------------------------------------------------------------------

def record_hash(data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"sha256={digest}"


def metadata(version, long_description):
    project = tomllib.loads((ROOT / "python" / "fmus" / "pyproject.toml").read_text())["project"]
    lines = [
        "Metadata-Version: 2.4",
        f"Name: {project['name']}",
        f"Version: {version}",
        f"Summary: {project['description']}",
        f"License-Expression: {project['license']}",
    ]
    lines += [f"License-File: {name}" for name in LICENCES]
    lines += [f"Keywords: {','.join(project.get('keywords', []))}"]
    lines += [f"Classifier: {c}" for c in project.get("classifiers", [])]
    lines += [f"Requires-Python: {project['requires-python']}"]
    lines += [f"Requires-Dist: {d}" for d in project.get("dependencies", [])]
    for extra, deps in project.get("optional-dependencies", {}).items():
        lines.append(f"Provides-Extra: {extra}")
        lines += [f'Requires-Dist: {d}; extra == "{extra}"' for d in deps]
    lines += ["Description-Content-Type: text/markdown", "", long_description]
    return project["name"], "\n".join(lines)


def write_wheel(out, version, data_files, long_description):
    name, meta = metadata(version, long_description)
    path = out / f"{name}-{version}-py3-none-any.whl"
    info = f"{name}-{version}.dist-info"
    w = Archive(path)
    w.add(f"{name}/__init__.py", (ROOT / "python" / "fmus" / name / "__init__.py").read_bytes())
    for entry, data in data_files:
        w.add(f"{name}/data/{entry}", data)
    w.add(f"{info}/METADATA", meta.encode())
    w.add(f"{info}/WHEEL", b"Wheel-Version: 1.0\nGenerator: flexarm tools/dist.py\n"
                           b"Root-Is-Purelib: true\nTag: py3-none-any\n")
    for lic in LICENCES:
        w.add(f"{info}/licenses/{lic}", (ROOT / lic).read_bytes())
    record = [f"{n},{record_hash(d)},{len(d)}" for n, d in w.written] + [f"{info}/RECORD,,"]
    w.add(f"{info}/RECORD", ("\n".join(record) + "\n").encode())
    w.close()
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "dist", help="where to write (default: dist/ of the checkout)")
    ap.add_argument("--fmus", type=Path, default=ROOT / "target" / "fmus", help="the packaged FMUs (FMI 3.0 in fmi3/)")
    ap.add_argument("--ssp", type=Path, default=ROOT / "target" / "ssp", help="the packaged bundles")
    a = ap.parse_args()
    fmus, ssp, out = a.fmus.resolve(), a.ssp.resolve(), a.out.resolve()
    models = sorted(p.stem for p in fmus.glob("*.fmu"))
    bundles = sorted(ssp.glob("*.ssp"))
    if not models:
        fail(f"no FMUs in {fmus}: run `flexarm package` (or the main job) first")
    if not bundles:
        fail(f"no bundles in {ssp}: run `flexarm package` (or the main job) first")
    missing = [m for m in models if not (fmus / "fmi3" / f"{m}.fmu").is_file()]
    if missing:
        fail(f"{', '.join(missing)}: no FMI 3.0 archive in {fmus / 'fmi3'}")
    version = workspace_version()
    out.mkdir(parents=True, exist_ok=True)

    data_files = [(f"2.0/{m}.fmu", (fmus / f"{m}.fmu").read_bytes()) for m in models]
    data_files += [(f"3.0/{m}.fmu", (fmus / "fmi3" / f"{m}.fmu").read_bytes()) for m in models]
    data_files += [(f"ssp/{b.name}", b.read_bytes()) for b in bundles]
    text = readme(version, models, fmus, bundles)

    zpath = out / f"flexarm-fmus-{version}.zip"
    z = Archive(zpath)
    for entry, data in data_files:
        z.add(entry, data)
    z.add("README.md", text.encode())
    for lic in LICENCES:
        z.add(lic, (ROOT / lic).read_bytes())
    z.close()
    wheel = write_wheel(out, version, data_files + [("README.md", text.encode())], text)
    print(f"wrote {zpath} and {wheel} ({len(models)} models x 2 FMI versions, {len(bundles)} bundles)")


if __name__ == "__main__":
    main()
