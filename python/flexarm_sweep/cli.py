"""`flexarm-sweep SPEC.toml`: a sweep's batches on Dask distributed, results in Parquet.

Batches are Dask tasks. The client writes each finished batch to `<out>.parts/` at once (so an
interrupted sweep loses nothing), logs it, and at the end joins the parts into `<out>`, one row
per case. A worker that dies takes its running batch with it; Dask runs that batch again on
another worker, and since only the client writes results, every case appears once.
"""

import argparse
import hashlib
import json
import os
import pathlib
import sys
import time

import pyarrow as pa
import pyarrow.parquet as pq

from .runner import run_batch
from .spec import Spec, SpecError


def _fingerprint(spec):
    h = hashlib.sha256(spec.path.read_bytes())
    h.update(spec.system.read_bytes())
    return h.hexdigest()


def _table(spec, batch, result):
    by_id = {r["case"]: r for r in result["rows"]}
    rows = []
    for case_id, variables, values in batch:
        r = by_id.get(case_id, {"status": "error", "message": "no result returned for this case"})
        row = {"case": case_id, "status": r["status"], "message": r.get("message", "")}
        row.update({f"var:{k}": v for k, v in variables.items()})
        row.update({f"set:{k}": v for k, v in values.items()})
        row.update({m: r.get(m, float("nan")) for m in spec.metrics})
        row.update({"batch": result["batch"], "host": result["host"]})
        rows.append(row)
    return pa.Table.from_pylist(rows)


def _write_atomic(table, path):
    tmp = path.with_suffix(".tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def sweep(spec, out, client, resume=False, flexarm=None, progress=True, on_batch=None):
    """Runs the spec's batches that are not on disk yet; returns the whole result table."""
    out = pathlib.Path(out)
    parts = out.with_name(out.name + ".parts")
    stamp = parts / "spec.json"
    fingerprint = _fingerprint(spec)
    if parts.exists() and not resume:
        raise SpecError(f"{parts} exists (an earlier sweep): --resume continues it, or remove it")
    if resume and stamp.exists() and json.loads(stamp.read_text())["fingerprint"] != fingerprint:
        raise SpecError(f"{parts} belongs to another spec or system: remove it to start anew")
    parts.mkdir(parents=True, exist_ok=True)
    stamp.write_text(json.dumps({"spec": str(spec.path), "fingerprint": fingerprint}))
    batches = spec.batches()
    done = {int(p.stem.split("-")[1]) for p in parts.glob("batch-*.parquet")}
    todo = [k for k in range(len(batches)) if k not in done]
    total = sum(len(b) for b in batches)
    finished = sum(len(batches[k]) for k in done)
    if progress:
        print(f"{spec.title}: {total} cases in {len(batches)} batches, {finished} cases already done; "
              f"dashboard {client.dashboard_link}", file=sys.stderr)
    from distributed import as_completed

    ssp = client.scatter(spec.system.read_bytes(), broadcast=True)
    futures = [client.submit(run_batch, k, [(c, v) for c, _, v in batches[k]], ssp, spec.metrics, spec.options,
                             flexarm, key=f"flexarm-batch-{fingerprint[:8]}-{k}", pure=False, retries=3)
               for k in todo]
    started, ran = time.time(), 0
    log = parts / "log.jsonl"
    for fut in as_completed(futures):
        result = fut.result()
        k = result["batch"]
        _write_atomic(_table(spec, batches[k], result), parts / f"batch-{k:05d}.parquet")
        with open(log, "a") as f:
            f.write(json.dumps({"batch": k, "cases": len(batches[k]), "host": result["host"],
                                "pid": result["pid"], "time": time.time()}) + "\n")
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
    _write_atomic(table, out)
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


def main(argv=None):
    p = argparse.ArgumentParser(prog="flexarm-sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("spec", help="the sweep spec (TOML)")
    p.add_argument("-o", "--out", help="results (Parquet); default <spec>.parquet beside the spec")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786); "
                                      "default: a LocalCluster with one worker per core")
    p.add_argument("--workers", type=int, help="workers of the LocalCluster (default: one per core)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted sweep from its parts")
    p.add_argument("--flexarm", help="path of the flexarm binary on the workers (default: $FLEXARM or PATH)")
    p.add_argument("--no-plot", action="store_true")
    a = p.parse_args(argv)
    try:
        spec = Spec(a.spec)
        out = pathlib.Path(a.out) if a.out else spec.path.with_suffix(".parquet")
        from distributed import Client, LocalCluster

        if a.scheduler:
            client = Client(a.scheduler)
        else:
            cluster = LocalCluster(n_workers=a.workers or os.cpu_count(), threads_per_worker=1,
                                   processes=True, dashboard_address=":0")
            client = Client(cluster)
        with client:
            table = sweep(spec, out, client, resume=a.resume, flexarm=a.flexarm)
        statuses = table.column("status").to_pylist()
        print(f"wrote {out}: {len(statuses)} cases, {statuses.count('ok')} ok, "
              f"{len(statuses) - statuses.count('ok')} failed")
        if not a.no_plot:
            png = out.with_suffix(".png")
            plot(spec, table, png)
            print(f"wrote {png}")
    except SpecError as e:
        print(f"flexarm-sweep: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\nflexarm-sweep: interrupted; finished batches are on disk, --resume continues", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
