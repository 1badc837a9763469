"""One way to run many: a list of tasks run by one function, in this process, in a local pool
of spawned workers or on a Dask cluster, each result handed back as soon as it is done.

Sweep, compare, regress and BARN all run their jobs through `execute`.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import multiprocessing
import os
import signal
import sys
import threading
import uuid
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool
from typing import Generic, TypeVar

from planner.checks import is_integer_at_least
from sim.errors import FailureError

__all__ = ["ExecutionError", "Executor", "describe_error", "execute"]

T = TypeVar("T")
R = TypeVar("R")

# Tasks kept queued per local worker, so that a worker never waits for the next one.
_TASKS_PER_WORKER = 2

# pybullet is safest in a fresh interpreter: forked copies of a process that has used it
# can deadlock or crash.
_POOL_CONTEXT = multiprocessing.get_context("spawn")


class ExecutionError(FailureError):
    """Work that could not be run: a worker that died, a Dask scheduler out of reach."""


def describe_error(error: BaseException) -> str:
    """`error` as one line: ``<ExceptionType>: <message>``."""
    return " ".join(f"{type(error).__name__}: {error}".split())


class Executor(Generic[T, R]):
    """Where tasks run: serially in this process (`workers` None), in `workers` local
    processes, or on the Dask scheduler at `scheduler`.

    Parameters
    ----------
    workers : int, optional
        Local worker processes, each spawned fresh with its own PyBullet client; None runs
        every task here, one after the other. Ignored with `scheduler`. Spawned workers
        import the main module: a script must use them under ``if __name__ == "__main__":``.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``) whose workers run the tasks. They
        need this package installed, and one thread each.
    failed : callable, optional
        ``failed(task, message)``: the result of a task that raised in a worker, whose
        worker died, or whose result could not be sent back. Without it, the task's own
        exception reaches the caller, and a dead worker raises `ExecutionError`.
    key : callable, optional
        ``key(task)``: a task's name on the Dask dashboard; default its position.
    """

    def __init__(
        self,
        workers: int | None = None,
        scheduler: str | None = None,
        *,
        failed: Callable[[T, str], R] | None = None,
        key: Callable[[T], str] | None = None,
    ) -> None:
        if workers is not None and not is_integer_at_least(workers, 1):
            raise ValueError(f"workers: must be an integer >= 1, got {workers!r}")
        self.workers = workers
        self.scheduler = scheduler
        self._failed = failed
        self._key = key

    @property
    def kind(self) -> str:
        """``serial``, ``local`` or ``dask``."""
        if self.scheduler is not None:
            return "dask"
        return "serial" if self.workers is None else "local"

    @property
    def records_failures(self) -> bool:
        """True if a task that fails gives a result (`failed`) rather than raising."""
        return self._failed is not None

    def failure(self, task: T, message: str) -> R:
        """The result of `task` that could not run, or `ExecutionError`."""
        if self._failed is None:
            raise ExecutionError(message)
        return self._failed(task, message)

    def key(self, task: T, index: int) -> str:
        return self._key(task) if self._key is not None else str(index)


def execute(
    work: Callable[[T], R],
    tasks: Sequence[T],
    record: Callable[[int, R], None],
    executor: Executor[T, R] | None = None,
) -> None:
    """Run ``work(task)`` for every task on `executor`, calling ``record(index, result)`` in
    this process as each one finishes (in the order they finish).

    `work` and the tasks must be picklable for a pool or Dask (a module-level function, or
    a `functools.partial` of one). An exception `work` raises reaches the caller as it is,
    from any executor. Any exception here, such as the `KeyboardInterrupt` of Ctrl-C or
    SIGTERM, ends every worker at once.

    Examples
    --------
    >>> done = {}
    >>> execute(abs, [-2, 3, -5], lambda index, value: done.update({index: value}))
    >>> done
    {0: 2, 1: 3, 2: 5}
    """
    executor = executor or Executor()
    if not tasks:
        return
    if executor.kind == "dask":
        _run_dask(work, tasks, record, executor)
    elif executor.kind == "local":
        _run_local(work, tasks, record, executor)
    else:
        for index, task in enumerate(tasks):
            record(index, work(task))


# Ctrl-C reaches the whole process group and SIGTERM may too; only the sweep's own process
# acts on them, by killing its workers, so a worker never prints a traceback of its own.
_STOP_SIGNALS = frozenset({signal.SIGINT, signal.SIGTERM})


def _start_worker() -> None:
    """Set up a pool worker: ignore the stop signals (held since its spawn, see `_held`) and
    send its stdout to /dev/null, since its results return by value and nothing it prints
    (pybullet's C code writes there) may mix into the summary on stdout."""
    for signum in _STOP_SIGNALS:
        signal.signal(signum, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)


@contextlib.contextmanager
def _held():
    """Hold the stop signals back while the body runs; one that came is acted on after it.

    A pool spawns its workers inside `submit`, and a spawned process starts with the signal
    mask of the thread that spawned it: blocked here, a worker cannot be interrupted while it
    imports, before `_start_worker` makes it ignore those signals. The mask alone does not
    hold this process back, though: another thread (numpy's BLAS threads) may take the signal,
    and Python then runs its handler in the main thread all the same, in the middle of a
    spawn, leaving a worker to read its start-up data from a closed pipe. So the handlers only
    note the signal until the body ends.
    """
    caught: list[int] = []
    previous_handlers = {}
    if threading.current_thread() is threading.main_thread():
        previous_handlers = {
            signum: signal.signal(signum, lambda signum, frame: caught.append(signum))
            for signum in _STOP_SIGNALS
        }
    previous_mask = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous_mask)
        for signum, handler in previous_handlers.items():
            # None: a handler set outside Python, which cannot be put back.
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)
        if caught:
            signal.raise_signal(caught[0])


