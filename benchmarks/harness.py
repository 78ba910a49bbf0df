"""The timing harness every script in ``benchmarks/`` shares.

What the scripts need in common, written once:

* **clocks**: :class:`Clock` sums the wall time (``time.perf_counter``) and the
  CPU time of this process (``time.process_time``) of the blocks it times.  On
  a machine shared with other jobs the wall time mostly measures the queue for
  a core; the CPU time is what the work itself costs, so the scripts quote it
  where they can and say which one a figure is;
* **whole processes**: :func:`run_process` times a command as a process of
  its own (wall time, CPU time of it and its children, peak resident memory)
  through a small wrapper process, so that one measurement never mixes with
  another's (``RUSAGE_CHILDREN`` of the caller would keep the largest child of
  all);
* **another release**: ``--old PYTHON`` (:func:`add_old`) names the
  interpreter of an installed release to measure in the same sitting.  It is
  always an argument, never a default path.  :func:`run_json` runs a script or
  snippet under it and reads its last stdout line as JSON, and
  :func:`nspmr_command` finds that release's ``nspmr`` command.  An interpreter
  given on the command line runs **without** ``PYTHONPATH`` (see :func:`env`),
  so that it imports its own installed nspmr, not the checkout that
  ``PYTHONPATH`` points this interpreter at;
* **repeats**: :func:`best` and :func:`median` of repeated measurements;
* **results that resume**: :class:`JsonLines`, an append-only file of JSON
  records keyed by some of their fields; a killed script started again skips
  the keys already written;
* **data and arguments**: :func:`movingai_dir` (``$NSPMR_MOVINGAI_DIR``, else
  ``../shared/maps/movingai`` beside the repository), :func:`parser` (the
  script's docstring as its ``--help``, and a bad argument as one ``error:``
  line with exit code 2, like the ``nspmr`` command) and argument types.

It imports only the standard library, so that a script runs its child half
under an old release's interpreter.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from typing import NoReturn

#: the repository this file belongs to
ROOT = pathlib.Path(__file__).resolve().parent.parent


# -- arguments ----------------------------------------------------------------------------

class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one ``error:`` line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        fail(f"{message} (see '{self.prog} --help')")


def parser(doc: str | None, **kw) -> Parser:
    """The parser of a script, with the whole module docstring ``doc`` as its description.

    Parameters
    ----------
    doc : str or None
        The script's ``__doc__``: its first line says what it measures, the rest how.
    **kw
        Passed to :class:`argparse.ArgumentParser`.

    Returns
    -------
    Parser
    """
    kw.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
    return Parser(description=(doc or "").strip(), **kw)


def fail(message: str) -> NoReturn:
    """Print ``error: message`` on stderr and exit with code 2 (bad input)."""
    print(f"error: {message}", file=sys.stderr, flush=True)
    raise SystemExit(2)


def positive_int(text: str) -> int:
    """An argument type: a whole number of at least 1."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {v}")
    return v


def int_list(text: str) -> list[int]:
    """An argument type: comma-separated whole numbers of at least 1 (``72,360``)."""
    out = [positive_int(x.strip()) for x in text.split(",") if x.strip()]
    if not out:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}")
    return out


def planner_list(text: str) -> list[str]:
    """An argument type: comma-separated planner labels whose names are registered.

    A label is ``NAME`` or ``NAME:KEY=VALUE...`` (the options are checked by nspmr when a
    run starts); only the names are checked here, against ``nspmr.PLANNERS``.
    """
    import nspmr

    out = [x.strip() for x in text.split(",") if x.strip()]
    unknown = [x for x in out if x.split(":")[0] not in nspmr.PLANNERS]
    if unknown or not out:
        raise argparse.ArgumentTypeError(
            f"{', '.join(unknown) or 'no planner given'}: choose among "
            f"{', '.join(nspmr.PLANNERS)}")
    return out


def interpreter(text: str) -> str:
    """An argument type: an executable file (an interpreter or command), as an absolute path.

    Not resolved through symbolic links: a venv's ``bin/python`` must stay in its venv.
    """
    path = os.path.abspath(os.path.expanduser(text))
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        raise argparse.ArgumentTypeError(f"{text}: no such executable file")
    return path


def add_old(ap: argparse.ArgumentParser, what: str = "") -> None:
    """Add ``--old PYTHON``: the interpreter of another release to measure in the same sitting."""
    ap.add_argument("--old", metavar="PYTHON", type=interpreter,
                    help="the Python of an installed release (e.g. 0.1's venv/bin/python) to "
                    "measure in the same sitting" + (f", {what}" if what else "")
                    + "; it runs without PYTHONPATH")


