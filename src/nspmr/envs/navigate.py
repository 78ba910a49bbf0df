"""``nspmr/Navigate-v0``: a Gymnasium environment over nspmr's worlds, sensors and collision checks.

The robot is a point in an unknown 2D world, as for every nspmr planner.  It
sees what a planner sees (:class:`~nspmr.core.observation.Observation`): a
ring of range rays and the goal's distance and bearing, never the map.

Observation (a ``Dict``, every value ``float64``: ``docs/gym.md`` says why)
    ``ranges``: ``Box(0, d, (rays,))``, the free distance along ray ``i`` at
    angle ``2 pi i / rays`` (0 = east, counter-clockwise), capped at the
    sensor range ``d`` (``d`` means nothing seen); ``goal``: ``Box([0, 0],
    [D, 2 pi])``, the goal's distance (m) and bearing (rad, Eq. 2 of the
    paper: ``atan2`` in ``[0, 2 pi)``); ``goal_range``: ``Box(0, d, (1,))``,
    one more ray cast towards the goal, as every planner of the package gets
    it.  Bearings are in the world frame (the robot has no heading).  ``D`` is
    the start-goal distance plus ``max_steps`` moves (infinite for a suite).

Actions
    ``action_type="lattice"`` (default): ``Discrete(8)``; action ``k`` moves
    delta/2 (delta/sqrt(2) diagonally) in direction ``k * 45 deg`` (``k = 0``
    east, ``2`` north), NSPMR's Table 1 moves on its lattice of pitch delta/2
    anchored at the start (Table 1's compass bearing is ``90 deg - 45 k``).
    ``"heading"``: ``Box(-1, 1, (1,))``, a move of delta/2 along the heading
    ``a * pi``.  ``"move"``: ``Box(-1, 1, (2,))``, a move by ``(u, v) *
    max_move`` (default: the sensor range, the furthest a ray can vouch for),
    the free-form moves of :class:`~nspmr.envs.policy.PlannerPolicy`.  As
    NSPMR does, the env makes the final straight move onto the goal, whatever
    the action, when the goal is within one move and the ray towards it is free.

Episode end
    ``terminated`` when the robot reaches the goal, collides (the move that
    would touch an obstacle is not made) or, with odometry noise, believes it
    is at the goal while it is not (``lost``).  ``truncated`` after
    :data:`~nspmr.envs.MAX_EPISODE_STEPS` moves (the ``TimeLimit`` of
    ``gymnasium.make``; ``docs/gym.md`` says how it was chosen), or after the
    env's own ``max_steps`` (default :func:`nspmr.default_max_steps`, far
    longer).  ``info["status"]`` says which, in the words of
    :class:`~nspmr.core.status.Status` (``"running"`` under ``TimeLimit``).
    The step that ends an episode adds the reference optimum to ``info``
    (``optimal_length``, ``optimum_note``, ``length_over_optimum``:
    :mod:`nspmr.envs.optimum_info`), computed then, once per world.

Reward
    ``-length`` of each move in metres, plus ``reach_reward`` (default 100) on
    reaching the goal, minus ``collision_penalty`` (default 100) on a collision.

Seeding and rendering
    ``reset(seed=...)`` seeds the noise of the episode and, for
    ``scenario="suite:KIND"``, the generated world (without noise, every
    episode of a fixed scenario is the same).  ``render_mode="rgb_array"``
    returns a ``uint8`` RGB frame (:class:`~nspmr.envs.render.Raster`),
    ``"human"`` shows it in a matplotlib window.

Motion, sensing and collision checks are the simulator's own
(:class:`~nspmr.sim.sensing.RangeSensor`, the world's ``collides`` over the
move's time, :class:`~nspmr.sim.noise.NoiseModel`), so a policy meets the
same worlds as :func:`nspmr.simulate`.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from nspmr.api import default_max_steps, load_scenario
from nspmr.core import checks
from nspmr.core.errors import InputError
from nspmr.core.limits import MAX_RAYS, MAX_SENSOR_RANGE, MAX_STEPS, OPTIMUM_BUDGET_S
from nspmr.core.observation import SensorConfig
from nspmr.core.status import Status
from nspmr.envs.optimum_info import optimum_keys, reference_optimum
from nspmr.planners.nspmr.planner import DI, DJ
from nspmr.scenarios.generate import SUITES
from nspmr.scenarios.spec import Scenario
from nspmr.scenarios.validate import check_built
from nspmr.sim.episode import Episode
from nspmr.sim.noise import Noise, NoiseModel, parse_noise
from nspmr.sim.sensing import RangeSensor
from nspmr.sim.simulator import DEFAULT_GOAL_TOLERANCE, NOISY_GOAL_TOLERANCE

if TYPE_CHECKING:                               # drawn only when rendering: imported there
    from matplotlib.figure import Figure
    from matplotlib.image import AxesImage

    from nspmr.envs.render import Raster
    from nspmr.evaluation.optimum import ShortestPath

ACTION_TYPES = ("lattice", "heading", "move")
_EPS = 1e-9
#: the source named by the env's errors
SOURCE = "NavigateEnv"
#: the largest magnitude of a reward term (reach_reward, collision_penalty)
MAX_REWARD = 1e12


def _check_args(*, action_type, render_mode, max_steps, sensor_range, rays, step,
                goal_tolerance, reach_reward, collision_penalty, max_move,
                render_size, optimum_budget) -> tuple[int, int]:
    """Every argument checked like the command line's flags: :class:`InputError` naming it.

    Returns the frame's size, ``(width, height)``.
    """
    if action_type not in ACTION_TYPES:
        raise InputError(SOURCE, "action_type", f"must be one of {', '.join(ACTION_TYPES)}, "
                         f"got {checks.echo(action_type)}")
    modes = NavigateEnv.metadata["render_modes"]
    if render_mode is not None and render_mode not in modes:
        raise InputError(SOURCE, "render_mode", f"must be one of {', '.join(modes)} or None, "
                         f"got {checks.echo(render_mode)}")
    if max_steps is not None:
        checks.integer(max_steps, SOURCE, "max_steps", lo=1, hi=MAX_STEPS, error=InputError)
    if rays is not None:
        checks.integer(rays, SOURCE, "rays", lo=1, hi=MAX_RAYS, error=InputError)
    for key, v in (("sensor_range", sensor_range), ("step", step),
                   ("goal_tolerance", goal_tolerance), ("optimum_budget", optimum_budget)):
        if v is not None:
            checks.number(v, SOURCE, key, lo=0.0, lo_open=True, hi=MAX_SENSOR_RANGE,
                          error=InputError)
    for key, v in (("reach_reward", reach_reward), ("collision_penalty", collision_penalty)):
        checks.number(v, SOURCE, key, lo=-MAX_REWARD, hi=MAX_REWARD, error=InputError)
    if max_move is not None:
        checks.number(max_move, SOURCE, "max_move", lo=0.0, lo_open=True,
                      hi=MAX_SENSOR_RANGE, error=InputError)
    size = (render_size, render_size) if isinstance(render_size, int) else render_size
    if not (isinstance(size, (tuple, list)) and len(size) == 2 and all(
            isinstance(v, int) and not isinstance(v, bool) and 16 <= v <= 4096
            for v in size)):
        raise InputError(SOURCE, "render_size", "must be a number of pixels (16 to 4096) "
                         f"or (width, height), got {checks.echo(render_size)}")
    return (size[0], size[1])


def _first_scenario(scenario: str | os.PathLike | Scenario,
                    load: dict[str, Any]) -> tuple[Scenario, str | None]:
    """The scenario of the first episode, and the suite that makes a world per reset (or None)."""
    if isinstance(scenario, Scenario):
        check_built(scenario, SOURCE)
        return scenario, None
    if isinstance(scenario, str) and scenario.startswith("suite:"):
        kind = scenario.split(":", 1)[1]
        if kind not in SUITES:
            raise InputError(SOURCE, "scenario", f"unknown suite {kind!r} (suites: "
                             f"{', '.join(SUITES)})")
        return SUITES[kind](0), kind
    return load_scenario(scenario, **load), None


def _noise_arg(noise: Noise | dict | str | None) -> Noise | None:
    """The ``noise`` argument as a :class:`~nspmr.sim.noise.Noise` (None: the scenario's)."""
    if isinstance(noise, (str, dict)):
        return parse_noise(noise, "noise", "noise")
    if noise is not None and not isinstance(noise, Noise):
        raise InputError(SOURCE, "noise", "expected None, an nspmr Noise, a dict or a "
                         f"text like 'range_sigma=0.05', got {checks.echo(noise)}")
    return noise


def move_target(at: tuple[float, float], u: float, v: float,
                max_move: float) -> tuple[float, float]:
    """Where the move action ``(u, v)`` leads from ``at`` (the env's and the policy's arithmetic)."""
    return (at[0] + u * max_move, at[1] + v * max_move)


class NavigateEnv(gym.Env):
    """Reach the goal in an unknown world from range readings; see the module docstring."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(self, scenario: str | os.PathLike | Scenario = "paper-1", *,
                 action_type: str = "lattice", max_steps: int | None = None,
                 sensor_range: float | None = None, rays: int | None = None,
                 step: float | None = None, noise: Noise | dict | str | None = None,
                 goal_tolerance: float | None = None, reach_reward: float = 100.0,
                 collision_penalty: float = 100.0, render_mode: str | None = None,
                 max_move: float | None = None, render_size: int | tuple[int, int] = 256,
                 optimum_budget: float | None = None, **load: Any) -> None:
        """``scenario``: a built-in name, a scenario YAML, a map file (with the
        :func:`nspmr.load_scenario` keywords ``start``, ``goal``, ``scen``,
        ``row``, ``resolution``), a :class:`~nspmr.Scenario`, or
        ``"suite:KIND"`` for a fresh generated world at every reset.
        ``max_move``: the length of a move action of 1 (``action_type="move"``;
        default: the sensor range).  ``render_size``: the frame's pixels, one
        number for a square or ``(width, height)``.  ``optimum_budget``: the
        seconds the reference optimum of the episode's final ``info`` may take
        (default ``OPTIMUM_BUDGET_S``, as ``nspmr run``'s;
        :mod:`nspmr.envs.optimum_info`).

        Every argument is checked like the command line's flags: a bad one
        raises :class:`~nspmr.InputError` naming it."""
        self.render_size = _check_args(
            action_type=action_type, render_mode=render_mode, max_steps=max_steps,
            sensor_range=sensor_range, rays=rays, step=step, goal_tolerance=goal_tolerance,
            reach_reward=reach_reward, collision_penalty=collision_penalty, max_move=max_move,
            render_size=render_size, optimum_budget=optimum_budget)
        self.optimum_budget = OPTIMUM_BUDGET_S if optimum_budget is None else float(optimum_budget)
        self.episode = 0                        # resets so far (a PlannerPolicy follows it)
        self.action_type = action_type
        self.render_mode = render_mode
        self.reach_reward = float(reach_reward)
        self.collision_penalty = float(collision_penalty)
        self._max_steps = None if max_steps is None else int(max_steps)
        self._max_move = None if max_move is None else float(max_move)
        self._overrides = {"step": step, "sensor_range": sensor_range}
        first, self._suite = _first_scenario(scenario, load)
        self._noise = _noise_arg(noise)
        self._tolerance = None if goal_tolerance is None else float(goal_tolerance)
        self._set_scenario(first)
        n = int(rays) if rays is not None else (first.sensor_rays or 8)
        self.sensor_config = SensorConfig(rays=n, range=float(self.scenario.sensor_range))
        self.sensor = RangeSensor(self.sensor_config)
        if self._suite is None:
            # a true bound: the robot cannot get further than max_steps moves away
            far = (math.dist(first.start, first.goal) + self.max_steps * self.reach) * 1.01
        else:
            far = np.inf                        # worlds change at every reset
        d = self.sensor_config.range
        self.observation_space = spaces.Dict({
            "ranges": spaces.Box(0.0, d, (n,), np.float64),
            "goal": spaces.Box(np.array([0.0, 0.0]), np.array([far, 2.0 * math.pi]),
                               (2,), np.float64),
            "goal_range": spaces.Box(0.0, d, (1,), np.float64),
        })
        if action_type == "lattice":
            self.action_space = spaces.Discrete(8)
        else:
            dim = 1 if action_type == "heading" else 2
            self.action_space = spaces.Box(-1.0, 1.0, (dim,), np.float64)
        self._raster: Raster | None = None
        self._window: tuple[Figure, AxesImage] | None = None
        self._done = True

    # -- the world of an episode ------------------------------------------------

    def _set_scenario(self, scen: Scenario) -> None:
        scen = scen.with_overrides(**self._overrides)
        self.scenario = scen
        self.world = scen.world()
        self.pitch = scen.robot.step / 2.0
        self.max_steps = self._max_steps or default_max_steps(scen)
        noise = scen.noise if self._noise is None else self._noise
        self.noise = noise
        drift = noise.active and noise.odometry
        tol = self._tolerance
        self.goal_tolerance = tol if tol is not None else (
            NOISY_GOAL_TOLERANCE if drift else DEFAULT_GOAL_TOLERANCE)
        self.reach = (self.pitch if self.action_type == "heading"
                      else self.pitch * math.sqrt(2.0))
        self.max_move = float(self._max_move or scen.sensor_range)
        self._raster = None
        self._optimum: ShortestPath | None = None     # computed when an episode ends

    def optimum(self) -> ShortestPath:
        """The reference optimum of the current world, start, goal and robot radius.

        Computed (within ``optimum_budget`` seconds, never raising) the first
        time an episode of this world ends, then cached: every episode of a
        fixed scenario shares it; a suite's new world at each reset gets its own.

        Returns
        -------
        ShortestPath
            :func:`nspmr.evaluation.optimum.shortest_path`'s answer, the
            denominator of ``info["length_over_optimum"]``.
        """
        if self._optimum is None:
            self._optimum = reference_optimum(self.scenario, self.optimum_budget)
        return self._optimum

    # -- the Gymnasium interface ------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if self._suite is not None:
            self._set_scenario(SUITES[self._suite](int(self.np_random.integers(2**31))))
        noise = self.noise
        self._model = (NoiseModel(replace(noise, seed=int(self.np_random.integers(2**31))))
                       if noise.active else None)
        self._drift = noise.active and noise.odometry
        s = self.scenario
        self.start = (float(s.start[0]), float(s.start[1]))
        self.goal = (float(s.goal[0]), float(s.goal[1]))
        self.node = (0, 0)
        # the run's state and its step rules: the simulator's own (nspmr.sim.episode)
        self._ep = Episode(self.world, self.start, self.goal, s.robot.speed, self.goal_tolerance,
                           self._model, noise.odometry, noise.sensing)
        self.steps = 0
        self.status: Status | None = None
        self._done = False
        self.episode += 1
        if self._raster is not None:
            self._raster.reset()
        obs = self._observe()
        if self.render_mode == "human":
            self.render()
        return obs, self._info()

    def step(self, action):
        if self._done:
            raise RuntimeError("the episode has ended: call reset()")
        last = self._last
        dist = last.goal_distance
        if dist <= self.reach + _EPS and last.goal_range > dist + _EPS:
            target = self.goal                  # the final straight move, as NSPMR makes it
            final = True
        else:
            final = False
            target = self._target(action)
        ep = self._ep
        before = ep.length
        reward = 0.0
        terminated = False
        self.steps += 1
        if not ep.move(target):                 # drift, the move and its collision check
            self.status = Status.COLLISION
            reward -= self.collision_penalty
            terminated = True
        else:
            reward -= ep.length - before
            if not final and self.action_type == "lattice":
                self.node = (self.node[0] + DI[int(action)], self.node[1] + DJ[int(action)])
            if ep.arrived():                    # the goal test: reached, or lost under drift
                self.status = ep.status
                if ep.status is Status.REACHED:
                    reward += self.reach_reward
                terminated = True
        truncated = not terminated and self.steps >= self.max_steps
        if truncated:
            self.status = Status.STEP_LIMIT
        self._done = terminated or truncated
        obs = self._observe()
        if self.render_mode == "human":
            self.render()
        info = self._info()
        if self._done:                          # the only time the optimum is computed
            info.update(optimum_keys(self.optimum(), info["status"], info["path_length"]))
        return obs, reward, terminated, truncated, info

    def _target(self, action) -> tuple[float, float]:
        if self.action_type == "lattice":
            if not self.action_space.contains(action):
                raise ValueError(f"a lattice action is an integer 0..7, got {action!r}")
            k = int(action)
            i, j = self.node[0] + DI[k], self.node[1] + DJ[k]
            # from the start, never accumulated: the lattice stays exact (as NSPMR's)
            return (self.start[0] + self.pitch * i, self.start[1] + self.pitch * j)
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        b = self.belief
        if self.action_type == "move":
            if a.shape != (2,) or not np.isfinite(a).all():
                raise ValueError(f"a move action is two numbers in [-1, 1], got {action!r}")
            u, v = np.clip(a, -1.0, 1.0)
            return move_target(b, float(u), float(v), self.max_move)
        if a.shape != (1,) or not np.isfinite(a[0]):
            raise ValueError(f"a heading action is one number in [-1, 1], got {action!r}")
        heading = float(np.clip(a[0], -1.0, 1.0)) * math.pi
        return (b[0] + self.pitch * math.cos(heading), b[1] + self.pitch * math.sin(heading))

    # the episode's state, read (and, for tests and teleports, set) through the env
    position = property(lambda self: self._ep.position,
                        lambda self, v: setattr(self._ep, "position", v))
    belief = property(lambda self: self._ep.belief,
                      lambda self, v: setattr(self._ep, "belief", v))
    trajectory = property(lambda self: self._ep.trajectory)
    time = property(lambda self: self._ep.time)
    path_length = property(lambda self: self._ep.length)

    def _observe(self) -> dict:
        obs = self._ep.observe(self.sensor)
        self._last = obs
        return {"ranges": np.asarray(obs.ranges, dtype=np.float64).copy(),
                "goal": np.array([obs.goal_distance, obs.goal_bearing], dtype=np.float64),
                "goal_range": np.array([obs.goal_range], dtype=np.float64)}

    def _info(self) -> dict:
        return {"position": self.belief, "true_position": self.position, "goal": self.goal,
                "status": self.status.value if self.status else "running",
                "path_length": self.path_length, "steps": self.steps, "time": self.time}

    # -- rendering --------------------------------------------------------------

    def _frame(self) -> np.ndarray:
        from nspmr.envs.render import Raster

        if self._raster is None:
            self._raster = Raster(self.scenario, *self.render_size)
        obs = self._last
        return self._raster.frame(self.trajectory, self.position, self.time, obs.angles,
                                  np.asarray(obs.ranges, dtype=np.float64))

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() without a render_mode: pass render_mode='rgb_array' "
                            "or 'human' to gymnasium.make")
            return None
        frame = self._frame()
        if self.render_mode == "rgb_array":
            return frame
        import matplotlib.pyplot as plt

        if self._window is None or not plt.fignum_exists(self._window[0].number):
            fig = plt.figure("nspmr/Navigate-v0")
            ax = fig.add_axes((0, 0, 1, 1))
            ax.set_axis_off()
            self._window = (fig, ax.imshow(frame))
        else:
            self._window[1].set_data(frame)
        plt.pause(1.0 / self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._window is not None:
            import matplotlib.pyplot as plt

            plt.close(self._window[0])
            self._window = None
        self._raster = None
