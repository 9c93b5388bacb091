"""The same rows from every backend; lost workers retried; one BLAS thread per worker.

Dask and Ray run on this machine only: a LocalCluster (scheduler on 127.0.0.1, no
dashboard) and a local Ray instance (no dashboard), both shut down by the time each test
ends (checked: no child process of this one is left but loky's resource tracker, one
helper for the whole session).
"""

from __future__ import annotations

import contextlib
import socket
import time

import pandas as pd
import psutil
import pytest

from regressor_ctrl.exceptions import SweepError
from regressor_ctrl.sweep import SweepSpec, expand, map_tasks, run_sweep
from regressor_ctrl.sweep.backends import THREAD_ENV, thread_settings
from sweep_support import SMALL_SWEEP_SATURATES, DiesOnce, small_sweep

pytestmark = pytest.mark.filterwarnings(SMALL_SWEEP_SATURATES)


@pytest.fixture(scope="module")
def spec():
    return SweepSpec.from_dict(small_sweep())


@pytest.fixture(scope="module")
def reference(spec):
    return run_sweep(spec, backend="serial", figures=False).table


def _alive(proc: psutil.Process) -> bool:
    try:
        if not proc.is_running() or proc.status() == psutil.STATUS_ZOMBIE:
            return False
        # loky's resource tracker is one helper for the whole session (it exits with it)
        return not any("resource_tracker" in part for part in proc.cmdline())
    except psutil.NoSuchProcess:
        return False


def _children_gone(timeout: float = 20.0) -> list[str]:
    """Wait for the child processes of this process to exit; return those still alive."""
    deadline = time.monotonic() + timeout
    while True:
        alive = [p for p in psutil.Process().children(recursive=True) if _alive(p)]
        if not alive or time.monotonic() > deadline:
            return [" ".join(p.cmdline()[:4]) for p in alive]
        time.sleep(0.2)


@pytest.fixture
def no_leftover_processes():
    yield
    try:
        import ray

        if ray.is_initialized():  # only after a failure inside the backend
            ray.shutdown()
    except ImportError:  # pragma: no cover
        pass
    assert _children_gone() == []


def test_local_processes_give_the_serial_rows(spec, reference, no_leftover_processes):
    table = run_sweep(spec, backend="local", workers=2, figures=False).table
    assert table.equals(reference)


def test_workers_run_with_one_blas_thread(spec, no_leftover_processes):
    tasks = expand(spec)[:4]
    rows = list(map_tasks(thread_settings, tasks, backend="local", workers=2))
    assert sorted(r["run_id"] for r in rows) == [0, 1, 2, 3]
    assert all(r[k] == "1" for r in rows for k in THREAD_ENV)


def test_a_killed_local_worker_is_retried(spec, reference, no_leftover_processes):
    killed: list[int] = []

    def kill_a_worker(row):
        if killed:
            return
        for proc in psutil.Process().children(recursive=True):
            if any("LokyProcess" in part for part in proc.cmdline()):
                proc.kill()
                killed.append(proc.pid)
                return

    table = run_sweep(
        spec, backend="local", workers=2, figures=False, on_row=kill_a_worker
    ).table
    assert len(killed) == 1
    assert table.equals(reference)


@contextlib.contextmanager
def _port_taken(port: int):
    """Hold 127.0.0.1:``port`` (if nothing else does already) for the block."""
    with socket.socket() as sock:
        with contextlib.suppress(OSError):  # already taken: as good
            sock.bind(("127.0.0.1", port))
            sock.listen()
        yield


# Dask's default HTTP port taken (a notebook's cluster, a concurrent sweep): the
# LocalCluster's scheduler (health and metrics routes; no dashboard) binds an ephemeral
# port, and warns nothing (was: 'Port 8787 is already in use', a UserWarning)
@pytest.mark.filterwarnings("error:Port .* is already in use:UserWarning")
def test_dask_local_cluster_gives_the_serial_rows(spec, reference, no_leftover_processes):
    pytest.importorskip("distributed")
    with _port_taken(8787):
        table = run_sweep(spec, backend="dask", workers=2, figures=False).table
    assert table.equals(reference)


def test_a_dask_worker_killed_mid_run_is_retried(
    spec, reference, tmp_path, no_leftover_processes
):
    # The first attempt of run 0 SIGKILLs its own worker process while it holds the task
    # (deterministic, no timing); the nanny restarts the worker and the scheduler
    # reschedules the lost task (counted against allowed-failures = max_retries).
    pytest.importorskip("distributed")
    marker = tmp_path / "killed"
    rows = list(map_tasks(DiesOnce(str(marker)), expand(spec), backend="dask", workers=2))
    assert marker.exists()  # the worker did die once holding run 0
    table = pd.DataFrame(sorted(rows, key=lambda r: r["run_id"]))
    assert table.equals(reference)


def test_a_dask_run_whose_worker_dies_too_often_is_a_sweep_error(
    spec, tmp_path, no_leftover_processes
):
    # max_retries=0: the scheduler gives up on the first death (KilledWorker) -> one line
    pytest.importorskip("distributed")
    die = DiesOnce(str(tmp_path / "killed"))
    with pytest.raises(SweepError, match="a Dask worker died 1 times running one run"):
        list(map_tasks(die, expand(spec)[:2], backend="dask", workers=2, max_retries=0))


def test_ray_local_gives_the_serial_rows(spec, reference, no_leftover_processes):
    ray = pytest.importorskip("ray")
    table = run_sweep(spec, backend="ray", workers=2, figures=False).table
    assert table.equals(reference)
    assert not ray.is_initialized()  # the backend shut down the instance it started


def test_backend_errors():
    tasks = expand(SweepSpec.from_dict(small_sweep()))[:1]
    with pytest.raises(SweepError, match="backend must be one of"):
        list(map_tasks(thread_settings, tasks, backend="mpi"))
    with pytest.raises(SweepError, match="workers must be >= 1"):
        list(map_tasks(thread_settings, tasks, backend="local", workers=0))
