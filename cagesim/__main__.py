"""``python -m cagesim`` runs the console script.

This module belongs to the CLI layer (it is the command line's second entry point, beside the
``cagesim`` console script); no library module imports it, and ``tests/test_layers.py`` ranks it
with :mod:`cagesim.cli`.
"""

import sys

from cagesim.cli import main

sys.exit(main())
