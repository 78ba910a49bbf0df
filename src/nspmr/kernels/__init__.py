"""The compiled kernels: the only package of nspmr that imports numba.

Each module here is the compiled twin of readable code elsewhere (the
readable form is the reference; a test demands identical results):

* :mod:`.rays`: the ray walk over a polygon world's edge buckets (casts and
  collision checks of :class:`~nspmr.world.polygon.PolygonWorld`);
* :mod:`.grid`: the same two queries on an occupancy grid (a DDA);
* :mod:`.ring`: loops over the sensor ring for the Bug family's boundary
  following (:mod:`nspmr.planners.bug.boundary`);
* :mod:`.nspmr`: the faithful NSPMR decision and the whole simulator loop
  that runs it (:mod:`nspmr.planners.nspmr`, :mod:`nspmr.sim.compiled`);
* :mod:`.search` (with :mod:`.search_graph`), :mod:`.search_steps`,
  :mod:`.search_field`, :mod:`.search_lattice`: the incremental search core and
  the per-step work round it for dstar-lite, field-dstar and nspmr-m (:mod:`nspmr.planners.search.core`, :mod:`nspmr.planners.search.twin`);
  :mod:`.search_floor`, a compiled A* on the same graph (a benchmark's floor);
* :mod:`.nspmr_m_memory`: nspmr-m's guard (:mod:`nspmr.planners.nspmr_m.moving`);
* :mod:`.visibility`: line of sight, corner graph and A* of the any-angle
  grid optimum (:mod:`nspmr.evaluation.grid_optimum`).

Two modules import no numba: :mod:`.cells` (the search box's edge rule) and
:mod:`.sight` (the grid optimum's line of sight, build and A*) are plain Python in
numba's subset, one text that the readable code calls and a kernel module compiles
(``register_jitable``), where two forms would only repeat each other.

Modules load through :func:`load`, on first use: importing numba costs
about half a second, so neither ``import nspmr`` nor ``nspmr --help`` pays
it.  Functions are compiled with ``cache=True``; when a module's cache is
cold, :func:`load` says so on stderr in one line, once per process.

Compiling, and loading a compilation from numba's cache, is guarded
(:class:`_CompileGuard`, a listener on numba's compiler lock):

* SIGINT and SIGTERM are held back while numba compiles and delivered the
  moment it is done.  A signal landing inside numba's code generation
  (llvmlite's ctypes callbacks ignore the exception and leave a broken
  function behind) otherwise ends the process with a segmentation fault, or
  is swallowed as "Exception ignored" and the command goes on.  Blocking the
  signals in the main thread is not enough: the kernel then delivers a
  process-directed signal to another thread (numpy's BLAS pool), whose C
  handler marks it pending, and the main thread runs the Python handler at
  its next bytecode, which may be in such a callback.  So while held, the
  Python-level handlers are replaced by one that only records the signal,
  and the recorded signal goes to the saved handler when the hold ends;
* the time it takes is summed (:func:`compile_seconds`), so that the
  simulator can leave it out of a run's planning time: compilation is a
  one-time set-up, not planning.
"""

from __future__ import annotations

import importlib
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from types import FrameType, ModuleType
from typing import Any

#: roughly how long each module takes to compile from cold on one core (seconds)
COMPILE_S = {"rays": 4, "grid": 3, "ring": 6, "nspmr": 8, "nspmr_run": 10, "visibility": 4,
             "search_graph": 3, "search": 12, "search_field": 3, "search_steps": 17,
             "search_lattice": 8, "search_floor": 1, "nspmr_m_memory": 2}

_LOADED: dict[str, ModuleType] = {}
#: held while numba compiles or loads: Ctrl-C, SIGTERM, and the simulator's wall-clock
#: timeout (SIGALRM), which raised inside numba's code generation and left a half-built
#: library behind (the run then failed with an error instead of ``timeout``)
_HELD = (signal.SIGINT, signal.SIGTERM, signal.SIGALRM)
_depth = 0          # nested holds (a kernel call that compiles holds twice)
#: what ``signal.signal`` returns: a Python handler, SIG_DFL or SIG_IGN
_Handler = Callable[[int, FrameType | None], Any] | int | signal.Handlers
_saved: dict[int, _Handler] = {}     # the handlers a hold replaced
_pending: list[int] = []                    # the signals that came while held


def _record(signum: int, frame: FrameType | None) -> None:
    """The Python handler while held: note the signal, raise nothing (it may run in a callback)."""
    if signum not in _pending:
        _pending.append(signum)


def _hold() -> bool:
    global _depth
    if threading.current_thread() is not threading.main_thread():
        return False
    _depth += 1
    if _depth == 1:
        signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
        for sig in _HELD:
            old = signal.getsignal(sig)
            if old is not None:                         # None: not installed from Python
                signal.signal(sig, _record)
                _saved[sig] = old
    return True


