"""Per-step cost on occupancy grids of 32x32 and 256x256 cells (MovingAI-like random maps).

    python benchmarks/grid_step_cost.py [--min-steps 20000] [--planners nspmr,bug2]
                                        [--density 0.10]

A plain script, not a test: quote the ratio printed by one run.  Each step
casts the planner's rays through the cells (DDA) and checks the move; the
cost must not depend on the size of the map, only on the ray lengths.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from nspmr.world.grid import GridMap, GridWorld
from nspmr.planners import make_planner
from nspmr.sim.simulator import Run, run


def random_map(n: int, seed: int, density: float = 0.10) -> GridMap:
    rng = np.random.default_rng(seed)
    blocked = rng.random((n, n)) < density
    blocked[0, 0] = blocked[-1, -1] = False
    return GridMap(blocked, 1.0)


def measure(n: int, planner: str, min_steps: int,
            density: float = 0.10) -> tuple[int, float, float]:
    """(steps, seconds in all, seconds inside the planner)."""
    steps, seconds, planning, seed = 0, 0.0, 0.0, 0
    rng = np.random.default_rng(99)
    while steps < min_steps:
        grid = random_map(n, seed, density)
        world = GridWorld(grid)
        free = np.argwhere(~grid.blocked)
        a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
        start, goal = grid.centre(a[1], a[0]), grid.centre(b[1], b[0])
        p = make_planner(planner, step=2.0, sensor_range=3.0)
        setup = Run(world=world, start=start, goal=goal, step=2.0, max_steps=min_steps)
        t0 = time.perf_counter()
        r = run(setup, p)
        seconds += time.perf_counter() - t0
        planning += r.planning_time_s
        steps += r.steps
        seed += 1
    return steps, seconds, planning


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--min-steps", type=int, default=20000)
    ap.add_argument("--planners", default="nspmr,bug2")
    ap.add_argument("--density", type=float, default=0.10,
                    help="share of blocked cells (0 for open maps)")
    args = ap.parse_args()
    measure(32, "nspmr", 100)
    print("us/step: the whole loop; world: sensing, collision check and simulator, i.e. "
          "everything but the planner")
    print(f"{'planner':<8} {'map':>8} {'steps':>8} {'us/step':>8} {'world us':>9} "
          f"{'256 vs 32':>10} {'world 256 vs 32':>16}")
    for planner in args.planners.split(","):
        per, world = {}, {}
        for n in (32, 256):
            steps, seconds, planning = measure(n, planner, args.min_steps, args.density)
            per[n] = seconds / steps
            world[n] = (seconds - planning) / steps
            ratio = f"{per[n] / per[32]:.2f}" if n == 256 else ""
            wratio = f"{world[n] / world[32]:.2f}" if n == 256 else ""
            print(f"{planner:<8} {f'{n}x{n}':>8} {steps:>8} {per[n] * 1e6:>8.1f} "
                  f"{world[n] * 1e6:>9.1f} {ratio:>10} {wratio:>16}")


if __name__ == "__main__":
    main()
