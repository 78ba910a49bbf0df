"""Old module paths of release 0.1, kept importable for one release.

0.2 moved the flat modules into subpackages that show the layers.  Importing
an old path (``nspmr.reference``, ``nspmr.scenario``, ...) gives the new
module itself, with a ``DeprecationWarning`` naming the new path.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

#: old module (0.1) -> new module (0.2)
MOVED: dict[str, str] = {
    "nspmr.observation": "nspmr.core.observation",
    "nspmr.errors": "nspmr.core.errors",
    "nspmr._kernels": "nspmr.world._kernels",
    "nspmr._grid_kernels": "nspmr.world._grid_kernels",
    "nspmr.grid": "nspmr.world.grid",
    "nspmr.dynamic": "nspmr.world.dynamic",
    "nspmr.maps": "nspmr.world.maps",
    "nspmr.noise": "nspmr.sim.noise",
    "nspmr.sensing": "nspmr.sim.sensing",
    "nspmr.simulator": "nspmr.sim.simulator",
    "nspmr.result": "nspmr.sim.result",
    "nspmr.scenario": "nspmr.scenarios.spec",
    "nspmr.worlds": "nspmr.scenarios.catalogue",
    "nspmr.generate": "nspmr.scenarios.generate",
    "nspmr.reference": "nspmr.evaluation.optimum",
    "nspmr.bench": "nspmr.evaluation.bench",
    "nspmr.report": "nspmr.evaluation.report",
    "nspmr.reproduce": "nspmr.evaluation.reproduce",
    "nspmr.plots": "nspmr.viz.plots",
    "nspmr.animate": "nspmr.viz.animate",
}


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path=None, target=None):
        if fullname in MOVED:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        new = MOVED[spec.name]
        warnings.warn(f"{spec.name} moved to {new} in nspmr 0.2; the old path goes in 0.3",
                      DeprecationWarning, stacklevel=3)
        return importlib.import_module(new)

    def exec_module(self, module):
        pass


def install() -> None:
    if not any(isinstance(f, _Alias) for f in sys.meta_path):
        sys.meta_path.append(_Alias())
