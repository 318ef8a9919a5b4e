"""`flexarm run --isolate` (issue 45): every FMU in a host process of its own, so that a
third-party FMU that crashes, aborts or hangs ends the run with one error naming it, and the
rows up to the fault are kept; a healthy system gives the same CSV with and without it.

The faulty FMU is tests/c/Faulty: y integrates u = 1 until the step that starts at faultTime
(0.5 s), where it dereferences NULL (fault 1), aborts (2), hangs (3) or returns fmi2Error (4)."""

import os
import signal
import subprocess
import time

import numpy as np
import pytest

from conftest import ROOT, c_fmu, fmu_path, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
FAULTS = {"segfault": (1, "SIGSEGV"), "abort": (2, "SIGABRT"), "hang": (3, "did not return within")}


@pytest.fixture(scope="module")
def faulty(tmp_path_factory):
    """The FMU's folder, named so that its instance alone is `Faulty`."""
    d = c_fmu(tmp_path_factory.mktemp("faulty"), "Faulty")
    return d.rename(d.with_name("Faulty"))


def rows(path):
    """The rows of a results CSV, and its last line."""
    text = path.read_text().splitlines()
    data = np.genfromtxt(path, delimiter=",", names=True, comments="#")
    return np.atleast_1d(data), text[-1]


@pytest.mark.parametrize("kind", FAULTS)
def test_a_fault_ends_the_isolated_run_with_one_line_and_its_rows(faulty, tmp_path, kind):
    fault, said = FAULTS[kind]
    out = tmp_path / "out.csv"
    started = time.monotonic()
    r = run([FLEXARM, "run", faulty, "--set", f"Faulty.fault={fault}", "--isolate",
             "--call-timeout", "1", "-q", "-o", out])
    took = time.monotonic() - started
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) <= 3, r.stderr
    error = lines[-1]
    assert error.startswith("flexarm: error:"), r.stderr
    for word in ("Faulty", "fmi2DoStep", "t = 0.5", said):
        assert word in error, (word, error)
    data, last = rows(out)
    # The steps before the fault, each recorded: t = 0, 0.01, ..., 0.5.
    assert len(data) >= 49, len(data)
    assert np.allclose(data["time"], np.arange(len(data)) * 0.01, atol=1e-12)
    assert np.allclose(data["Faultyy"], data["time"], atol=1e-12)  # numpy drops the dot
    assert last.startswith("# incomplete: ") and said in last
    if kind == "hang":
        assert took < 30, f"the hang was ended after {took:.1f} s"


def test_an_fmu_error_keeps_the_rows_without_isolation(faulty, tmp_path):
    """What a run completed is kept whenever it fails: an FMU's fmi2Error in this process."""
    out = tmp_path / "out.csv"
    r = run([FLEXARM, "run", faulty, "--set", "Faulty.fault=4", "-q", "-o", out])
    assert r.returncode == 1
    assert "fmi2DoStep(t = 0.5, h = 0.01) of Faulty returned fmi2Error" in r.stderr
    assert "the fault asked for" in r.stderr
    data, last = rows(out)
    assert len(data) == 51
    assert last.startswith("# incomplete: at t = 0.5: fmi2DoStep")


def test_a_run_that_fails_before_recording_leaves_the_file_as_it_was(faulty, tmp_path):
    out = tmp_path / "out.csv"
    out.write_text("before\n")
    r = run([FLEXARM, "run", faulty, "--set", "Faulty.nothing=1", "--isolate", "-q", "-o", out])
    assert r.returncode == 1 and "nothing" in r.stderr
    assert out.read_text() == "before\n"


def isolated_and_not(system, tmp_path, *args):
    outs = []
    for extra in ([], ["--isolate"]):
        out = tmp_path / f"out{len(outs)}.csv"
        r = run([FLEXARM, "run", system, "-q", "-o", out, *args, *extra])
        assert r.returncode == 0, r.stderr
        outs.append(out.read_bytes())
    return outs


