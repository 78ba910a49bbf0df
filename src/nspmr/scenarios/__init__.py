"""Scenarios: what a run is asked to do.

:mod:`.spec` (the scenario type and its YAML format, read key by key by
:mod:`.fields`, its start and goal checked by :mod:`.placement`),
:mod:`.validate` (the same limits for a scenario built in Python), :mod:`.catalogue` (the
built-in scenarios of ``nspmr list``), :mod:`.generate` (seeded world
generators and suites) and the packaged YAML files.
"""
