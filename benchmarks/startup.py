"""Start-up of the ``nspmr`` command: ``--help``, ``list`` and a short run, as whole processes.

    python benchmarks/startup.py [--nspmr .venv/bin/nspmr] [--nspmr /work/rel01/.venv/bin/nspmr]
                                 [--repeat 7]

For each executable and command it starts the process ``--repeat`` times and
prints the best wall time and the best CPU time (user + system, from
``resource.getrusage(RUSAGE_CHILDREN)``).  On a machine shared with other
jobs the wall time mostly measures the queue for a core; the CPU time is
what the command itself costs.  Run each command once before timing so that
numba's on-disk cache is filled (``nspmr run`` compiles nothing once the
package has run once).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import time

COMMANDS = [["--help"], ["list"], ["run", "paper-1", "--planner", "nspmr"]]


def once(cmd: list[str]) -> tuple[float, float]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nspmr", action="append", help="an nspmr executable (repeatable)")
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    exes = args.nspmr or [os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                       ".venv", "bin", "nspmr")]
    print(f"best of {args.repeat}; load average {os.getloadavg()[0]:.1f}")
    print(f"{'command':<36}" + "".join(f" {os.path.abspath(e)[-28:]:>28}" for e in exes))
    print(f"{'':<36}" + "".join(f" {'wall s':>13} {'cpu s':>14}" for _ in exes))
    for c in COMMANDS:
        line = f"{'nspmr ' + ' '.join(c):<36}"
        for e in exes:
            once([e, *c])                                  # fill caches
            runs = [once([e, *c]) for _ in range(args.repeat)]
            line += f" {min(w for w, _ in runs):>13.3f} {min(u for _, u in runs):>14.3f}"
        print(line, flush=True)


if __name__ == "__main__":
    main()
