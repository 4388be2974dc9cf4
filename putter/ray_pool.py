"""Runs as Ray tasks: the engine beyond one machine (`putter experiment ... --backend ray`).

`ray_pool` stands where putter.workers.worker_pool stands: `submit(fn, *args, **kwargs)` returns a
concurrent.futures.Future, so the driver collects results with `as_completed` and alone appends
`runs.csv`, as with local processes. Without an address it starts a local Ray instance of
`workers` CPUs and stops it on leaving; with one (`ray start --head` prints it) it joins that
cluster, whose nodes must have putter installed. Leaving by an exception (Ctrl-C, SIGTERM, a
failed run) cancels every unfinished task, so nothing keeps computing for a command that ended.
Ray is imported only here, and only when asked for (the `ray` extra).
"""

from __future__ import annotations

import contextlib
import logging


class RayPool:
    """Submits functions as Ray tasks of one CPU each, and remembers the unfinished ones."""

    def __init__(self, ray):
        self._ray = ray
        self._remote = {}
        self._pending = []

    def submit(self, fn, /, *args, **kwargs):
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._remote[fn] = self._ray.remote(num_cpus=1, max_retries=0)(fn)
        ref = remote.remote(*args, **kwargs)
        self._pending.append(ref)
        return ref.future()

    def cancel_unfinished(self) -> None:
        ready, unfinished = self._ray.wait(self._pending, num_returns=len(self._pending), timeout=0)
        for ref in unfinished:
            self._ray.cancel(ref, force=True)
        self._pending = []


def _import_ray():
    try:
        import ray
    except ImportError:
        raise ImportError("--backend ray: ray is not installed; pip install 'putter[ray]'") from None
    return ray


@contextlib.contextmanager
def ray_pool(workers: int, *, address: str | None = None):
    """A RayPool on the cluster at `address`, or on a local Ray instance of `workers` CPUs."""
    ray = _import_ray()
    if address is None:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING)
    else:
        ray.init(address=address, log_to_driver=False, logging_level=logging.WARNING)
    pool = RayPool(ray)
    try:
        yield pool
    except BaseException:
        pool.cancel_unfinished()
        raise
    finally:
        ray.shutdown()
