"""Ctrl-C and SIGTERM at any moment of a command: exit 130 (143) with one line, never a crash.

Issue 19 (item 6): ``run``, ``compare``, ``bench``, ``reproduce`` and ``show``
each get SIGINT at 20 seeded moments, spread from nspmr's first line (see
:func:`started`) to well inside the command's work, so that signals land in imports, in world
building, in numba's compiler or cache loading, in the compiled NSPMR loop, in
worker processes' start and in the database's writes.  Every interrupted
``bench`` (half of its moments counted from its first stored run, so that they
land in the sweep's writes) is then resumed with the same command, and its database must pass
``PRAGMA integrity_check`` and hold exactly the runs of an uninterrupted
reference (none lost, none twice, no claim left).  SIGTERM gets 3 moments per
command.  The trials run a few at a time (a process that is slower because its
neighbours run only moves the moment earlier in its work).
"""

from __future__ import annotations

import os
import random
import re
import signal
import sqlite3
import subprocess
import sys
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from contextlib import closing

import pytest

NSPMR = os.path.join(os.path.dirname(sys.executable), "nspmr")
pytestmark = pytest.mark.skipif(not os.path.exists(NSPMR),
                                reason="the nspmr command is not installed")

# a long run of the compiled loop (about 400,000 steps)
LONG_RUN = [NSPMR, "run", "office", "-p", "nspmr", "--sensor-range", "10"]
LONG_COMPARE = [NSPMR, "compare", "office", "-p", "nspmr,bug2", "--sensor-range", "10"]
# 20 short runs in one worker process: a few seconds
BENCH = [NSPMR, "bench", "--suite", "random:10:5", "-p", "nspmr,bug2", "--workers", "1",
         "--no-progress"]
#: the latest moment (s) per command: well inside the work of run, compare and reproduce
#: (each takes far longer); bench's and show's are measured on their reference runs, so
#: that on a loaded machine the moments still spread over the whole command
SPAN = {"run": 3.0, "compare": 3.0, "bench": None, "reproduce": 3.0, "show": None}
#: half of bench's moments are counted from its start, half from its first stored run
ANCHORED = ("bench",)
#: what standard output holds when the command finished before the signal
FINISHED = {"run": "  planning time ", "compare": "nspmr", "bench": "done: ",
            "reproduce": "report.md", "show": "  smoothness "}
CONCURRENT = 3
SIGNALS = {signal.SIGINT: (130, "interrupted"), signal.SIGTERM: (143, "terminated")}


def started(p: subprocess.Popen) -> None:
    """Wait until nspmr's first line has run: its SIGTERM handler shows in /proc (SigCgt).

    Before it, the interpreter itself starts (site's ``.pth`` files): a signal there ends
    it with "Fatal Python error: init_import_site" before any of nspmr's code could run,
    so the moments are counted from here (where /proc is missing: from 0.3 s).
    """
    status = f"/proc/{p.pid}/status"
    if not os.path.exists(status):
        time.sleep(0.3)
        return
    bit = 1 << (signal.SIGTERM - 1)
    t = time.monotonic()
    while time.monotonic() - t < 60 and p.poll() is None:
        with open(status) as f:
            caught = next(ln for ln in f if ln.startswith("SigCgt:"))
        if int(caught.split()[1], 16) & bit:
            return
        time.sleep(0.002)


def stored_a_run(db: str) -> Callable[[], bool]:
    """Whether the bench writing ``db`` has stored a run (read beside it: the file is in WAL
    mode, where a reader never blocks the writer)."""
    def check() -> bool:
        if not os.path.exists(db):
            return False
        try:
            with closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=0.1)) as c:
                return c.execute("SELECT count(*) FROM runs").fetchone()[0] > 0
        except sqlite3.Error:           # no table yet, or busy
            return False
    return check


def reached(p: subprocess.Popen, anchor: Callable[[], bool] | None) -> None:
    """Wait until nspmr's first line has run and then until ``anchor()`` holds (if given)."""
    started(p)
    while anchor is not None and p.poll() is None and not anchor():
        time.sleep(0.01)


