"""flexarm-sweep on Dask distributed: metrics equal separate runs; a killed worker costs only
the batch it was running, a bad worker only its own tries, --resume reruns only missing
batches (runs counted by a wrapper around the binary, not read from the sweep's own log); a
failing case is recorded; a scheduler and workers in separate processes (the cluster
stand-in); every bad spec ends in one clean line and leaves nothing behind."""

import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pyarrow.parquet as pq
import pytest
from distributed import Client, LocalCluster
from fmpy.util import read_csv

from conftest import ROOT, run

sys.path.insert(0, str(ROOT / "python"))
from flexarm_sweep import Spec, sweep  # noqa: E402

FLEXARM = ROOT / "target" / "release" / "flexarm"
SSP = ROOT / "target" / "ssp"
METRICS = ["max_abs(arm.joint[2].angle - reference.joint[2].angle)",
           "rms(arm.link[2].tip.deflection, after=1.5)"]
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "python"))


def write_spec(tmp_path, name, grid, stop=2.0, batch_size=2, system="deluca-fig5.ssp", extra="",
               metrics=METRICS):
    lines = [f'system = "{SSP / system}"', f"stop = {stop}", f"batch_size = {batch_size}",
             "metrics = [" + ", ".join(json.dumps(m) for m in metrics) + "]", extra, "[grid]"]
    lines += [f'"{k}" = {json.dumps(v)}' for k, v in grid.items()]
    path = tmp_path / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def wrapper(tmp_path, name, then=f'exec "{FLEXARM}" "$@"'):
    """A stand-in for the binary: a check is the binary's own; a batch appends a line to
    <name>.runs, then does `then`."""
    count = tmp_path / f"{name}.runs"
    script = tmp_path / f"{name}.sh"
    script.write_text(f"""#!/bin/sh
case " $* " in *" --check "*) exec "{FLEXARM}" "$@" ;; esac
echo "$$" >> "{count}"
{then}
""")
    script.chmod(0o755)
    return script, count


def runs(count):
    return len(count.read_text().splitlines()) if count.exists() else 0


def sweep_cli(spec, *args):
    return [sys.executable, "-m", "flexarm_sweep", str(spec), "--no-plot", *map(str, args)]


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def independent_metrics(tmp_path, case_id, values, stop):
    """The case run on its own by `flexarm run --set`, the metrics computed here."""
    out = tmp_path / f"{case_id}.csv"
    args = [FLEXARM, "run", SSP / "deluca-fig5.ssp", "-q", "--stop", stop, "-o", out]
    for k, v in values.items():
        args += ["--set", f"{k}={v!r}"]
    r = run(args)
    assert r.returncode == 0, r.stderr
    res = read_csv(out)
    err = np.max(np.abs(res["arm.joint[2].angle"] - res["reference.joint[2].angle"]))
    after = res["time"] >= 1.5
    rms = math.sqrt(np.mean(res["arm.link[2].tip.deflection"][after] ** 2))
    return [err, rms]


def test_every_metric_equals_a_separate_run(tmp_path, client):
    # A stray space around a metric is the metric (its column is the trimmed text).
    spaced = [METRICS[0] + " ", " " + METRICS[1]]
    spec = Spec(write_spec(tmp_path, "eight", {"controller.joint[2].kp": [0.02, 0.04],
                                               "arm.payload.mass": [0.0, 0.05, 0.1, 0.15]},
                           metrics=spaced))
    table = sweep(spec, tmp_path / "eight.parquet", client, flexarm=str(FLEXARM), progress=False)
    rows = table.to_pylist()
    assert len(rows) == 8 and all(r["status"] == "ok" for r in rows)
    for r in rows:
        values = {k[4:]: v for k, v in r.items() if k.startswith("set:")}
        theirs = independent_metrics(tmp_path, r["case"], values, spec.options["stop"])
        for m, t in zip(METRICS, theirs):
            assert abs(r[m] - t) <= 1e-12 * max(1.0, abs(t)), (r["case"], m, r[m], t)
    # The results file is the table, and it is all that is left.
    assert pq.read_table(tmp_path / "eight.parquet").num_rows == 8
    assert not (tmp_path / "eight.parquet.parts").exists()


