"""The one place where user input is checked and converted.

Every public function of :mod:`wtmrc` that takes parameters or matrices passes
them through the converters below, so that bad input is reported the same way
everywhere: an exception that names the parameter, the value it got and what
is allowed, raised before any expensive work starts. A value of the right type
outside what is allowed raises :class:`ValueError`; a value of the wrong type
(a string, a bool or an object where a number or an array is asked for) raises
:class:`TypeError`, as Python's convention has it. A reader of user files
(turbine files, wind files) catches both and names the file.
"""

from __future__ import annotations

import math
from typing import Iterable

import numpy as np

__all__ = [
    "MAX_SIM_STEPS",
    "MAX_RUNS",
    "MAX_WIND_SAMPLES",
    "check_size",
    "as_matrix",
    "as_stack",
    "as_vector",
    "check_finite",
    "check_in_range",
    "check_increasing",
    "check_positive",
    "check_scheduler_address",
]


#: Largest number of integration steps of one simulation (``duration / dt``): 1e6 steps
#: is 10,000 s of simulated time at the default ``dt = 0.01 s``, about 12 minutes of
#: computing and 0.3 GB of recorded samples at the default ``output_dt``.
MAX_SIM_STEPS = 1_000_000
#: Largest number of samples of a generated wind series (``duration / dt``), 80 MB per array.
MAX_WIND_SAMPLES = 10_000_000
#: Largest Monte Carlo campaign (seeds x wind speeds x controllers): 100,000 runs of
#: 100 s are about 6 hours on two cores and 0.1 GB of run records.
MAX_RUNS = 100_000


def check_size(what: str, count: float, limit: int, how: str) -> int:
    """Refuse a problem size above ``limit`` before anything is allocated.

    Parameters
    ----------
    what : str
        What is counted (``"simulation steps"``).
    count : float
        The size asked for (may be huge or non-integer).
    limit : int
        The documented limit.
    how : str
        How the size came about, for the message (``"duration / dt = 1e9 s / 0.01 s"``).
    """
    if not math.isfinite(count) or count > limit:
        raise ValueError(f"too many {what}: {how} = {count:.6g}, the limit is {limit:,}")
    return int(count)


def _fmt(value) -> str:
    """Short printable form of a value for an error message."""
    try:
        arr = np.asarray(value)
    except Exception:  # pragma: no cover - exotic objects
        return repr(value)
    if arr.ndim == 0:
        return repr(value)
    text = np.array2string(arr, precision=6, threshold=8)
    return text.replace("\n", "")


def _show(value) -> str:
    """``repr`` of a scalar, with numpy scalars shown as plain Python numbers."""
    if isinstance(value, np.generic):
        value = value.item()
    return repr(value)


def check_finite(name: str, value) -> float:
    """Return ``value`` as a float, or raise if it is not a finite number.

    A string (``"16"``) and a bool (``True``) are not numbers here, though
    ``float()`` would take them: they are refused.
    """
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a finite number, got the string {value!r}")
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be a finite number, got the bool {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a finite number, got {_show(value)}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name} must be a finite number, got {_show(value)}")
    return number


