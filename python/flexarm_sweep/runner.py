"""What a worker does with one batch: `flexarm run SYSTEM --cases ... --metric ...` in a
subprocess, the FMUs loaded once for the whole batch."""

import csv
import hashlib
import os
import pathlib
import shutil
import socket
import subprocess
import tempfile

# Per worker process: the system archive, written once per content.
_SYSTEMS = {}


def _system_file(ssp_bytes):
    digest = hashlib.sha256(ssp_bytes).hexdigest()[:16]
    path = _SYSTEMS.get(digest)
    if path is None or not os.path.exists(path):
        d = tempfile.mkdtemp(prefix="flexarm-sweep-")
        path = os.path.join(d, f"system-{digest}.ssp")
        with open(path, "wb") as f:
            f.write(ssp_bytes)
        _SYSTEMS[digest] = path
    return path


def flexarm_binary(given=None):
    path = given or os.environ.get("FLEXARM") or shutil.which("flexarm")
    if not path or not os.path.exists(path):
        raise RuntimeError("the flexarm binary was not found: install it on every worker "
                           "(cargo install --path tools, or copy target/release/flexarm) and put it on "
                           "PATH, or pass --flexarm PATH / set FLEXARM")
    return path


def run_batch(batch_id, cases, ssp_bytes, metrics, options, flexarm=None):
    """Runs the cases of one batch; returns its rows (case id, status, message, metrics) and
    where it ran. `cases` is [(id, {component.variable: value})]."""
    exe = flexarm_binary(flexarm)
    system = _system_file(ssp_bytes)
    names = sorted({k for _, values in cases for k in values})
    with tempfile.TemporaryDirectory(prefix="flexarm-batch-") as d:
        cases_csv = pathlib.Path(d) / "cases.csv"
        with open(cases_csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["case"] + names)
            for case_id, values in cases:
                w.writerow([case_id] + [repr(values[n]) if n in values else "" for n in names])
        out = pathlib.Path(d) / "results.csv"
        args = [exe, "run", system, "--cases", cases_csv, "-o", out, "-q"]
        for m in metrics:
            args += ["--metric", m]
        for k, v in options.items():
            args += [f"--{k.replace('_', '-')}", repr(v)]
        r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
        if r.returncode != 0:
            # The batch as a whole could not run (the system, an option): every case says why.
            message = " ".join(r.stderr.split()) or f"flexarm exited with {r.returncode}"
            rows = [{"case": c, "status": "error", "message": message} for c, _ in cases]
        else:
            with open(out, newline="") as f:
                rows = list(csv.DictReader(f))
    for row in rows:
        for m in metrics:
            v = row.get(m, "")
            row[m] = float(v) if v not in ("", None) else float("nan")
    return {"batch": batch_id, "rows": rows, "host": socket.gethostname(), "pid": os.getpid()}
