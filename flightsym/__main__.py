"""``python -m flightsym`` runs the command line."""

import sys

from flightsym.cli import main

sys.exit(main())
