"""Where tasks run: local worker processes, or a Dask distributed cluster.

Both executors take a module-level function and its arguments and give back, for
each, a :class:`Done`: the value, or why there is none.  A task never ends a sweep:

* **Local processes** (:class:`LocalProcesses`): one task at a time per worker,
  over a pipe.  A worker that raises sends the exception's text; one that exits
  (``os._exit``, a segmentation fault, the kernel's OOM killer) is seen by its
  process sentinel; one past its task's deadline is killed from outside
  (SIGKILL).  A dead worker is replaced.  Workers ignore SIGINT (the coordinating
  process handles it) and exit when the coordinating process dies.
* **Dask** (:class:`~nspmr.evaluation.bench.cluster.DaskCluster`): an address, or
  ``"local"`` for a LocalCluster on this machine.  A task that raises or whose worker dies comes back as its
  exception (a dead worker: ``KilledWorker``); a task past its deadline is cancelled
  and its worker restarted.  Map and .scen files are scattered to every worker once.

The number of local workers is capped by the task count and the cores
(:func:`worker_count`).
"""

from __future__ import annotations

import faulthandler
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from nspmr.core.errors import NspmrError

#: a task past its deadline is stopped this long after it (seconds), at the least
KILL_GRACE_S = 10.0
#: a fresh worker's first task may take this much longer (seconds): the first run in a
#: process loads and compiles the kernels it needs, which is not the planner hanging
FIRST_TASK_EXTRA_S = 60.0


@dataclass
class Done:
    """The end of one submitted call: its ``value``, or a ``failure`` (why none)."""

    ticket: int
    value: Any = None
    failure: str | None = None
    timed_out: bool = False


def worker_count(requested: int | None, tasks: int) -> int:
    """Workers to start: ``requested`` (default: the cores), at most one per task and at most
    the cores this process may use."""
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return max(1, min(requested or cores, cores, max(tasks, 1)))


def deadline_after(timeout: float | None) -> float | None:
    """The wall-clock allowance of a task with ``timeout`` before it is stopped from outside."""
    if timeout is None:
        return None
    return timeout + max(KILL_GRACE_S, timeout)


def _die_with_parent(parent: int) -> None:
    """In a worker: exit as soon as the coordinating process ``parent`` is gone.

    On Linux the kernel sends SIGKILL when the parent dies (prctl PR_SET_PDEATHSIG);
    everywhere a daemon thread also polls the parent's pid.
    """
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            PR_SET_PDEATHSIG = 1
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:          # the parent died before the line above
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="nspmr-parent-watch", daemon=True).start()


def _describe(e: BaseException) -> str:
    text = str(e).replace("\n", " ")
    return f"{type(e).__name__}: {text[:1000]}" if text else type(e).__name__


def _serve(conn, parent: int) -> None:
    """A worker's loop: receive (ticket, fn, args), send (ticket, ok, value or text)."""
    _die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    faulthandler.disable()        # a crash is reported by the coordinator, in one line
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        ticket, fn, args = msg
        try:
            reply = (ticket, True, fn(*args))
        except BaseException as e:           # a planner's SystemExit too: reported, not obeyed
            reply = (ticket, False, f"the task raised {_describe(e)}")
        try:
            conn.send(reply)
        except Exception as e:               # an unpicklable value: say so instead
            conn.send((ticket, False, f"the task's result cannot be sent back: {_describe(e)}"))


class TaskFailed(NspmrError):
    """A task that raised something other than an ``Exception`` (``SystemExit``, a
    planner's own ``BaseException``), as an ordinary error: on a Dask worker such an
    exception would take the worker's thread down with it."""


def guarded(fn: Callable, *args):
    """``fn(*args)``, with any non-``Exception`` it raises turned into :class:`TaskFailed`."""
    try:
        return fn(*args)
    except Exception:
        raise
    except BaseException as e:                 # noqa: BLE001 - reported, not obeyed
        raise TaskFailed(f"the task raised {_describe(e)}") from None


