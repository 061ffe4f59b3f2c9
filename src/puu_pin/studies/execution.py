"""Where a sweep's chunks run: a local Dask cluster, an existing scheduler, or this process.

- ``scheduler=None``: a ``LocalCluster`` sized to the machine (one single-threaded worker
  process per core, every service bound to 127.0.0.1, no dashboard);
- ``scheduler="tcp://host:port"``: an existing scheduler (``dask scheduler`` and ``dask worker``;
  the workers need puu_pin installed);
- ``scheduler="serial"`` or ``workers=0``: in this process (:func:`connect` gives no client).

A worker that dies is restarted by its nanny and the scheduler reruns its tasks; the caller of
:func:`run_tasks` keeps one result per task (the first), so nothing is lost or counted twice.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import signal
import threading
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from puu_pin.exceptions import SchedulerUnreachableError, SweepError

CONNECT_TIMEOUT = 10.0
"""Seconds to wait for an existing scheduler before :class:`SchedulerUnreachableError`."""


_SPAWNING = threading.Lock()
"""Held while a child is spawned with this process's stderr moved aside (one spawn at a time)."""


def _spawn_blocking_ctrl_c(spawn: Callable[..., int]) -> Callable[..., int]:
    """``multiprocessing.util.spawnv_passfds`` with SIGINT blocked and the child's stderr on /dev/null.

    The child inherits the blocked signal across ``exec`` (Python never unblocks it), so a
    worker never sees a terminal's Ctrl-C, which goes to the whole process group. This process
    keeps its own handler: its main thread takes the signal at any time, the cluster's start
    included (ignoring SIGINT here for the start, as before, made a Ctrl-C in those 1-3 s lost).

    The child's stderr is /dev/null (this process's descriptor 2 is pointed there for the spawn
    only). The workers' logs are silenced anyway (``silence_logs``), and a task's error reaches
    this process through its future; what a worker or multiprocessing's resource tracker could
    still write comes after a Ctrl-C in the cluster's start, and after the command's one line: a
    worker whose parent had already let go of the semaphores it was handed prints its
    bootstrap's traceback (FileNotFoundError), and the tracker warns of them at its exit
    (measured: 4 of 25 interrupts 0.5 s after the first worker appeared).
    """

    def spawn_without_ctrl_c(path: Any, args: Any, passfds: Any) -> int:
        with _SPAWNING:
            old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
            null = os.open(os.devnull, os.O_WRONLY)
            saved = os.dup(2)
            try:
                os.dup2(null, 2)
                return spawn(path, args, passfds)
            finally:
                os.dup2(saved, 2)
                os.close(saved)
                os.close(null)
                signal.pthread_sigmask(signal.SIG_SETMASK, old)

    spawn_without_ctrl_c.blocks_ctrl_c = True  # type: ignore[attr-defined]
    return spawn_without_ctrl_c


def _abandon_start() -> None:
    """After an interrupt inside dask's start: end its worker processes now, and keep it quiet.

    The half-built cluster cannot be closed (the interrupted constructor never returned it); its
    worker processes are this process's children, killed here, and what dask's exit hooks and
    asyncio then log about the tasks that lost them is dropped (the command is ending with its
    one line; the logs would be dozens of lines of tracebacks after it).
    """
    import atexit

    from distributed.deploy import spec

    atexit.unregister(spec.close_clusters)  # it would close the cluster it never finished starting
    logging.getLogger("asyncio").setLevel(logging.CRITICAL + 1)
    logging.getLogger("distributed").setLevel(logging.CRITICAL + 1)
    _end_workers()


_WORKER_PROCESS = "Dask Worker process"
"""How dask's nannies name the worker processes they spawn (multiprocessing process names)."""


def _end_workers() -> None:
    """Kill this process's Dask worker processes and reap them (no other child is touched)."""
    import multiprocessing

    children = [c for c in multiprocessing.active_children() if c.name.startswith(_WORKER_PROCESS)]
    for child in children:
        with contextlib.suppress(OSError, ValueError):
            child.kill()
    for child in children:  # reaped here: no zombie outlives this process
        with contextlib.suppress(OSError, ValueError, AssertionError):
            child.join(timeout=1.0)


def _workers_ignore_ctrl_c() -> None:
    """Make the worker processes that dask spawns (now and on a nanny's restart) deaf to SIGINT.

    The worker processes would each raise KeyboardInterrupt inside their event loop and print
    their own tracebacks, dozens of lines before this process's one-line message; they leave the
    interrupt to this process, which closes the cluster on its way out. Installed once for the
    process (dask spawns with multiprocessing's "spawn" method, through ``spawnv_passfds``).
    """
    from multiprocessing import util

    if not hasattr(signal, "pthread_sigmask"):  # not POSIX: no process group gets the signal
        return
    if not getattr(util.spawnv_passfds, "blocks_ctrl_c", False):
        util.spawnv_passfds = _spawn_blocking_ctrl_c(util.spawnv_passfds)


