"""The simulator: one planner, one world, motion, collision checks, time, status.

Each step it senses, asks the planner, checks the proposed straight move
against the world, and applies it.  It never repairs a move: a move that
would touch an obstacle ends the run with ``collision``, so that a planner
bug surfaces instead of being clipped away.

Time advances by the length of each move divided by the robot's speed, or
by the length of a wait.  A move is checked over the whole time it takes, so
a moving obstacle that sweeps into the robot, moving or waiting, is a
collision too.

With odometry noise the robot's *believed* position (what the planner is
told) drifts from its *true* position (where it senses and collides).  The
run then ends when the robot believes it is at the goal: ``reached`` if it
truly is within ``goal_tolerance``, ``lost`` if not.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from nspmr.sim.noise import Noise, NoiseModel
from nspmr.core.observation import Point
from nspmr.core.actions import Event
from nspmr.planners.base import Planner
from nspmr.sim.result import Result, Status
from nspmr.sim.sensing import RangeSensor
from nspmr.world.polygon import World

DEFAULT_GOAL_TOLERANCE = 1e-6
NOISY_GOAL_TOLERANCE = 0.25   # m: the default when odometry is noisy


@dataclass(frozen=True)
class Run:
    """Everything one simulation needs besides the planner."""

    world: World
    start: Point
    goal: Point
    step: float = 0.2
    speed: float = 10.0
    max_steps: int = 100_000
    goal_tolerance: float | None = None   # default: 1e-6 m, or 0.25 m with odometry noise
    scenario: str = ""
    noise: Noise = field(default_factory=Noise)


def run(setup: Run, planner: Planner) -> Result:
    """Simulate ``planner`` in ``setup`` until it reaches the goal or stops.

    NSPMR in its default configuration on a static world without noise runs in
    the compiled twin of this loop (:mod:`nspmr.sim.compiled`), with the same
    result; ``NSPMR_REFERENCE=1`` in the environment runs it here instead.
    """
    if type(planner).__name__ == "NSPMR":
        from nspmr.sim import compiled
        if compiled.applies(setup, planner):
            tol = setup.goal_tolerance
            return compiled.run_nspmr(setup, planner,
                                      DEFAULT_GOAL_TOLERANCE if tol is None else tol)
    sensor_cfg = planner.sensor()
    sensor = RangeSensor(sensor_cfg)
    world = setup.world
    noise = NoiseModel(setup.noise) if setup.noise.active else None
    sensing_noise = noise if setup.noise.sensing else None
    drift = noise is not None and setup.noise.odometry
    tol = setup.goal_tolerance
    if tol is None:
        tol = NOISY_GOAL_TOLERANCE if drift else DEFAULT_GOAL_TOLERANCE
    contact = getattr(world, "contact", None)
    goal = (float(setup.goal[0]), float(setup.goal[1]))
    pos = (float(setup.start[0]), float(setup.start[1]))     # true position
    belief = pos                                             # what the planner is told
    planner.reset(pos, goal)
    trajectory = [pos]
    times = [0.0]
    believed = [pos] if drift else None
    length = 0.0
    sim_time = 0.0
    planning = 0.0
    status = Status.STEP_LIMIT
    message = f"stopped after max_steps={setup.max_steps} steps"
    extra: list[Event] = []
    steps = 0
    perf = time.perf_counter
    speed = setup.speed
    while True:
        here = belief if drift else pos
        if math.hypot(goal[0] - here[0], goal[1] - here[1]) <= (1e-9 if drift else tol):
            if not drift or math.hypot(goal[0] - pos[0], goal[1] - pos[1]) <= tol:
                status, message = Status.REACHED, ""
            else:
                status = Status.LOST
                message = (f"the robot believes it is at the goal but is "
                           f"{math.hypot(goal[0] - pos[0], goal[1] - pos[1]):.3f} m from it")
            break
        if steps >= setup.max_steps:
            break
        obs = sensor.observe(world, pos, goal, sim_time, steps, belief if drift else None,
                             sensing_noise)
        t0 = perf()
        action = planner.act(obs)
        planning += perf() - t0
        if action.unreachable:
            status, message = Status.UNREACHABLE, action.reason
            break
        if action.wait > 0:
            t_end = sim_time + action.wait
            if contact is not None and world.collides(pos, pos, sim_time, t_end):
                status, message = _collision(world, contact, pos, pos, sim_time, t_end, extra, steps)
                break
            sim_time = t_end
            steps += 1
            trajectory.append(pos)
            times.append(sim_time)
            if drift:
                believed.append(belief)
            continue
        target = action.target
        if target is None or not (math.isfinite(target[0]) and math.isfinite(target[1])):
            status = Status.COLLISION
            message = f"planner returned an invalid target {target!r}"
            extra.append(Event("collision", pos, steps, message))
            break
        if drift:
            dx, dy = noise.move(target[0] - belief[0], target[1] - belief[1])
            true_target = (pos[0] + dx, pos[1] + dy)
        else:
            true_target = target
        seg = math.hypot(true_target[0] - pos[0], true_target[1] - pos[1])
        t_end = sim_time + seg / speed
        if world.collides(pos, true_target, sim_time, t_end):
            status, message = _collision(world, contact, pos, true_target, sim_time, t_end,
                                         extra, steps)
            break
        length += seg
        sim_time = t_end
        pos = true_target
        trajectory.append(pos)
        times.append(sim_time)
        if drift:
            belief = target
            believed.append(belief)
        steps += 1
    stats = planner.stats() if hasattr(planner, "stats") else {}
    return Result(
        scenario=setup.scenario, planner=planner.name, status=status, path_length=length,
        travel_time_s=sim_time, steps=steps, planning_time_s=planning,
        trajectory=trajectory, sensor=sensor_cfg, start=setup.start, goal=goal,
        step=setup.step, speed=setup.speed, max_steps=setup.max_steps, message=message,
        events=list(planner.events) + extra, planner_options=planner.options(), stats=stats,
        noise=setup.noise if setup.noise.active else None, believed_trajectory=believed,
        times=times)


def _collision(world, contact, a: Point, b: Point, t: float, t_end: float,
               extra: list[Event], steps: int) -> tuple[Status, str]:
    hit = contact(a, b, t, t_end) if contact is not None else None
    if hit is not None:
        i, when = hit
        message = (f"moving obstacle {i} meets the robot at t = {when:.3f} s on the move from "
                   f"({a[0]:.6g}, {a[1]:.6g}) to ({b[0]:.6g}, {b[1]:.6g})")
        extra.append(Event("collision", a, steps, f"dynamic_obstacles[{i}] at t={when:.3f}"))
    else:
        message = (f"move from ({a[0]:.6g}, {a[1]:.6g}) to ({b[0]:.6g}, {b[1]:.6g}) touches "
                   "an obstacle")
        extra.append(Event("collision", b, steps, message))
    return Status.COLLISION, message
