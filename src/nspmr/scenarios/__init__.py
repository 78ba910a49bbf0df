"""Scenarios: what a run is asked to do.

:mod:`.spec` (the scenario type and its YAML format), :mod:`.catalogue` (the
built-in scenarios of ``nspmr list``), :mod:`.generate` (seeded world
generators and suites) and the packaged YAML files.
"""
