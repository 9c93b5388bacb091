"""Where the runs execute: a plain loop, local processes, Dask distributed or Ray.

Every backend maps :func:`~regressor_ctrl.sweep.runs.run_task` over tasks and yields the
rows as they complete (in any order; the engine sorts them by ``run_id``). None of them
changes a number: a row depends only on its task.

- ``"serial"``: a loop in this process (the baseline of ``benchmarks/sweep.py``).
- ``"local"`` (default): loky's ``ProcessPoolExecutor`` (the process pool of joblib:
  fresh interpreters, no ``if __name__ == "__main__"`` guard needed in scripts). The
  workers start with :data:`THREAD_ENV` (``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``,
  ``MKL_NUM_THREADS``, ... = 1) in their environment, i.e. before numpy is imported in
  them, so ``n`` workers use ``n`` cores. A worker that dies (killed,
  out of memory) breaks the pool: the unfinished runs are resubmitted to a new pool, up to
  ``max_retries`` times.
- ``"dask"``: a :class:`distributed.Client` on ``scheduler`` (``"tcp://host:8786"``), or
  a :class:`distributed.LocalCluster` of ``workers`` single-threaded worker processes
  (scheduler on 127.0.0.1, no dashboard, its HTTP server on a free port rather than
  8787) when ``scheduler`` is ``None``. Dask's nanny sets the same thread variables to 1
  before a worker starts (its ``distributed.nanny.pre-spawn-environ`` default); the
  nanny restarts a worker process that dies and the scheduler reschedules the runs it
  held. A run whose workers die more than ``max_retries`` times (the LocalCluster's
  ``distributed.scheduler.allowed-failures``; on a remote scheduler its own setting, 3 by
  default) raises :class:`SweepError`.
- ``"ray"``: :func:`ray.remote` tasks with ``num_cpus=1`` (Ray then sets
  ``OMP_NUM_THREADS=1`` in the worker) and ``max_retries`` (a task whose worker dies is
  retried), on the cluster at ``ray_address`` or, when it is ``None``, on a local Ray
  instance of ``workers`` CPUs (no dashboard, bound to 127.0.0.1) that is shut down at the
  end.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from ..exceptions import SweepError

__all__ = ["BACKENDS", "THREAD_ENV", "default_workers", "map_tasks", "thread_settings"]

#: Backend names.
BACKENDS: tuple[str, ...] = ("serial", "local", "dask", "ray")

#: Environment of a worker process: one thread for every BLAS / OpenMP runtime.
THREAD_ENV: dict[str, str] = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "BLIS_NUM_THREADS": "1",
    "VECLIB_MAXIMUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
}


def thread_settings(task: Any) -> dict[str, Any]:
    """Return ``run_id``, ``pid`` and the :data:`THREAD_ENV` variables of this process.

    A diagnostic to map over a backend instead of
    :func:`~regressor_ctrl.sweep.runs.run_task`: it shows the thread settings a worker runs
    with (``None`` for a variable that is not set).
    """
    return {
        "run_id": task.run_id,
        "pid": os.getpid(),
        **{k: os.environ.get(k) for k in THREAD_ENV},
    }


def default_workers() -> int:
    """Return the number of CPUs this process may use (``os.sched_getaffinity``)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - macOS, Windows
        return max(1, os.cpu_count() or 1)


def map_tasks(
    fn: Callable[[Any], dict[str, Any]],
    tasks: Sequence[Any],
    *,
    backend: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    ray_address: str | None = None,
    max_retries: int = 3,
) -> Iterator[dict[str, Any]]:
    """Yield ``fn(task)`` for every task, as the results arrive (any order).

    Parameters
    ----------
    fn : callable
        A module-level function (picklable by reference), here
        :func:`~regressor_ctrl.sweep.runs.run_task`.
    tasks : sequence
        Picklable tasks, each with a ``run_id``.
    backend : {"serial", "local", "dask", "ray"}
        See the module docstring.
    workers : int, optional
        Local processes / LocalCluster workers / CPUs of a local Ray instance; default
        :func:`default_workers`.
    scheduler : str, optional
        Dask scheduler address (``"tcp://host:8786"``); ``None``: a LocalCluster.
    ray_address : str, optional
        Ray cluster address (``"ray://host:10001"`` or ``"auto"``); ``None``: local Ray.
    max_retries : int
        Local backend: how many times a broken pool is replaced; Dask LocalCluster: how
        many times a run's worker may die (``allowed-failures``); Ray: retries of a task
        whose worker died.

    Raises
    ------
    SweepError
        Unknown backend, a missing optional package, or workers lost more than
        ``max_retries`` times.
    """
    if backend not in BACKENDS:
        raise SweepError(f"backend must be one of {list(BACKENDS)}, got {backend!r}")
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise SweepError(f"workers must be >= 1, got {workers!r}")
    if not tasks:
        return iter(())
    if backend == "serial":
        return (fn(t) for t in tasks)
    if backend == "local":
        return _local(fn, tasks, n, max_retries)
    if backend == "dask":
        return _dask(fn, tasks, n, scheduler, max_retries)
    return _ray(fn, tasks, n, ray_address, max_retries)


