"""Executors behind one ``concurrent.futures.Executor`` seam: serial, processes and Dask.

``serial`` runs each chunk when it is submitted; ``processes`` is a ``ProcessPoolExecutor`` (spawned
workers); ``dask`` is ``distributed.Client.get_executor()`` on an embedded ``LocalCluster`` (one thread
per worker process) or on an existing scheduler. Dask's scheduler reruns the chunk of a worker that is
lost; nothing here schedules.
"""

from __future__ import annotations

import contextlib
import gc
import logging
import os
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from typing import Any, Literal

from mountlab.errors import InputError, SourceLocation

__all__ = [
    "EXECUTORS",
    "SCHEDULER_TIMEOUT_S",
    "ExecutorKind",
    "SerialExecutor",
    "check_executor",
    "embedded_cluster",
    "open_executor",
    "release_workers",
]

ExecutorKind = Literal["serial", "processes", "dask"]
EXECUTORS: tuple[str, ...] = ("serial", "processes", "dask")
# How long to try to reach a Dask scheduler before giving up [s].
SCHEDULER_TIMEOUT_S = 10.0
# Default worker count of ``processes`` and of the embedded Dask cluster.
DEFAULT_WORKERS = 2
MAX_WORKERS = 1024
# Each worker is one single-threaded process: BLAS threads would only oversubscribe the cores (the
# matrices are tiny), so the spawned workers get one thread unless the user chose otherwise.
_ONE_THREAD = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


# How often a worker process looks whether the process that started it is still there [s].
PARENT_CHECK_S = 0.5


