"""Settings of the whole test suite.

The tests use no design cache of the user's: with ``python3 dev.py test`` they share that run's
own cache (``_build/design_cache``, emptied when the run starts, so every controller is
synthesised afresh once per run and verified again whenever it is loaded); run in any other
way (``pytest tests``), the cache is off (``WTMRC_NO_CACHE=1``) and every controller is
synthesised where it is used. ``tests/test_cache.py`` sets a temporary folder of its own.
"""

import os
from pathlib import Path

RUN_DESIGN_CACHE = Path(__file__).resolve().parent.parent / "_build" / "design_cache"

if os.environ.get("WTMRC_CACHE_DIR") != str(RUN_DESIGN_CACHE) or os.environ.get("WTMRC_NO_CACHE") != "0":
    os.environ["WTMRC_NO_CACHE"] = "1"