def test_a_killed_worker_costs_only_the_batch_it_was_running(tmp_path, client):
    grid = {"arm.payload.mass": [0.01 * k for k in range(9)]}
    spec = Spec(write_spec(tmp_path, "kill", grid, batch_size=1, stop=2.0))
    exe, count = wrapper(tmp_path, "kill")
    written, killed = [], []

    def kill_one_after_six(batch):
        written.append(batch)
        if len(written) == 6:
            victim = sorted(client.run(os.getpid).values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    table = sweep(spec, tmp_path / "kill.parquet", client, flexarm=str(exe), progress=False,
                  on_batch=kill_one_after_six)
    rows = table.to_pylist()
    assert killed, "a worker was killed"
    cases = [r["case"] for r in rows]
    assert sorted(cases) == sorted(set(cases)) and len(cases) == 9, "every case exactly once"
    assert all(r["status"] == "ok" for r in rows)
    # One thread per worker: the victim loses at most the batch it was running and one it had
    # just finished whose result was still on its way to the client (the kill follows the
    # client's 6th result, not the worker's); nothing the client had received is rerun (the
    # old code reran every batch the victim had finished: 13).
    assert 9 <= runs(count) <= 11, f"{runs(count)} runs for 9 batches"


def test_a_failing_case_is_recorded_and_a_worker_that_cannot_run_fails_only_its_batches(tmp_path, client):
    # controller.joint[2].kp = 1e6 drives the arm unstable: the plant stops with an error (its
    # validity guard, when a tip passes the link's length).
    grid = {"controller.joint[2].kp": [0.04, 1e6], "arm.payload.mass": [0.0, 0.1]}
    spec = Spec(write_spec(tmp_path, "fail", grid, batch_size=1, stop=2.0))
    rows = sweep(spec, tmp_path / "fail.parquet", client, flexarm=str(FLEXARM), progress=False).to_pylist()
    failed = [r for r in rows if r["status"] != "ok"]
    assert len(rows) == 4 and len(failed) == 2, rows
    assert all(r["set:controller.joint[2].kp"] == 1e6 and "beyond the link's length" in r["message"]
               and math.isnan(r[METRICS[0]]) for r in failed), failed
    # A binary that crashes on every worker: each batch tried 1 + RETRIES times, then recorded.
    crash, count = wrapper(tmp_path, "crash", then="kill -SEGV $$")
    rows = sweep(spec, tmp_path / "crash.parquet", client, flexarm=str(crash), progress=False).to_pylist()
    assert len(rows) == 4 and all(r["status"] == "error" and "exited with -11" in r["message"]
                                  for r in rows), rows
    assert runs(count) == 4 * 3
    # A batch that outlives its timeout is killed, with what it started.
    slow, count = wrapper(tmp_path, "slow", then="exec sleep 60")
    spec = Spec(write_spec(tmp_path, "slow", {"arm.payload.mass": [0.0]}, extra="batch_timeout = 0.5"))
    started = time.time()
    rows = sweep(spec, tmp_path / "slow.parquet", client, flexarm=str(slow), progress=False).to_pylist()
    assert time.time() - started < 30
    assert rows[0]["status"] == "error" and "timeout of 0.5 s" in rows[0]["message"], rows


def test_resume_reruns_only_missing_batches_and_a_finished_sweep_can_be_rerun(tmp_path):
    grid = {"arm.payload.mass": [0.01 * k for k in range(12)]}
    spec = write_spec(tmp_path, "resume", grid, batch_size=1, stop=3.0)
    out = tmp_path / "resume.parquet"
    parts = tmp_path / "resume.parquet.parts"
    # Each batch at least 0.3 s, so that the interrupt lands mid-sweep: a batch of the real
    # binary takes 0.05 s with the FMU cache warm, and the sweep ended before 3 were polled.
    exe, count = wrapper(tmp_path, "resume", then=f'sleep 0.3; exec "{FLEXARM}" "$@"')
    cli = sweep_cli(spec, "-o", out, "--workers", 1, "--flexarm", exe)
    # SIGINT as a terminal would send it: a shell that runs the suite in the background (`cmd &`)
    # starts it with SIGINT ignored, which a child inherits, and the sweep then ran to its end.
    p = subprocess.Popen(cli, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 120
    while time.time() < deadline and len(list(parts.glob("batch-*.parquet"))) < 3:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    first = len(list(parts.glob("batch-*.parquet")))
    assert 3 <= first < 12, f"interrupted after {first} of 12 batches; its stderr: {err.decode()[-2000:]}"
    # Without --resume an unfinished sweep is not overwritten. (Its finished batches only: a
    # batch interrupted while being written may leave its `.parquet.tmp`, which resume replaces.)
    r = run(cli, env=ENV)
    assert r.returncode == 2 and "--resume" in r.stderr and len(list(parts.glob("batch-*.parquet"))) == first
    before = runs(count)
    r = run(cli + ["--resume"], env=ENV)
    assert r.returncode == 0, r.stderr
    assert runs(count) - before == 12 - first, "resume ran the missing batches only"
    table = pq.read_table(out)
    assert table.num_rows == 12 and set(table.column("status").to_pylist()) == {"ok"}
    assert sorted(table.column("case").to_pylist()) == [f"c{k:06d}" for k in range(12)]
    assert not parts.exists(), "a finished sweep leaves its results only"
    # The same command again: a new sweep over the old results.
    r = run(cli, env=ENV)
    assert r.returncode == 0, r.stderr
    assert pq.read_table(out).num_rows == 12 and runs(count) - before == 24 - first


def test_a_scheduler_and_workers_in_separate_processes_and_one_bad_worker(tmp_path):
    """The stand-in for a cluster (docs/sweeps.md): `dask scheduler` and two `dask worker`s,
    each finding the binary through its own $FLEXARM; one worker's binary crashes."""
    dask = ROOT / ".venv" / "bin" / "dask"
    good, good_runs = wrapper(tmp_path, "good")
    bad, bad_runs = wrapper(tmp_path, "bad", then="kill -SEGV $$")
    address_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--dashboard-address", "127.0.0.1:0", "--scheduler-file", address_file],
                              env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.time() + 60
        while time.time() < deadline and not address_file.exists():
            time.sleep(0.1)
        address = json.loads(address_file.read_text())["address"]
        for exe in (good, bad):
            procs.append(subprocess.Popen(
                [dask, "worker", address, "--nthreads", "1", "--nworkers", "1", "--host", "127.0.0.1",
                 "--no-dashboard"], env=dict(ENV, FLEXARM=str(exe)),
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with Client(address, timeout=30) as c:
            c.wait_for_workers(2, timeout=60)
        grid = {"controller.joint[2].kp": [0.04, 1e6], "arm.payload.mass": [0.0, 0.05, 0.1]}
        spec = write_spec(tmp_path, "cluster", grid, batch_size=1, stop=2.0)
        out = tmp_path / "cluster.parquet"
        r = run(sweep_cli(spec, "-o", out, "--scheduler", address), env=ENV)
        assert r.returncode == 0, r.stderr
        rows = pq.read_table(out).to_pylist()
        assert len(rows) == 6
        for row in rows:
            assert row["status"] == ("ok" if row["set:controller.joint[2].kp"] < 1e3 else "error"), row
        assert runs(good_runs) == 6, "every batch ran once on the good worker"
        assert runs(bad_runs) <= 6, "the bad worker's tries cost only its own batches"
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            p.wait(timeout=30)


BASE = {"system": f'"{SSP / "deluca-fig5.ssp"}"', "stop": "1.0", "batch_size": "2",
        "metrics": '["max_abs(arm.joint[2].angle)"]'}
GRID = '[grid]\n"arm.payload.mass" = [0.0, 0.1]\n'

# (what is wrong, the spec's top-level keys changed, its tables, options, a word the error says)
BAD = [
    ("unknown [set] variable", {}, GRID + '[set]\n"arm.nosuch" = "1.0"\n', [], "nosuch"),
    ("unknown [grid] variable", {}, '[grid]\n"arm.nosuch" = [1.0, 2.0]\n', [], "nosuch"),
    ("unknown reduction", {"metrics": '["p95(arm.joint[2].angle)"]'}, GRID, [], "p95"),
    ("metric on no variable", {"metrics": '["rms(arm.nosuch)"]'}, GRID, [], "nosuch"),
    ("window past stop", {"metrics": '["rms(arm.joint[2].angle, after=5)"]'}, GRID, [], "after"),
    ("window inverted", {"metrics": '["rms(arm.joint[2].angle, after=0.5, before=0.2)"]'}, GRID, [],
     "before"),
    ("negative stop", {"stop": "-1.0"}, GRID, [], "stop"),
    ("metrics a string", {"metrics": '"max_abs(arm.joint[2].angle)"'}, GRID, [], "list"),
    ("infinite grid value", {}, '[grid]\n"arm.payload.mass" = [0.0, inf]\n', [], "inf"),
    ("unknown expression name", {}, GRID + '[set]\n"arm.link[1].EI" = "2 * nosuch"\n', [], "nosuch"),
    ("unknown base()", {}, GRID + "[set]\n\"arm.link[1].EI\" = \"base('arm.nosuch')\"\n", [], "nosuch"),
    ("bad distribution", {}, '[random]\nsamples = 3\nf = { uniform = [1.1, 0.9] }\n', [], "uniform"),
    ("batch_size a string", {"batch_size": '"ten"'}, GRID, [], "batch_size"),
    ("division by zero", {}, '[grid]\ng = [1.0, 0.0]\n[set]\n"arm.payload.mass" = "1 / g"\n', [], "zero"),
    ("negative workers", {}, GRID, ["--workers", "-1"], "--workers"),
    ("unreachable scheduler", {}, GRID, ["--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "2"],
     "scheduler"),
    ("no such system", {"system": '"nosuch.ssp"'}, GRID, [], "nosuch.ssp"),
    ("unknown key", {"stopp": "2.0"}, GRID, [], "stopp"),
    ("not TOML", {"stop": "= 2"}, GRID, [], "toml"),
    ("unknown coupling", {"coupling": '"implicit"'}, GRID, [], "coupling"),
    ("tolerance without continuous coupling", {"tolerance": "1e-6"}, GRID, [], "tolerance"),
    ("zero step", {"step": "0.0"}, GRID, [], "step"),
    ("value outside the FMU's range", {}, '[grid]\n"arm.payload.mass" = [0.0, -1.0]\n', [], "outside"),
    ("setting a calculated output", {}, '[grid]\n"reference.joint[2].angle" = [0.1]\n', [], "cannot set"),
    ("no cases", {}, "", [], "no cases"),
]


@pytest.mark.parametrize("what,keys,tables,options,word", BAD, ids=[b[0] for b in BAD])
def test_a_bad_spec_or_option_is_one_line_and_leaves_nothing(tmp_path, what, keys, tables, options, word):
    doc = dict(BASE, **keys)
    spec = tmp_path / "bad.toml"
    spec.write_text("".join(f"{k} = {v}\n" for k, v in doc.items()) + tables)
    r = run(sweep_cli(spec, "--flexarm", FLEXARM, "--workers", 1, *options), env=ENV)
    assert r.returncode != 0, (what, r.stdout)
    lines = r.stderr.strip().splitlines()
    assert 1 <= len(lines) <= 3 and "Traceback" not in r.stderr, (what, r.stderr)
    assert word.lower() in r.stderr.lower(), (what, word, r.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"], f"{what}: left files behind"


def test_a_cases_parameter_set_runs_that_case(tmp_path):
    """`--sets DIR` writes each case as an SSP parameter set; `flexarm run --parameters` with it
    is the case run by `--set`, byte for byte."""
    from flexarm_sweep.cli import write_sets
    spec = Spec(write_spec(tmp_path, "sets", {"controller.joint[2].kp": [0.02, 0.04],
                                              "arm.payload.mass": [0.0, 0.1]}))
    files = write_sets(spec, tmp_path / "sets")
    assert [f.name for f in files] == [f"c{k:06d}.ssv" for k in range(4)]
    for case, _, values in spec.cases()[1:3]:
        outs = []
        for how in ("parameters", "set"):
            out = tmp_path / f"{case}-{how}.csv"
            args = [FLEXARM, "run", SSP / "deluca-fig5.ssp", "-q", "--stop", "1", "-o", out]
            if how == "parameters":
                args += ["--parameters", tmp_path / "sets" / f"{case}.ssv"]
            else:
                for k, v in values.items():
                    args += ["--set", f"{k}={v!r}"]
            r = run(args)
            assert r.returncode == 0, r.stderr
            outs.append(out.read_bytes())
        assert outs[0] == outs[1], case
