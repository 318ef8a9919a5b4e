"""`flexarm-sweep SPEC.toml`: a sweep's batches on Dask distributed, results in Parquet.

The spec is checked completely before any batch runs (its keys here, then every case against
the system by `flexarm run --check`). Batches are Dask tasks; the client writes each finished
batch to `<out>.parts/` at once (so an interrupted sweep loses nothing and `--resume` continues
it), releases its future (a worker that dies later costs no finished work), and at the end
folds the parts into `<out>`, one row per case, and removes them. A worker that cannot run a
batch (no binary, a crash, the timeout) loses that batch only: it is tried on another worker,
at most twice, then its cases are recorded as failed.
"""

import argparse
import hashlib
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time

from .runner import BinaryNotFound, flexarm_binary, option_args, run_batch
from .spec import Spec, SpecError

# Tries of a batch on other workers after its worker could not run it.
RETRIES = 2


def _fingerprint(spec):
    h = hashlib.sha256(spec.path.read_bytes())
    h.update(spec.system.read_bytes())
    return h.hexdigest()


def _table(spec, batch, result):
    import pyarrow as pa

    by_id = {r["case"]: r for r in result.get("rows", [])}
    failure = result.get("failure")
    rows = []
    for case_id, variables, values in batch:
        missing = {"status": "error", "message": failure or "no result returned for this case"}
        r = by_id.get(case_id, missing)
        row = {"case": case_id, "status": r["status"], "message": r.get("message", "")}
        row.update({f"var:{k}": v for k, v in variables.items()})
        row.update({f"set:{k}": v for k, v in values.items()})
        row.update({m: r.get(m, float("nan")) for m in spec.metrics})
        row.update({"batch": result["batch"], "host": result["host"]})
        rows.append(row)
    return pa.Table.from_pylist(rows)


