"""The reference optimum in an episode's final ``info``: length ÷ optimum, as the bench reports it.

Every consumer of nspmr takes the denominator of length ÷ optimum from
:func:`nspmr.evaluation.optimum.shortest_path` (issue 19): ``run``, ``compare``,
``bench``, the reports and the Gym env.  The env computes it lazily, once per
world (:meth:`~nspmr.envs.navigate.NavigateEnv.optimum`), only when an episode
ends, so a learning loop's ``step`` stays as cheap as without it, and it never
raises there: an optimum that is not computed (past its budget, or any failure
of the computation) is ``None`` with the reason.

The keys, named as the bench database's ``runs`` columns and ``nspmr run
--json`` name them (:data:`KEYS`):

``optimal_length``
    The optimum's length in metres for the episode's world, start, goal and
    robot radius; ``None`` when it was not computed or the goal cannot be
    reached.
``optimum_note``
    Why the optimum was not computed; ``None`` when it was (then
    ``optimal_length`` ``None`` means the goal cannot be reached).
``length_over_optimum``
    The episode's ``path_length`` ÷ ``optimal_length`` when the robot reached
    the goal and the optimum is positive, else ``None``.

``TimeLimit`` (which ``gym.make`` adds) truncates an episode the env itself
does not see end, so ``gym.make`` also wraps the env in :class:`OptimumInfo`
outside the ``TimeLimit`` (the registration's ``additional_wrappers``): it adds
the keys to the step that ends the episode when the env has not.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import gymnasium as gym

from nspmr.core.status import Status
from nspmr.evaluation.optimum import (
    ANY_ANGLE,
    VISIBILITY_GRAPH,
    ShortestPath,
    not_computed,
    shortest_path,
)

if TYPE_CHECKING:
    from nspmr.scenarios.spec import Scenario

#: the keys an episode's final ``info`` carries (see the module docstring)
KEYS = ("optimal_length", "optimum_note", "length_over_optimum")


def reference_optimum(scenario: Scenario, budget: float) -> ShortestPath:
    """The scenario's reference optimum within ``budget`` seconds, never raising.

    Parameters
    ----------
    scenario : Scenario
        The episode's world, start, goal and robot (its radius grows the obstacles).
    budget : float
        Wall-clock seconds the computation may take.

    Returns
    -------
    ShortestPath
        :func:`~nspmr.evaluation.optimum.shortest_path`'s answer, or one not
        computed whose reason names the failure, since an episode's ``step``
        must not raise for its statistics.
    """
    try:
        return shortest_path(scenario, budget)
    except Exception as e:                      # the step's statistics must not end the loop
        method = ANY_ANGLE if scenario.grid is not None else VISIBILITY_GRAPH
        return not_computed(f"the optimum failed: {type(e).__name__}: {e}", method)


def optimum_keys(opt: ShortestPath, status: str, path_length: float) -> dict[str, Any]:
    """The :data:`KEYS` of an ended episode.

    Parameters
    ----------
    opt : ShortestPath
        The episode's reference optimum.
    status : str
        The episode's status (``info["status"]``).
    path_length : float
        The episode's path length (m).

    Returns
    -------
    dict
        ``optimal_length``, ``optimum_note``, ``length_over_optimum`` (see the module docstring).
    """
    reached = status == Status.REACHED.value
    ratio = (opt.ratio(path_length) if reached and opt.reachable and opt.length > 0
             else None)
    return {"optimal_length": opt.length if opt.reachable else None,
            "optimum_note": None if opt.computed else opt.reason,
            "length_over_optimum": ratio}


class OptimumInfo(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Adds the optimum's :data:`KEYS` to the step that ends an episode, whoever ended it.

    ``gym.make("nspmr/Navigate-v0")`` puts it outside the ``TimeLimit``, so an
    episode truncated there carries the keys too.  Wrapping by hand:
    ``OptimumInfo(TimeLimit(NavigateEnv(...), n))``.
    """

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.Wrapper.__init__(self, env)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if (terminated or truncated) and "optimal_length" not in info:
            u: Any = self.env.unwrapped         # a NavigateEnv (its optimum is cached there)
            info = {**info, **optimum_keys(u.optimum(), info.get("status", ""),
                                           info.get("path_length", 0.0))}
        return obs, reward, terminated, truncated, info