@pytest.mark.parametrize("scenario", ["deluca-fig4", "khorrami-fig4-outer"])
def test_a_healthy_loop_gives_the_same_csv_isolated(tmp_path, scenario):
    plain, isolated = isolated_and_not(ROOT / "scenarios" / f"{scenario}.ssd", tmp_path, "--stop", "1")
    assert plain == isolated


def test_model_exchange_and_fmi3_give_the_same_csv_isolated(tmp_path):
    """Continuous coupling (Model Exchange calls, event handling) of the De Luca loop, and an
    FMI 3.0 arm alone."""
    plain, isolated = isolated_and_not(ROOT / "scenarios" / "deluca-fig4.ssd", tmp_path,
                                       "--stop", "0.5", "--coupling", "continuous", "--tolerance", "1e-8")
    assert plain == isolated
    plain, isolated = isolated_and_not(fmu_path("DeLucaSicilianoArm", 3), tmp_path, "--stop", "0.2")
    assert plain == isolated


def test_a_batch_goes_on_after_a_case_crashes(faulty, tmp_path):
    """The crashed case's host is replaced for the next case."""
    cases = tmp_path / "cases.csv"
    cases.write_text("case,Faulty.fault\nfine,0\ncrash,1\nabort,2\nagain,0\n")
    out = tmp_path / "batch.csv"
    r = run([FLEXARM, "run", faulty, "--cases", cases, "--metric", "final(Faulty.y)", "--isolate", "-q",
             "-o", out])
    assert r.returncode == 0, r.stderr
    lines = out.read_text().splitlines()
    status = {line.split(",")[0]: line.split(",")[1] for line in lines[1:]}
    assert status == {"fine": "ok", "crash": "error", "abort": "error", "again": "ok"}, lines
    assert "SIGSEGV" in lines[2] and "SIGABRT" in lines[3]
    assert lines[1].split(",")[-1] == lines[4].split(",")[-1]  # the same final y


def test_no_host_outlives_a_killed_master(faulty, tmp_path):
    """A master killed while its FMU hangs takes the host with it (Linux: the parent-death
    signal)."""
    p = subprocess.Popen([FLEXARM, "run", faulty, "--set", "Faulty.fault=3", "--isolate", "-q", "-o",
                          tmp_path / "out.csv"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    hosts = []
    deadline = time.monotonic() + 20
    while not hosts and time.monotonic() < deadline:
        time.sleep(0.1)
        hosts = [int(d) for d in os.listdir("/proc") if d.isdigit() and _parent(int(d)) == p.pid]
    assert hosts, "no host process started"
    p.send_signal(signal.SIGKILL)
    p.wait()
    deadline = time.monotonic() + 10
    while any(_alive(h) for h in hosts) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(h) for h in hosts)


def _parent(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return int(f.read().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        return None


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_the_host_is_not_for_people(tmp_path):
    r = run([FLEXARM, "fmu-host"])
    assert r.returncode == 1
    assert "started by `flexarm run --isolate`" in r.stderr
    r = run([FLEXARM, "run", "x.ssd", "--call-timeout", "1"])
    assert r.returncode == 2 and "--isolate" in r.stderr


def test_a_sweep_spec_runs_its_batches_isolated(tmp_path):
    """`isolate = true` in a sweep spec is `--isolate` on every batch's `flexarm run`."""
    from flexarm_sweep.runner import option_args
    from flexarm_sweep.spec import Spec, SpecError

    bundle = ROOT / "target" / "ssp" / "deluca-fig4.ssp"
    head = f'system = "{bundle}"\nmetrics = ["final(arm.joint[1].angle)"]\n[grid]\n"arm.payload.mass" = [0.0]\n'
    spec = tmp_path / "s.toml"
    spec.write_text("isolate = true\ncall_timeout = 5\n" + head)
    options = Spec(spec).options
    assert sorted(option_args(options)) == ["--call-timeout", "--isolate", "5.0"]
    spec.write_text("isolate = false\n" + head)
    assert option_args(Spec(spec).options) == []
    for bad, said in (('isolate = "yes"', "true or false"), ("call_timeout = 5", "isolate = true")):
        spec.write_text(bad + "\n" + head)
        with pytest.raises(SpecError, match=said):
            Spec(spec)
