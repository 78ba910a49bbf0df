"""The exception family for bad input.

``NspmrError`` is the root of every error the package raises on purpose.
``InputError`` (also a ``ValueError``) is bad input: a file, a key, a flag or
an argument; ``str()`` is one line naming the source, the key and the
problem, and the command line turns exactly these into ``error: ...`` and
exit code 2.  ``ScenarioError`` (a scenario or map file), ``OptionError`` (a
planner option), ``DatabaseError`` (a benchmark database) and ``OutputError``
(an output file or folder that cannot be written: a full disk, a read-only
folder, a broken link) are the kinds of bad input.  Anything else that escapes is a bug.  Every error
of the family pickles and unpickles as itself (it crosses process boundaries in sweeps).
"""

from __future__ import annotations

from typing import Any, Self


class NspmrError(Exception):
    """The root of every error nspmr raises on purpose.

    Every error of the family pickles as itself, whatever its ``__init__`` takes: it is
    rebuilt from the arguments it was made with (Exception's own pickling calls
    ``__init__`` with the one formatted message, which breaks a subclass taking three,
    and with it a process pool that a worker's error crosses).
    """

    _made_with: tuple[tuple[Any, ...], dict[str, Any]]

    def __new__(cls, *args: Any, **kwargs: Any) -> Self:
        self = super().__new__(cls, *args)
        self._made_with = (args, kwargs)
        return self

    def __reduce__(self):
        args, kwargs = getattr(self, "_made_with", (self.args, {}))
        state = {k: v for k, v in self.__dict__.items() if k != "_made_with"}
        return (_rebuild, (type(self), args, kwargs, state))


def _rebuild(cls, args, kwargs, state):
    """An error of the family from the arguments it was made with (see NspmrError)."""
    e = cls(*args, **kwargs)
    e.__dict__.update(state)
    return e


class InputError(NspmrError, ValueError):
    """Bad input; ``str()`` is one line naming the source and key.

    Parameters
    ----------
    source : str
        The file, flag or function the input came from.
    key : str or None
        The key, field or argument that is wrong.
    problem : str
        What is wrong with it.

    Examples
    --------
    >>> str(InputError("room.yaml", "robot.step", "must be positive, got -1"))
    'room.yaml: robot.step: must be positive, got -1'
    """

    def __init__(self, source: str, key: str | None, problem: str) -> None:
        self.source, self.key, self.problem = source, key, problem
        where = f"{one_line(source, 400)}: {one_line(key, 200)}" if key \
            else one_line(source, 400)
        super().__init__(f"{where}: {one_line(problem, 1000)}")


def one_line(text: object, n: int) -> str:
    """A text as one line of at most ``n`` characters: a message is never more than one line.

    Parameters
    ----------
    text : object
        Its ``str()`` is used; carriage returns and newlines become ``\\r`` and ``\\n``.
    n : int
        The most characters kept; a longer text ends in ``...``.

    Returns
    -------
    str
    """
    s = str(text).replace("\r", "\\r").replace("\n", "\\n")
    return s if len(s) <= n else s[:n - 3] + "..."


class ScenarioError(InputError):
    """A bad scenario, map file or map option.

    Parameters
    ----------
    source, key, problem : str
        As for :class:`InputError`.
    """


class OptionError(InputError):
    """A bad planner configuration or option value.

    Parameters
    ----------
    source, key, problem : str
        As for :class:`InputError`.
    """


class DatabaseError(InputError):
    """A benchmark database that cannot be used (foreign, newer, or a bad ``--db``/``--dask``).

    Parameters
    ----------
    source, key, problem : str
        As for :class:`InputError`.
    """


class OutputError(InputError):
    """An output that cannot be written: a full disk, a read-only folder, a dangling link
    or a link loop, a directory where a file should go (``--plot``, ``--out``, ``--csv``).

    Parameters
    ----------
    source, key, problem : str
        As for :class:`InputError`: the path, the flag and what went wrong.
    """


class PlannerError(NspmrError, RuntimeError):
    """A planner found its own invariant broken (a bug in the planner, not bad input).

    The simulator records such a run (and any other exception a planner raises) with
    status ``error`` and the exception's type and message, so one bad run never kills
    a sweep.
    """
