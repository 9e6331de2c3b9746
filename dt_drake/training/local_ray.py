"""The Ray the project's parallel jobs run on: a sweep's jobs (dt_drake.apps.sweep) and the
episodes of a parallel evaluation (dt_drake.training.evaluate, `--workers`).

`session(num_cpus)` uses a Ray already initialised in this process as it is (a caller's, a
cluster joined with `address`), else starts a local one on the loopback address with `num_cpus`
CPUs, no dashboard and a small object store (the jobs pass small dicts), and shuts down only the
Ray it started.  Starting one costs a few seconds and every worker imports Drake afresh, so a
caller running many parallel evaluations (an experiment) holds one session around them all.
"""

from __future__ import annotations

import contextlib
import logging

OBJECT_STORE_BYTES = 128 * 1024 ** 2


@contextlib.contextmanager
def session(num_cpus: int, address: str | None = None):
    """Ray for the block (see the module docstring); yields the `ray` module."""
    import ray

    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address, logging_level=logging.WARNING)
        else:
            ray.init(num_cpus=num_cpus, include_dashboard=False, _node_ip_address="127.0.0.1",
                     logging_level=logging.WARNING, object_store_memory=OBJECT_STORE_BYTES)
    try:
        yield ray
    finally:
        if started:
            ray.shutdown()
