"""The Dask cluster that parallel work runs on (``eco-sim sweep``, ``eco-grade``).

By default an embedded ``LocalCluster`` of ``workers`` processes, one task at a time each, bound to
127.0.0.1 and without a dashboard; with ``scheduler`` (``tcp://HOST:8786``) a running cluster
(``dask scheduler`` / ``dask worker``: every worker needs this repository set up and env.sh sourced).
"""

from __future__ import annotations

from eco_sim.executor import stop_signal

POLL_S = 0.05
"""How often :func:`completed` looks at the stop flag while no task has finished [s]."""


def completed(futures):
    """Yield ``futures`` as they finish (``as_completed``); raise ``KeyboardInterrupt`` in the
    caller's own code once SIGINT or SIGTERM has set :mod:`eco_sim.executor.stop_signal`'s flag
    (installed by the command-line programs), so the caller stops its cluster in ``finally``
    instead of a signal's exception being dropped inside a finalizer."""
    import time

    from dask.distributed import as_completed
    pending = as_completed(futures)
    while not pending.is_empty():
        stop_signal.raise_if_requested()
        if not pending.has_ready():
            time.sleep(POLL_S)
            continue
        yield from pending.next_batch(block=False)
    stop_signal.raise_if_requested()


def start_client(workers: int, scheduler: str | None):
    """(client, cluster or None): close the client, then the cluster, when done."""
    from dask.distributed import Client, LocalCluster
    if scheduler:
        return Client(scheduler), None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=None, silence_logs=40)
    return Client(cluster), cluster


def timed_map(workers: int, fn, items, *args, warm_up=None):
    """Run ``fn(item, *args)`` for every item on a fresh local cluster of ``workers`` processes:
    (the results, in the order they finished; the wall time of the runs alone [s]).

    ``warm_up``: called on every worker before the clock starts (``client.run`` reaches each
    worker; submitted warm-up tasks may all land on one, leaving another to import or compile
    during the timing). For the benchmarks; a sweep or a grading uses :func:`start_client`."""
    import time

    from dask.distributed import as_completed
    client, cluster = start_client(workers, None)
    try:
        if warm_up is not None:
            client.run(warm_up)
        t0 = time.perf_counter()
        futures = [client.submit(fn, item, *args, pure=False) for item in items]
        results = [f.result() for f in as_completed(futures)]
        return results, time.perf_counter() - t0
    finally:
        client.close()
        cluster.close()
