"""The base of a world whose two queries run a compiled kernel module.

numba is a slow import and a kernel compiles (or loads from numba's on-disk
cache) at its first call, so a world loads its module when it is built, not
at a run's first query; a world unpickled in another process (a sweep's
worker) has not been built there, so it loads the module again when its
state is restored.
"""

from __future__ import annotations

from typing import Any, ClassVar

from nspmr import kernels


class CompiledWorld:
    """A world backed by the kernel module ``nspmr.kernels.<KERNELS>``."""

    #: the kernel module's name (a key of :data:`nspmr.kernels.COMPILE_S`)
    KERNELS: ClassVar[str]

    def __setstate__(self, state: dict[str, Any]) -> None:   # unpickled in another process
        self.__dict__.update(state)
        kernels.load(self.KERNELS)
