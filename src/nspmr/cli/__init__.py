"""The ``nspmr`` command line: a thin parser (:mod:`.parser`) over commands (:mod:`.commands`).

``-v``/``-q`` set the level of the package's :mod:`logging` on stderr
(:mod:`.logs`).

Exit codes: 0 when a run completed (whatever its status); 2 for bad input or
usage (an :class:`~nspmr.core.errors.InputError` from the package, an output
file that cannot be written included, or a usage error of the parser), with
one line ``error: ...`` on stderr and no traceback; 1 with one ``error:`` line
when standard output cannot be written (full, closed, a broken pipe); 1 for
anything else, which is a bug: its traceback is printed, followed by a line
asking to report it.  130 when interrupted (Ctrl-C), 143 when terminated
(SIGTERM), with one line ``interrupted`` or ``terminated``.

Warnings raised while a command runs (PIL's ``DecompressionBombWarning``,
numpy's, numba's, matplotlib's) are held back: a command that fails prints
its one ``error:`` line and nothing else; one that succeeds prints each
distinct warning as one ``warning: ...`` line on stderr at the end.
"""

from __future__ import annotations

import os
import signal
import sys


def _interrupted_early(signum, frame) -> None:
    print("interrupted" if signum == signal.SIGINT else "terminated", file=sys.stderr,
          flush=True)
    os._exit(130 if signum == signal.SIGINT else 143)


if os.path.basename(sys.argv[0]) in ("nspmr", "__main__.py"):
    # the command itself (not an import by a test or a program): a Ctrl-C while the
    # modules load exits as interrupted too, not with an import traceback
    signal.signal(signal.SIGINT, _interrupted_early)
    signal.signal(signal.SIGTERM, _interrupted_early)

import traceback  # noqa: E402 (after the early handler)
import warnings  # noqa: E402
from collections.abc import Sequence

from nspmr._version import __version__
from nspmr.cli.parser import UsageError, build_parser
from nspmr.core.errors import InputError

#: where a bug is reported (printed under the traceback of anything that is not bad input)
REPORT = ("please report this at the nspmr issue tracker, with the command line, the input "
          "files and the traceback above")


def _quiet_exit() -> None:
    # an interrupt may leave a half-built compiled function behind, whose clean-up at exit
    # would print "Exception ignored ..." below the one line: the process is ending anyway
    sys.unraisablehook = lambda unraisable: None


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C's KeyboardInterrupt so that the same clean-up runs."""


def _terminate(signum, frame) -> None:
    raise Terminated()


def interrupt_of(e: BaseException) -> KeyboardInterrupt | None:
    """The Ctrl-C (or SIGTERM) behind ``e``: ``e`` itself, or one in its chain of causes.

    Python wraps an exception raised where it cannot pass through, e.g. a
    KeyboardInterrupt landing in a class body's ``__set_name__`` (Python 3.11:
    "RuntimeError: Error calling __set_name__", with the interrupt as its cause,
    seen while matplotlib imports pyparsing); such an error is the interrupt.
    """
    seen: set[int] = set()
    cur: BaseException | None = e
    while cur is not None and id(cur) not in seen:
        if isinstance(cur, KeyboardInterrupt):
            return cur
        seen.add(id(cur))
        cur = cur.__cause__ or cur.__context__
    return None


def _stopped(e: KeyboardInterrupt) -> int:
    """The one line and the exit code of an interrupted (130) or terminated (143) command."""
    _quiet_exit()
    term = isinstance(e, Terminated)
    print("terminated" if term else "interrupted", file=sys.stderr)
    return 143 if term else 130


#: a Ctrl-C or SIGTERM that Python swallowed (see :func:`_unraisable`), to end the command with
_swallowed: list[KeyboardInterrupt] = []


def _unraisable(unraisable) -> None:
    """``sys.unraisablehook`` while a command runs: a signal's exception that landed where
    Python cannot raise it (a finalizer, a ctypes callback of llvmlite) would be printed as
    "Exception ignored ..." and lost, the command running on; it is kept instead, and the
    command ends as interrupted (terminated) when its work returns."""
    if isinstance(unraisable.exc_value, KeyboardInterrupt):
        _swallowed.append(unraisable.exc_value)
    else:
        sys.__unraisablehook__(unraisable)


