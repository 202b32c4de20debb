"""pytest plugin: keep each chapter as nbval executed it, so that the book need not run it again.

``python3 dev.py test`` loads this plugin (``-p tests.chapter_record``) for its one pytest run
over ``tests`` and the chapters converted into ``_build/nbval/book``. nbval runs every code
cell of a chapter in one kernel and keeps what the cell printed and displayed
(``IPyNbCell.test_outputs``). When the last cell of a chapter has run, and every one of its
cells ran and passed, this plugin writes the chapter with those outputs, as the book's own
execution would have left it, to ``_build/nbval/executed/book/NAME.ipynb``. A chapter with a
failed, skipped or deselected cell is not written.

``python3 dev.py book`` then takes these notebooks instead of executing the chapters again,
but only when they belong to the sources being built: ``dev.py`` writes the digest of the
sources into ``_build/nbval/sources.sha256`` before the test run and checks it again after
the run and before the build (see ``dev.py``'s ``source_digest``). With ``pytest-xdist``
every chapter runs in one worker (``--dist loadfile``), and the worker that ran it writes it.

The plugin also starts nbval's kernels over IPC (Unix sockets named after a fresh id) instead of
TCP: two workers that start kernels at once over TCP can pick the same free port, and the
kernel that loses dies before it answers ("Kernel died before replying to kernel_info", a known
race of jupyter_client's port choice); socket files named by a unique id cannot collide.
"""

from __future__ import annotations

import copy
import tempfile
import uuid
from pathlib import Path

import nbformat
import nbval.kernel
import pytest
from ipykernel.ipkernel import IPythonKernel
from jupyter_client import KernelManager

#: Where the executed chapters go, below the folder of the converted chapters (``_build/nbval``).
EXECUTED = "executed"


def _start_new_kernel(startup_timeout: float = 60, kernel_name: str = "python", **kwargs):
    """nbval's ``start_new_kernel`` (its kernel-spec manager, for ``--nbval-current-env``) over IPC: the
    kernel's five sockets are files ``/tmp/wtmrc-kernel-ID-N`` (removed when the kernel shuts down),
    so no two kernels share one."""
    ip = str(Path(tempfile.gettempdir()) / f"wtmrc-kernel-{uuid.uuid4().hex[:16]}")
    km = KernelManager(kernel_name=kernel_name, kernel_spec_manager=nbval.kernel.NbvalKernelspecManager(),
                       transport="ipc", ip=ip)
    km.start_kernel(**kwargs)
    kc = km.client()
    kc.start_channels()
    try:
        kc.wait_for_ready(timeout=startup_timeout)
    except RuntimeError:
        kc.stop_channels()
        km.shutdown_kernel()
        raise
    return km, kc


def pytest_configure(config):
    nbval.kernel.start_new_kernel = _start_new_kernel  # RunningKernel calls it by this module-level name


def _is_cell(item) -> bool:
    return type(item).__name__ == "IPyNbCell" and hasattr(item, "test_outputs")


def _chapter_state(item) -> dict:
    file = item.parent
    state = getattr(file, "_chapter_record", None)
    if state is None:
        state = {"outputs": {}, "failed": False}
        file._chapter_record = state
    return state


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    if not _is_cell(item):
        return
    report = outcome.get_result()
    state = _chapter_state(item)
    if report.failed or report.skipped:
        state["failed"] = True
    elif call.when == "call" and report.passed:
        state["outputs"][item.cell_num] = list(item.test_outputs or [])


def pytest_runtest_teardown(item, nextitem):
    if not _is_cell(item) or (nextitem is not None and nextitem.parent is item.parent):
        return
    state = _chapter_state(item)
    _write(item.parent, state)


def _ends_quiet(source: str) -> bool:
    """Whether the cell's last line of code (comments left out) ends in ``;``, as IPython's display hook checks."""
    lines = [ln.split("#", 1)[0].rstrip() for ln in source.splitlines()]
    code = [ln for ln in lines if ln]
    return bool(code) and code[-1].endswith(";")


def _write(file, state) -> None:
    nb = copy.deepcopy(file.nb)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]  # nbval's cell_num counts these
    if state["failed"] or set(state["outputs"]) != set(range(len(code))):
        return
    for count, cell in enumerate(code, start=1):
        cell.execution_count = count
        outputs = copy.deepcopy(state["outputs"][count - 1])
        if _ends_quiet(cell.source):
            # IPython leaves out the value of a cell that ends in ';', but it reads the cell from its
            # history, which nbval's executions do not enter: leave it out here as the book's run would
            outputs = [out for out in outputs if out.get("output_type") != "execute_result"]
        cell.outputs = outputs
        for out in cell.outputs:
            if out.get("output_type") == "execute_result":
                out["execution_count"] = count
    # what the kernel reports when the book executes a chapter (nbval runs the same interpreter,
    # --nbval-current-env): myst-nb takes the code cells' lexer from it
    nb.metadata["language_info"] = copy.deepcopy(IPythonKernel.language_info)
    converted = Path(file.path)
    root = converted.parent
    while root.name != "book" and root != root.parent:
        root = root.parent
    target = root.parent / EXECUTED / converted.relative_to(root.parent)
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.with_suffix(".ipynb.partial")
    nbformat.write(nb, partial)
    partial.replace(target)
