"""Run independent jobs on local processes or a Ray cluster, results in input order.

``"process"``: ``jobs`` worker processes on this machine (1: in this process). ``"ray"``
(the optional extra ``eigenmotion[cluster]``): joins the Ray cluster at ``address`` or starts a
local Ray instance with ``jobs`` CPUs. Every job runs with one BLAS / OpenMP thread, in this
process too: N workers with the libraries' default of a thread per core oversubscribe the cores
(a 2-process sweep on 2 cores ran 2.3x slower), and the thread count changes the last bits of
some results, which must not depend on the executor. ``progress(done, total, eta_s)`` is called as results come in.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

from eigenmotion.errors import InputError

EXECUTORS = ("process", "ray")
Progress = Callable[[int, int, float], None]


def _quiet(done: int, total: int, eta: float) -> None:
    pass


def run_jobs(
    func: Callable[[Any], Any],
    items: Sequence[Any],
    executor: str = "process",
    jobs: int = 1,
    address: str | None = None,
    progress: Progress | None = None,
) -> list[Any]:
    """``[func(item) for item in items]``, spread over the executor's workers.

    Args:
        func: a module-level function (it is pickled to the workers).
        items: its arguments.
        executor: ``"process"`` or ``"ray"``.
        jobs: worker processes (``"process"``) or CPUs of a local Ray instance.
        address: Ray cluster address (``"ray"`` only; default: start a local instance).
        progress: called with (done, total, estimated seconds left).
    """
    if executor not in EXECUTORS:
        raise InputError(f"--executor must be one of {EXECUTORS}, got {executor!r}")
    if address is not None and executor != "ray":
        raise InputError("--address is only for --executor ray")
    if jobs < 1:
        raise InputError(f"--jobs must be >= 1, got {jobs}")
    progress = progress or _quiet
    total, start = len(items), time.perf_counter()
    results: list[Any] = [None] * total

    def done(count: int) -> None:
        elapsed = time.perf_counter() - start
        progress(count, total, elapsed / count * (total - count))

    if executor == "ray":
        return _run_ray(func, items, jobs, address, results, done)
    if jobs == 1 or total <= 1:
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1):  # the workers' setting: the same numbers
            for i, item in enumerate(items):
                results[i] = func(item)
                done(i + 1)
        return results
    with ProcessPoolExecutor(max_workers=min(jobs, total), initializer=_one_thread) as pool:
        futures = {pool.submit(func, item): i for i, item in enumerate(items)}
        for count, future in enumerate(as_completed(futures), 1):
            results[futures[future]] = future.result()
            done(count)
    return results


def _one_thread() -> None:
    """Limit BLAS / OpenMP to one thread in this process (a worker's initializer)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1)


def _single_threaded(func: Callable[[Any], Any], item: Any) -> Any:
    """``func(item)`` with one BLAS / OpenMP thread (a Ray task)."""
    _one_thread()
    return func(item)


def _run_ray(func, items, jobs, address, results, done) -> list[Any]:
    try:
        import ray
    except ImportError:
        raise InputError("--executor ray needs Ray: pip install 'eigenmotion[cluster]'") from None
    started = not ray.is_initialized()
    if started:
        kwargs = {"address": address} if address else {"num_cpus": jobs}
        try:
            ray.init(include_dashboard=False, log_to_driver=False, **kwargs)
        except (ConnectionError, ValueError, RuntimeError) as exc:
            raise InputError(f"--address {address}: cannot join the Ray cluster ({exc})") from None
    try:
        remote = ray.remote(num_cpus=1)(_single_threaded)
        refs = [remote.remote(func, item) for item in items]
        index = {ref: i for i, ref in enumerate(refs)}
        pending, count = list(refs), 0
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                results[index[ref]] = ray.get(ref)
                count += 1
                done(count)
    finally:
        if started:
            ray.shutdown()
    return results
