"""The package's version (one home: ``wtmrc.__version__``, the design cache's key, pyproject.toml)."""

__version__ = "0.1.0"