def _exit_cause(code: int | None) -> str:
    if code is None:
        return "the worker process vanished"
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        hint = {"SIGSEGV": " (a segmentation fault)", "SIGKILL": " (killed; out of memory?)",
                "SIGABRT": " (aborted)"}.get(name, "")
        return f"the worker process died of {name}{hint}"
    return f"the worker process exited with code {code} while running it"


class _Slot:
    """One worker process and the call it runs."""

    def __init__(self, ctx) -> None:
        here, there = ctx.Pipe()
        self.proc = ctx.Process(target=_serve, args=(there, os.getpid()), daemon=True,
                                name="nspmr-bench-worker")
        self.proc.start()
        there.close()
        self.conn = here
        self.ticket: int | None = None
        self.deadline: float | None = None
        self.served = 0

    def kill(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(5)
        self.conn.close()


class LocalProcesses:
    """Local worker processes that survive any task: see the module docstring."""

    def __init__(self, workers: int) -> None:
        self.size = max(1, workers)
        self.ctx = multiprocessing.get_context()
        self.slots: list[_Slot] = []
        self.queue: list[tuple[int, Callable, tuple, float | None]] = []
        self.next_ticket = 0

    def submit(self, fn: Callable, *args, allowance: float | None = None) -> int:
        """Queue ``fn(*args)``; a call running longer than ``allowance`` seconds is killed."""
        self.next_ticket += 1
        self.queue.append((self.next_ticket, fn, args, allowance))
        self._dispatch()
        return self.next_ticket

    def _dispatch(self) -> None:
        while self.queue:
            idle = [s for s in self.slots if s.ticket is None]
            if not idle and len(self.slots) < self.size:
                self.slots.append(_Slot(self.ctx))
                continue
            if not idle:
                return
            slot = idle[0]
            ticket, fn, args, allowance = self.queue.pop(0)
            slot.ticket = ticket
            if allowance is not None:
                allowance += FIRST_TASK_EXTRA_S if slot.served == 0 else 0.0
            slot.deadline = None if allowance is None else time.monotonic() + allowance
            slot.served += 1
            try:
                slot.conn.send((ticket, fn, args))
            except (OSError, EOFError):        # it died idle: replace it, try again
                self.queue.insert(0, (ticket, fn, args, allowance))
                self._replace(slot)

    def _replace(self, slot: _Slot) -> None:
        slot.kill()
        self.slots.remove(slot)

    def wait(self) -> list[Done]:
        """Block until at least one call ends; return the ends."""
        from multiprocessing.connection import wait

        while True:
            busy = [s for s in self.slots if s.ticket is not None]
            if not busy:
                return []
            now = time.monotonic()
            deadlines = [s.deadline for s in busy if s.deadline is not None]
            timeout = max(0.0, min(deadlines) - now) if deadlines else None
            ready = set(wait([s.conn for s in busy] + [s.proc.sentinel for s in busy],
                             timeout))
            out = []
            for slot in busy:
                done = self._collect(slot, ready)
                if done is not None:
                    out.append(done)
            self._dispatch()
            if out:
                return out

    def _collect(self, slot: _Slot, ready: set) -> Done | None:
        ticket = slot.ticket
        if ticket is None:                            # an idle slot: nothing to collect
            return None
        if slot.conn in ready:
            try:
                got, ok, value = slot.conn.recv()
            except (EOFError, OSError):
                pass                                  # it died: the sentinel tells how
            else:
                slot.ticket = slot.deadline = None
                return Done(got, value=value) if ok else Done(got, failure=value)
        if slot.proc.sentinel in ready or not slot.proc.is_alive():
            slot.proc.join(1)
            cause = _exit_cause(slot.proc.exitcode)
            self._replace(slot)
            return Done(ticket, failure=cause)
        if slot.deadline is not None and time.monotonic() >= slot.deadline:
            self._replace(slot)
            return Done(ticket, failure="stopped from outside: the run did not return "
                        "within its --timeout (and the grace after it)", timed_out=True)
        return None

    def close(self, cancel: bool) -> None:
        self.queue.clear()
        for slot in self.slots:
            if not cancel and slot.proc.is_alive():
                try:
                    slot.conn.send(None)
                except (OSError, EOFError):
                    pass
                slot.proc.join(5)
            slot.kill()
        self.slots.clear()
