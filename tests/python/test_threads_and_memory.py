"""Many instances stepped from several threads (one instance per thread at a time, as FMI 2.0
allows) give the same results as a single-threaded run; a short run under valgrind shows no
invalid access and no definite leak; a stiff loop that blows up is reported, not passed on."""

import shutil
import threading

import pytest

from conftest import ALL, ROOT, fmu_path, run
from robustness import Fmu

INSTANCES, THREADS, STEPS = 64, 8, 200


def drive(f, c, index):
    """Deterministic per-instance inputs, then STEPS steps; returns the outputs' bits."""
    ins = f.reals(causality="input")
    if ins:
        f.set_real(c, [v["vr"] for v in ins], [1e-3 * (index + 1) * (k + 1) for k, _ in enumerate(ins)])
    for v in [v for v in f.reals(causality="parameter", variability="tunable") if "gain" in v["name"]][:1]:
        f.set_real(c, [v["vr"]], [0.01 * (index + 1)])
    for k in range(STEPS):
        assert f.step(c, k * 1e-3) == 0
    return f.get_real(c, f.outputs())[1]


@pytest.mark.parametrize("name", ALL)
def test_threads_give_the_single_threaded_results(name):
    f = Fmu(fmu_path(name))
    reference = {}
    for i in range(INSTANCES):
        c = f.ready()
        reference[i] = drive(f, c, i)
        f.lib.fmi2FreeInstance(c)
    instances = {i: f.ready() for i in range(INSTANCES)}
    results, errors = {}, []

    def worker(t):
        try:
            for i in range(t, INSTANCES, THREADS):
                results[i] = drive(f, instances[i], i)
        except AssertionError as e:  # reported below, from the main thread
            errors.append(str(e))

    threads = [threading.Thread(target=worker, args=(t,)) for t in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert results == reference, "a threaded run differs from the single-threaded one"
    if f.reals(causality="input"):
        assert len({tuple(v) for v in reference.values()}) == INSTANCES, "every instance differs, so a mix-up would show"
    for c in instances.values():
        f.lib.fmi2FreeInstance(c)


def test_valgrind_finds_no_invalid_access_or_leak(tmp_path):
    valgrind = shutil.which("valgrind")
    assert valgrind, "valgrind is part of the test machine (apt-get install valgrind)"
    r = run([valgrind, "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=definite",
             ROOT / "target" / "release" / "flexarm", "run", ROOT / "scenarios" / "deluca-fig7.ssd",
             "--stop", "0.05", "-q", "-o", tmp_path / "out.csv"])
    tail = "\n".join(r.stderr.splitlines()[-25:])
    assert r.returncode == 0, tail
    assert "ERROR SUMMARY: 0 errors" in r.stderr, tail
    assert "definitely lost: 0 bytes" in r.stderr or "All heap blocks were freed" in r.stderr, tail


def test_a_diverging_loop_is_reported_with_time_and_state(tmp_path):
    """The Khorrami PD loop sampled at 1 ms is unstable (a pole near -1e5 1/s): the plant must
    stop with fmi2Error, the time and the offending state, instead of passing on NaN."""
    r = run([ROOT / "target" / "release" / "flexarm", "run", ROOT / "scenarios" / "khorrami-fig3-pd.ssd",
             "--step", "1e-3", "-q", "-o", tmp_path / "out.csv"])
    assert r.returncode != 0
    assert "fmi2DoStep" in r.stderr and "of arm returned fmi2Error" in r.stderr, r.stderr
    assert "at t = " in r.stderr and "q = [" in r.stderr, r.stderr
