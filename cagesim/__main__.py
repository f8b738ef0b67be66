"""``python -m cagesim`` runs the console script."""

import sys

from cagesim.cli.main import main

sys.exit(main())