def movingai_dir() -> pathlib.Path:
    """The MovingAI dev maps: ``$NSPMR_MOVINGAI_DIR``, else ``../shared/maps/movingai``."""
    env_dir = os.environ.get("NSPMR_MOVINGAI_DIR")
    return pathlib.Path(env_dir) if env_dir else ROOT.parent / "shared" / "maps" / "movingai"


def need_files(folder: pathlib.Path, names: Iterable[str]) -> None:
    """Exit with one ``error:`` line unless every named file is in ``folder``."""
    for name in names:
        if not (folder / name).is_file():
            fail(f"{folder / name} not found (set NSPMR_MOVINGAI_DIR to the MovingAI maps)")


def scen_rows(path: str | os.PathLike) -> int:
    """The number of rows of a MovingAI ``.scen`` file (its non-blank lines after the first)."""
    with open(path, encoding="utf-8") as f:
        return max(0, sum(1 for line in f if line.strip()) - 1)


def spread(total: int, n: int) -> list[int]:
    """``n`` row numbers spread evenly over ``0 .. total - 1`` (the middle one if n is 1)."""
    if n <= 1:
        return [total // 2]
    return [round(k * (total - 1) / (n - 1)) for k in range(n)]


# -- clocks -------------------------------------------------------------------------------

class Clock:
    """The summed wall and CPU time of the blocks timed with it (``with clock: ...``).

    Attributes
    ----------
    wall : float
        Seconds of ``time.perf_counter``.
    cpu : float
        Seconds of ``time.process_time`` (this process's user + system time).
    """

    def __init__(self) -> None:
        self.wall = 0.0
        self.cpu = 0.0
        self._t = self._c = 0.0

    def __enter__(self) -> Clock:
        self._t, self._c = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc) -> None:
        self.wall += time.perf_counter() - self._t
        self.cpu += time.process_time() - self._c

    def get(self, which: str) -> float:
        """``"wall"`` or ``"cpu"`` seconds."""
        return self.wall if which == "wall" else self.cpu


def timed(fn: Callable, *args, **kw) -> tuple[object, Clock]:
    """``fn(*args, **kw)`` and the :class:`Clock` of that one call."""
    clock = Clock()
    with clock:
        result = fn(*args, **kw)
    return result, clock


def best(values: Sequence[float]) -> float:
    """The least of repeated measurements (the one least disturbed by other jobs)."""
    return min(values)


def median(values: Sequence[float]) -> float:
    """The median of repeated measurements."""
    return statistics.median(values)


def load() -> str:
    """The machine's one-minute load average, for the heading of a table."""
    return f"load average {os.getloadavg()[0]:.1f}"


# -- other processes and interpreters -----------------------------------------------------

def env(clean: bool, extra: dict | None = None) -> dict:
    """The environment of a child process.

    Parameters
    ----------
    clean : bool
        Drop ``PYTHONPATH``: for an interpreter or command given on the command line,
        which must import its own nspmr.
    extra : dict, optional
        Variables to set on top.
    """
    out = dict(os.environ)
    if clean:
        out.pop("PYTHONPATH", None)
    out.update(extra or {})
    return out


def nspmr_command(python: str | None = None) -> list[str]:
    """The argv that starts the ``nspmr`` command of an interpreter (None: this one).

    For another interpreter, the ``nspmr`` script beside it (a venv's ``bin/nspmr``) if
    there is one, else ``PYTHON -m nspmr``.
    """
    if python is None:
        return [sys.executable, "-m", "nspmr"]
    beside = os.path.join(os.path.dirname(python), "nspmr")
    return [beside] if os.access(beside, os.X_OK) else [python, "-m", "nspmr"]


def run_json(python: str, argv: Sequence[str], clean: bool = True, cwd: str = "/"):
    """Run ``python argv...`` and return its last stdout line read as JSON.

    Parameters
    ----------
    python : str
        The interpreter.
    argv : sequence of str
        A script and its arguments, or ``-c`` and a snippet.
    clean : bool
        Run without ``PYTHONPATH`` (see :func:`env`): True for ``--old``, False for this
        interpreter running the script's child half.
    cwd : str
        Where the child runs: not the repository, so that it cannot import the checkout.

    Raises
    ------
    SystemExit
        With one ``error:`` line if the child fails.
    """
    p = subprocess.run([python, *argv], capture_output=True, text=True, cwd=cwd,
                       env=env(clean))
    lines = p.stdout.strip().splitlines()
    if p.returncode != 0 or not lines:
        why = (p.stderr.strip().splitlines() or [f"exit code {p.returncode}"])[-1]
        fail(f"{python} {argv[0] if argv[0] != '-c' else '-c ...'}: {why}")
    return json.loads(lines[-1])


