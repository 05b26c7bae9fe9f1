import sys

from spt.cli import main

sys.exit(main())