def _release() -> None:
    global _depth
    _depth -= 1
    if _depth:
        return
    # unblocked, a signal pending on this thread is marked for Python, and signal.signal
    # runs the marked handlers (still _record) before it restores each saved one
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _HELD)
    for sig, handler in _saved.items():
        signal.signal(sig, handler)
    _saved.clear()
    if _pending:                    # an interrupt before a timeout: the user asked first
        _deliver(min(_pending, key=_HELD.index))


def _deliver(sig: int) -> None:
    """Hand a signal that came while held to its handler, now that the hold is over."""
    _pending.clear()
    handler = signal.getsignal(sig)
    if callable(handler):
        handler(sig, None)          # KeyboardInterrupt (or the CLI's Terminated) from here
    elif handler == signal.SIG_DFL:
        signal.raise_signal(sig)


class _CompileGuard:
    """Listens to numba's compiler lock: holds back signals and times what it covers."""

    def __init__(self) -> None:
        self.depth = 0
        self.seconds = 0.0
        self.began = 0.0

    def on_start(self, event) -> None:
        if not _hold():
            return
        self.depth += 1
        if self.depth == 1:
            self.began = time.perf_counter()

    def on_end(self, event) -> None:
        if threading.current_thread() is not threading.main_thread() or self.depth == 0:
            return
        self.depth -= 1
        if self.depth == 0:
            self.seconds += time.perf_counter() - self.began
        _release()


_GUARD = _CompileGuard()
_GUARDED = False


def _guard() -> None:
    global _GUARDED
    if not _GUARDED:
        from numba.core import event

        class Listener(event.Listener):
            def on_start(self, ev) -> None:
                _GUARD.on_start(ev)

            def on_end(self, ev) -> None:
                _GUARD.on_end(ev)

        event.register("numba:compiler_lock", Listener())
        _GUARDED = True


class held:
    """Within this block SIGINT and SIGTERM wait (main thread only): around a kernel call.

    A compiled function that calls back into Python (numba boxes a typed dict
    through ``_numba_unpickle``) must not meet a pending KeyboardInterrupt
    there; a caller that runs a long kernel in bounded slices holds signals
    during each slice and lets them through between slices.
    """

    def __enter__(self) -> held:
        self.on = _hold()
        return self

    def __exit__(self, *exc) -> None:
        if self.on:
            _release()


def compile_seconds() -> float:
    """Seconds this process has spent in numba's compiler (compiling or loading its cache)."""
    return _GUARD.seconds


def wanted() -> bool:
    """Whether compiled twins may be used: not when ``NSPMR_REFERENCE=1``."""
    return os.environ.get("NSPMR_REFERENCE", "") in ("", "0")


def _cold(module: ModuleType) -> bool:
    """Whether none of ``module``'s cached functions has an entry in numba's cache yet.

    (A module some of whose functions were compiled before is not called cold:
    the rest, e.g. the moving-obstacle casts, compile in well under a second.)
    """
    indexes = []
    for value in vars(module).values():
        cache = getattr(value, "_cache", None)
        index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
        if index is not None and getattr(value, "__module__", None) == module.__name__:
            indexes.append(index)
    return bool(indexes) and not any(os.path.exists(i) for i in indexes)


class Lazy:
    """A kernel module that loads at the first attribute read (then reads at full speed).

    ``rays = kernels.Lazy("rays")`` at the top of a module costs nothing;
    ``rays.cast_rays(...)`` loads :mod:`.rays` the first time (through
    :func:`load`) and copies its names in, so later reads are plain attributes.
    """

    def __init__(self, name: str) -> None:
        self._name = name

    def __getattr__(self, attr: str):
        module = load(self._name)
        self.__dict__.update(vars(module))
        return getattr(module, attr)


def load(name: str) -> ModuleType:
    """The kernel module ``nspmr.kernels.<name>``, imported on first use.

    Parameters
    ----------
    name : str
        One of the keys of :data:`COMPILE_S`.

    Returns
    -------
    module
        The imported module; its functions compile (or load from numba's
        on-disk cache) at their first call.
    """
    got = _LOADED.get(name)
    if got is None:
        # numba colours its error messages with colorama, whose exit handler then writes
        # ESC[0m to a terminal's stdout: no colours (read when numba is first imported)
        os.environ.setdefault("NUMBA_DISABLE_ERROR_MESSAGE_HIGHLIGHTING", "1")
        _guard()
        got = importlib.import_module(f"{__name__}.{name}")
        if _cold(got) and not os.environ.get("NSPMR_QUIET_COMPILE"):
            print(f"nspmr: compiling the {name} kernels once (about {COMPILE_S.get(name, 5)} s); "
                  "later runs load them from the cache", file=sys.stderr, flush=True)
        _LOADED[name] = got
    return got
