"""Write your own planner: a greedy "head for the goal, else the freest ray" robot.

A planner subclasses nspmr.Planner, declares its options as dataclass fields,
and answers each Observation (ranges, goal, position; never the map) with an
Action. Here it is run beside NSPMR on the paper's scenario 1, where it does well,
and in a U-shaped cup, where a robot without memory is trapped.

    python examples/own_planner.py [--out DIR]
"""

from __future__ import annotations

import argparse
import math
import os
from dataclasses import dataclass

import nspmr
from nspmr import Action, Observation, Planner, SensorConfig
from nspmr.evaluation.optimum import shortest_path
from nspmr.viz.plots import save_runs


@dataclass
class Greedy(Planner):
    """Move one step along the goal bearing when that ray is free; else along the free ray
    nearest to it. No memory, so it can oscillate in front of a wall: a baseline, not a planner
    to trust."""

    name = "greedy"
    reference = "examples/own_planner.py"
    clearance: float = 0.3          # keep this far from what the rays see (m)

    def sensor(self) -> SensorConfig:
        return SensorConfig(rays=self.rays or 36, range=self.sensor_range)

    def act(self, obs: Observation) -> Action:
        here, goal, d = obs.position, obs.goal, obs.goal_distance
        if d <= self.step and obs.goal_range > d:
            return Action.move_to(goal)                      # the last step onto the goal
        bearing = obs.goal_bearing
        free = [(a, r) for a, r in zip(obs.angles, obs.ranges) if r > self.step + self.clearance]
        if obs.goal_range > self.step + self.clearance:
            heading = bearing
        elif free:
            heading = min(free, key=lambda ar: abs(math.remainder(ar[0] - bearing, 2 * math.pi)))[0]
        else:
            return Action.give_up("every ray is blocked within a step")
        return Action.move_to((here[0] + self.step * math.cos(heading),
                               here[1] + self.step * math.sin(heading)))


def main(out: str) -> None:
    os.makedirs(out, exist_ok=True)
    for name in ("paper-1", "u-cup"):
        scen = nspmr.load_scenario(name)
        mine = nspmr.simulate(scen, Greedy(step=scen.robot.step, sensor_range=scen.sensor_range),
                              max_steps=2_000)
        theirs = nspmr.simulate(scen, "nspmr")
        best = shortest_path(scen)
        print(f"{name}: the optimum is {best.length:.2f} m")
        for r in (mine, theirs):
            ratio = f"{r.path_length / best.length:.3f} x" if r.reached else "not reached"
            print(f"  {r.planner:<8} {r.status.value:<11} {r.path_length:8.2f} m ({ratio}), "
                  f"{r.steps} steps")
        path = os.path.join(out, f"own_planner-{name}.png")
        save_runs(path, scen, [mine, theirs], title=f"{name}: a greedy planner beside NSPMR",
                  optimum=best.points)
        print(f"  wrote {path}")


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=".", help="directory for the plot (default: .)")
    main(p.parse_args().out)
