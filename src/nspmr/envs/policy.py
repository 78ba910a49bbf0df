"""Any registered planner as a Gymnasium policy: ``action = policy(obs)``.

:class:`PlannerPolicy` is the adapter between ``nspmr/Navigate-v0``'s
observation (ranges, the goal's distance and bearing, the free range towards
the goal) and a planner's :class:`~nspmr.core.observation.Observation`, and
between the planner's answer (a point to move to) and the env's action.  The
planner still sees observations only: the policy keeps the robot's position
the way a robot's odometry does, from the moves it commanded, in a frame
anchored at the episode's start (the env's ``belief`` is the same sum, so the
two agree exactly), and takes the goal's place from the first observation.

With lattice actions (the env's default) the planner must move on the env's
lattice, one move of delta/2 (or delta/sqrt(2) diagonally) at a time, as
NSPMR and D* Lite do: NSPMR through the policy then takes
:func:`nspmr.simulate`'s path, point for point.  Move actions
(``action_type="move"``) take any planner: a move longer than the env's
``max_move`` is made in equal pieces before the planner is asked again.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from nspmr.core.actions import Action
from nspmr.core.errors import NspmrError
from nspmr.core.observation import Observation, SensorConfig
from nspmr.planners.nspmr import DI, DJ
from nspmr.planners.registry import PlannerConfig, make_planner

_TOL = 1e-9


class PlannerStopped(NspmrError):
    """The planner ended the episode itself: a verdict (``unreachable``) or a stop (``gave_up``).

    The env has no action for this; the policy raises instead of inventing a
    move.  ``status`` is ``"unreachable"`` or ``"gave_up"``, ``reason`` the
    planner's words.
    """

    def __init__(self, status: str, reason: str) -> None:
        super().__init__(f"the planner stopped ({status}): {reason}")
        self.status = status
        self.reason = reason


class PlannerPolicy:
    """A registered planner as ``policy(obs) -> action`` for ``nspmr/Navigate-v0``.

    Parameters
    ----------
    planner : str or PlannerConfig
        A registered name (``"nspmr"``), a ``NAME:KEY=VALUE`` text
        (``"nspmr:forget_after=5"``) or a :class:`~nspmr.PlannerConfig`.
    env : gymnasium.Env
        The environment the policy acts in (wrapped or not).  The planner takes
        the env's step, sensor range and number of rays, and is reset whenever
        the env is (the policy watches the env's episode counter).
    **options
        Further planner options (the text's or config's own win).

    Raises
    ------
    ValueError
        If the env's action type cannot express the planner's moves
        (``"heading"``), or the planner cannot use the env's sensor (NSPMR
        needs exactly 8 rays).
    nspmr.OptionError
        For an unknown planner or option.

    Examples
    --------
    >>> import gymnasium as gym, nspmr.envs
    >>> env = gym.make("nspmr/Navigate-v0", scenario="paper-1")
    >>> policy = nspmr.envs.PlannerPolicy("nspmr", env)
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = env.step(policy(obs))
    """

    def __init__(self, planner: str | PlannerConfig, env: Any, **options: Any) -> None:
        u = env.unwrapped
        if u.action_type == "heading":
            raise ValueError("a planner's moves are points, which heading actions (delta/2 "
                             "along a heading) cannot make: make the env with "
                             "action_type='lattice' (NSPMR, D* Lite) or 'move' (any planner)")
        self.env = u
        cfg = u.sensor_config
        opts = {"step": u.scenario.robot.step, "sensor_range": cfg.range, "rays": cfg.rays,
                **options}
        self.planner = make_planner(planner, **opts)
        own = self.planner.sensor()
        if own.rays != cfg.rays or not math.isclose(own.range, cfg.range, rel_tol=1e-5):
            raise ValueError(f"{self.planner.name} senses with {own.rays} rays of "
                             f"{own.range:g} m, the env with {cfg.rays} of {cfg.range:g} m: "
                             f"make the env with rays={own.rays}, sensor_range={own.range:g}")
        self.sensor = SensorConfig(rays=cfg.rays, range=cfg.range)
        self.angles = self.sensor.angles()
        self._episode = None

    def reset(self, obs: dict) -> None:
        """Start a new episode at ``obs`` (done by itself when the env was reset)."""
        u = self.env
        d, b = float(obs["goal"][0]), float(obs["goal"][1])
        self.start = (0.0, 0.0)                     # the policy's frame: the start at 0
        self.goal = (d * math.cos(b), d * math.sin(b))
        self.position = self.start
        self.node = (0, 0)
        self.pitch = u.pitch
        self.time = 0.0
        self.steps = 0
        self.pending: list[tuple[float, float]] = []  # pieces of a long move still to make
        self.planner.reset(self.start, self.goal)
        self._episode = u.episode

    def __call__(self, obs: dict):
        """The env action for ``obs``: the planner's next move in the env's terms.

        Raises
        ------
        PlannerStopped
            When the planner declares the goal unreachable or gives up.
        ValueError
            When the planner asks for something the env cannot do: a wait, or
            (lattice actions) a move off the lattice.
        """
        if self._episode != self.env.episode:
            self.reset(obs)
        if not self.pending:
            self._ask(obs)
        target = self.pending.pop(0)
        return self._action(target)

    # -- the planner's side ------------------------------------------------------

    def _ask(self, obs: dict) -> None:
        o = Observation(position=self.position, goal=self.goal, angles=self.angles,
                        ranges=np.asarray(obs["ranges"], dtype=np.float64),
                        max_range=self.sensor.range,
                        goal_range=float(np.asarray(obs["goal_range"]).reshape(-1)[0]),
                        time=self.time, step=self.steps)
        action = self.planner.act(o)
        if not isinstance(action, Action):
            raise ValueError(f"{self.planner.name} answered {action!r:.80}, not an Action")
        if action.unreachable:
            raise PlannerStopped("unreachable", action.reason)
        if action.gave_up:
            raise PlannerStopped("gave_up", action.reason)
        if action.wait:
            raise ValueError(f"{self.planner.name} asked to wait {action.wait:g} s: the env "
                             "has no wait action")
        if action.target is None:
            raise ValueError(f"{self.planner.name} answered an Action with no target")
        tx, ty = float(action.target[0]), float(action.target[1])
        x, y = self.position
        if self.env.action_type == "lattice":
            self.pending = [(tx, ty)]
            return
        pieces = max(1, math.ceil(math.hypot(tx - x, ty - y) / self.env.max_move - _TOL))
        self.pending = [(x + (tx - x) * k / pieces, y + (ty - y) * k / pieces)
                        for k in range(1, pieces)] + [(tx, ty)]

    # -- the env's side ----------------------------------------------------------

    def _action(self, target: tuple[float, float]):
        from nspmr.envs.navigate import move_target

        u = self.env
        x, y = self.position
        dx, dy = target[0] - x, target[1] - y
        if u.action_type == "lattice":
            k = self._direction(dx, dy, target)
            if k is None:                # the final move onto the goal: the env makes it
                self._advance(target)
                return np.int64(self._nearest(dx, dy))
            self.node = (self.node[0] + DI[k], self.node[1] + DJ[k])
            # as the env does: from the start, never accumulated
            self._advance((self.start[0] + self.pitch * self.node[0],
                           self.start[1] + self.pitch * self.node[1]))
            return np.int64(k)
        m = u.max_move
        a = np.clip(np.array([dx / m, dy / m], dtype=np.float64), -1.0, 1.0)
        self._advance(move_target(self.position, float(a[0]), float(a[1]), m))
        return a

    def _direction(self, dx: float, dy: float, target) -> int | None:
        """The lattice direction of a move, None for the final move onto the goal."""
        for k in range(8):
            if (abs(dx - DI[k] * self.pitch) <= _TOL * max(1.0, self.pitch)
                    and abs(dy - DJ[k] * self.pitch) <= _TOL * max(1.0, self.pitch)):
                return k
        if math.dist(target, self.goal) <= _TOL and math.hypot(dx, dy) <= self.env.reach + _TOL:
            return None
        raise ValueError(f"{self.planner.name} moved by ({dx:.6g}, {dy:.6g}), not a lattice "
                         f"move of {self.pitch:g} m: make the env with action_type='move'")

    @staticmethod
    def _nearest(dx: float, dy: float) -> int:
        return int(round(math.atan2(dy, dx) / (math.pi / 4))) % 8

    def _advance(self, to: tuple[float, float]) -> None:
        x, y = self.position
        self.time += math.hypot(to[0] - x, to[1] - y) / self.env.scenario.robot.speed
        self.position = to
        self.steps += 1
