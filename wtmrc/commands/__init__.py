"""Sub-commands of the ``wtmrc`` command line.

Each sub-command is one module in this package, named in
:data:`wtmrc.cli.COMMAND_MODULES`, and exposes three names:

``NAME`` : str
    The sub-command as typed on the command line (for example
    ``"operating-points"``).
``add_arguments(parser)``
    Adds the sub-command's options to the :class:`argparse.ArgumentParser` it
    is given. The parser's help text is the first line of the module docstring.
``run(args) -> int``
    Does the work with the parsed :class:`argparse.Namespace` and returns the
    exit status (0 on success). Output goes to stdout; a :class:`ValueError`
    raised for bad input is reported by :func:`wtmrc.cli.main` as
    ``wtmrc: error: <message>`` on stderr with exit status 2, without a
    traceback; the other exit statuses are listed in :mod:`wtmrc.cli` (an
    unexpected exception is a bug: one line, exit 1, ``WTMRC_TRACEBACK=1``
    re-raises it). Check every input and output path before the expensive
    work (:mod:`wtmrc._io`) and write files through :func:`wtmrc._io.atomic_write`.

Only the command that runs is imported (:func:`wtmrc.cli.build_parser`); the others
are listed from their source, so ``NAME`` must be a plain string assignment and the
docstring's first line is the summary ``wtmrc --help`` shows. A command module
imports what it needs at its top; heavy libraries (cvxpy, matplotlib) inside
``run``. To add a command, write the module and append its module name (not
``NAME``) to ``COMMAND_MODULES``.
"""
