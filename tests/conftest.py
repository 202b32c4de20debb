"""Settings of the whole test suite.

The tests run with the design cache off (``WTMRC_NO_CACHE=1``, as ``python3 dev.py test``
sets it too): every controller is synthesised, nothing is read from or written to the
user's cache folder. ``tests/test_cache.py`` turns it on for itself, in a temporary folder.
"""

import os

os.environ["WTMRC_NO_CACHE"] = "1"
