"""flexarm-sweep on Dask distributed: metrics equal separate runs, a killed worker loses no
case, a failing case is recorded, and --resume runs no case twice."""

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


def write_spec(tmp_path, name, grid, stop=2.0, batch_size=2, system="deluca-fig5.ssp"):
    lines = [f'system = "{SSP / system}"', f"stop = {stop}", f"batch_size = {batch_size}",
             "metrics = [" + ", ".join(json.dumps(m) for m in METRICS) + "]", "[grid]"]
    lines += [f'"{k}" = {json.dumps(v)}' for k, v in grid.items()]
    path = tmp_path / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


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
    spec = Spec(write_spec(tmp_path, "eight", {"controller.joint[2].kp": [0.02, 0.04],
                                               "arm.payload.mass": [0.0, 0.05, 0.1, 0.15]}))
    table = sweep(spec, tmp_path / "eight.parquet", client, flexarm=str(FLEXARM), progress=False)
    rows = table.to_pylist()
    assert len(rows) == 8 and all(r["status"] == "ok" for r in rows)
    assert len({r["host"] for r in rows}) >= 1
    for r in rows:
        values = {k[4:]: v for k, v in r.items() if k.startswith("set:")}
        theirs = independent_metrics(tmp_path, r["case"], values, spec.options["stop"])
        for m, t in zip(METRICS, theirs):
            assert abs(r[m] - t) <= 1e-12 * max(1.0, abs(t)), (r["case"], m, r[m], t)
    # The results file is the table.
    assert pq.read_table(tmp_path / "eight.parquet").num_rows == 8


def test_a_killed_worker_loses_no_case_and_a_failing_case_is_recorded(tmp_path, client):
    grid = {"arm.payload.mass": [-1.0] + [0.01 * k for k in range(11)]}
    spec = Spec(write_spec(tmp_path, "kill", grid, batch_size=1, stop=2.0))
    killed = []

    def kill_one(_batch):
        if not killed:
            pids = client.run(os.getpid)
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    table = sweep(spec, tmp_path / "kill.parquet", client, flexarm=str(FLEXARM), progress=False,
                  on_batch=kill_one)
    rows = table.to_pylist()
    assert killed, "a worker was killed"
    cases = [r["case"] for r in rows]
    assert sorted(cases) == sorted(set(cases)) and len(cases) == 12, "every case exactly once"
    failed = [r for r in rows if r["status"] != "ok"]
    assert len(failed) == 1 and "outside" in failed[0]["message"], failed
    assert failed[0]["set:arm.payload.mass"] == -1.0
    assert all(math.isfinite(r[METRICS[0]]) for r in rows if r["status"] == "ok")


def test_resume_runs_no_case_twice(tmp_path):
    grid = {"arm.payload.mass": [0.01 * k for k in range(12)]}
    spec = write_spec(tmp_path, "resume", grid, batch_size=1, stop=3.0)
    out = tmp_path / "resume.parquet"
    parts = tmp_path / "resume.parquet.parts"
    cli = [sys.executable, "-m", "flexarm_sweep.cli", spec, "-o", out, "--workers", "1",
           "--flexarm", FLEXARM, "--no-plot"]
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    p = subprocess.Popen([str(a) for a in cli], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(parts.glob("batch-*.parquet"))) < 3:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    p.communicate(timeout=60)
    first = len(list(parts.glob("batch-*.parquet")))
    assert 3 <= first < 12, f"interrupted after {first} of 12 batches"
    r = run(cli + ["--resume"], env=env)
    assert r.returncode == 0, r.stderr
    log = [json.loads(l) for l in (parts / "log.jsonl").read_text().splitlines()]
    batches = [e["batch"] for e in log]
    assert sorted(batches) == list(range(12)), "each batch logged once over both runs"
    assert sum(e["cases"] for e in log) == 12, "no case ran twice"
    table = pq.read_table(out)
    assert table.num_rows == 12 and set(table.column("status").to_pylist()) == {"ok"}
    # Without --resume an existing sweep is not overwritten.
    r = run(cli, env=env)
    assert r.returncode == 2 and "--resume" in r.stderr
