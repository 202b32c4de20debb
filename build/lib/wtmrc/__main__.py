"""``python -m wtmrc``: the same as the ``wtmrc`` console script."""

import sys

from wtmrc.cli import main

sys.exit(main())