def entry() -> None:
    """The ``nspmr`` command: :func:`main`, then an exit that a late Ctrl-C cannot turn
    into a traceback (the work is done and its output written)."""
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, _terminate)
    sys.unraisablehook = _unraisable
    code = main()
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if _swallowed and code not in (130, 143):
        code = _stopped(_swallowed[0])
    if sys.stdout is not None:
        try:
            sys.stdout.flush()
        except (OSError, ValueError):   # reported by main() already, or nothing was left
            _silence_stdout()
    sys.exit(code)


class StdoutError(Exception):
    """Standard output cannot be written: it is closed, full, or a pipe nobody reads."""


class _Stdout:
    """``sys.stdout`` while a command runs: a write that fails raises :class:`StdoutError`."""

    def __init__(self, stream) -> None:
        self._stream = stream

    def _fail(self, e: OSError | None) -> StdoutError:
        return StdoutError("stdout is closed" if e is None else
                           f"cannot write to stdout: {e.strerror or type(e).__name__}")

    def write(self, text: str) -> int:
        if self._stream is None:
            raise self._fail(None)
        try:
            return self._stream.write(text)
        except (OSError, ValueError) as e:      # ValueError: a closed file
            raise self._fail(e if isinstance(e, OSError) else None) from None

    def flush(self) -> None:
        if self._stream is None:
            return
        try:
            self._stream.flush()
        except (OSError, ValueError) as e:
            raise self._fail(e if isinstance(e, OSError) else None) from None

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _silence_stdout() -> None:
    """After a failed write, point file descriptor 1 at /dev/null, so that the
    interpreter's last flush at exit cannot fail again with a second message."""
    stream = sys.__stdout__
    if stream is None:                  # no standard output at all: nothing to flush
        return
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, stream.fileno())
        os.close(fd)
    except (OSError, ValueError, AttributeError):
        pass


def _warning_line(w: warnings.WarningMessage) -> str:
    text = str(w.message).splitlines()[0] if str(w.message) else ""
    return f"warning: {w.category.__name__}: {text[:300]}"


def main(argv: Sequence[str] | None = None) -> int:
    for stream in (sys.stdout, sys.stderr):    # a terminal that cannot show "…" gets "?"
        if hasattr(stream, "reconfigure") and getattr(stream, "errors", "") == "strict":
            stream.reconfigure(errors="replace")
    real = sys.stdout
    sys.stdout = _Stdout(real)
    try:
        with warnings.catch_warnings(record=True) as caught:
            code = _main(argv)
            if code == 0:
                sys.stdout.flush()
    except StdoutError as e:
        print(f"error: {e}", file=sys.stderr)
        if real is sys.__stdout__ and real is not None:
            _silence_stdout()
        return 1
    finally:
        sys.stdout = real
    if code == 0 and caught:
        import logging

        log = logging.getLogger("py.warnings")      # -q silences it (cli/logs.py)
        for line in dict.fromkeys(_warning_line(w) for w in caught):
            log.warning(line)
    return code


def _main(argv: Sequence[str] | None) -> int:
    try:
        parser = build_parser()
        argv = list(sys.argv[1:] if argv is None else argv)
        args = parser.parse_args(argv)
        args.argv = argv
        from nspmr.cli import logs

        args.verbose = args.verbose + getattr(args, "sub_verbose", 0)
        args.quiet = args.quiet + getattr(args, "sub_quiet", 0)
        if args.verbose and args.quiet:
            raise UsageError("-v and -q cannot go together (see 'nspmr --help')")
        logs.setup(args.verbose, args.quiet)
        if args.command is None:
            parser.print_help()
            return 2
        # the commands (and what they import) load only once the arguments parse
        from nspmr.cli.commands import COMMANDS

        return COMMANDS[args.command](args)
    except (UsageError, InputError) as e:     # bad input: one line, no traceback
        print(f"error: {e}", file=sys.stderr)
        return 2
    except StdoutError:
        raise
    except KeyboardInterrupt as e:            # Ctrl-C, or SIGTERM (Terminated)
        return _stopped(e)
    except Exception as e:                    # not bad input: a bug, shown as one
        stop = interrupt_of(e)                # unless it is an interrupt another error wraps
        if stop is not None:
            return _stopped(stop)
        traceback.print_exc()
        print(f"nspmr {__version__}: internal error (a bug, not bad input); {REPORT}",
              file=sys.stderr)
        return 1