def _exit_with_parent(parent: int) -> None:
    """Pool initializer: end this worker when its parent is gone (killed with SIGKILL, say), instead of
    computing on as an orphan that holds the parent's output pipes. A daemon thread polls the parent's
    pid: no signal handler, no platform call."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_CHECK_S)
        os._exit(1)

    threading.Thread(target=watch, name="mountlab-parent-watch", daemon=True).start()


def _warm_up() -> None:
    """Import the kernel's modules in a worker (submitted once per worker as the pool opens, so the
    workers start up while the parent draws the samples)."""
    import mountlab.design._study  # noqa: F401


@contextlib.contextmanager
def _single_threaded_children() -> Iterator[None]:
    """Processes spawned inside get one BLAS thread (unset variables only; the parent's are restored)."""
    added = [name for name in _ONE_THREAD if name not in os.environ]
    for name in added:
        os.environ[name] = "1"
    try:
        yield
    finally:
        for name in added:
            os.environ.pop(name, None)


class SerialExecutor(Executor):
    """Runs every call at submission, in this process (the reference for the other executors)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        future: Future[Any] = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:  # a Ctrl-C (KeyboardInterrupt) or SystemExit stops the study at once
            future.set_exception(exc)
        return future


def _check_options(kind: str, workers: int | None, scheduler: str | None) -> None:
    if kind not in EXECUTORS:
        raise InputError(
            f"unknown executor {kind!r}; use one of {', '.join(EXECUTORS)}",
            SourceLocation(field="--executor"),
        )
    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        raise InputError(f"must be 1 to {MAX_WORKERS}, got {workers}", SourceLocation(field="--workers"))
    if scheduler is not None and kind != "dask":
        raise InputError("--scheduler needs --executor dask", SourceLocation(field="--scheduler"))


def _import_distributed() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise InputError(
            "the dask executor needs the 'dask' extra: pip install 'mountlab[dask]'",
            SourceLocation(field="--executor"),
        ) from None


def _connect(scheduler: str, timeout_s: float) -> Any:
    """A ``distributed.Client`` of the scheduler at ``scheduler``, or the error that says why not."""
    from distributed import Client

    try:
        return Client(scheduler, timeout=f"{timeout_s}s")
    except Exception as exc:  # OSError, TimeoutError, ValueError; TypeError for tls:// without its setup
        cause = type(exc).__name__
    # A Client that failed half-way sits in a reference cycle; collected later, inside another cluster's
    # start-up, its __del__ deadlocks distributed's loop runner. Collect it now, with no loop starting.
    gc.collect()
    raise InputError(
        f"cannot reach the Dask scheduler at {scheduler} within {timeout_s:g} s ({cause}); "
        "check the address (tcp://HOST:8786) and that the scheduler runs",
        SourceLocation(field="--scheduler"),
    )


def check_executor(
    kind: ExecutorKind | str,
    workers: int | None = None,
    scheduler: str | None = None,
    *,
    timeout_s: float | None = None,
) -> None:
    """Every check of :func:`open_executor` that can fail, without starting workers: the options, the
    ``dask`` extra, and that ``scheduler`` answers within ``timeout_s`` (default
    :data:`SCHEDULER_TIMEOUT_S`; the connection is closed again). The CLI calls it before it makes the
    results folder.

    Raises
    ------
    InputError
        As :func:`open_executor`.
    """
    _check_options(kind, workers, scheduler)
    if kind != "dask":
        return
    _import_distributed()
    if scheduler is not None:
        _connect(scheduler, SCHEDULER_TIMEOUT_S if timeout_s is None else timeout_s).close()


# The embedded cluster runs beside the study on the same cores, so its monitors run at a batch job's
# pace: the event-loop tick (20 ms), the system monitor (dashboard data, 500 ms), the nannies' memory
# monitor (100 ms) and the workers' statistical profiler (every 10 ms) took 12 % of a 2-core machine
# with the cluster idle (main process 0.49 s and workers 0.71 s of CPU in 5 s; 0.09 s and 0.07 s so).
EMBEDDED_CLUSTER_CONFIG: dict[str, Any] = {
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.worker.profile.enabled": False,
}


@contextlib.contextmanager
def embedded_cluster(workers: int = DEFAULT_WORKERS) -> Iterator[Any]:
    """The ``LocalCluster`` of ``--executor dask`` without ``--scheduler``: ``workers`` processes with one
    thread each (and one BLAS thread: Dask's nanny sets it), no dashboard, quiet monitors
    (:data:`EMBEDDED_CLUSTER_CONFIG`); closed on exit."""
    _import_distributed()
    import dask
    from distributed import LocalCluster

    with dask.config.set(EMBEDDED_CLUSTER_CONFIG):  # read as the scheduler, nannies and workers start
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
    try:
        yield cluster
    finally:
        cluster.close()


def release_workers(pool: Executor) -> None:
    """Every result of ``pool`` is in: let its worker processes exit in the background (``processes``),
    so that the caller's remaining work overlaps their exit; the executor's context still joins them.
    Other executors keep their workers until the context closes."""
    release: Callable[[], None] | None = getattr(pool, "mountlab_release", None)
    if release is not None:
        release()


@contextlib.contextmanager
def open_executor(
    kind: ExecutorKind | str,
    workers: int | None = None,
    scheduler: str | None = None,
    *,
    timeout_s: float = SCHEDULER_TIMEOUT_S,
) -> Iterator[Executor]:
    """An executor of ``kind``, shut down on exit.

    Raises
    ------
    InputError
        Unknown kind, a worker count out of range, ``scheduler`` without ``dask``, the ``dask`` extra
        missing, or a scheduler that cannot be reached within ``timeout_s``.
    """
    _check_options(kind, workers, scheduler)
    if kind == "serial":
        yield SerialExecutor()
        return
    if kind == "processes":
        import multiprocessing

        n_workers = workers or DEFAULT_WORKERS
        pool = ProcessPoolExecutor(
            n_workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_exit_with_parent,
            initargs=(os.getpid(),),
        )
        closing = threading.Thread(target=pool.shutdown, name="mountlab-pool-shutdown", daemon=True)
        pool.mountlab_release = closing.start  # type: ignore[attr-defined]
        try:
            # A spawning pool starts a worker per submission while none is idle: start them all now.
            with _single_threaded_children():
                for _ in range(n_workers):
                    pool.submit(_warm_up)
            yield pool
        finally:
            if closing.is_alive():
                closing.join()
            pool.shutdown(wait=True, cancel_futures=True)
        return
    _import_distributed()
    from distributed import Client

    with contextlib.ExitStack() as stack:
        if scheduler is None:
            cluster = stack.enter_context(embedded_cluster(workers or DEFAULT_WORKERS))
            client = stack.enter_context(Client(cluster))
        else:
            client = stack.enter_context(_connect(scheduler, timeout_s))
        executor = client.get_executor(pure=False)
        # How many chunks to keep in flight: a remote cluster may have many workers.
        executor.mountlab_workers = max(1, len(client.scheduler_info().get("workers", {})))
        for _ in range(executor.mountlab_workers):
            executor.submit(_warm_up)
        yield executor
