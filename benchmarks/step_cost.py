"""NSPMR steps per second on random worlds of 10, 100 and 1000 obstacles.

A plain script, not a test: machines are shared and noisy, so compare the
ratios printed by one run, not absolute figures across runs.

    python benchmarks/step_cost.py [--min-steps 30000]

The worlds keep a constant obstacle density (the area grows with the count),
so a flat per-step cost means a query's cost does not grow with the number
of obstacles.  Each step senses 8 rays plus the goal ray, asks the planner,
and checks the move: the whole simulator loop is timed.
"""

from __future__ import annotations

import argparse
import time

from nspmr.scenarios.generate import random_polygons
from nspmr.planners import make_planner
from nspmr.sim.simulator import Run, run


def measure(n: int, min_steps: int) -> tuple[int, int, float]:
    steps = 0
    seconds = 0.0
    seed = 0
    edges = 0
    while steps < min_steps:
        scen = random_polygons(n, seed=seed)
        world = scen.world()
        edges = len(world.grid.edges)
        setup = Run(world=world, start=scen.start, goal=scen.goal, step=scen.robot.step,
                    max_steps=min_steps)
        planner = make_planner("nspmr", step=scen.robot.step, sensor_range=scen.sensor_range)
        t0 = time.perf_counter()
        r = run(setup, planner)
        seconds += time.perf_counter() - t0
        steps += r.steps
        seed += 1
    return edges, steps, seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--min-steps", type=int, default=30000,
                    help="steps to time per obstacle count (default 30000)")
    args = ap.parse_args()
    measure(10, 100)  # compile and warm the caches
    print(f"{'obstacles':>9} {'edges':>7} {'steps':>8} {'seconds':>8} {'steps/s':>9} "
          f"{'us/step':>8} {'vs 10':>6}")
    base = None
    for n in (10, 100, 1000):
        edges, steps, seconds = measure(n, args.min_steps)
        per = seconds / steps
        base = base or per
        print(f"{n:>9} {edges:>7} {steps:>8} {seconds:>8.2f} {steps / seconds:>9.0f} "
              f"{per * 1e6:>8.1f} {per / base:>6.2f}")


if __name__ == "__main__":
    main()
