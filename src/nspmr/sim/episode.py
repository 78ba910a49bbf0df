"""One episode: a run's state and the step rules every loop shares.

The simulator's loop (:func:`nspmr.sim.simulator.run`) and the Gymnasium
environment (:mod:`nspmr.envs.navigate`) both move a robot through a world
by the same rules, written once here:

* **drift**: with odometry noise the robot moves by the commanded
  displacement as the noise model distorts it; the planner is told the
  commanded (believed) position, the world sees the true one;
* **the move**: a straight segment at the robot's speed, checked against
  the world over the whole time it takes (touching counts); a move that
  collides is never applied or clipped: it ends the episode;
* **waits**: time passes in place, and a moving obstacle that sweeps into
  the robot meanwhile is a collision too;
* **the goal test**: the episode ends when the robot *believes* it is at
  the goal (within ``goal_tolerance``, or 1e-9 m under drift), ``reached``
  if it truly is within ``goal_tolerance``, ``lost`` if not.
"""

from __future__ import annotations

import math

from nspmr.core.actions import Event
from nspmr.core.observation import Observation, Point
from nspmr.core.status import Status
from nspmr.sim.noise import NoiseModel
from nspmr.sim.sensing import RangeSensor

DEFAULT_GOAL_TOLERANCE = 1e-6
NOISY_GOAL_TOLERANCE = 0.25   # m: the default when odometry is noisy
_DRIFT_EPS = 1e-9


class Episode:
    """The state of one run: true and believed position, time, length, trajectory, status.

    Parameters
    ----------
    world : World
        The true world (ray distances and collision checks).
    start, goal : Point
        Where the robot starts and where it must go.
    speed : float
        The robot's speed (m/s): a move of length d takes d / speed seconds.
    goal_tolerance : float or None
        How near the goal counts as there; None: 1e-6 m, or 0.25 m under drift.
    noise : NoiseModel or None
        The run's noise model, or None for a noiseless run.
    odometry, sensing : bool
        Which of the noise model's parts apply.

    Attributes
    ----------
    status : Status or None
        None while the episode runs; the stop status once it has ended.
    message : str
        What ended the episode, in words.
    events : list of Event
        The simulator's own events (collisions); the planner keeps its own.
    """

    def __init__(self, world, start: Point, goal: Point, speed: float,
                 goal_tolerance: float | None = None, noise: NoiseModel | None = None,
                 odometry: bool = False, sensing: bool = False) -> None:
        self.world = world
        self.contact = getattr(world, "contact", None)
        self.goal = (float(goal[0]), float(goal[1]))
        self.position = (float(start[0]), float(start[1]))   # true position
        self.belief = self.position                           # what the planner is told
        self.noise = noise
        self.drift = noise is not None and odometry
        self.sensing_noise = noise if sensing else None
        if goal_tolerance is None:
            goal_tolerance = NOISY_GOAL_TOLERANCE if self.drift else DEFAULT_GOAL_TOLERANCE
        self.tolerance = goal_tolerance
        self.speed = speed
        self.trajectory = [self.position]
        self.times = [0.0]
        self.believed = [self.position] if self.drift else None
        self.length = 0.0
        self.time = 0.0
        self.steps = 0
        self.status: Status | None = None
        self.message = ""
        self.events: list[Event] = []

    def observe(self, sensor: RangeSensor) -> Observation:
        """What ``sensor`` sees from the true position, told the believed one."""
        return sensor.observe(self.world, self.position, self.goal, self.time, self.steps,
                              self.belief if self.drift else None, self.sensing_noise)

    def arrived(self) -> bool:
        """The goal test: True (and ``status`` set) when the robot believes it is at the goal."""
        here = self.belief if self.drift else self.position
        g = self.goal
        if math.hypot(g[0] - here[0], g[1] - here[1]) > (_DRIFT_EPS if self.drift
                                                         else self.tolerance):
            return False
        off = math.hypot(g[0] - self.position[0], g[1] - self.position[1])
        if not self.drift or off <= self.tolerance:
            self.status, self.message = Status.REACHED, ""
        else:
            self.status = Status.LOST
            self.message = f"the robot believes it is at the goal but is {off:.3f} m from it"
        return True

    def wait(self, duration: float) -> bool:
        """Stay in place for ``duration`` seconds; False (and ``collision``) if hit meanwhile."""
        pos = self.position
        t_end = self.time + duration
        if self.contact is not None and self.world.collides(pos, pos, self.time, t_end):
            self._collide(pos, pos, t_end)
            return False
        self.time = t_end
        self.steps += 1
        self.trajectory.append(pos)
        self.times.append(t_end)
        if self.believed is not None:           # kept under drift only
            self.believed.append(self.belief)
        return True

    def move(self, target: Point) -> bool:
        """Move towards the commanded ``target``; False (and ``collision``) if the move touches.

        Under drift the true displacement is the noise model's distortion of
        the commanded one, and the believed position becomes ``target``.
        """
        pos = self.position
        if self.drift and self.noise is not None:
            dx, dy = self.noise.move(target[0] - self.belief[0], target[1] - self.belief[1])
            true_target = (pos[0] + dx, pos[1] + dy)
        else:
            true_target = target
        seg = math.hypot(true_target[0] - pos[0], true_target[1] - pos[1])
        t_end = self.time + seg / self.speed
        if self.world.collides(pos, true_target, self.time, t_end):
            self._collide(pos, true_target, t_end)
            return False
        self.length += seg
        self.time = t_end
        self.position = true_target
        self.trajectory.append(true_target)
        self.times.append(t_end)
        self.belief = target                    # without drift, the true position
        if self.believed is not None:
            self.believed.append(target)
        self.steps += 1
        return True

    def stop(self, status: Status, message: str, event: str | None = None) -> None:
        """End the episode with ``status``; ``event`` also records it at the robot's position."""
        self.status, self.message = status, message
        if event is not None:
            self.events.append(Event(event, self.position, self.steps, message))

    def _collide(self, a: Point, b: Point, t_end: float) -> None:
        hit = self.contact(a, b, self.time, t_end) if self.contact is not None else None
        if hit is not None:
            i, when = hit
            message = (f"moving obstacle {i} meets the robot at t = {when:.3f} s on the move "
                       f"from ({a[0]:.6g}, {a[1]:.6g}) to ({b[0]:.6g}, {b[1]:.6g})")
            self.events.append(Event("collision", a, self.steps,
                                     f"dynamic_obstacles[{i}] at t={when:.3f}"))
        else:
            message = (f"move from ({a[0]:.6g}, {a[1]:.6g}) to ({b[0]:.6g}, {b[1]:.6g}) "
                       "touches an obstacle")
            self.events.append(Event("collision", b, self.steps, message))
        self.status, self.message = Status.COLLISION, message
