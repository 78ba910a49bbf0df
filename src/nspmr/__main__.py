import sys

from nspmr.cli import main

sys.exit(main())