def machine_workers() -> int:
    """Cores this process may use (the default number of local workers)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class _DropAllExit(logging.Filter):
    """Drop asyncio's "Task exception was never retrieved" for dask's internal ``AllExit``.

    ``Client.gather`` stops its waiting tasks by raising ``AllExit``, an exception it means to
    swallow; when Ctrl-C or SIGTERM cancels the gather, the client closes before they are
    awaited and asyncio logs each one with a traceback (ten and more after the one-line
    message of ``puu-pin optimize``). Any other task error is kept.
    """

    def filter(self, record: logging.LogRecord) -> bool:
        error = record.exc_info[1] if record.exc_info else None
        return type(error).__name__ != "AllExit"


def _quiet_gather_exits() -> None:
    """Install :class:`_DropAllExit` on the asyncio logger, once."""
    log = logging.getLogger("asyncio")
    if not any(isinstance(f, _DropAllExit) for f in log.filters):
        log.addFilter(_DropAllExit())


class connect:  # noqa: N801 - used as a function: ``with connect(...) as client``
    """A Dask client on a new LocalCluster, on an existing scheduler, or None for serial runs.

    ``with connect(scheduler, workers, timeout) as client:``; the cluster it started and the
    client are closed on exit.

    Args:
        scheduler: None (a LocalCluster of ``workers`` single-threaded processes, default one per
            core, every service on 127.0.0.1, no dashboard), ``"serial"`` (the client is None) or
            the address of a running scheduler.
        workers: Size of the local cluster.
        timeout: Seconds to wait for an existing scheduler.

    Raises:
        SchedulerUnreachableError: When the scheduler does not answer within ``timeout``.
    """

    def __init__(
        self, scheduler: str | None = None, workers: int | None = None, timeout: float = CONNECT_TIMEOUT
    ) -> None:
        self.scheduler, self.workers, self.timeout = scheduler, workers, timeout
        self.cluster = None
        self.client = None
        self._quiet: Any = None

    def __enter__(self):
        if self.scheduler == "serial":
            return None
        # dask adds 0.2 to 0.3 s to an import of the studies; serial runs never need it.
        from dask.distributed import Client, LocalCluster
        from distributed.utils import silence_logging_cmgr

        _quiet_gather_exits()

        if self.scheduler is None:
            # Two worker defaults that cost this workload (many small numpy temporaries) time and
            # buy a short-lived sweep nothing: the nanny's MALLOC_TRIM_THRESHOLD_=65536 (hands
            # memory back to the OS, and pins glibc's mmap threshold: 15 % slower; None unsets
            # it), and the statistical profiler that samples the task's stack every 10 ms for
            # the dashboard (4 %, measured with one worker busy at a time).
            settings = {
                "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                "distributed.worker.profile.enabled": False,
            }
            # The cluster silences dask's log handlers only until its own close returns, while
            # its event loop still runs: a comm to a worker that a signal has killed then logs
            # "Batched Comm Closed" with a traceback after the one-line message. Held here until
            # the loop has stopped (__exit__).
            self._quiet = silence_logging_cmgr(logging.CRITICAL)
            self._quiet.__enter__()
            try:
                self._start_local(LocalCluster, Client, settings)
            except KeyboardInterrupt:
                if self.client is None:  # inside dask's start: nothing to close, only to end
                    _abandon_start()
                    self._quiet = None  # dask's logs stay silenced until the process ends
                self.__exit__()
                raise
            except BaseException:
                self.__exit__()  # a failed start must not leave dask's logs silenced
                raise
        else:
            probe_scheduler(self.scheduler, self.timeout)
            try:
                self.client = Client(self.scheduler, timeout=self.timeout)
            except (OSError, TimeoutError) as error:
                raise SchedulerUnreachableError(self.scheduler, self.timeout, type(error).__name__) from error
        return self.client

    def _start_local(self, local_cluster: Any, client: Any, settings: dict) -> None:
        """Start the LocalCluster (single-threaded worker processes on 127.0.0.1) and its client."""
        import dask  # lazy, as in __enter__

        _workers_ignore_ctrl_c()
        with dask.config.set(settings):
            self.cluster = local_cluster(
                n_workers=self.workers or machine_workers(),
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                # The scheduler still serves health and metrics over HTTP: on 127.0.0.1 and
                # a free port, not the dashboard's well-known 8787.
                scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                # CRITICAL, not ERROR: after Ctrl-C the workers outlive the scheduler by a few
                # heartbeats and log each failed one with a traceback. A task's own error
                # still reaches this process, through its future.
                silence_logs=logging.CRITICAL,
            )
        self.client = client(self.cluster)

    def __exit__(self, *exc: Any) -> None:
        if exc and isinstance(exc[0], type) and issubclass(exc[0], KeyboardInterrupt) and self.cluster:
            # Ctrl-C or SIGTERM: a graceful close waits for the running chunks (4 s and more);
            # the finished ones are on disk already, so the workers end now and the close is quick
            # (their nannies, told they are closing, close instead of starting new ones).
            from distributed.core import Status

            for nanny in list(getattr(self.cluster, "workers", {}).values()):
                nanny.status = Status.closing_gracefully
            _end_workers()
        try:
            if self.client is not None:
                self.client.close()
            if self.cluster is not None:
                self.cluster.close()
        finally:
            if self._quiet is not None:
                self._quiet.__exit__(None, None, None)
                self._quiet = None


def probe_scheduler(address: str, timeout: float) -> None:
    """Check that a Dask scheduler answers the Dask handshake at ``address`` within ``timeout`` s.

    ``Client(address, timeout=...)`` bounds only the TCP connection: its handshake read has no
    deadline, so a port where something else listens (an HTTP server) hangs it forever, and one
    that sends other bytes makes it read them as frame lengths (a multi-exabyte allocation). Here
    the whole exchange runs under one deadline, and any failure reads as "not a scheduler".

    Raises:
        SchedulerUnreachableError: Naming the address, the timeout and what happened.
    """
    import asyncio

    from distributed.comm import connect as dask_connect

    async def handshake() -> dict:
        comm = await dask_connect(address, timeout=timeout)
        try:
            return dict(comm.remote_info or {})
        finally:
            comm.abort()

    try:
        asyncio.run(asyncio.wait_for(handshake(), timeout))
    except (TimeoutError, asyncio.TimeoutError):
        raise SchedulerUnreachableError(address, timeout, "no Dask handshake") from None
    except (Exception, MemoryError) as error:  # whatever a foreign server's bytes make dask raise
        detail = f"no Dask handshake: {type(error).__name__}"
        raise SchedulerUnreachableError(address, timeout, detail) from None


def check_execution(scheduler: str | None, workers: int | None, timeout: float) -> str | None:
    """Where a run goes: ``"serial"``, None (a LocalCluster) or the scheduler address.

    Raises:
        SweepError: For a negative or non-integer worker count, a bad timeout, a scheduler that
            is not ``"serial"`` or an address, or workers given with an existing scheduler.
    """
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 0
    ):
        raise SweepError(f"workers must be a non-negative integer (0: serial); got {workers!r}")
    if not (isinstance(timeout, (int, float)) and math.isfinite(timeout) and timeout > 0):
        raise SweepError(f"timeout must be a positive number of seconds; got {timeout!r}")
    if scheduler in ("serial",) or workers == 0:
        if scheduler not in (None, "serial"):
            raise SweepError(f"workers=0 runs serially: it does not go with scheduler={scheduler!r}")
        return "serial"
    if scheduler is not None:
        if not isinstance(scheduler, str) or "://" not in scheduler:
            raise SweepError(
                f"scheduler must be 'serial' or an address like tcp://127.0.0.1:8786; got {scheduler!r}"
            )
        if workers is not None:
            raise SweepError("workers sizes the local cluster: an existing scheduler brings its own workers")
    return scheduler


def run_tasks(
    client: Any,
    function: Callable[..., Any],
    tasks: Mapping[int, tuple[Any, ...]],
    key: str,
    keep: Callable[[Any], None],
) -> None:
    """Submit ``function(*args)`` per task to the client and pass each result to ``keep``, as it finishes.

    Args:
        client: A client of :class:`connect`.
        function: The task function (it must be importable on the workers).
        tasks: Task number -> arguments.
        key: Prefix of the task keys (``{key}-chunk-{k}``): one sweep's tasks share it.
        keep: Called on this process with each result, in the order they finish; a rerun task
            (after a worker died) may deliver a result twice. An exception it raises cancels the
            remaining tasks and propagates.
    """
    # dask.distributed is loaded once a client exists (connect imported it).
    from dask.distributed import as_completed

    futures = [
        client.submit(function, *args, key=f"{key}-chunk-{k}", pure=False, retries=0)
        for k, args in tasks.items()
    ]
    try:
        # This client's loop: as_completed defaults to the process's default client, which is
        # another one when the caller has its own client open (a notebook's, a test's).
        for future in as_completed(futures, loop=client.loop):
            keep(future.result())
    except BaseException:
        client.cancel(futures)
        raise