def _kill_workers(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """End every worker of `pool` now, busy or not: a sweep that stops waits for no run.

    The executor has no public way to do this before Python 3.14 (``terminate_workers``).
    """
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(OSError, ValueError):
            process.kill()


def _run_local(
    work: Callable[[T], R],
    tasks: Sequence[T],
    record: Callable[[int, R], None],
    executor: Executor[T, R],
) -> None:
    """Run `tasks` in a spawned process pool.

    A worker that dies (killed, out of memory, a crash in pybullet) breaks the pool. The
    tasks in flight then are retried in a new pool, first one at a time, so that a task that
    kills its worker again is recorded as failed and every other task still runs.
    """
    workers = executor.workers or 1
    queue = deque(enumerate(tasks))
    suspects: deque[tuple[int, T]] = deque()
    while queue or suspects:
        pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=max(1, min(workers, len(queue) + len(suspects))),
            mp_context=_POOL_CONTEXT,
            initializer=_start_worker,
        )
        in_flight: dict[concurrent.futures.Future, tuple[int, T]] = {}

        isolated = False
        broken = False
        try:
            while (queue or suspects or in_flight) and not broken:
                if not in_flight:
                    isolated = bool(suspects)
                if isolated and not in_flight:
                    _submit(pool, work, suspects.popleft(), in_flight)
                while not isolated and queue and len(in_flight) < _TASKS_PER_WORKER * workers:
                    _submit(pool, work, queue.popleft(), in_flight)
                done, _ = concurrent.futures.wait(
                    in_flight, return_when=concurrent.futures.FIRST_COMPLETED
                )
                for future in done:
                    broken |= _collect(
                        future, in_flight.pop(future), isolated, suspects, record, executor
                    )
            # A broken pool fails every future it still holds, but some may have finished first.
            for future in concurrent.futures.wait(in_flight).done:
                _collect(future, in_flight[future], isolated, suspects, record, executor)
        except BaseException:
            _kill_workers(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _submit(
    pool: concurrent.futures.ProcessPoolExecutor,
    work: Callable[[T], R],
    item: tuple[int, T],
    in_flight: dict[concurrent.futures.Future, tuple[int, T]],
) -> None:
    with _held():
        in_flight[pool.submit(work, item[1])] = item


def _collect(
    future: concurrent.futures.Future,
    item: tuple[int, T],
    isolated: bool,
    suspects: deque[tuple[int, T]],
    record: Callable[[int, R], None],
    executor: Executor[T, R],
) -> bool:
    """Record the finished `future` of `item`; True if its worker died and broke the pool."""
    index, task = item
    try:
        result = future.result()
    except BrokenProcessPool:
        if isolated:
            message = "worker process died while running it, alone, twice"
            record(index, executor.failure(task, message))
        else:
            suspects.append(item)
        return True
    except Exception as error:  # the work raised, or its task or result could not be pickled
        if not executor.records_failures:
            raise
        record(index, executor.failure(task, describe_error(error)))
        return False
    record(index, result)
    return False


def _run_dask(
    work: Callable[[T], R],
    tasks: Sequence[T],
    record: Callable[[int, R], None],
    executor: Executor[T, R],
) -> None:
    """Run `tasks` on the Dask cluster whose scheduler is at `executor.scheduler`."""
    try:
        from dask.distributed import Client, as_completed
    except ImportError as error:
        raise ExecutionError(
            "--scheduler needs dask.distributed, an optional extra: pip install .[dask]"
        ) from error
    address = executor.scheduler
    try:
        client = Client(address)
    except (OSError, TimeoutError, ValueError) as error:
        message = " ".join(str(error).split())
        raise ExecutionError(f"cannot reach the Dask scheduler at {address}: {message}") from error
    with client:
        # One key per task and run: readable on the dashboard, never shared with another run.
        run_id = uuid.uuid4().hex[:8]
        keys = [f"testbed-run-{run_id}-{executor.key(task, k)}" for k, task in enumerate(tasks)]
        futures = client.map(work, tasks, key=keys, pure=False)
        index_of = {future.key: k for k, future in enumerate(futures)}
        for future in as_completed(futures):
            index = index_of.pop(future.key)
            try:
                result = future.result()
            except Exception as error:  # such as KilledWorker: the task took workers down
                if not executor.records_failures:
                    raise
                result = executor.failure(tasks[index], describe_error(error))
            record(index, result)
            future.release()
