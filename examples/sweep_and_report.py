"""A benchmark sweep and its report, from Python: what `nspmr bench` and `nspmr report` do.

Generated indoor worlds (seeded) x three planners x two sensor ranges, stored
in SQLite (started again, the sweep skips what is stored), then the table,
the per-map pivot, the CSV and the figures.

    python examples/sweep_and_report.py [--out DIR] [--worlds N]
"""

from __future__ import annotations

import argparse
import os

from nspmr.evaluation import bench as b
from nspmr.evaluation import report as rp


def main(out: str, worlds: int) -> None:
    os.makedirs(out, exist_ok=True)
    db = os.path.join(out, "sweep.sqlite")
    tasks = b.make_tasks(b.suite_tasks(f"indoor:{worlds}:7"),
                         [("nspmr", {}), ("bug2", {}), ("tangentbug", {})],
                         sensor_ranges=[1.0, 3.0])
    print(b.task_summary(tasks))
    counts = b.bench(db, tasks, name="example", workers=1, progress=False)
    print(f"{counts['ran']} run now, {counts['skipped']} already stored")
    groups = rp.load_groups(db)
    print(rp.table(groups))
    print(rp.pivot(groups))
    n = rp.write_csv(db, os.path.join(out, "sweep.csv"))
    print(f"wrote {n} rows to {os.path.join(out, 'sweep.csv')}")
    for path in rp.plots(groups, out):
        print(f"wrote {path}")


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=".", help="directory for the database, CSV and figures")
    p.add_argument("--worlds", type=int, default=3, help="generated worlds (default 3)")
    a = p.parse_args()
    main(a.out, a.worlds)