def _write_atomic(table, path):
    import pyarrow.parquet as pq

    tmp = path.with_name(path.name + ".tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def check(spec, exe):
    """Every case against the system: names, ranges, metrics and their windows, run options,
    by the flexarm binary itself (`flexarm run --check`), before any batch runs."""
    cases = spec.cases()
    names = sorted({k for _, _, values in cases for k in values})
    with tempfile.TemporaryDirectory(prefix="flexarm-sweep-check-") as d:
        path = pathlib.Path(d) / "cases.csv"
        with open(path, "w") as f:
            f.write(",".join(["case"] + names) + "\n")
            for case_id, _, values in cases:
                f.write(",".join([case_id] + [repr(values[n]) if n in values else "" for n in names]) + "\n")
        args = [exe, "run", str(spec.system), "--check", "--cases", str(path)]
        for m in spec.metrics:
            args += ["--metric", m]
        args += option_args(spec.options)
        r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        message = " ".join(r.stderr.split()).removeprefix("flexarm: error: ")
        # A case by its variables, not only by its id.
        variables = {case_id: v for case_id, v, _ in cases}
        message = re.sub(r"case '(c\d+)'", lambda m: f"case {m[1]} {variables.get(m[1], '')}", message)
        raise SpecError(f"{spec.path}: {message}")
    return len(cases)


class Plan:
    """What a sweep will do, decided and checked before any cluster starts: the spec checked
    against the system, the batches, which of them are on disk already (`--resume`)."""

    def __init__(self, spec, out, resume=False, force=False, flexarm=None):
        self.spec, self.out, self.flexarm = spec, pathlib.Path(out), flexarm
        exe = flexarm_binary(flexarm)
        self.parts = self.out.with_name(self.out.name + ".parts")
        self.fingerprint = _fingerprint(spec)
        stamp = self.parts / "spec.json"
        if self.parts.exists() and (force or not any(self.parts.glob("batch-*.parquet"))):
            shutil.rmtree(self.parts)  # asked to, or nothing finished there to keep
        if self.parts.exists() and not resume:
            raise SpecError(f"{self.parts} holds an unfinished sweep: --resume continues it, "
                            "--force starts anew")
        if resume and stamp.exists() and json.loads(stamp.read_text())["fingerprint"] != self.fingerprint:
            raise SpecError(f"{self.parts} belongs to another spec or system: --force starts anew")
        self.batches = spec.batches()
        check(spec, exe)
        done = {int(p.stem.split("-")[1]) for p in self.parts.glob("batch-*.parquet")}
        self.todo = [k for k in range(len(self.batches)) if k not in done]
        self.total = sum(len(b) for b in self.batches)
        self.finished = sum(len(self.batches[k]) for k in done)


def sweep(spec, out, client, resume=False, force=False, flexarm=None, progress=True, on_batch=None):
    """Runs the spec's batches that are not on disk yet; returns the whole result table."""
    return run(Plan(spec, out, resume, force, flexarm), client, progress, on_batch)


def run(plan, client, progress=True, on_batch=None):
    """Runs a plan's batches on the client's cluster; returns the whole result table."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    from distributed import as_completed

    spec, parts, batches, fingerprint = plan.spec, plan.parts, plan.batches, plan.fingerprint
    total, finished = plan.total, plan.finished
    parts.mkdir(parents=True, exist_ok=True)
    (parts / "spec.json").write_text(json.dumps({"spec": str(spec.path), "fingerprint": fingerprint}))
    if progress:
        link = getattr(client, "dashboard_link", None)
        print(f"{spec.title}: {total} cases in {len(batches)} batches, {finished} cases already done"
              + (f"; dashboard {link}" if link else ""), file=sys.stderr)
    ssp = client.scatter(spec.system.read_bytes(), broadcast=True)

    batch_of = {}

    def submit(k, avoid=()):
        workers = [w for w in client.scheduler_info()["workers"] if w not in avoid] if avoid else None
        where = {"workers": workers} if workers else {}
        fut = client.submit(run_batch, k, [(c, v) for c, _, v in batches[k]], ssp, spec.metrics,
                            spec.options, plan.flexarm, spec.batch_timeout,
                            key=f"flexarm-batch-{fingerprint[:8]}-{k}-{len(avoid)}", pure=False, **where)
        batch_of[fut.key] = k
        return fut

    pending = as_completed([submit(k) for k in plan.todo])
    failed_on = {k: [] for k in plan.todo}
    started, ran = time.time(), 0
    log = parts / "log.jsonl"
    for fut in pending:
        k = batch_of.pop(fut.key)
        try:
            result = fut.result()
        except Exception as e:  # the task itself failed (its worker died too often, ...)
            result = {"batch": k, "host": "?", "pid": None, "worker": None,
                      "failure": f"{type(e).__name__}: {' '.join(str(e).split())[:300]}"}
        fut.release()  # finished work is on disk: nothing to recompute if its worker dies
        del fut
        if "failure" in result and len(failed_on[k]) < RETRIES:
            failed_on[k].append(result["worker"])
            pending.add(submit(k, avoid=failed_on[k]))
            continue
        _write_atomic(_table(spec, batches[k], result), parts / f"batch-{k:05d}.parquet")
        with open(log, "a") as f:
            f.write(json.dumps({"batch": k, "cases": len(batches[k]), "host": result["host"],
                                "pid": result["pid"], "failure": result.get("failure"),
                                "time": time.time()}) + "\n")
        ran += len(batches[k])
        finished += len(batches[k])
        if progress:
            rate = ran / max(time.time() - started, 1e-9)
            eta = (total - finished) / rate if rate > 0 else float("inf")
            print(f"\r{finished}/{total} cases, {rate:.1f} cases/s, ETA {eta:.0f} s   ", end="", file=sys.stderr)
        if on_batch:
            on_batch(k)
    if progress:
        print(file=sys.stderr)
    tables = [pq.read_table(p) for p in sorted(parts.glob("batch-*.parquet"))]
    table = pa.concat_tables(tables, promote_options="default").sort_by("case")
    _write_atomic(table, plan.out)
    shutil.rmtree(parts)
    return table


def plot(spec, table, path):
    """A heat map per metric for a 2-D grid, histograms for anything else."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    rows = table.to_pylist()
    ok = [r for r in rows if r["status"] == "ok"]
    n = len(spec.metrics)
    fig, axes = plt.subplots(1, n, figsize=(5.5 * n, 4.2), squeeze=False)
    grid = list(spec.grid)
    for ax, m in zip(axes[0], spec.metrics):
        if len(grid) == 2 and not spec.random:
            xs, ys = spec.grid[grid[0]], spec.grid[grid[1]]
            z = np.full((len(ys), len(xs)), np.nan)
            for r in ok:
                z[ys.index(r[f"var:{grid[1]}"]), xs.index(r[f"var:{grid[0]}"])] = r[m]
            im = ax.pcolormesh(xs, ys, z, shading="nearest")
            fig.colorbar(im, ax=ax)
            ax.set_xlabel(grid[0])
            ax.set_ylabel(grid[1])
        else:
            ax.hist([r[m] for r in ok], bins=min(30, max(5, len(ok) // 5)))
            ax.set_xlabel("value")
            ax.set_ylabel("cases")
        ax.set_title(m, fontsize=9)
    failed = len(rows) - len(ok)
    fig.suptitle(f"{spec.title}: {len(rows)} cases" + (f", {failed} failed" if failed else ""))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _client(a):
    from distributed import Client, LocalCluster

    if a.scheduler:
        try:
            return Client(a.scheduler, timeout=a.connect_timeout)
        except (OSError, TimeoutError) as e:
            raise SpecError(f"cannot reach the Dask scheduler {a.scheduler} "
                            f"within {a.connect_timeout} s: {str(e).splitlines()[0]}") from None
    cluster = LocalCluster(n_workers=a.workers or os.cpu_count(), threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=f"{a.dashboard_host}:0")
    return Client(cluster)


def _positive_int(text):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {n}")
    return n


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        """A bad option in one line, not the usage block."""
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def write_sets(spec, directory):
    """Each case's values as an SSP parameter set, `directory/<case>.ssv` (names
    `instance.variable`): `flexarm run SYSTEM --parameters <case>.ssv` runs that case alone, and
    other SSP tools read it. Returns the files written."""
    from xml.sax.saxutils import quoteattr
    directory = pathlib.Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for case, _, values in spec.cases():
        lines = ['<?xml version="1.0" encoding="UTF-8"?>',
                 '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
                 f'version="1.0" name={quoteattr(case)}>', "  <ssv:Parameters>"]
        lines += [f'    <ssv:Parameter name={quoteattr(k)}><ssv:Real value="{float(v)!r}"/></ssv:Parameter>'
                  for k, v in values.items()]
        lines += ["  </ssv:Parameters>", "</ssv:ParameterSet>", ""]
        path = directory / f"{case}.ssv"
        path.write_text("\n".join(lines))
        written.append(path)
    return written


def main(argv=None):
    p = _Parser(prog="flexarm-sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("spec", help="the sweep spec (TOML; docs/sweeps.md)")
    p.add_argument("-o", "--out", help="results (Parquet); default <spec>.parquet beside the spec")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786); "
                                      "default: a LocalCluster with one worker per core")
    p.add_argument("--connect-timeout", type=float, default=10.0,
                   help="seconds to wait for --scheduler (default 10)")
    p.add_argument("--workers", type=_positive_int, help="workers of the LocalCluster (default: one per core)")
    p.add_argument("--dashboard-host", default="127.0.0.1",
                   help="where the LocalCluster's dashboard listens (default loopback only)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted sweep from its parts")
    p.add_argument("--force", action="store_true", help="discard an unfinished sweep's parts and start anew")
    p.add_argument("--flexarm", help="the flexarm binary (default: $FLEXARM, this checkout's "
                                     "target/release/flexarm, then PATH)")
    p.add_argument("--no-plot", action="store_true")
    p.add_argument("--sets", metavar="DIR", help="also write each case's values as DIR/<case>.ssv, "
                                                 "an SSP parameter set (`flexarm run --parameters`)")
    a = p.parse_args(argv)
    try:
        spec = Spec(a.spec)
        if a.sets:
            print(f"wrote {len(write_sets(spec, a.sets))} parameter sets into {a.sets}")
        out = pathlib.Path(a.out) if a.out else spec.path.with_suffix(".parquet")
        plan = Plan(spec, out, resume=a.resume, force=a.force, flexarm=a.flexarm)
        with _client(a) as client:
            table = run(plan, client)
        statuses = table.column("status").to_pylist()
        print(f"wrote {out}: {len(statuses)} cases, {statuses.count('ok')} ok, "
              f"{len(statuses) - statuses.count('ok')} failed")
        if not a.no_plot:
            png = out.with_suffix(".png")
            plot(spec, table, png)
            print(f"wrote {png}")
    except (SpecError, BinaryNotFound) as e:
        print(f"flexarm-sweep: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\nflexarm-sweep: interrupted; finished batches are on disk, --resume continues", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
