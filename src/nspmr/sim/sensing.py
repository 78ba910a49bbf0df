"""Sensing: turn the world into an :class:`~nspmr.core.observation.Observation`."""

from __future__ import annotations

import math

import numpy as np

from nspmr.core.observation import Observation, Point, SensorConfig
from nspmr.sim.noise import NoiseModel
from nspmr.world.polygon import World


class RangeSensor:
    """A ring of range rays plus one ray towards the goal (see :class:`Observation`)."""

    def __init__(self, config: SensorConfig) -> None:
        self.config = config
        self.angles = config.angles()
        self.angles.setflags(write=False)
        n = config.rays
        # the last slot is the goal ray, rewritten every step
        self._dx = np.empty(n + 1)
        self._dy = np.empty(n + 1)
        self._dx[:n] = np.cos(self.angles)
        self._dy[:n] = np.sin(self.angles)
        # exact axis directions keep lattice rays exactly on the lattice
        self._dx[:n][np.abs(self._dx[:n]) < 1e-15] = 0.0
        self._dy[:n][np.abs(self._dy[:n]) < 1e-15] = 0.0

    def directions(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the unit ray directions (x and y parts); the last slot is the goal ray's."""
        return self._dx.copy(), self._dy.copy()

    def observe(self, world: World, position: Point, goal: Point, t: float = 0.0,
                step: int = 0, believed: Point | None = None,
                noise: NoiseModel | None = None) -> Observation:
        """Sense from the true ``position``; the planner is told ``believed`` (default: the same).

        With odometry drift the two differ: the rays leave the true position,
        and the goal ray points where the robot *believes* the goal lies.
        """
        n = self.config.rays
        here = position if believed is None else believed
        gx, gy = goal[0] - here[0], goal[1] - here[1]
        gd = math.hypot(gx, gy)
        if gd > 0.0:
            self._dx[n] = gx / gd
            self._dy[n] = gy / gd
        else:
            self._dx[n], self._dy[n] = 1.0, 0.0
        r = world.ray_distances(position, self._dx, self._dy, self.config.range, t)
        if noise is not None:
            r = noise.ranges(r, self.config.range)
        return Observation(position=here, goal=goal, angles=self.angles, ranges=r[:n],
                           max_range=self.config.range, goal_range=float(r[n]),
                           time=t, step=step)
