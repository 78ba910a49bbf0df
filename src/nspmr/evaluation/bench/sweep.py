"""``bench``: run the tasks of an experiment that are not stored yet.

Tasks are claimed in the database a few at a time before they are handed to a
worker, so that another ``bench`` on the same database and experiment takes the
rest.  Each result is stored as it arrives.  Every task ends as a stored run with a
status: a worker that raises, exits, crashes or hangs gives a row with status
``error`` (or ``timeout``, past ``--timeout``) and the cause, so a resume never
stops at the same task.

An experiment holds one set of tasks: a ``bench`` with another set on an existing
experiment is refused unless ``extend`` (then each command is recorded, in
``task_sets``).  Runs of one configuration made by another nspmr version, planner
version or planner source (:func:`~nspmr.evaluation.bench.digest.planner_digest`)
are refused too, unless ``rerun_changed`` deletes them so that they run again.
"""

from __future__ import annotations

import hashlib
import sys
from collections.abc import Callable, Iterator

from nspmr._version import __version__
from nspmr.core.errors import DatabaseError

from .cluster import DaskCluster
from .digest import planner_digest
from .executors import Done, LocalProcesses, deadline_after, worker_count
from .records import ERROR, TIMEOUT, Counts, Task, version_of
from .store import Store
from .worker import failed_row, run_shipped_task, run_task


def task_set_digest(tasks: list[Task]) -> str:
    """SHA-256 of the sorted, distinct task keys (what an experiment holds)."""
    h = hashlib.sha256()
    for key in sorted({t.key for t in tasks}):
        h.update(key.encode() + b"\n")
    return h.hexdigest()


def _check_task_set(store: Store, exp: int, name: str, tasks: list[Task], command: str,
                    extend: bool) -> None:
    """Refuse another set of tasks on an existing experiment (see the module docstring)."""
    digest = task_set_digest(tasks)
    sets = store.task_sets(exp)
    if any(d == digest for d, _, _ in sets):
        return
    if sets and not extend:
        held = "; ".join(f"`{cmd}` ({n} runs)" for _, n, cmd in sets)
        raise DatabaseError(store.path, "--name", f"experiment {name!r} holds other tasks "
                            f"(made by {held}); give --name NEW for a new experiment, or "
                            "--extend to add these to it")
    if not sets:
        stored = store.done(exp, keep_timeouts=True)
        if stored - {t.key for t in tasks} and not extend:
            raise DatabaseError(store.path, "--name", f"experiment {name!r} holds other tasks "
                                f"(made by `{store.experiment_command(exp)}`); give --name NEW "
                                "for a new experiment, or --extend to add these to it")
    store.add_task_set(exp, digest, len({t.key for t in tasks}), command)


def _check_versions(store: Store, exp: int, name: str, configs, rerun_changed: bool) -> None:
    """Refuse (or, with ``rerun_changed``, delete) stored runs of a configuration made by
    another nspmr, planner version or planner source."""
    for config, d in configs:
        digest = planner_digest(config)
        for version, nspmr_version, stored_digest, n in store.stored_versions(exp, config, d):
            same = (version == version_of(config) and (nspmr_version or "unknown") == __version__
                    and stored_digest in (None, digest))
            if same:
                continue
            if rerun_changed:
                store.forget(exp, config, d, digest)
                break
            source = "" if stored_digest in (None, digest) else \
                f", planner source {stored_digest} (now {digest})"
            raise DatabaseError(
                store.path, None,
                f"experiment {name!r} holds {n} runs of {config.label()} {version} "
                f"(nspmr {nspmr_version or 'unknown'}{source}); this is {version_of(config)} "
                f"(nspmr {__version__}): old and new results would mix; give a new --name, "
                "or --rerun-changed to run them again")


