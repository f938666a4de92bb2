"""Independent runs in parallel through Dask: a local cluster by default
(one single-threaded worker process per core), an existing cluster with
``scheduler="tcp://host:8786"``, or in-process with ``scheduler="serial"``.
Results come back in submission order, so the outcome does not depend on
which worker finished first."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

T = TypeVar("T")


def run_all(
    fn: Callable[..., T],
    tasks: Sequence[tuple[Any, ...]],
    scheduler: str | None = None,
    workers: int | None = None,
    label: str = "task",
) -> list[T]:
    if not tasks:
        return []
    if scheduler == "serial":
        out = []
        for i, args in enumerate(tasks):
            out.append(fn(*args))
            print(f"[{label}] {i + 1}/{len(tasks)} done", file=sys.stderr, flush=True)
        return out
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        n = workers or min(len(tasks), os.cpu_count() or 1)
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # any free port: two trainers may run at once
            # CRITICAL only: a worker's heartbeat racing the scheduler's shutdown
            # logs an ERROR with a traceback; a task's own error reaches
            # f.result() below and is raised there
            silence_logs=50,
        )
        client = Client(cluster)
    try:
        futures = [client.submit(fn, *args, pure=False) for args in tasks]
        for done, _ in enumerate(as_completed(futures), start=1):
            print(f"[{label}] {done}/{len(tasks)} done", file=sys.stderr, flush=True)
        return [f.result() for f in futures]
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
