"""`python -m bench` is the `touchbench` command."""

import sys

from bench.cli import main

sys.exit(main())