def bench(db: str, tasks: list[Task], name: str = "bench", workers: int | None = None,
          dask: str | None = None, command: str = "", progress: bool = True,
          keep_timeouts: bool = False, on_result: Callable[[Task, dict], None] | None = None,
          extend: bool = False, rerun_changed: bool = False) -> Counts:
    """Run the tasks of experiment ``name`` not stored yet; return the :class:`Counts`.

    Parameters
    ----------
    db : str
        The database file (created if missing).
    tasks : list of Task
        From :func:`~nspmr.evaluation.bench.make_tasks`.
    name : str
        The experiment (default ``bench``).
    workers : int, optional
        Local worker processes (default: the cores; never more than the tasks or the
        cores).
    dask : str, optional
        A Dask scheduler's address, or ``"local"``.
    command : str
        The command recorded with the experiment (default: this process's arguments).
    progress : bool
        Draw a progress bar on stderr.
    keep_timeouts : bool
        Keep stored ``timeout`` runs (by default they run again).
    on_result : callable, optional
        Called with (task, row) after each run is stored.
    extend : bool
        Add these tasks to an experiment that holds other tasks (refused without it).
    rerun_changed : bool
        Delete and run again the stored runs of a configuration made by another nspmr,
        planner version or planner source (refused without it).

    Returns
    -------
    Counts
        What the call did: ``ran + skipped + elsewhere == total``.

    Raises
    ------
    DatabaseError
        The database cannot be used, or the experiment holds other tasks or changed runs.
    """
    store = Store(db)
    try:
        command = command or " ".join(sys.argv)
        configs = dict.fromkeys((t.config, t.sensor_range) for t in tasks)
        exp = store.find_experiment(name)
        if exp is not None:
            _check_versions(store, exp, name, configs, rerun_changed)
            _check_task_set(store, exp, name, tasks, command, extend)
        exp = store.experiment(name, command)
        _check_task_set(store, exp, name, tasks, command, extend)
        ids = {ck: store.config(*ck) for ck in configs}
        done = store.done(exp, keep_timeouts)
        seen: set[str] = set()
        pending = []
        for t in tasks:
            if t.key not in done and t.key not in seen:
                seen.add(t.key)
                pending.append(t)
        counts = Counts(total=len(tasks), skipped=len(tasks) - len(pending))
        if pending:
            _run(store, exp, ids, pending, counts, workers, dask, progress, keep_timeouts,
                 on_result)
        return counts
    finally:
        store.close()


def _row(task: Task, done: Done) -> dict:
    if done.failure is None:
        return done.value
    status = TIMEOUT if done.timed_out else ERROR
    return failed_row(task, status, done.failure)


def _submit(runner, task: Task) -> int:
    allowance = deadline_after(task.timeout)
    w = task.case
    if isinstance(runner, DaskCluster) and w.kind == "movingai":
        files = [runner.ship(w.source)]
        if not w.cells and w.scen is not None:      # a row read on the worker: its .scen too
            files.append(runner.ship(w.scen))
        return runner.submit(run_shipped_task, task, files, allowance=allowance)
    return runner.submit(run_task, task, allowance=allowance)


def _run(store: Store, exp: int, ids: dict, pending: list[Task], counts: Counts,
         workers: int | None, dask: str | None, progress: bool, keep_timeouts: bool,
         on_result) -> None:
    workers = worker_count(workers, len(pending))
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(pending), unit="run", desc="bench", file=sys.stderr,
                   dynamic_ncols=True, mininterval=0.1 if sys.stderr.isatty() else 30.0)
    runner = DaskCluster(dask, workers) if dask else LocalProcesses(workers)
    queue: Iterator[Task] = iter(pending)
    in_flight: dict[int, Task] = {}
    # tasks claimed and handed out ahead: a Dask task's round trip (scheduler, pickling) is
    # long beside a short run, so a Dask cluster gets a deeper window to keep workers busy
    # (benchmarks/dask_scaling.py measures it)
    window = (16 if dask else 2) * workers
    finished = False
    try:
        while True:
            while len(in_flight) < window:          # claim and hand out until full
                batch = [t for _, t in zip(range(window - len(in_flight)), queue)]
                if not batch:
                    break
                mine, stored, held = store.claim(exp, [t.key for t in batch], keep_timeouts)
                counts.skipped += stored
                counts.elsewhere += held
                if bar and stored + held:
                    bar.update(stored + held)
                keys = set(mine)
                for t in batch:
                    if t.key in keys:
                        in_flight[_submit(runner, t)] = t
            if not in_flight:
                break
            for done in runner.wait():
                task = in_flight.pop(done.ticket)
                row = _row(task, done)
                store.write(exp, ids[(task.config, task.sensor_range)], row)
                counts.ran += 1
                counts.timeouts += row["status"] == TIMEOUT
                counts.errors += row["status"] == ERROR
                if row.get("optimum_note"):
                    counts.no_optimum += 1
                    counts.no_optimum_why = counts.no_optimum_why or row["optimum_note"]
                if bar:
                    bar.update(1)
                if on_result:
                    on_result(task, row)
        finished = True
    finally:
        if bar:
            bar.close()
        runner.close(cancel=not finished)
        if in_flight:
            try:
                store.release(exp, [t.key for t in in_flight.values()])
            except DatabaseError:       # the database failed already: that error is the news
                pass                    # (a claim of a process gone is taken over anyway)