def check_positive(name: str, value, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a float, or raise unless it is finite and > 0 (>= 0)."""
    if value is None:
        raise ValueError(f"{name} is missing; a positive number is required")
    number = check_finite(name, value)
    if number < 0 or (number == 0 and not allow_zero):
        allowed = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be {allowed}, got {_show(value)}")
    return number


def check_int_in_range(name: str, value, low: int, high: int) -> int:
    """Return ``value`` as an int, or raise unless it is an integer with ``low <= value <= high``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer in [{low}, {high}], got {_show(value)}")
    if not low <= value <= high:
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {_show(value)}")
    return int(value)


def check_in_range(
    name: str,
    value,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> float:
    """Return ``value`` as a float, or raise unless ``low <= value <= high``.

    ``low_open`` / ``high_open`` make the corresponding end exclusive.
    """
    number = check_finite(name, value)
    too_low = number <= low if low_open else number < low
    too_high = number >= high if high_open else number > high
    if too_low or too_high:
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        suffix = f" {unit}" if unit else ""
        raise ValueError(
            f"{name} must lie in {left}{low:g}, {high:g}{right}{suffix}, got {_show(value)}"
        )
    return number


def as_vector(name: str, value, *, length: int | None = None) -> np.ndarray:
    """Return ``value`` as a finite 1-D float array (optionally of a given length)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a vector of numbers, got {_fmt(value)}") from None
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {arr.shape}")
    if length is not None and arr.shape[0] != length:
        raise ValueError(f"{name} must have length {length}, got length {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must contain only finite numbers, got {_fmt(arr)}")
    return arr


def as_matrix(name: str, value, *, shape: tuple[int | None, int | None] | None = None) -> np.ndarray:
    """Return ``value`` as a finite 2-D float array, checking ``shape`` if given.

    A scalar becomes a 1x1 matrix. A 1-D array is refused unless ``shape``
    says one of the dimensions is 1, in which case it is reshaped to that
    column or row. ``None`` in ``shape`` means any size along that axis.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a matrix of numbers, got {_fmt(value)}") from None
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    elif arr.ndim == 1:
        if shape is not None and shape[1] == 1:
            arr = arr.reshape(-1, 1)
        elif shape is not None and shape[0] == 1:
            arr = arr.reshape(1, -1)
        else:
            raise ValueError(f"{name} must be two-dimensional, got shape {arr.shape}")
    if arr.ndim != 2:
        raise ValueError(f"{name} must be two-dimensional, got shape {arr.shape}")
    if shape is not None:
        for axis, want in enumerate(shape):
            if want is not None and arr.shape[axis] != want:
                expected = tuple("any" if s is None else s for s in shape)
                raise ValueError(f"{name} must have shape {expected}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must contain only finite numbers")
    return arr


def as_stack(name: str, value, *, n_rules: int | None, shape: tuple[int | None, int | None]) -> np.ndarray:
    """Return ``value`` as a finite (N, *shape) float array, a stack of N matrices (one per rule).

    A single matrix becomes a stack of one. ``None`` in ``shape`` means any size along that axis;
    ``n_rules``, if given, is the N the stack must hold.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers, got {_fmt(value)}") from None
    if arr.ndim == 2:
        arr = arr[None]
    if arr.ndim != 3:
        raise ValueError(f"{name} must be a stack of matrices with shape (N, {shape[0]}, {shape[1]}), "
                         f"got shape {arr.shape}")
    for axis, want in enumerate(shape):
        if want is not None and arr.shape[axis + 1] != want:
            shown = ("N",) + tuple("any" if t is None else t for t in shape)
            raise ValueError(f"{name} must have shape {shown}, got shape {arr.shape}")
    if n_rules is not None and arr.shape[0] != n_rules:
        raise ValueError(f"{name} must hold {n_rules} submodels, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must contain only finite numbers")
    return arr


def check_increasing(name: str, values: Iterable[float], *, min_length: int = 1) -> np.ndarray:
    """Return ``values`` as a 1-D float array, or raise unless strictly increasing."""
    arr = as_vector(name, list(values) if not isinstance(values, np.ndarray) else values)
    if arr.shape[0] < min_length:
        raise ValueError(f"{name} needs at least {min_length} values, got {arr.shape[0]}")
    steps = np.diff(arr)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0))
        raise ValueError(
            f"{name} must be strictly increasing, got {_fmt(arr)} "
            f"(entry {k + 1} = {arr[k + 1]:g} does not exceed entry {k} = {arr[k]:g})"
        )
    return arr


#: Protocols of a Dask scheduler address that :func:`check_scheduler_address` accepts.
SCHEDULER_PROTOCOLS = ("tcp", "tls")


def check_scheduler_address(name: str, value) -> str:
    """A Dask scheduler address ``tcp://HOST:PORT`` (or ``tls://``), as printed by ``dask scheduler``.

    Raises
    ------
    ValueError
        For anything else: naming ``name``, the value and the form allowed. Only
        the form is checked here; whether a scheduler answers is not.
    """
    import re

    form = f"an address {' or '.join(p + '://HOST:PORT' for p in SCHEDULER_PROTOCOLS)} (as `dask scheduler` prints it)"
    if not isinstance(value, str):
        raise TypeError(f"{name} must be {form}, got {value!r}")
    m = re.fullmatch(r"([a-z]+)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):([0-9]{1,5})", value.strip())
    if m is None or m.group(1) not in SCHEDULER_PROTOCOLS or not 1 <= int(m.group(3)) <= 65535:
        raise ValueError(f"{name} must be {form}, got {value!r}")
    return value.strip()
