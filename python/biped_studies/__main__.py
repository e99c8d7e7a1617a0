"""``python -m biped_studies <study> ...`` (same as the ``biped-studies`` console script)."""

import sys

from .cli import main

sys.exit(main())
