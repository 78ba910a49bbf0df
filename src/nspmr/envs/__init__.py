"""Gymnasium environments over nspmr's worlds (the ``[gym]`` extra).

Importing this package registers ``nspmr/Navigate-v0``
(:class:`~nspmr.envs.navigate.NavigateEnv`) with a ``TimeLimit`` of
:data:`MAX_EPISODE_STEPS` moves (and :class:`~nspmr.envs.optimum_info.OptimumInfo`
outside it, so that every episode's last ``info`` carries the reference optimum)::

    import gymnasium as gym
    import nspmr.envs

    gym.register_envs(nspmr.envs)        # keeps the import; registration is done
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1")
    policy = nspmr.envs.PlannerPolicy("nspmr", env)     # any planner as a policy

``gym.make("nspmr.envs:nspmr/Navigate-v0", ...)`` imports it by itself.
Without Gymnasium the import raises an ``ImportError`` that names the extra.
"""

from __future__ import annotations

try:
    import gymnasium
except ModuleNotFoundError as e:          # pragma: no cover - exercised in a test by hiding it
    if e.name != "gymnasium":
        raise
    raise ImportError("nspmr.envs needs Gymnasium, which is not installed: "
                      "pip install 'nspmr[gym]'") from None

from nspmr.envs.navigate import NavigateEnv
from nspmr.envs.optimum_info import OptimumInfo
from nspmr.envs.policy import PlannerPolicy, PlannerStopped

ENV_ID = "nspmr/Navigate-v0"

#: The ``TimeLimit`` the env is registered with, in moves of delta/2.  Long enough
#: for a planner of the package that knows where it is going (D* Lite's 1,892
#: moves on ``office``, the longest built-in scenario) with room to spare, eight
#: times the longest straight start-goal line of a built-in scenario (618 moves),
#: and short enough that a random policy's episode ends (the simulator's own
#: bound on ``paper-1`` is 1,970,000).  ``docs/gym.md`` has the table and the
#: command that measures it.
MAX_EPISODE_STEPS = 5_000


def register() -> None:
    """Register ``nspmr/Navigate-v0`` with Gymnasium (done on import; safe to repeat)."""
    if ENV_ID not in gymnasium.registry:
        # OptimumInfo outside the TimeLimit: a truncated episode carries the optimum too
        wrapper = gymnasium.envs.registration.WrapperSpec(
            "OptimumInfo", "nspmr.envs.optimum_info:OptimumInfo", {})
        gymnasium.register(id=ENV_ID, entry_point="nspmr.envs.navigate:NavigateEnv",
                           max_episode_steps=MAX_EPISODE_STEPS, additional_wrappers=(wrapper,))


register()

__all__ = ["NavigateEnv", "OptimumInfo", "PlannerPolicy", "PlannerStopped", "ENV_ID", "MAX_EPISODE_STEPS",
           "register"]
