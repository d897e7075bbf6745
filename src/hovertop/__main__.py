"""``python -m hovertop`` runs the command-line interface."""

import sys

from hovertop.cli import main

sys.exit(main())
