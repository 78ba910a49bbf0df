"""The ``nspmr`` command line: a thin parser (:mod:`.parser`) over commands (:mod:`.commands`).

Exit codes: 0 when a run completed (whatever its status), 2 for bad input or
usage, with one line ``error: ...`` on stderr and no traceback.
"""

from __future__ import annotations

import sys
from typing import Sequence

from nspmr.cli.commands import COMMANDS
from nspmr.cli.parser import UsageError, build_parser
from nspmr.core.errors import InputError


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        argv = list(sys.argv[1:] if argv is None else argv)
        args = parser.parse_args(argv)
        args.argv = argv
        if args.command is None:
            parser.print_help()
            return 2
        return COMMANDS[args.command](args)
    except (UsageError, InputError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0