_WRAP = """
import json, resource, subprocess, sys, time
keep = sys.argv[1] == "1"
t = time.perf_counter()
p = subprocess.run(sys.argv[2:], stdout=subprocess.PIPE if keep else subprocess.DEVNULL,
                   stderr=subprocess.PIPE, text=True)
wall = time.perf_counter() - t
u = resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"code": p.returncode, "wall": wall, "cpu": u.ru_utime + u.ru_stime,
                  "peak_mb": u.ru_maxrss / 1024, "out": (p.stdout or "")[-4000:],
                  "err": p.stderr[-4000:]}))
"""


class Process:
    """What :func:`run_process` measured of one command."""

    def __init__(self, record: dict) -> None:
        self.code: int = record["code"]
        self.wall: float = record["wall"]          # seconds from start to exit
        self.cpu: float = record["cpu"]            # user + system, the command and its children
        self.peak_mb: float = record["peak_mb"]    # largest resident set of any of them
        self.out: str = record["out"]              # the tail of stdout (if kept)
        self.err: str = record["err"]              # the tail of stderr


def run_process(cmd: Sequence[str], clean: bool = False, extra_env: dict | None = None,
                stdout: bool = False, check: bool = True) -> Process:
    """Time ``cmd`` as a whole process, in a wrapper process of its own.

    Parameters
    ----------
    cmd : sequence of str
        The command.
    clean : bool
        Run it without ``PYTHONPATH`` (see :func:`env`).
    extra_env : dict, optional
        Variables to set for it (e.g. ``NUMBA_CACHE_DIR``).
    stdout : bool
        Keep the tail of its stdout (else it goes to /dev/null).
    check : bool
        Exit with one ``error:`` line if the command fails.

    Returns
    -------
    Process
    """
    p = subprocess.run([sys.executable, "-c", _WRAP, "1" if stdout else "0", *cmd],
                       capture_output=True, text=True, env=env(clean, extra_env))
    if p.returncode != 0:
        fail(f"{cmd[0]}: {(p.stderr.strip().splitlines() or ['could not start'])[-1]}")
    got = Process(json.loads(p.stdout.strip().splitlines()[-1]))
    if check and got.code != 0:
        why = (got.err.strip().splitlines() or [f"exit code {got.code}"])[-1]
        fail(f"{' '.join(cmd)}: exited {got.code}: {why}")
    return got


# -- results that resume ------------------------------------------------------------------

class JsonLines:
    """An append-only file of JSON records, keyed by some of their fields, that resumes.

    Opening it reads the records already there (a last line torn by a crash is dropped,
    so its record runs again); :meth:`add` appends one record and flushes it at once.
    Use it as a context manager (``with JsonLines(path, ("world",)) as out: ...``) to
    close the file at the end.

    Parameters
    ----------
    path : str or PathLike
        The file (created, with its folder, if missing).
    key : tuple of str
        The fields that identify a record.

    Raises
    ------
    SystemExit
        With one ``error:`` line if a line other than the last is not a record.
    """

    def __init__(self, path: str | os.PathLike, key: tuple[str, ...]) -> None:
        self.path = pathlib.Path(path)
        self.key = tuple(key)
        self.done: dict[tuple, dict] = {}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        lines = self.path.read_text().splitlines(True) if self.path.exists() else []
        lines = [line for line in lines if line.strip()]
        for i, line in enumerate(lines, 1):
            try:
                rec = json.loads(line)
                self.done[self.key_of(rec)] = rec
            except (ValueError, KeyError, TypeError):
                if i < len(lines):
                    fail(f"{self.path}: line {i} is not a record of this script")
                self.path.write_text("".join(lines[:-1]))     # torn by a crash: run it again
        self._f = None

    def key_of(self, record: dict) -> tuple:
        """The key of a record."""
        return tuple(record[k] for k in self.key)

    def __contains__(self, key) -> bool:
        return (key if isinstance(key, tuple) else (key,)) in self.done

    def add(self, record: dict) -> None:
        """Append ``record`` to the file and flush it."""
        if self._f is None:
            self._f = open(self.path, "a", encoding="utf-8")
        self._f.write(json.dumps(record) + "\n")
        self._f.flush()
        self.done[self.key_of(record)] = record

    def records(self) -> list[dict]:
        """Every record, those of earlier runs first."""
        return list(self.done.values())

    def close(self) -> None:
        """Close the file (a later :meth:`add` opens it again)."""
        if self._f is not None:
            self._f.close()
            self._f = None

    def __enter__(self) -> JsonLines:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
