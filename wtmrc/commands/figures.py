"""Regenerate every figure of the book into a folder, without building the book.

The figures are those of :data:`wtmrc.report.FIGURES`, the list the
chapters save through; each group is recomputed as its chapters compute it
(:func:`wtmrc.report.make`) and written byte-stably with the chapters'
file names. Prints one line per file written.
The folder is checked first (not a file, writable; exit 2); each figure is
written to a temporary file and renamed into place.
"""

from __future__ import annotations

from wtmrc._io import check_output_dir
from wtmrc.report import figures
from wtmrc.report.figures import GROUPS

NAME = "figures"


def add_arguments(parser):

    parser.add_argument("--out", required=True, metavar="DIR", help="folder to write the figures into")
    parser.add_argument("--only", nargs="+", metavar="GROUP",
                        help=f"only these groups ({', '.join(GROUPS)})")


def run(args) -> int:

    groups = figures.GROUPS if not args.only else figures.check_groups(args.only)
    out = check_output_dir("--out", args.out)
    import matplotlib

    matplotlib.use("Agg")
    written = figures.make(out, groups)
    for path in written:
        print(path)
    print(f"{len(written)} figures written to {out}")
    return 0