def interrupt(cmd: list[str], after: float, sig: int, out_path: str,
              anchor: Callable[[], bool] | None = None) -> tuple[int, str, str]:
    """Start ``cmd`` (stdout to ``out_path``), send ``sig`` ``after`` seconds past ``anchor``
    (see :func:`reached`); (exit code, stdout, stderr)."""
    with open(out_path, "w") as out_file:
        p = subprocess.Popen(cmd, stdout=out_file, stderr=subprocess.PIPE, text=True)
    reached(p, anchor)
    time.sleep(after)
    p.send_signal(sig)
    try:
        _, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:       # a hang is a failure too (a worker left behind
        p.kill()                            # holds the stderr pipe open: that is one)
        p.communicate()
        pytest.fail(f"{cmd} did not stop within 60 s of signal {sig} at {after} s")
    with open(out_path) as f:
        return p.returncode, f.read(), err


def moments(seed: int, n: int, latest: float) -> list[float]:
    rng = random.Random(seed)
    return sorted(round(rng.uniform(0.0, latest), 3) for _ in range(n))


def notes(err: str) -> list[str]:
    """stderr without the compile notice and the ``wrote FILE`` notes of finished work."""
    return [ln for ln in err.splitlines() if ln.strip()
            and not ln.startswith(("nspmr: compiling", "wrote "))]


def runs_of(db: str) -> list[tuple[int, str]]:
    """(experiment, task key) of every stored run, after checking the file's integrity."""
    with sqlite3.connect(db) as c:
        assert c.execute("PRAGMA integrity_check").fetchall() == [("ok",)], db
        if not c.execute("SELECT 1 FROM sqlite_master WHERE name = 'runs'").fetchall():
            return []                   # interrupted before its schema's one transaction
        return sorted(c.execute("SELECT experiment_id, task_key FROM runs"))


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[str, list[tuple[int, str]], dict[str, float]]:
    """An uninterrupted bench: its database (the one ``show`` reads), its runs, and the
    spans of the moments measured here, now: bench's start-up (to its header), its sweep
    (from the header), and show."""
    work = tmp_path_factory.mktemp("reference")
    db, out = str(work / "ref.sqlite"), str(work / "out.txt")
    spans = {}
    for name, cmd, anchor in (("bench", BENCH + ["--db", db], stored_a_run(db)),
                              ("show", command("show", str(work), db), None)):
        t = time.perf_counter()
        with open(out, "w") as out_file:
            p = subprocess.Popen(cmd, stdout=out_file, stderr=subprocess.PIPE, text=True)
        reached(p, anchor)
        spans[name + " start"] = time.perf_counter() - t
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        spans[name] = time.perf_counter() - t - spans[name + " start"]
    runs = runs_of(db)
    assert len(runs) == 20 and len(set(runs)) == 20
    return db, runs, spans


def command(name: str, work: str, reference_db: str) -> list[str]:
    """The command line of trial ``name``, writing its files under ``work``."""
    if name == "run":
        return LONG_RUN
    if name == "compare":
        return LONG_COMPARE
    if name == "bench":
        return BENCH + ["--db", os.path.join(work, "b.sqlite")]
    if name == "reproduce":
        return [NSPMR, "reproduce", "--workers", "1", "--out", os.path.join(work, "rep")]
    return [NSPMR, "show", reference_db, "3", "--plot", os.path.join(work, "show.png")]


def trial(name: str, cmd: list[str], after: float, anchor: Callable[[], bool] | None, sig: int,
          reference_runs, out_path: str) -> str:
    """One interrupted command, checked (and a bench resumed and checked); what happened."""
    code, line = SIGNALS[sig]
    rc, out, err = interrupt(cmd, after, sig, out_path, anchor)
    lines = notes(err)
    if rc == 0:                                       # it finished first: a whole answer
        assert FINISHED[name] in out and not lines, (name, after, out, err)
        happened = "finished"
    else:
        assert rc == code, f"{name}: signal {sig} at {after} s: exit {rc}, stderr:\n{err}"
        happened = "interrupted"
        if name == "bench" and out.startswith("bench "):   # once the sweep began, it says
            said = re.fullmatch(                         # what is stored and how to resume
                rf"{line}: \d+ runs? of experiment \"bench\" stored in \S+ \((\d+) by this "
                r"command\); run the same command to resume", lines[0]) if lines else None
            assert len(lines) == 1 and said, (after, err)
            if int(said.group(1)):
                happened = "interrupted in the sweep"
        else:
            assert lines == [line], (name, after, err)
    if name == "bench":
        db = cmd[-1]
        if os.path.exists(db):
            stored = runs_of(db)
            assert len(set(stored)) == len(stored) and set(stored) <= set(reference_runs)
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        assert p.returncode == 0 and "20 in all" in p.stdout, (after, p.stdout, p.stderr)
        assert runs_of(db) == reference_runs, after  # none lost, none twice
        with sqlite3.connect(db) as c:
            assert c.execute("SELECT count(*) FROM claims").fetchone() == (0,)
    return happened


