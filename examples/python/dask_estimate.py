#!/usr/bin/env python3
"""A dataset run on Dask workers, merged into the BOP CSV `pose6d estimate` writes (time column aside).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/dask_estimate.py --dataset synth_ds --out r.csv
    # on a cluster (README "On a cluster"): the dataset on shared storage, a scheduler and workers started
    PYTHONPATH=build/python /usr/bin/python3 examples/python/dask_estimate.py --scheduler tcp://head:8786 \\
        --dataset /shared/synth_ds --out r.csv

Without --scheduler it starts a LocalCluster of --workers single-threaded processes.
"""

import argparse

import distributed

import pose6d.dask


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", required=True, help="BOP dataset folder, at the same path on every worker")
    parser.add_argument("--out", required=True, help="the results CSV to write")
    parser.add_argument("--method", default="locate")
    parser.add_argument("--preset", default="fast", help="the locate method's preset")
    parser.add_argument("--images-per-task", type=int, default=10)
    parser.add_argument("--scheduler", help="a running scheduler's address (tcp://host:8786); default: a LocalCluster")
    parser.add_argument("--workers", type=int, default=2, help="the LocalCluster's worker processes")
    args = parser.parse_args()

    if args.scheduler:
        client, cluster = distributed.Client(args.scheduler), None
    else:
        cluster = distributed.LocalCluster(n_workers=args.workers, processes=True, threads_per_worker=1,
                                           dashboard_address=None, env=pose6d.dask.worker_env())
        client = distributed.Client(cluster)
    try:
        rows, stats = pose6d.dask.estimate_dataset(client, args.dataset, args.method, out=args.out,
                                                   images_per_task=args.images_per_task, preset=args.preset)
        workers = len(client.scheduler_info()["workers"])
        print(f"{stats['frames']} frames in {stats['tasks']} tasks on {workers} workers: {len(rows)} rows, "
              f"{stats['with_detection']} frames with an object, {stats['seconds']:.2f} s; wrote {args.out}")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


if __name__ == "__main__":
    main()
