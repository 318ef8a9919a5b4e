"""The release files (tools/dist.py, issue 44) as a user without our build machine meets them:
the zip in the Reference-FMUs layout, and the `flexarm` wheel installed into a fresh venv
with FMPy and nothing else, run from a folder outside the checkout."""

import base64
import hashlib
import os
import subprocess
import sys
import zipfile

import pytest

from conftest import ALL, FMU_DIR, ROOT

SSP_DIR = ROOT / "target" / "ssp"
SCENARIOS = sorted(p.stem for p in (ROOT / "scenarios").glob("*.ssd"))


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    r = subprocess.run([sys.executable, ROOT / "tools" / "dist.py", "--out", out], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    (zip_path,) = out.glob("flexarm-fmus-*.zip")
    (wheel,) = out.glob("flexarm-*-py3-none-any.whl")
    return zip_path, wheel


def test_the_zip_has_every_fmu_in_the_reference_fmus_layout_every_bundle_and_the_licences(dist):
    zip_path, _ = dist
    with zipfile.ZipFile(zip_path) as z:
        names = set(z.namelist())
        for m in ALL:
            assert z.read(f"2.0/{m}.fmu") == (FMU_DIR / f"{m}.fmu").read_bytes()
            assert z.read(f"3.0/{m}.fmu") == (FMU_DIR / "fmi3" / f"{m}.fmu").read_bytes()
        for s in SCENARIOS:
            assert z.read(f"ssp/{s}.ssp") == (SSP_DIR / f"{s}.ssp").read_bytes()
        assert {"README.md", "LICENSE-MIT", "LICENSE-APACHE"} <= names
        assert len(names) == 2 * len(ALL) + len(SCENARIOS) + 3, sorted(names)
        readme = z.read("README.md").decode()
    # Each model is described with its inputs and outputs, read from its own description.
    for m in ALL:
        assert f"### {m}" in readme
    assert "- inputs: `joint[1].torque` [N.m]" in readme  # the arms
    assert "x86_64-windows" in readme and "parameter_set=" in readme


def test_the_release_files_are_the_same_bytes_when_written_again(dist, tmp_path):
    r = subprocess.run([sys.executable, ROOT / "tools" / "dist.py", "--out", tmp_path], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for f in dist:
        assert (tmp_path / f.name).read_bytes() == f.read_bytes(), f.name


def test_the_wheel_record_holds_every_file_with_its_hash(dist):
    _, wheel = dist
    with zipfile.ZipFile(wheel) as z:
        (record,) = [n for n in z.namelist() if n.endswith(".dist-info/RECORD")]
        rows = [line.split(",") for line in z.read(record).decode().splitlines()]
        listed = {name for name, _, _ in rows}
        assert listed == set(z.namelist())
        for name, digest, size in rows:
            if name == record:
                assert digest == size == ""
                continue
            data = z.read(name)
            expected = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
            assert digest == f"sha256={expected}" and int(size) == len(data), name
        meta = z.read(record.replace("RECORD", "METADATA")).decode()
    assert "Name: flexarm" in meta and "Provides-Extra: fmpy" in meta


def test_a_fresh_venv_with_only_the_wheel_and_fmpy_simulates_every_model(dist, tmp_path):
    """No Rust, no checkout on the path: pip installs the wheel and FMPy (pinned as in
    tests/requirements.txt), and FMPy simulates every model from it, FMI 2.0 and 3.0."""
    _, wheel = dist
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", venv], check=True)
    py = venv / "bin" / "python"
    pip = subprocess.run(
        [py, "-m", "pip", "install", "-q", "--disable-pip-version-check",
         "-c", ROOT / "tests" / "requirements.txt", f"{wheel}[fmpy]"],
        capture_output=True, text=True)
    assert pip.returncode == 0, pip.stderr
    script = tmp_path / "user" / "simulate.py"
    script.parent.mkdir()
    script.write_text(
        "import pathlib, sys, fmpy, numpy, flexarm\n"
        "root = pathlib.Path(sys.argv[1])\n"
        "assert root not in pathlib.Path(flexarm.__file__).parents, flexarm.__file__\n"
        "print(','.join(flexarm.models()))\n"
        "print(','.join(flexarm.scenarios()))\n"
        "for m in flexarm.models():\n"
        "    for v in (2, 3):\n"
        "        r = fmpy.simulate_fmu(str(flexarm.fmu(m, fmi=v)), stop_time=0.2, output_interval=0.01)\n"
        "        assert abs(r['time'][-1] - 0.2) < 1e-9 and len(r) > 10, (m, v)\n"
        "        assert all(numpy.isfinite(r[n]).all() for n in r.dtype.names), (m, v)\n"
        "        print(m, v, 'ok')\n"
        "for s in flexarm.scenarios():\n"
        "    assert flexarm.bundle(s).is_file()\n"
        "for bad in (lambda: flexarm.fmu('Nobody'), lambda: flexarm.fmu(flexarm.models()[0], fmi=4),\n"
        "            lambda: flexarm.bundle('nowhere')):\n"
        "    try:\n"
        "        bad()\n"
        "        raise SystemExit('no error')\n"
        "    except ValueError as e:\n"
        "        print('refused:', e)\n")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    r = subprocess.run([py, script, ROOT], cwd=script.parent, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].split(",") == sorted(ALL)
    assert lines[1].split(",") == SCENARIOS
    assert sum(line.endswith(" ok") for line in lines) == 2 * len(ALL)
    assert sum(line.startswith("refused: ") for line in lines) == 3
