"""Batches of bcid runs with Dask: many cases, or sweeps over E and nu (a patient's stiffness
is never known), on a local cluster by default and on any dask.distributed scheduler otherwise."""


def run_batch(function, cases, client=None):
    """function(case) for each case on the Dask client (a LocalCluster of processes, one thread
    each, when None); results in the order of `cases`, an exception object where a case failed."""
    import logging

    from dask.distributed import Client, LocalCluster

    own = client is None
    if own:
        cluster = LocalCluster(processes=True, threads_per_worker=1, dashboard_address=None,
                               silence_logs=logging.WARNING)
        client = Client(cluster)
    try:
        futures = client.map(_guarded, [function] * len(cases), list(cases), pure=False)
        return client.gather(futures)
    finally:
        if own:
            client.close()
            cluster.close()


def _guarded(function, case):
    try:
        return function(case)
    except Exception as e:  # noqa: BLE001 - a failed case is a result of the batch
        return e
