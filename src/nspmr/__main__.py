import sys

from nspmr.cli.commands import main

sys.exit(main())
