"""``python -m verify`` runs the ``caging-verify`` command line."""

import sys

from verify.cli import main

sys.exit(main())
