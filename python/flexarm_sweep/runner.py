"""What a worker does with one batch: `flexarm run SYSTEM --cases ... --metric ...` in a
subprocess, the FMUs loaded once for the whole batch, in a temporary folder removed after."""

import csv
import os
import pathlib
import shutil
import signal
import socket
import subprocess
import tempfile

# The checkout this package lives in (python/flexarm_sweep/runner.py): its release build.
CHECKOUT_BINARY = pathlib.Path(__file__).resolve().parents[2] / "target" / "release" / "flexarm"


class BinaryNotFound(RuntimeError):
    pass


def flexarm_binary(given=None):
    """The flexarm binary: `given` (--flexarm), else $FLEXARM, else the release build of this
    package's checkout, else `flexarm` on PATH; the error says what was tried."""
    tried = []
    for label, path in (("--flexarm", given), ("$FLEXARM", os.environ.get("FLEXARM")),
                        ("the checkout's build", str(CHECKOUT_BINARY)),
                        ("PATH", shutil.which("flexarm") or "no flexarm on it")):
        if path is None:
            continue
        if os.path.isfile(path) and os.access(path, os.X_OK):
            return path
        tried.append(f"{label} ({path})")
    raise BinaryNotFound("the flexarm binary was not found: tried " + ", ".join(tried) +
                         "; build it (cargo build --release -p flexarm-tools) or pass --flexarm PATH")


def _worker():
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return None


def _run(args, timeout):
    """`args` run to the end, or killed with everything it started after `timeout` s (None)."""
    with subprocess.Popen([str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, start_new_session=True) as p:
        try:
            out, err = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
            return None
    return subprocess.CompletedProcess(p.args, p.returncode, out, err)


# Run options that are flags: `isolate = true` runs every FMU in a process of its own
# (`flexarm run --isolate`).
FLAG_OPTIONS = ("isolate",)


def option_args(options):
    """The `flexarm run` arguments of a spec's run options."""
    args = []
    for k, v in options.items():
        flag = f"--{k.replace('_', '-')}"
        if k in FLAG_OPTIONS:
            args += [flag] if v else []
        else:
            args += [flag, v if isinstance(v, str) else repr(v)]
    return args


def run_batch(batch_id, cases, ssp_bytes, metrics, options, flexarm=None, timeout=None):
    """Runs the cases of one batch; returns its rows (case id, status, message, metrics) and
    where it ran. `cases` is [(id, {component.variable: value})]. A batch this worker cannot
    run (no binary, a crash, the timeout) comes back with `failure` set instead of rows, so
    that the client can try it on another worker."""
    where = {"batch": batch_id, "host": socket.gethostname(), "pid": os.getpid(), "worker": _worker()}
    try:
        exe = flexarm_binary(flexarm)
    except BinaryNotFound as e:
        return {**where, "failure": str(e)}
    names = sorted({k for _, values in cases for k in values})
    with tempfile.TemporaryDirectory(prefix="flexarm-batch-") as d:
        system = pathlib.Path(d) / "system.ssp"
        system.write_bytes(ssp_bytes)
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
        args += option_args(options)
        r = _run(args, timeout)
        if r is None:
            return {**where, "failure": f"the batch did not finish within its timeout of {timeout} s"}
        if r.returncode < 0 or r.returncode > 1 or (r.returncode == 1 and not r.stderr.strip()):
            return {**where, "failure": f"flexarm exited with {r.returncode}: {' '.join(r.stderr.split())[:300]}"}
        if r.returncode != 0:
            # The batch as a whole could not run (the system, an option): every case says why.
            message = " ".join(r.stderr.split())
            rows = [{"case": c, "status": "error", "message": message} for c, _ in cases]
        else:
            with open(out, newline="") as f:
                rows = list(csv.DictReader(f))
    for row in rows:
        for m in metrics:
            v = row.get(m, "")
            row[m] = float(v) if v not in ("", None) else float("nan")
    return {**where, "rows": rows}
