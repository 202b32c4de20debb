"""ROSCO's generator-speed low-pass filter, discrete, at the controller's sampling rate.

ROSCO filters the measured generator speed before its pitch and torque loops
(``Filters.f90``, ``PreFilterMeasuredSignals``): a first-order low-pass
(``F_LPFType = 1``) or a second-order one (``F_LPFType = 2``, with damping
``F_LPFDamping``), both discretised with the bilinear (Tustin) transform at the
controller's time step. Its shipped NREL 5 MW controller file
(``Examples/Test_Cases/NREL-5MW/DISCON.IN`` of ROSCO 2.10, written by ROSCO's
tuning for the NREL 5 MW) sets ``F_LPFType = 1`` and ``F_LPFCornerFreq =
1.5708 rad/s`` (0.25 Hz, time constant 0.64 s): :data:`ROSCO_NREL5MW_CORNER`.
The code here is ours; the filter structure and the numbers are ROSCO's.

:class:`LowPassFilter` is the discrete filter; :func:`rosco_pi_baseline` is the
PI baseline with ROSCO's filter on the measured speed for ideal-measurement
runs (ROSCO's filter and pitch-loop rule on this package's constant-torque PI,
not ROSCO's controller: that one runs constant power above rated for the NREL
5 MW, with set-point smoothing, peak shaving and a torque law on the estimated
wind below rated) (the continuous first-order filter :class:`wtmrc.control.PIBaseline`
already has, ``speed_filter_tau = 1 / corner``; at ``corner dt = 0.016`` the two
agree to 1e-4 of the signal); with sensors,
:class:`wtmrc.measure.EstimatedMeasurements` runs :class:`LowPassFilter` on
the noisy sampled speed.
"""

from __future__ import annotations

from wtmrc._validation import check_in_range, check_positive

__all__ = ["ROSCO_NREL5MW_CORNER", "ROSCO_NREL5MW_FILTER_ORDER", "LowPassFilter", "lowpass_step", "rosco_pi_baseline"]

#: ROSCO's NREL 5 MW ``F_LPFCornerFreq`` (rad/s): corner (-3 dB) frequency of the generator-speed filter.
ROSCO_NREL5MW_CORNER = 1.5708
#: ROSCO's NREL 5 MW ``F_LPFType``: first order.
ROSCO_NREL5MW_FILTER_ORDER = 1


def lowpass_step(b, a, u_past, y_past, u):
    """One step of the filter ``y = b0 u + b1 u_1 + b2 u_2 + a1 y_1 + a2 y_2``; shifts the pasts in place.

    ``u_past = [u_1, u_2]``, ``y_past = [y_1, y_2]`` are the last two inputs
    and outputs. Plain arithmetic on indexables: ``LowPassFilter.__call__``
    runs it as Python, the simulator's kernel compiles the same function.
    """
    y = b[0] * u + b[1] * u_past[0] + b[2] * u_past[1] + a[0] * y_past[0] + a[1] * y_past[1]
    u_past[1] = u_past[0]
    u_past[0] = u
    y_past[1] = y_past[0]
    y_past[0] = y
    return y


