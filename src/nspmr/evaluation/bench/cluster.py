"""The Dask executor: a bench sweep on a Dask distributed cluster.

Like :class:`~nspmr.evaluation.bench.executors.LocalProcesses`, it gives back a
:class:`~nspmr.evaluation.bench.executors.Done` for every call, whatever the call does:

* a call that raises comes back as its exception's text (one that raises something
  other than an ``Exception`` travels as :class:`~.executors.TaskFailed`, since on a
  Dask worker it would take the worker's thread down);
* a call whose worker dies is run again *alone* once the others are done (a worker
  holds several tasks; only the one that killed it is stored as an error);
* a call past its deadline (counted from when a worker takes it) is given up and its
  worker exits (its nanny starts a new one).

On a LocalCluster a task whose worker dies is not retried by the scheduler
(``allowed-failures`` 0).  Map files are scattered to every worker once.
"""

from __future__ import annotations

import hashlib
import os
import threading
import time
from collections.abc import Callable
from typing import Any

from nspmr.core.errors import DatabaseError

from . import executors
from .executors import Done, TaskFailed, _describe, guarded


def _exit_soon() -> None:
    """On a Dask worker: exit the process a moment after this call has answered."""
    threading.Timer(0.2, os._exit, (1,)).start()


class DaskCluster:
    """A Dask distributed cluster (an address, or ``local``); see the module docstring."""

    def __init__(self, address: str, workers: int) -> None:
        try:
            import dask
            from distributed import Client, LocalCluster
        except ImportError:
            raise DatabaseError(address, "--dask", "needs dask[distributed]: "
                                "pip install 'nspmr[dask]'") from None
        self.cluster = None
        self.resources = None
        if address == "local":
            # one task per worker at a time (a resource of one slot each), so that a task
            # whose worker dies is the only one on it: it is not retried but stored as an
            # error, and no task waiting behind it is lost with it
            self.resources = {"nspmr-slot": 1}
            with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
                self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                            processes=True, host="127.0.0.1",
                                            dashboard_address=None, resources=self.resources)
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(address, timeout="20s")
            except (OSError, TimeoutError, ValueError) as e:
                raise DatabaseError(address, "--dask", f"cannot reach the scheduler: {e}") \
                    from None
        self.shipped: dict[str, object] = {}
        self.futures: dict[Any, tuple[int, float | None]] = {}     # dask Futures
        self.deadlines: dict[object, float] = {}
        self.calls: dict[object, tuple[Callable, tuple]] = {}
        self.suspects: list[tuple[int, Callable, tuple, float | None]] = []
        self.alone: set[int] = set()
        self.seen_workers: set[str] = set()
        self.next_ticket = 0

    def ship(self, path: str):
        """The file at ``path`` scattered to every worker once (a future per file, keyed by
        its digest), so that a task carries only a reference to it."""
        if path not in self.shipped:
            with open(path, "rb") as f:
                data = f.read()
            digest = hashlib.sha1(data).hexdigest()[:16]
            self.shipped[path] = self.client.scatter((path, digest, data), broadcast=True,
                                                     hash=False)
        return self.shipped[path]

    def submit(self, fn: Callable, *args, allowance: float | None = None) -> int:
        """Submit ``fn(*args)``; one running longer than ``allowance`` seconds (counted from
        when a worker takes it) is stopped and its worker restarted."""
        self.next_ticket += 1
        self._send(self.next_ticket, fn, args, allowance)
        return self.next_ticket

    def _send(self, ticket: int, fn: Callable, args: tuple, allowance: float | None) -> None:
        f = self.client.submit(guarded, fn, *args, pure=False, resources=self.resources)
        self.futures[f] = (ticket, allowance)
        self.calls[f] = (fn, args)

    def wait(self) -> list[Done]:
        """Block until at least one call ends; return the ends.

        A call whose worker died is run again *alone* (nothing else in flight) once the
        others are done: a worker holds several tasks, and only the one that killed it is
        stored as an error, the others run again."""
        from distributed import wait

        while self.futures or self.suspects:
            if not self.futures:
                ticket, fn, args, allowance = self.suspects.pop(0)
                self._send(ticket, fn, args, allowance)
                self.alone.add(ticket)
            bounded = any(a is not None for _, a in self.futures.values())
            try:
                done, _ = wait(list(self.futures), timeout=1.0 if bounded else None,
                               return_when="FIRST_COMPLETED")
            except TimeoutError:
                done = set()
            out = [d for d in (self._end(f) for f in done) if d is not None]
            if bounded:
                out += self._stop_late()
            if out:
                return out
        return []

    def _end(self, f) -> Done | None:
        ticket, allowance = self.futures.pop(f)
        fn, args = self.calls.pop(f)
        self.deadlines.pop(f, None)
        if f.status == "finished":
            return Done(ticket, value=f.result())
        e = f.exception()
        if type(e).__name__ == "KilledWorker":
            if ticket not in self.alone:
                self.suspects.append((ticket, fn, args, allowance))
                return None
            return Done(ticket, failure="the Dask worker running it died")
        if isinstance(e, TaskFailed):
            return Done(ticket, failure=str(e))
        return Done(ticket, failure=f"the task raised {_describe(e)}")

    def _stop_late(self) -> list[Done]:
        """Start the clock of each task a worker has taken; stop those past it."""
        now = time.monotonic()
        processing = self.client.processing()
        where = {key: w for w, keys in processing.items() for key in keys}
        late = []
        for f, (_, allowance) in self.futures.items():
            if allowance is None:
                continue
            if f not in self.deadlines and f.key in where:
                first = where[f.key] not in self.seen_workers
                self.seen_workers.add(where[f.key])
                self.deadlines[f] = now + allowance + (executors.FIRST_TASK_EXTRA_S if first else 0.0)
            if f in self.deadlines and now >= self.deadlines[f]:
                late.append(f)
        hosts = sorted({where[f.key] for f in late if f.key in where})
        out = []
        for f in late:
            ticket, _ = self.futures.pop(f)
            self.calls.pop(f, None)
            self.deadlines.pop(f, None)
            out.append(Done(ticket, failure="stopped from outside: the run did not return "
                            "within its --timeout (and the grace after it)", timed_out=True))
        if hosts:
            # the worker process exits (its nanny starts a new one); the task, alone on it,
            # is not run again (allowed-failures 0 on a local cluster)
            try:
                self.client.run(_exit_soon, workers=hosts, on_error="ignore")
            except Exception:                     # noqa: BLE001 - a worker already gone
                pass
        return out

    def close(self, cancel: bool) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()