# --- local processes --------------------------------------------------------------------
def _local(
    fn: Callable[[Any], dict[str, Any]], tasks: Sequence[Any], workers: int, max_retries: int
) -> Iterator[dict[str, Any]]:
    try:
        from joblib.externals.loky import ProcessPoolExecutor
    except ImportError:
        raise SweepError(
            "the local backend needs joblib (loky): pip install 'regressor_ctrl[sweep]'"
        ) from None
    pending = {t.run_id: t for t in tasks}
    lost = 0
    while pending:
        pool = ProcessPoolExecutor(
            max_workers=min(workers, len(pending)), env=dict(THREAD_ENV)
        )
        broken = False
        futures = {pool.submit(fn, t): rid for rid, t in pending.items()}
        try:
            remaining = set(futures)
            while remaining and not broken:
                done, remaining = wait(remaining, return_when=FIRST_COMPLETED)
                for fut in done:
                    try:
                        row = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        continue
                    pending.pop(futures[fut], None)
                    yield row
        finally:
            for fut in futures:
                fut.cancel()
            pool.shutdown(wait=True, kill_workers=True)
        if broken:
            lost += 1
            if lost > max_retries:
                raise SweepError(
                    f"a local worker died {lost} times ({len(pending)} runs left); "
                    "rerun with --resume to continue from the rows written"
                )


# --- Dask -------------------------------------------------------------------------------
def _dask(
    fn: Callable[[Any], dict[str, Any]],
    tasks: Sequence[Any],
    workers: int,
    scheduler: str | None,
    max_retries: int,
) -> Iterator[dict[str, Any]]:
    try:
        import dask
        from distributed import Client, KilledWorker, LocalCluster, as_completed
    except ImportError:
        raise SweepError(
            "the dask backend needs dask.distributed: pip install 'regressor_ctrl[dask]'"
        ) from None
    cluster = None
    with contextlib.ExitStack() as stack:
        if scheduler is None:
            # read by the scheduler this LocalCluster starts in this process
            stack.enter_context(
                dask.config.set({"distributed.scheduler.allowed-failures": max_retries})
            )
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                # the scheduler's HTTP server (health, metrics; no dashboard) on a free
                # port: Dask's default 8787 may be taken (a notebook's cluster)
                scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                env=dict(THREAD_ENV),
            )
            stack.enter_context(cluster)
            client = stack.enter_context(Client(cluster))
        else:
            try:
                client = stack.enter_context(Client(scheduler, timeout="30s"))
            except OSError as err:
                raise SweepError(
                    f"cannot reach the Dask scheduler {scheduler}: {err}"
                ) from None
        keys = [f"regressor-ctrl-run-{t.run_id}-{id(tasks)}" for t in tasks]
        futures = client.map(fn, tasks, key=keys, pure=False)
        try:
            for fut in as_completed(futures):
                try:
                    row = fut.result()
                except KilledWorker:
                    raise SweepError(
                        f"a Dask worker died {max_retries + 1} times running one run; "
                        "rerun with --resume to continue from the rows written"
                    ) from None
                yield row
        finally:
            client.cancel(futures)


# --- Ray --------------------------------------------------------------------------------
def _ray(
    fn: Callable[[Any], dict[str, Any]],
    tasks: Sequence[Any],
    workers: int,
    address: str | None,
    max_retries: int,
) -> Iterator[dict[str, Any]]:
    try:
        import ray
    except ImportError:
        raise SweepError(
            "the ray backend needs ray: pip install 'regressor_ctrl[ray]'"
        ) from None
    started = False
    if not ray.is_initialized():
        kw: dict[str, Any] = {
            "include_dashboard": False,
            "log_to_driver": False,
            "runtime_env": {"env_vars": dict(THREAD_ENV)},
        }
        if address is None:
            kw.update(num_cpus=workers, _node_ip_address="127.0.0.1")
        else:
            kw["address"] = address
        try:
            ray.init(**kw)
        except ConnectionError as err:
            raise SweepError(f"cannot reach the Ray cluster {address}: {err}") from None
        started = True
    remote = ray.remote(num_cpus=1, max_retries=max_retries)(fn)
    try:
        refs = [remote.remote(t) for t in tasks]
        while refs:
            done, refs = ray.wait(refs, num_returns=1)
            yield ray.get(done[0])
    finally:
        if started:
            ray.shutdown()
