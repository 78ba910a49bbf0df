"""The ``nspmr`` command line: a thin layer over the API and :mod:`nspmr.evaluation`."""

from nspmr.cli.commands import main

__all__ = ["main"]