def trials(name: str, sig: int, seed: int, n: int, reference, tmp_path) -> list[str]:
    ref_db, ref_runs, spans = reference
    when = [(after, None) for after in moments(seed, n, SPAN[name] or spans[name])]
    if name in ANCHORED:                # half from the start (to the anchor), half past it
        when = [(after, False) for after in moments(seed, n // 2, spans[name + " start"])] + \
               [(after, True) for after in moments(seed + 1, n - n // 2, spans[name])]
    jobs = []
    for i, (after, anchored) in enumerate(when):
        work = tmp_path / f"{name}-{i}"
        work.mkdir()
        cmd = command(name, str(work), ref_db)
        anchor = stored_a_run(cmd[-1]) if anchored else None
        jobs.append((name, cmd, after, anchor, sig, ref_runs, str(work / "out.txt")))
    with ThreadPoolExecutor(CONCURRENT) as pool:
        return list(pool.map(lambda job: trial(*job), jobs))


@pytest.mark.parametrize("name", list(SPAN))
def test_sigint_at_20_moments_ends_the_command_cleanly(name, reference, tmp_path):
    happened = trials(name, signal.SIGINT, 7, 20, reference, tmp_path)
    # the moments fall inside the work: most trials are interrupted, not finished, and
    # some benches once runs were stored
    assert sum(h.startswith("interrupted") for h in happened) >= 10, happened
    if name == "bench":
        assert happened.count("interrupted in the sweep") >= 5, happened


@pytest.mark.parametrize("name", list(SPAN))
def test_sigterm_ends_the_command_cleanly(name, reference, tmp_path):
    trials(name, signal.SIGTERM, 8, 3, reference, tmp_path)


def _wrapped(stop: KeyboardInterrupt):
    def command(args) -> int:
        try:
            raise stop
        except KeyboardInterrupt as e:      # as Python 3.11 wraps one in __set_name__
            raise RuntimeError("Error calling __set_name__ on 'cached_property'") from e
    return command


@pytest.mark.parametrize("make,code,line", [(KeyboardInterrupt, 130, "interrupted"),
                                            ("Terminated", 143, "terminated")])
def test_an_interrupt_another_error_wraps_is_an_interrupt(make, code, line, monkeypatch,
                                                          capsys):
    """An error whose cause is a Ctrl-C (a signal landing in a class body's __set_name__
    while matplotlib imports) ends with the interrupt's one line, not an internal error."""
    import nspmr.cli as cli
    from nspmr.cli.commands import COMMANDS

    stop = cli.Terminated() if make == "Terminated" else make()
    monkeypatch.setattr(sys, "unraisablehook", sys.unraisablehook)   # _quiet_exit sets it
    monkeypatch.setitem(COMMANDS, "list", _wrapped(stop))
    assert cli.main(["list"]) == code
    assert capsys.readouterr().err.splitlines() == [line]
    assert cli.interrupt_of(RuntimeError("no")) is None


SWALLOWED = """
import nspmr.cli as cli

class Finalizer:
    def __del__(self):
        raise cli.Terminated()     # where Python cannot raise: printed as "Exception ignored"

def main(argv=None):
    f = Finalizer()
    del f                          # the signal's exception lands in a finalizer and is lost
    print("the work is done")
    return 0

cli.main = main
cli.entry()
"""


def test_a_signal_python_swallows_still_ends_the_command_as_terminated():
    """A SIGTERM whose exception lands in a finalizer or a C callback (seen: llvmlite's
    object-cache callback, in reproduce) is not lost: one line, exit 143, no traceback."""
    p = subprocess.run([sys.executable, "-c", SWALLOWED], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 143, p.stderr
    assert p.stderr.strip().splitlines() == ["terminated"], p.stderr
    assert "the work is done" in p.stdout