class LowPassFilter:
    """First- or second-order low-pass filter, bilinear transform at ``dt`` (ROSCO's ``LPFilter`` / ``SecLPFilter``).

    First order, ``H(s) = w / (s + w)``::

        y_k = ((2 - w dt) y_k-1 + w dt (u_k + u_k-1)) / (2 + w dt)

    Second order, ``H(s) = w^2 / (s^2 + 2 zeta w s + w^2)``, its Tustin form.

    Parameters
    ----------
    corner : float
        Corner frequency ``w`` in rad/s (> 0); default ROSCO's NREL 5 MW value.
    dt : float
        Sample period in s (> 0).
    order : {1, 2}
    damping : float
        ``zeta`` of the second-order filter (> 0; ROSCO's ``F_LPFDamping``).
    """

    def __init__(self, corner: float = ROSCO_NREL5MW_CORNER, dt: float = 0.01, *, order: int = ROSCO_NREL5MW_FILTER_ORDER,
                 damping: float = 0.7):
        self.corner = check_positive("corner", corner)
        self.dt = check_positive("dt", dt)
        if order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {order!r}")
        self.order = order
        self.damping = check_positive("damping", damping)
        check_in_range("corner * dt", self.corner * self.dt, 0.0, 2.0, low_open=True, high_open=True)
        w, h, z = self.corner, self.dt, self.damping
        if order == 1:
            self._b = (w * h / (2 + w * h),) * 2 + (0.0,)
            self._a = ((2 - w * h) / (2 + w * h), 0.0)
        else:
            a0 = h * h * w * w + 4 + 4 * z * w * h
            a1 = 2 * h * h * w * w - 8
            a2 = h * h * w * w + 4 - 4 * z * w * h
            b = h * h * w * w / a0
            self._b = (b, 2 * b, b)
            self._a = (-a1 / a0, -a2 / a0)
        self.reset(0.0)

    def reset(self, value: float) -> None:
        """Steady state at ``value`` (input and output histories equal to it)."""
        v = float(value)
        self._u = [v, v]
        self._y = [v, v]

    @property
    def value(self) -> float:
        return self._y[0]

    def flat_parameters(self) -> list[float]:
        """The filter as nine numbers: ``b`` (3), ``a`` (2), the last two inputs, the last two outputs.

        ``y_k = b_0 u_k + b_1 u_k-1 + b_2 u_k-2 + a_0 y_k-1 + a_1 y_k-2`` (:func:`lowpass_step`), newest
        first in the histories; :meth:`restore` puts histories back. What the simulator's compiled
        kernel runs (:mod:`wtmrc.measure.steps`, ``E_SF_B`` to ``E_SF_Y + 2``).
        """
        return [float(v) for v in (*self._b, *self._a, *self._u, *self._y)]

    def restore(self, inputs, outputs) -> None:
        """Set the filter's past: the last two ``inputs`` and ``outputs``, newest first (:meth:`flat_parameters`)."""
        u = [float(v) for v in inputs]
        y = [float(v) for v in outputs]
        if len(u) != 2 or len(y) != 2:
            raise ValueError(f"inputs and outputs must hold 2 values each, got {len(u)} and {len(y)}")
        self._u, self._y = u, y

    def __call__(self, u: float) -> float:
        """Filter one sample; returns the output."""
        u_past, y_past = list(self._u), list(self._y)  # new lists: a copy of the filter keeps its own past
        y = lowpass_step(self._b, self._a, u_past, y_past, u)
        self._u, self._y = u_past, y_past
        return y

    def dc_gain(self) -> float:
        """Steady-state gain (1 to rounding)."""
        return sum(self._b) / (1.0 - sum(self._a))

    def __repr__(self) -> str:
        return f"LowPassFilter(corner={self.corner:g} rad/s, dt={self.dt:g} s, order={self.order})"


def rosco_pi_baseline(params=None, aero=None, **kwargs):
    """:meth:`wtmrc.control.PIBaseline.tuned` with ROSCO's NREL 5 MW speed filter (first order, 1.5708 rad/s).

    The schedule is :meth:`~wtmrc.control.PIBaseline.tuned`'s (constant-torque plant unless
    ``kwargs`` say otherwise); this is not ROSCO's controller (module docstring). For ideal
    measurements: the PI's own continuous filter with
    ``speed_filter_tau = 1 / ROSCO_NREL5MW_CORNER`` (0.637 s).
    """
    # layers: PIBaseline's module imports this one (the ROSCO corner); the ROSCO-tuned PI is built here by name
    from wtmrc.control.pi import PIBaseline

    if "speed_filter_tau" in kwargs:
        raise ValueError("rosco_pi_baseline sets speed_filter_tau itself (1 / ROSCO_NREL5MW_CORNER)")
    return PIBaseline.tuned(params, aero, speed_filter_tau=1.0 / ROSCO_NREL5MW_CORNER, **kwargs)

