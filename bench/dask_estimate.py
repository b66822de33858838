#!/usr/bin/env python3
"""Wall time of one dataset run three ways in the same run: pose6d estimate, Python in one process, Dask.

    build/pose6d synth --out /tmp/ds100 --scenes 10 --images 10 --sensor d435 --seed 11
    PYTHONPATH=build/python /usr/bin/python3 bench/dask_estimate.py --dataset /tmp/ds100 --cli build/pose6d

The same method and parameters each time (locate, --preset, threads=1): `pose6d estimate` as a
subprocess (its whole wall time), pose6d.estimate_bop in this process, and pose6d.dask.estimate_dataset
on a LocalCluster of --workers single-threaded processes (the cluster started beforehand, its start
reported apart). Checks that the three CSVs are identical except the time column.
"""

import argparse
import csv
import os
import subprocess
import tempfile
import time

import distributed

import pose6d
import pose6d.dask


def rows_without_time(path):
    with open(path) as f:
        return [row[:6] for row in csv.reader(f)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", required=True)
    parser.add_argument("--cli", default="build/pose6d")
    parser.add_argument("--preset", default="fast")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--images-per-task", type=int, default=10)
    args = parser.parse_args()
    out = tempfile.mkdtemp(prefix="dask_bench_")
    files = {k: os.path.join(out, f"{k}.csv") for k in ("cli", "python", "dask")}

    start = time.perf_counter()
    subprocess.run([args.cli, "estimate", "-q", "--dataset", args.dataset, "--method", "locate", "--preset", args.preset,
                    "--threads", "1", "--out", files["cli"]], check=True, stdout=subprocess.DEVNULL)
    cli_s = time.perf_counter() - start

    start = time.perf_counter()
    rows, stats = pose6d.estimate_bop(args.dataset, "locate", preset=args.preset, threads=1)
    pose6d.write_results_csv(files["python"], rows)
    python_s = time.perf_counter() - start

    start = time.perf_counter()
    cluster = distributed.LocalCluster(n_workers=args.workers, processes=True, threads_per_worker=1,
                                       dashboard_address=None, env=pose6d.dask.worker_env())
    client = distributed.Client(cluster)
    startup_s = time.perf_counter() - start
    start = time.perf_counter()
    _, dstats = pose6d.dask.estimate_dataset(client, args.dataset, "locate", out=files["dask"],
                                             images_per_task=args.images_per_task, preset=args.preset, threads=1)
    dask_s = time.perf_counter() - start
    client.close()
    cluster.close()

    same = rows_without_time(files["cli"]) == rows_without_time(files["python"]) == rows_without_time(files["dask"])
    n = stats["frames"]
    print(f"{n} frames, locate --preset {args.preset} --threads 1, {len(rows)} rows; CSVs identical but time: {same}")
    print(f"| run | wall s | frames/s |\n|---|---|---|")
    print(f"| pose6d estimate (one process) | {cli_s:.2f} | {n / cli_s:.1f} |")
    print(f"| pose6d.estimate_bop (one process) | {python_s:.2f} | {n / python_s:.1f} |")
    print(f"| pose6d.dask, {args.workers} workers, {dstats['tasks']} tasks | {dask_s:.2f} | {n / dask_s:.1f} |")
    print(f"(LocalCluster start, not counted above: {startup_s:.2f} s)")
    if not same:
        raise SystemExit("the CSVs differ")


if __name__ == "__main__":
    main()
