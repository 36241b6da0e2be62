"""``python -m aeroshear`` — same as the ``aeroshear`` console script."""

import sys

from .cli import main

sys.exit(main())
