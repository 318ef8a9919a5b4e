"""`flexarm compat`: the compatibility information in fmi-standard.org's layout, checked as the
listing's maintainers check it: the folder layout per FMI version, interface and platform, the
files of each entry, at most ten variables and under 1 MB per reference, and every FMI 2.0
Co-Simulation entry re-simulated in FMPy from its own `_in.csv` and `_ref.opt` equal to its
`_ref.csv` to 1e-6."""

import csv

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.util import read_csv

from conftest import ALL, ROOT, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
VERSION = run([FLEXARM, "--version"]).stdout.split()[-1]
PLATFORMS = {"2.0": ["linux64", "win64"], "3.0": ["x86_64-linux", "x86_64-windows", "aarch64-linux"]}


@pytest.fixture(scope="module")
def listing(tmp_path_factory):
    out = tmp_path_factory.mktemp("compat")
    r = run([FLEXARM, "compat", "-o", out])
    assert r.returncode == 0, r.stderr
    return out


def entry(listing, fmi, interface, platform, model):
    return listing / fmi / interface / platform / "flexarm" / VERSION / model


def test_every_fmu_has_an_entry_per_version_interface_and_platform(listing):
    for fmi, platforms in PLATFORMS.items():
        for interface in ("cs", "me"):
            for platform in platforms:
                for model in ALL:
                    d = entry(listing, fmi, interface, platform, model)
                    files = {p.name for p in d.iterdir()}
                    assert {f"{model}.fmu", f"{model}_ref.csv", f"{model}_ref.opt", "ReadMe.md"} <= files, d
                    md = read_model_description(str(d / f"{model}.fmu"))
                    has_inputs = any(v.causality == "input" for v in md.modelVariables)
                    assert (f"{model}_in.csv" in files) == has_inputs, d
                    ref = d / f"{model}_ref.csv"
                    assert ref.stat().st_size < 1 << 20, ref
                    with open(ref) as f:
                        header = next(csv.reader(f))
                    assert header[0] == "time" and 1 < len(header) <= 11, (ref, header)
    text = (listing / "README.md").read_text()
    for tool in ("FMPy", "libcosim", "fmi crate"):
        assert tool in text


@pytest.mark.parametrize("model", ALL)
def test_fmpy_reproduces_every_fmi2_cs_reference(listing, model):
    d = entry(listing, "2.0", "cs", "linux64", model)
    opt = dict(line.split(", ") for line in (d / f"{model}_ref.opt").read_text().splitlines())
    ref = read_csv(str(d / f"{model}_ref.csv"))
    inputs = read_csv(str(d / f"{model}_in.csv")) if (d / f"{model}_in.csv").exists() else None
    names = [n for n in ref.dtype.names if n != "time"]
    r = simulate_fmu(str(d / f"{model}.fmu"), fmi_type="CoSimulation", start_time=float(opt["StartTime"]),
                     stop_time=float(opt["StopTime"]), step_size=float(opt["StepSize"]),
                     output_interval=float(opt["StepSize"]), input=inputs, output=names)
    assert len(r) == len(ref), (len(r), len(ref))
    assert np.allclose(r["time"], ref["time"], rtol=0, atol=1e-12)
    for n in names:
        scale = max(1.0, float(np.max(np.abs(ref[n]))))
        assert np.max(np.abs(r[n] - ref[n])) <= 1e-6 * scale, n


def test_fmpys_cross_check_validator_finds_no_problem_in_any_entry(listing):
    """FMPy's own validator of the fmi-cross-check vendor repository (file sizes, schema, FMI
    version and interface against the folder, the options file, the CSVs' names) on every
    entry, as the repository's CI runs it."""
    from fmpy.cross_check.validate_vendor_repo import validate_test_fmu

    entries = sorted(p.parent for p in listing.rglob("*_ref.opt"))
    assert len(entries) == sum(len(p) for p in PLATFORMS.values()) * 2 * len(ALL)
    problems = {str(e.relative_to(listing)): validate_test_fmu(str(e)) for e in entries}
    assert {e: p for e, p in problems.items() if p} == {}
