"""The ``nspmr`` command line: a thin parser (:mod:`.parser`) over commands (:mod:`.commands`).

Exit codes: 0 when a run completed (whatever its status), 2 for bad input or
usage, with one line ``error: ...`` on stderr and no traceback.
"""

from __future__ import annotations

import sys
from typing import Sequence

from nspmr.cli.parser import UsageError, build_parser
from nspmr.core.errors import ScenarioError


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        # the commands (and what they import) load only once the arguments parse
        from nspmr.cli.commands import COMMANDS

        return COMMANDS[args.command](args)
    except (UsageError, ScenarioError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0

