"""Run the crs command line as ``python -m crs_py.cli``."""

import sys

from crs_py.cli import main

sys.exit(main())
