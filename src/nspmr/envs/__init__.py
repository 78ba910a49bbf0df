"""Gymnasium environments over nspmr's worlds (the ``[gym]`` extra).

Importing this package registers ``nspmr/Navigate-v0``
(:class:`~nspmr.envs.navigate.NavigateEnv`)::

    import gymnasium as gym
    import nspmr.envs

    gym.register_envs(nspmr.envs)        # keeps the import; registration is done
    env = gym.make("nspmr/Navigate-v0", scenario="paper-1")

``gym.make("nspmr.envs:nspmr/Navigate-v0", ...)`` imports it by itself.
"""

from __future__ import annotations

import gymnasium

from nspmr.envs.navigate import NavigateEnv

ENV_ID = "nspmr/Navigate-v0"


def register() -> None:
    """Register ``nspmr/Navigate-v0`` with Gymnasium (done on import; safe to repeat)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="nspmr.envs.navigate:NavigateEnv")


register()

__all__ = ["NavigateEnv", "ENV_ID", "register"]
