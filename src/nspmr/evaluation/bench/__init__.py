"""``nspmr bench``: benchmark sweeps stored in SQLite, resumable, on processes or Dask.

The database follows OMPL's benchmark database in spirit: an ``experiments``
table, a ``planner_configs`` table and a ``runs`` table with one row per run
(docs/benchmarks.md describes every table).  The package, from the bottom up:

* :mod:`.records`: :class:`Case` (one world), :class:`Task` (one run to make),
  :class:`Counts`.
* :mod:`.schema`: the layout, its migrations, opening a database (as a file, never
  a URI) and naming its failures; :mod:`.store`: the writer (:class:`Store`) and
  :func:`load_run`.
* :mod:`.tasks`: building the cases and tasks of a sweep (:func:`make_tasks`).
* :mod:`.worker`: one task in, one row out: the task made ready once (its world loaded
  and checked once, with its optimum) and its prebuilt objects handed to the simulator;
  :mod:`.digest`: the planner's source digest stored with each run.
* :mod:`.executors`: local worker processes; :mod:`.cluster`: Dask; both survive any task.
* :mod:`.sweep`: :func:`bench`, the orchestration.
"""

from .cluster import DaskCluster
from .digest import planner_digest
from .executors import Done, LocalProcesses, worker_count
from .records import (
                      ERROR,
                      MAX_SUITE_WORLDS,
                      MAX_TASKS,
                      TIMEOUT,
                      Case,
                      Counts,
                      Task,
                      scenario_of,
                      version_of,
)
from .schema import SCHEMA, SCHEMA_VERSION, open_db, schema_version
from .store import Store, load_run
from .sweep import bench, task_set_digest
from .tasks import (
                      make_tasks,
                      movingai_tasks,
                      scenario_tasks,
                      spread,
                      suite_tasks,
                      task_summary,
)
from .worker import run_task

__all__ = ["Case", "Task", "Store", "Counts", "Done", "bench", "make_tasks", "movingai_tasks",
           "scenario_tasks", "suite_tasks", "run_task", "scenario_of", "spread", "task_summary",
           "load_run", "open_db", "planner_digest", "task_set_digest", "version_of",
           "worker_count", "LocalProcesses", "DaskCluster", "SCHEMA", "SCHEMA_VERSION",
           "MAX_SUITE_WORLDS", "MAX_TASKS", "TIMEOUT", "ERROR", "schema_version"]
