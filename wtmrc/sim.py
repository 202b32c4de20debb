"""Nonlinear closed-loop simulation: 3-DOF drive train + torque actuator + a controller.

Plant
-----
The elastic drive train with the generator-torque actuator,
:class:`wtmrc.models.DriveTrainActuatorModel` (state ``[omega_r, omega_g,
delta_theta, T_g]``, input ``[beta, T_g_d]``, ``tau_T_g_act = 0.3 s``), with
the aerodynamic torque ``T_r = rho/2 pi R^3 v^2 c_Q(lambda, beta)`` of the
rotor-performance table. Around it the simulation adds what the paper's
simulation has and the linear design does not:

* premise ``z``: the wind speed through a first-order filter,
  ``dz/dt = (v - z) / tau_z``, ``tau_z = 2 s`` (the paper's emulated wind
  observer);
* pitch: the command is saturated to ``[beta_min, beta_max]`` (``beta_min``
  of :class:`~wtmrc.turbine.TurbineParameters`, 0 deg) and rate limited to
  ``beta_rate_max`` (8 deg/s);
* generator torque: the demand is rate limited to ``T_g_rate_max``
  (15 kN m/s) and saturated to ``[0, T_g_max]`` in normal operation; see
  "Grid faults" below.

Controller protocol
-------------------
Any object that fulfils :class:`Controller` can be simulated: the paper's MRC
PDC controller through :class:`MRCPDCController`, a gain-scheduled PI baseline,
or a user's own.

References
----------
The reference signal ``w = [omega_r_ref, T_g_ref]`` (rad/s, N m) is piecewise
constant, :class:`References`; the MRC controller's reference model turns it
into the smooth ``y_r`` that the plant output tracks.

Grid faults
-----------
The turbine table's torque rate limit (15 kN m/s) forbids reaching 0 p.u.
within the paper's 150 ms fault (it allows 0.05 p.u. in 150 ms), yet the paper's
fault ride through does: a grid fault removes the torque electrically, it is
not a torque command the converter ramps. A scenario therefore declares
:class:`GridFault` intervals, with one of three treatments:

``"lift-limits"`` (default, the paper's emulation through the reference channel)
    inside the interval the torque demand's rate limit and range are lifted: the
    demand may take any value (the 0.3 s actuator lag stands for the converter's
    current loop, which a grid fault does not hold to the mechanical rate limit; to
    make that lag follow a 25 ms reference exactly, the model-matching feedforward
    overdrives it by ``tau_act / tau_T_g = 12`` at the fault's start, and the Results
    chapter reports the demand); the generator torque itself stays within
    ``[0, T_g_max]`` (no motoring);
``"keep-limits"``
    the turbine's limits apply throughout (to show their effect);
``"remove-torque"``
    the grid removes the torque: the generator torque is 0 during the
    interval whatever the controller demands (limits on the demand lifted as
    for ``"lift-limits"``); after it the actuator follows the demand from 0.

Outside the intervals the turbine's limits apply.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Protocol, Sequence, runtime_checkable

import numpy as np

from ._validation import MAX_SIM_STEPS, as_vector, check_finite, check_positive, check_size
from .models import plant_coefficients, plant_rhs
from .turbine import operating_point

__all__ = [
    "Controller",
    "MRCPDCController",
    "Steps",
    "References",
    "GridFault",
    "GRID_FAULT_MODES",
    "PiecewiseBicubic",
    "COLUMNS",
    "SimulationResult",
    "simulate",
]


# ======================================================================================
# Controller protocol
# ======================================================================================


@runtime_checkable
class Controller(Protocol):
    """What :func:`simulate` needs from a controller.

    The simulation owns the plant, the premise filter and the actuator limits;
    the controller owns its own states (reference model, integrators, filters)
    and computes the commanded input. All values are SI (rad, rad/s, N m, s).
    For speed the simulator passes **plain Python lists / tuples of floats**
    (never numpy arrays) and accepts any sequence of floats in return; keep
    per-call work small (a 100 s run calls :meth:`derivatives` 40 000 times).

    Arguments shared by the methods
    -------------------------------
    t : float
        Time in s.
    xc : sequence of float, length ``n_states``
        The controller's own state.
    x_plant : sequence of float, length 4
        Plant state ``[omega_r, omega_g, delta_theta, T_g]`` (rad/s, rad/s,
        rad, N m), measured without noise (the paper's ideal measurement). The
        tracked output is ``y = [omega_r, T_g] = [x_plant[0], x_plant[3]]``.
    z : float
        Premise: the filtered wind speed in m/s (the same signal for every
        controller; a controller scheduled on something else may ignore it).
    refs : (float, float)
        Reference signal ``w = (omega_r_ref, T_g_ref)`` at ``t`` (rad/s, N m),
        piecewise constant.

    Attributes
    ----------
    state_names : tuple of str
        Names of the controller states; ``n_states = len(state_names)`` (may
        be 0).

    Notes
    -----
    Sampling: :meth:`command` is called once per integration step ``dt`` at the step's
    start, and the limited input is held over the step (a sampled controller,
    as on a turbine; 100 Hz by default). :meth:`derivatives` is called at every
    stage of the integrator, with the input held over the step.
    """

    state_names: tuple[str, ...]

    def initial_state(self, x_plant0, u0, z0, refs0) -> Sequence[float]:
        """Controller state at ``t = 0`` for a bumpless start.

        The plant starts in the steady state ``x_plant0`` with the input
        ``u0 = (beta_0, T_g_d0)`` (rad, N m) at the wind speed ``z0``; the
        returned state must make ``command(0, xc0, x_plant0, z0, refs0)``
        equal ``u0`` and :meth:`derivatives` zero, so that a constant wind
        holds the steady state. Raise :class:`ValueError` if that is
        impossible (for example a singular integral gain).
        """

    def command(self, t, xc, x_plant, z, refs) -> tuple[float, float]:
        """Commanded input ``(beta_cmd, T_g_d)`` in (rad, N m), before any limit."""

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied) -> Sequence[float]:
        """``dxc/dt``, length ``n_states``.

        ``u_cmd`` is the last :meth:`command` output, ``u_applied`` the input
        the plant actually receives after saturation and rate limits (both
        held over the step); a controller with anti-windup compares the two,
        one without ignores them.
        """

    def reference_output(self, t, xc, refs) -> tuple[float, float]:
        """The signal the plant output is made to track, ``(omega_r, T_g)``.

        For a model reference controller this is the reference model's output
        ``y_r``; a controller without a reference model returns ``refs``.
        Recorded as ``rotor_speed_ref_model`` / ``generator_torque_ref_model``.
        """


def _as_float_list(name: str, value, length: int) -> list[float]:
    out = [float(a) for a in value]
    if len(out) != length:
        raise ValueError(f"{name} must have length {length}, got {len(out)}")
    if not all(math.isfinite(a) for a in out):
        raise ValueError(f"{name} must contain only finite numbers, got {out}")
    return out


# ======================================================================================
# The paper's MRC PDC controller as a Controller
# ======================================================================================


def _weights_fn(rules: list[float]):
    """Triangular memberships on ``rules`` that saturate outside: ``z -> (k, 1 - f, f)``.

    Rule ``k`` gets weight ``1 - f`` and rule ``k + 1`` weight ``f``; below the
    first rule ``(0, 1, 0)``, above the last ``(N - 2, 0, 1)`` (one rule:
    always ``(0, 1, 0)``).
    """
    n = len(rules)
    if n == 1:
        return lambda z: (0, 1.0, 0.0)
    lo, hi = rules[0], rules[-1]

    def weights(z):
        if z <= lo:
            return 0, 1.0, 0.0
        if z >= hi:
            return n - 2, 0.0, 1.0
        k = bisect.bisect_right(rules, z) - 1
        f = (z - rules[k]) / (rules[k + 1] - rules[k])
        return k, 1.0 - f, f

    return weights


class MRCPDCController:
    """The paper's MRC PDC controller (its Fig. 1) as a :class:`Controller`.

    Control law (paper eq. ``TS_PDC_MRC_full_K_law``)::

        u = [beta_cmd, T_g_d] = - sum_i h_i(z) K_bar_i x_bar,
        x_bar = [x, x_r, x_I],   K_bar_i = [K_x,i, K_xr,i, -K_I,i],

    with the plant state ``x = [omega_r, omega_g, delta_theta, T_g]``, the
    reference-model state ``x_r`` (``dx_r/dt = A_r x_r + E_r w``,
    ``y_r = C_r x_r + F_r w``) and the integrals ``x_I`` of the tracking error
    ``eps = y_r - y``, ``y = [omega_r, T_g]``. The controller state is
    ``xc = [x_r, x_I]``. By default (``coordinates="deviation"``) the law
    acts on deviations from the rules' operating points, blended with the
    same memberships; ``coordinates="absolute"`` is the paper's equation
    taken literally on the absolute states (see below).

    Gain blending: ``h_i(z)`` are triangular memberships on the rules' premise
    values, ``sum_i h_i = 1``, at most two neighbouring rules active. Outside
    the rule range they **saturate**: the first (last) rule's gain is used for
    ``z`` below (above) the range, as a controller on a measured premise must
    (the design's guarantee holds only inside the range).

    Bumpless start: :meth:`Controller.initial_state` puts the reference model in its
    steady state for ``w(0)`` and solves ``-K_bar_I(z0) x_I0 = u0 + K_x(z0)
    x0 + K_xr(z0) x_r0`` for the integrator states, so that ``u(0) = u0``.

    Parameters
    ----------
    mrc : MRCController-like
        Anything with ``rules`` (N,) premise values in m/s (strictly
        increasing), ``K`` (N, 2, 4 + l + 2) gains in SI for ``x_bar``, and
        ``reference`` (a :class:`wtmrc.mrc.ReferenceModel` with ``l`` states,
        2 inputs, 2 outputs), e.g. ``wtmrc.design.paper_controller()``.
    anti_windup : bool
        ``False`` (default, as in the paper: it has none): the integrators
        integrate the tracking error whatever the actuators do. ``True``:
        conditional integration; the integrator that drives input ``k`` (the
        largest ``|K_I|`` entry of row ``k``) stops while ``u_applied[k] !=
        u_cmd[k]`` (saturated or rate limited) and its error would push the
        command further past the applied value.

    coordinates : {"deviation", "absolute"}
        ``"deviation"`` (default): ``u = u_0(z) - K(z) (x_bar - x_bar_0(z))``
        with ``x_bar_0,i = [x_0,i, x_r,ss, 0]`` and ``u_0,i`` the operating
        point of rule ``i`` (``x_r,ss`` the reference model's steady state for
        rated speed and torque), ``x_bar_0(z)`` and ``u_0(z)`` blended with
        the memberships: the local linear laws the LMI design is for, put
        together. ``"absolute"``: the paper's eq. literally, ``u = -K(z)
        x_bar`` on the absolute states, the affine terms of the TS model left
        to the integrators. The two agree at constant premise; when ``z``
        moves between rules, the absolute form's command moves by
        ``(K_i - K_j) x_bar``, which for the paper's torque row (gains of
        order 1e5 to 1e6 on speeds and torsion) is tens of kN m that the
        integrators must work off (the Results chapter shows it).
    aero : Aerodynamics, optional
        For ``coordinates="deviation"``: where the rules' operating points
        come from (the NREL 5 MW table by default).

    Raises
    ------
    ValueError
        On shapes that do not fit, non-finite gains or rules not increasing.
    """

    N_PLANT = 4

    def __init__(self, mrc, *, anti_windup: bool | None = None, coordinates: str = "deviation", aero=None,
                 partial_load: bool | None = None):
        from .mrc import ReferenceModel

        ref = getattr(mrc, "reference", None)
        if not isinstance(ref, ReferenceModel):
            raise ValueError(f"mrc.reference must be a ReferenceModel, got {type(ref).__name__}")
        if ref.n_inputs != 2 or ref.n_outputs != 2:
            raise ValueError(
                f"the reference model must have 2 inputs and 2 outputs (omega_r, T_g), got "
                f"{ref.n_inputs} inputs and {ref.n_outputs} outputs"
            )
        from ._validation import check_increasing

        rules = check_increasing("mrc.rules", getattr(mrc, "rules", None), min_length=1)
        l = ref.n_states
        nb = self.N_PLANT + l + 2
        K = np.asarray(getattr(mrc, "K", None), dtype=float)
        if K.shape != (rules.size, 2, nb):
            raise ValueError(f"mrc.K must have shape ({rules.size}, 2, {nb}) for {rules.size} rules, got {K.shape}")
        if not np.all(np.isfinite(K)):
            raise ValueError("mrc.K must contain only finite numbers")
        K_w = getattr(mrc, "feedforward", None)
        K_w = np.zeros((rules.size, 2, ref.n_inputs)) if K_w is None else np.asarray(K_w, dtype=float)
        if K_w.shape != (rules.size, 2, ref.n_inputs):
            raise ValueError(f"mrc.feedforward must have shape ({rules.size}, 2, {ref.n_inputs}), got {K_w.shape}")
        if not np.all(np.isfinite(K_w)):
            raise ValueError("mrc.feedforward must contain only finite numbers")
        if anti_windup is None:
            anti_windup = bool(getattr(mrc, "anti_windup", False))
        if partial_load is None:
            partial_load = bool(getattr(mrc, "partial_load", False))
        self.partial_load = bool(partial_load)
        if self.partial_load:
            from .baseline import optimal_mode_constant, partial_load_torque
            from .turbine import Aerodynamics, nrel5mw

            self._partial_load_torque = partial_load_torque

            aero_pl = aero if aero is not None else Aerodynamics(nrel5mw())
            p_pl = aero_pl.params
            self._n_G = p_pl.n_G
            self._fine_pitch = p_pl.beta_min + math.radians(1.0)
            self._c2 = optimal_mode_constant(p_pl, aero_pl) * p_pl.omega_g_rated**2 / p_pl.T_g_rated
        self.mrc = mrc
        self.reference = ref
        self.rules = rules
        self.K = K
        self.K_w = K_w
        self._Kw = K_w.tolist()
        self._has_ff = bool(np.any(K_w != 0.0))
        self.anti_windup = bool(anti_windup)
        self.n_ref = l
        self.state_names = tuple(ref.state_names) + ("x_I_omega_r", "x_I_T_g")
        self._rules = rules.tolist()
        self._weights = _weights_fn(self._rules)
        self._K = K.tolist()
        self._Ar = ref.A_r.tolist()
        self._Er = ref.E_r.tolist()
        self._Cr = ref.C_r.tolist()
        self._Fr = ref.F_r.tolist()
        if coordinates not in ("absolute", "deviation"):
            raise ValueError(f"coordinates must be 'absolute' or 'deviation', got {coordinates!r}")
        self.coordinates = coordinates
        self._w0 = [0.0, 0.0]
        self._aero = aero
        if coordinates == "deviation":
            from .models import DriveTrainActuatorModel
            from .turbine import operating_point, Aerodynamics, nrel5mw, steady_state

            aero = aero if aero is not None else Aerodynamics(nrel5mw())
            model = DriveTrainActuatorModel(aero.params, aero)
            self._x0, self._u0 = [], []
            w_ss = np.array([aero.params.omega_r_rated, aero.params.T_g_rated])
            self._w0 = w_ss.tolist()
            xr_ss = (-np.linalg.solve(ref.A_r, ref.E_r @ w_ss)).tolist()
            for v in rules.tolist():
                x0, u0, _ = model.equilibrium(steady_state(aero, v))
                self._x0.append(x0.tolist() + xr_ss + [0.0, 0.0])
                self._u0.append(u0.tolist())
        # which integrator drives which input (for the anti-windup option)
        KI = np.abs(K[:, :, self.N_PLANT + l:]).sum(axis=0)
        self._aw_index = [int(np.argmax(KI[k])) for k in range(2)]

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    def with_reference_time_constants(self, tau_omega_r=None, tau_T_g=None) -> "MRCPDCController":
        """A copy with another reference model and the same gains (``mrc.with_reference_time_constants``)."""
        if not hasattr(self.mrc, "with_reference_time_constants"):
            raise ValueError(f"{type(self.mrc).__name__} cannot change its reference time constants")
        mrc = self.mrc.with_reference_time_constants(tau_omega_r=tau_omega_r, tau_T_g=tau_T_g)
        return MRCPDCController(mrc, anti_windup=self.anti_windup, coordinates=self.coordinates, aero=self._aero,
                                partial_load=self.partial_load)

    def gain(self, z: float) -> np.ndarray:
        """Blended gain ``sum_i h_i(z) K_bar_i`` (2, 4 + l + 2), memberships saturating."""
        k, a, b = self._weights(float(z))
        if b == 0.0:
            return self.K[k].copy()
        return a * self.K[k] + b * self.K[k + 1]

    def _offsets(self, z):
        """``(x_bar_0(z), u_0(z))`` of the chosen coordinates (zeros for ``"absolute"``)."""
        if self.coordinates == "absolute":
            return [0.0] * (self.N_PLANT + self.n_ref + 2), (0.0, 0.0)
        k, a, b = self._weights(z)
        x0k, u0k = self._x0[k], self._u0[k]
        if b == 0.0:
            return list(x0k), tuple(u0k)
        x0n, u0n = self._x0[k + 1], self._u0[k + 1]
        return [a * p + b * q for p, q in zip(x0k, x0n)], (a * u0k[0] + b * u0n[0], a * u0k[1] + b * u0n[1])

    def initial_state(self, x_plant0, u0, z0, refs0):
        x0 = np.asarray(_as_float_list("x_plant0", x_plant0, 4))
        u0 = np.asarray(_as_float_list("u0", u0, 2))
        w0 = np.asarray(_as_float_list("refs0", refs0, 2))
        z0 = check_finite("z0", z0)
        ref = self.reference
        xr0 = -np.linalg.solve(ref.A_r, ref.E_r @ w0)
        Kb = self.gain(z0)
        n, l = self.N_PLANT, self.n_ref
        xb_off, u_off = self._offsets(z0)
        xb_off = np.asarray(xb_off)
        KbI = Kb[:, n + l:]
        k, a, b = self._weights(z0)
        u_off = np.asarray(u_off) + np.asarray(self._feedforward(k, a, b, tuple(w0)))
        # u0 = u_off - Kb (x_bar - x_bar_off), solved for the integrator part of x_bar
        rhs = (u_off - u0) - Kb[:, :n] @ (x0 - xb_off[:n]) - Kb[:, n:n + l] @ (xr0 - xb_off[n:n + l])
        if abs(np.linalg.det(KbI)) < 1e-12 * max(1.0, np.abs(KbI).max()) ** 2:
            raise ValueError(
                f"the integral gain at z0 = {z0:g} m/s is singular, K_I = {(-KbI).tolist()}: "
                "no integrator state gives a bumpless start"
            )
        xI0 = np.linalg.solve(KbI, rhs) + xb_off[n + l:]
        return xr0.tolist() + xI0.tolist()

    def _feedforward(self, k, a, b, refs):
        """``sum_j h_j K_w,j (w - w_0)`` (zero for a one-degree-of-freedom law)."""
        if not self._has_ff:
            return 0.0, 0.0
        dw0, dw1 = refs[0] - self._w0[0], refs[1] - self._w0[1]
        Wk = self._Kw[k]
        f0 = Wk[0][0] * dw0 + Wk[0][1] * dw1
        f1 = Wk[1][0] * dw0 + Wk[1][1] * dw1
        if b == 0.0:
            return f0, f1
        Wn = self._Kw[k + 1]
        return (a * f0 + b * (Wn[0][0] * dw0 + Wn[0][1] * dw1),
                a * f1 + b * (Wn[1][0] * dw0 + Wn[1][1] * dw1))

    def command(self, t, xc, x_plant, z, refs):
        k, a, b = self._weights(z)
        xb = list(x_plant) + list(xc)
        if self.coordinates == "absolute":
            off_u0 = off_u1 = 0.0
        else:
            xb_off, (off_u0, off_u1) = self._offsets(z)
            xb = [s - o for s, o in zip(xb, xb_off)]
        if self._has_ff:
            f0, f1 = self._feedforward(k, a, b, refs)
            off_u0, off_u1 = off_u0 + f0, off_u1 + f1
        Kk = self._K[k]
        if b == 0.0:
            r0, r1 = Kk
            return self._limit(off_u0 - sum(g * s for g, s in zip(r0, xb)),
                               off_u1 - sum(g * s for g, s in zip(r1, xb)), x_plant, refs)
        Kn = self._K[k + 1]
        u0 = a * sum(g * s for g, s in zip(Kk[0], xb)) + b * sum(g * s for g, s in zip(Kn[0], xb))
        u1 = a * sum(g * s for g, s in zip(Kk[1], xb)) + b * sum(g * s for g, s in zip(Kn[1], xb))
        return self._limit(off_u0 - u0, off_u1 - u1, x_plant, refs)

    def _partial_load_limit(self, beta, x_plant, refs):
        """The region-2 / 2.5 torque if the partial-load fallback is active, else ``None``."""
        if not self.partial_load:
            return None
        w_ref = self._n_G * refs[0]
        omega_g = x_plant[1]
        if omega_g >= w_ref or beta >= self._fine_pitch:
            return None
        return self._partial_load_torque(omega_g, w_ref, refs[1], self._c2)

    def _limit(self, beta, T_d, x_plant, refs):
        lim = self._partial_load_limit(beta, x_plant, refs)
        return (beta, T_d) if lim is None or T_d <= lim else (beta, lim)

    def _yr(self, xr, refs):
        Cr, Fr = self._Cr, self._Fr
        return [
            sum(c * s for c, s in zip(Cr[i], xr)) + Fr[i][0] * refs[0] + Fr[i][1] * refs[1] for i in range(2)
        ]

    def reference_output(self, t, xc, refs):
        y = self._yr(xc[: self.n_ref], refs)
        return (y[0], y[1])

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied):
        l = self.n_ref
        w0, w1 = refs[0], refs[1]
        if l == 2:  # the paper's case, unrolled (this runs 4 times per step)
            r0, r1 = xc[0], xc[1]
            (a00, a01), (a10, a11) = self._Ar
            (e00, e01), (e10, e11) = self._Er
            (c00, c01), (c10, c11) = self._Cr
            (f00, f01), (f10, f11) = self._Fr
            dxr = [a00 * r0 + a01 * r1 + e00 * w0 + e01 * w1, a10 * r0 + a11 * r1 + e10 * w0 + e11 * w1]
            eps = [
                c00 * r0 + c01 * r1 + f00 * w0 + f01 * w1 - x_plant[0],
                c10 * r0 + c11 * r1 + f10 * w0 + f11 * w1 - x_plant[3],
            ]
        else:
            xr = xc[:l]
            Ar, Er = self._Ar, self._Er
            dxr = [sum(a * s for a, s in zip(Ar[i], xr)) + Er[i][0] * w0 + Er[i][1] * w1 for i in range(l)]
            yr = self._yr(xr, refs)
            eps = [yr[0] - x_plant[0], yr[1] - x_plant[3]]
        if self.partial_load:
            lim = self._partial_load_limit(u_cmd[0], x_plant, refs)
            if lim is not None and u_cmd[1] >= lim and eps[1] > 0.0:
                eps[1] = 0.0           # conditional integration while the fallback limits the torque
        if self.anti_windup:
            k, a, b = self._weights(z)
            n = self.N_PLANT
            for inp in range(2):
                gap = u_cmd[inp] - u_applied[inp]
                if gap == 0.0:
                    continue
                j = self._aw_index[inp]
                col = n + l + j
                kb = a * self._K[k][inp][col] + (b * self._K[k + 1][inp][col] if b else 0.0)
                du = -kb * eps[j]  # rate of change of u_cmd[inp] caused by x_I[j]
                if du * gap > 0.0:
                    eps[j] = 0.0
        return dxr + eps


# ======================================================================================
# Reference signals and grid faults
# ======================================================================================


@dataclass(frozen=True)
class Steps:
    """A piecewise-constant signal: ``initial`` until ``times[0]``, then ``values[k]`` from ``times[k]``.

    Parameters
    ----------
    initial : float
        Value before the first step.
    times : sequence of float
        Step times in s, strictly increasing, ``>= 0``.
    values : sequence of float
        Value from each step time on; same length as ``times``.
    """

    initial: float
    times: tuple = ()
    values: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "initial", check_finite("initial", self.initial))
        times = tuple(float(t) for t in self.times)
        values = tuple(float(v) for v in self.values)
        if len(times) != len(values):
            raise ValueError(f"times and values must have the same length, got {len(times)} and {len(values)}")
        for k, t in enumerate(times):
            if not math.isfinite(t) or t < 0:
                raise ValueError(f"step times must be finite and >= 0 s, got {t!r} at index {k}")
            if k and t <= times[k - 1]:
                raise ValueError(f"step times must be strictly increasing, got {times}")
        for k, v in enumerate(values):
            if not math.isfinite(v):
                raise ValueError(f"step values must be finite, got {v!r} at index {k}")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)

    def at(self, t: float) -> float:
        """Value at time ``t`` (a step at ``t_k`` is in force from ``t_k`` on)."""
        k = bisect.bisect_right(self.times, t)
        return self.initial if k == 0 else self.values[k - 1]

    __call__ = at

    def scaled(self, factor: float) -> "Steps":
        """The same steps with every value multiplied by ``factor``."""
        return Steps(self.initial * factor, self.times, tuple(v * factor for v in self.values))


@dataclass(frozen=True)
class References:
    """The reference signal ``w = [omega_r_ref, T_g_ref]`` in SI (rad/s, N m)."""

    rotor_speed: Steps
    generator_torque: Steps

    def __post_init__(self):
        for name in ("rotor_speed", "generator_torque"):
            if not isinstance(getattr(self, name), Steps):
                raise ValueError(f"References.{name} must be a Steps, got {type(getattr(self, name)).__name__}")
        if self.rotor_speed.initial <= 0 or any(v <= 0 for v in self.rotor_speed.values):
            raise ValueError("the rotor-speed reference must stay > 0 rad/s")

    @classmethod
    def constant(cls, rotor_speed: float, generator_torque: float) -> "References":
        """Constant references (rad/s, N m)."""
        return cls(Steps(rotor_speed), Steps(generator_torque))

    @classmethod
    def per_unit(cls, params, rotor_speed=1.0, generator_torque=1.0) -> "References":
        """References in per unit of rated rotor speed and rated generator torque.

        ``rotor_speed`` and ``generator_torque`` are each a number or a
        :class:`Steps` in p.u.
        """
        def steps(v):
            return v if isinstance(v, Steps) else Steps(float(v))

        return cls(
            steps(rotor_speed).scaled(params.omega_r_rated), steps(generator_torque).scaled(params.T_g_rated)
        )

    def at(self, t: float) -> tuple[float, float]:
        return (self.rotor_speed.at(t), self.generator_torque.at(t))

    @property
    def step_times(self) -> tuple[float, ...]:
        return tuple(sorted(set(self.rotor_speed.times) | set(self.generator_torque.times)))


#: Treatments of a grid-fault interval (see the module docstring).
GRID_FAULT_MODES = ("lift-limits", "keep-limits", "remove-torque")


@dataclass(frozen=True)
class GridFault:
    """A grid-fault interval ``[start, end)`` in s and its treatment.

    Parameters
    ----------
    start, end : float
        ``0 <= start < end``.
    mode : {"lift-limits", "keep-limits", "remove-torque"}
        ``"lift-limits"`` (default): inside the interval the torque demand's
        rate limit and range are lifted (any value); the generator torque stays
        within ``[0, T_g_max]``.
        ``"keep-limits"``: the turbine's limits apply throughout.
        ``"remove-torque"``: the generator torque is held at 0 inside the
        interval (the grid removes it), the demand's limits lifted as for
        ``"lift-limits"``.
    """

    start: float
    end: float
    mode: str = "lift-limits"

    def __post_init__(self):
        s = check_positive("start", self.start, allow_zero=True)
        e = check_finite("end", self.end)
        if e <= s:
            raise ValueError(f"a grid fault must end after it starts, got start={s:g} s, end={e:g} s")
        if self.mode not in GRID_FAULT_MODES:
            raise ValueError(f"mode must be one of {GRID_FAULT_MODES}, got {self.mode!r}")
        object.__setattr__(self, "start", s)
        object.__setattr__(self, "end", e)

    def active(self, t: float) -> bool:
        """Whether ``t`` lies inside the interval."""
        return self.start <= t < self.end


# ======================================================================================
# Fast scalar evaluation of the torque coefficient
# ======================================================================================


class _OutsideTable(Exception):
    """Raised inside the integrator when (tsr, pitch) leaves the rotor-performance table."""


class PiecewiseBicubic:
    """Scalar evaluation of a bicubic interpolating spline, cell by cell.

    A :class:`scipy.interpolate.RectBivariateSpline` of degree 3 in both
    variables is a polynomial of degree 3 in each variable on every cell
    between neighbouring knots. This class builds, once, the 16 polynomial
    coefficients of every cell (from 4 x 4 values of the spline inside the
    cell, an exact fit) and then evaluates one point with a bisection and a
    two-dimensional Horner scheme on Python floats: about 1 us per call,
    against about 10 us for ``RectBivariateSpline.ev`` on a scalar (numpy
    overhead). ``__call__`` returns the same values as the spline to
    rounding (tested to 1e-12 relative).

    Parameters
    ----------
    x, y : array_like
        Grid of the table (strictly increasing), e.g. TSR and pitch (rad).
    values : array_like, shape (len(x), len(y))
        Table values.

    Notes
    -----
    Points outside ``[x[0], x[-1]] x [y[0], y[-1]]`` raise
    :class:`ValueError` (the simulation turns that into a divergence
    report); the spline itself is the same as
    :class:`wtmrc.turbine.RotorPerformance` uses (``kx = ky = 3``, ``s = 0``).
    """

    def __init__(self, x, y, values):
        from scipy.interpolate import RectBivariateSpline

        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        spline = RectBivariateSpline(x, y, np.asarray(values, dtype=float), kx=3, ky=3, s=0)
        self.spline = spline
        tx, ty = spline.get_knots()
        bx, by = np.unique(tx), np.unique(ty)
        frac = np.array([0.125, 0.375, 0.625, 0.875])
        nx, ny = bx.size - 1, by.size - 1
        hx, hy = np.diff(bx), np.diff(by)
        # sample points inside every cell, offsets from the cell's lower corner
        ox = hx[:, None] * frac[None, :]  # (nx, 4)
        oy = hy[:, None] * frac[None, :]  # (ny, 4)
        px = bx[:-1, None] + ox
        py = by[:-1, None] + oy
        F = spline(px.ravel(), py.ravel(), grid=True).reshape(nx, 4, ny, 4)
        # Vandermonde in local offsets: F[i,a,j,b] = sum_pq C[i,j,p,q] ox[i,a]^p oy[j,b]^q
        Vx = ox[:, :, None] ** np.arange(4)  # (nx, 4, 4)
        Vy = oy[:, :, None] ** np.arange(4)
        iVx = np.linalg.inv(Vx)
        iVy = np.linalg.inv(Vy)
        C = np.einsum("ipa,iajb,jqb->ijpq", iVx, F, iVy)
        self._bx = bx.tolist()
        self._by = by.tolist()
        self._cells = [[tuple(C[i, j].ravel().tolist()) for j in range(ny)] for i in range(nx)]
        self._nx1, self._ny1 = nx - 1, ny - 1
        self.x_range = (float(bx[0]), float(bx[-1]))
        self.y_range = (float(by[0]), float(by[-1]))

    def __call__(self, x: float, y: float) -> float:
        bx, by = self._bx, self._by
        if not (bx[0] <= x <= bx[-1] and by[0] <= y <= by[-1]):
            raise ValueError(
                f"tip-speed ratio {x:.6g}, pitch {y:.6g} rad lies outside the rotor-performance table "
                f"(tip-speed ratio {bx[0]:g} .. {bx[-1]:g}, pitch {by[0]:.6g} .. {by[-1]:.6g} rad)"
            )
        i = bisect.bisect_right(bx, x) - 1
        if i > self._nx1:
            i = self._nx1
        j = bisect.bisect_right(by, y) - 1
        if j > self._ny1:
            j = self._ny1
        c = self._cells[i][j]
        dx = x - bx[i]
        dy = y - by[j]
        r0 = c[0] + dy * (c[1] + dy * (c[2] + dy * c[3]))
        r1 = c[4] + dy * (c[5] + dy * (c[6] + dy * c[7]))
        r2 = c[8] + dy * (c[9] + dy * (c[10] + dy * c[11]))
        r3 = c[12] + dy * (c[13] + dy * (c[14] + dy * c[15]))
        return r0 + dx * (r1 + dx * (r2 + dx * r3))


# ======================================================================================
# Operating points
# ======================================================================================


# ======================================================================================
# Result
# ======================================================================================

#: Columns of a :class:`SimulationResult` (SI; pitch in degrees), in CSV order.
COLUMNS = (
    "time",                       # s
    "wind_speed",                 # m/s, hub height (the plant's input)
    "premise",                    # m/s, filtered wind speed z
    "rotor_speed",                # rad/s
    "generator_speed",            # rad/s
    "torsion_angle",              # rad, low-speed shaft
    "generator_torque",           # N m, actual (actuator output)
    "generator_torque_ref",       # N m, reference signal w (steps)
    "generator_torque_ref_model", # N m, reference-model output y_r
    "generator_torque_demand",    # N m, demand applied to the actuator (after limits)
    "rotor_speed_ref",            # rad/s, reference signal w
    "rotor_speed_ref_model",      # rad/s, reference-model output y_r
    "pitch_deg",                  # deg, applied pitch
    "pitch_command_deg",          # deg, controller's command before limits
    "rotor_torque",               # N m, aerodynamic torque
    "tip_speed_ratio",            # -
    "shaft_torque",               # N m, low-speed shaft
    "electrical_power",           # W, eta_el T_g omega_g
)


class SimulationResult:
    """Time series of one closed-loop run, and how it ended.

    Every name in :data:`COLUMNS` is an attribute (a 1-D numpy array, SI;
    pitch in degrees) and an item (``result["rotor_speed"]``).

    Attributes
    ----------
    diverged : bool
        The run stopped early (see :func:`simulate`).
    diverged_at : float or None
        Time of the stop in s.
    message : str
        ``"ok"`` or what went wrong, with the time and the state.
    final_state : dict
        Plant, premise and controller state (name -> value) at the end, or at
        the divergence (the offending values included).
    info : dict
        Settings of the run (dt, output_dt, controller, wind name, ...).
    """

    def __init__(self, data: dict, *, diverged: bool, diverged_at, message: str, final_state: dict, info: dict):
        self._data = {k: np.asarray(data[k], dtype=float) for k in COLUMNS}
        self.diverged = bool(diverged)
        self.diverged_at = None if diverged_at is None else float(diverged_at)
        self.message = message
        self.final_state = dict(final_state)
        self.info = dict(info)

    columns = COLUMNS

    def __getattr__(self, name):
        data = self.__dict__.get("_data")
        if data is not None and name in data:
            return data[name]
        raise AttributeError(name)

    def __getitem__(self, name):
        try:
            return self._data[name]
        except KeyError:
            raise KeyError(f"no column {name!r}; columns are {', '.join(COLUMNS)}") from None

    def __len__(self) -> int:
        return int(self._data["time"].size)

    def to_dict(self) -> dict:
        """Columns as a dict of arrays (copies)."""
        return {k: v.copy() for k, v in self._data.items()}

    def per_unit(self, params) -> dict:
        """Rotor speed, torques and power in p.u. of the rated values (dict of arrays)."""
        d = self._data
        return {
            "rotor_speed": d["rotor_speed"] / params.omega_r_rated,
            "rotor_speed_ref": d["rotor_speed_ref"] / params.omega_r_rated,
            "rotor_speed_ref_model": d["rotor_speed_ref_model"] / params.omega_r_rated,
            "generator_speed": d["generator_speed"] / params.omega_g_rated,
            "generator_torque": d["generator_torque"] / params.T_g_rated,
            "generator_torque_ref": d["generator_torque_ref"] / params.T_g_rated,
            "generator_torque_ref_model": d["generator_torque_ref_model"] / params.T_g_rated,
            "generator_torque_demand": d["generator_torque_demand"] / params.T_g_rated,
            "electrical_power": d["electrical_power"] / params.P_el_rated,
        }

    def to_csv(self, path) -> None:
        """Write the columns of :data:`COLUMNS` as CSV (header row, then one row per sample).

        Numbers use Python's shortest round-trip representation. The file is
        written to a temporary file and renamed into place (:func:`wtmrc._io.atomic_write`).
        """
        from ._io import atomic_write

        cols = [self._data[k].tolist() for k in COLUMNS]
        with atomic_write(path) as fh:  # a failed write leaves any previous file as it was
            fh.write(",".join(COLUMNS) + "\n")
            fh.writelines(",".join(repr(c[i]) for c in cols) + "\n" for i in range(len(cols[0])))

    def __repr__(self) -> str:
        t = self._data["time"]
        span = f"t = {t[0]:g} .. {t[-1]:g} s" if t.size else "empty"
        return f"SimulationResult({t.size} samples, {span}, diverged={self.diverged}, message={self.message!r})"


# ======================================================================================
# Simulation
# ======================================================================================

PLANT_STATE_NAMES = ("omega_r", "omega_g", "delta_theta", "T_g", "premise")


def _wind_function(wind):
    from .wind import WindSeries

    if isinstance(wind, WindSeries):
        return wind.at, wind
    if isinstance(wind, (int, float)) and not isinstance(wind, bool):
        v = check_positive("wind", wind)
        return (lambda t: v), None
    raise ValueError(f"wind must be a WindSeries or a wind speed in m/s (> 0), got {type(wind).__name__}")


def plant_derivative(x, u, v, *, params=None, aero=None, tau_T_g_act=None) -> np.ndarray:
    """The simulator's plant derivative ``dx/dt`` at one point, through the code :func:`simulate` runs.

    ``x = [omega_r, omega_g, delta_theta, T_g]``, ``u = [beta, T_g_d]`` (rad, N m),
    wind speed ``v`` (m/s); the actuator limits are not applied (a state inside
    ``(0, T_g_max)``). For tests against :class:`wtmrc.models.DriveTrainActuatorModel`.
    """
    from .turbine import Aerodynamics, nrel5mw

    p = nrel5mw() if params is None else params
    aero = Aerodynamics(p) if aero is None else aero
    x = as_vector("x", x, length=4)
    u = as_vector("u", u, length=2)
    v = check_positive("v", v)
    perf = aero.performance
    cq = PiecewiseBicubic(perf.tsr, perf.pitch, perf.cq)
    coef = plant_coefficients(p, tau_T_g_act)
    T_r = 0.5 * p.rho * math.pi * p.R**3 * v * v * cq(x[0] * p.R / v, u[0])
    return np.array(plant_rhs(coef, x[0], x[1], x[2], x[3], T_r, u[1]))


def _table_exit(lam, beta, tsr_lo, tsr_hi, pit_lo, pit_hi, t) -> str:
    """The divergence message when ``(lam, beta)`` lies outside the c_Q table, else ``""``.

    Names the quantity that left (tip-speed ratio, pitch or both) with the table's range.
    """
    parts = []
    if not tsr_lo <= lam <= tsr_hi:
        parts.append(f"tip-speed ratio {lam:.4g} outside the table's {tsr_lo:g} .. {tsr_hi:g}")
    if not pit_lo <= beta <= pit_hi:
        parts.append(f"pitch {math.degrees(beta):.4g} deg outside the table's "
                     f"{math.degrees(pit_lo):g} .. {math.degrees(pit_hi):g} deg")
    if not parts:
        return ""
    return f"the operating point left the rotor-performance table at t = {t:.4g} s: " + " and ".join(parts)


def simulate(
    controller,
    wind,
    *,
    duration: float | None = None,
    references: References | None = None,
    params=None,
    aero=None,
    grid_faults: Sequence[GridFault] = (),
    dt: float = 0.01,
    output_dt: float = 0.02,
    tau_premise: float = 2.0,
    tau_T_g_act: float | None = None,
    beta_max: float = math.radians(90.0),
    rotor_speed_limit: float = 1.3,
    initial_wind: float | None = None,
    raise_on_divergence: bool = False,
) -> SimulationResult:
    """Simulate the nonlinear turbine under ``controller``.

    Parameters
    ----------
    controller : Controller
        E.g. ``MRCPDCController(wtmrc.design.paper_controller())``.
    wind : WindSeries or float
        Hub-height wind speed: a series (constant, steps, gust, turbulence,
        a user's CSV via :meth:`wtmrc.wind.WindSeries.from_csv`) or a constant
        in m/s.
    duration : float, optional
        Simulated time in s, > 0; by default the end of the wind series
        (required for a constant wind).
    references : References, optional
        ``w(t)``; by default constant rated rotor speed and rated torque.
    params : TurbineParameters, optional
        NREL 5 MW by default.
    aero : Aerodynamics, optional
        Rotor-performance table; the shipped NREL 5 MW one by default.
    grid_faults : sequence of GridFault
        Intervals in which the torque limits are lifted (module docstring).
    dt : float
        Integration step in s (default 0.01; see Notes).
    output_dt : float
        Recording interval in s, a multiple of ``dt`` (default 0.02 s: 23
        samples per period of the 2.2 Hz drive-train mode).
    tau_premise : float
        Time constant of the premise filter in s (the paper: 2 s).
    tau_T_g_act : float, optional
        Generator-torque actuator time constant in s; by default the turbine's,
        ``params.tau_T_g_act`` (0.3 s); a number overrides it.
    beta_max : float
        Upper pitch limit in rad (90 deg). The table ends at 30 deg: a pitch
        beyond it is reported as a divergence, not clamped. It must not lie
        below the pitch of the initial steady state (the run would otherwise
        start with a pitch jump that ignores the rate limit): that is refused.
    rotor_speed_limit : float
        Divergence threshold on the rotor speed in p.u. of rated (1.3).
    initial_wind : float, optional
        Wind speed of the initial steady state; default ``wind(0)``.
    raise_on_divergence : bool
        ``False`` (default): a divergence ends the run and is reported in the
        result (``diverged``, ``diverged_at``, ``message``, ``final_state``).
        ``True``: raise :class:`wtmrc.exceptions.SimulationDiverged` (its
        ``result`` attribute holds the partial result).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        For bad arguments, or if there is no full-load steady state for the
        initial wind and references (e.g. a wind below rated); also for more
        than :data:`wtmrc._validation.MAX_SIM_STEPS` steps (``duration / dt``),
        an ``output_dt`` above ``duration``, or a ``beta_max`` below the
        initial steady-state pitch; all before anything is allocated.

    Notes
    -----
    *Initial state.* The plant starts in the steady state at the initial wind
    speed with the rotor speed and torque of ``w(0)``
    (:func:`wtmrc.turbine.operating_point`), the premise at the initial wind speed and the
    controller in its :meth:`Controller.initial_state`, so that a constant wind
    holds the steady state (no start-up transient).

    *Integrator.* Classical fourth-order Runge-Kutta with a fixed step ``dt``
    on the plant, the premise filter and the controller states. The controller
    command is sampled at the start of each step and the limited input held
    over it (a 100 Hz digital controller at ``dt = 0.01``; the hold adds a delay
    of ``dt / 2 = 5 ms``, a 4 deg phase lag at the 2.2 Hz drive-train mode).
    ``dt = 0.01`` resolves the drive-train mode (13.9 rad/s: ``|lambda| dt =
    0.14``) and the FRT reference pole (1 / 25 ms = 40 rad/s: 0.4), both well
    inside RK4's accuracy range. Halving ``dt`` changes the FRT scenario's
    generator torque by about 0.002 p.u. (0.03 p.u. when the grid removes the
    torque and the recovery is rate limited) and its rotor speed by less than
    1e-3 p.u.; the differences halve again with ``dt``: they are those of a
    faster-sampled controller (hold, discrete limiters), not integration
    errors (``tests/test_sim.py::test_step_halving_changes_little``).

    *Non-smooth elements*, applied once per step to the held input, in this
    order: pitch rate limit (``beta_rate_max dt`` per step) then saturation to
    ``[beta_min, beta_max]``; torque-demand rate limit (``T_g_rate_max dt``,
    lifted inside a grid fault) then saturation to ``[0, T_g_max]``
    (none inside a grid fault). The generator torque state
    is kept within ``[0, T_g_max]`` (its derivative is zeroed at a bound when
    it points outwards).

    *Divergence* ends the run: a non-finite state, a rotor speed above
    ``rotor_speed_limit`` times rated or at or below 0, or a tip-speed ratio
    or pitch outside the rotor-performance table.
    """
    from .exceptions import SimulationDiverged
    from .turbine import Aerodynamics, nrel5mw

    # ---------------------------------------------------------------- arguments
    for name in ("initial_state", "command", "derivatives", "reference_output"):
        if not callable(getattr(controller, name, None)):
            raise ValueError(f"controller must implement the Controller protocol; it has no method {name!r}")
    p = nrel5mw() if params is None else params
    if aero is None:
        aero = Aerodynamics(p)
    wind_at, series = _wind_function(wind)
    if duration is None:
        if series is None:
            raise ValueError("duration is required for a constant wind")
        duration = series.t_end
    duration = check_positive("duration", duration)
    dt = check_positive("dt", dt)
    if dt > 0.05:
        raise ValueError(f"dt must be <= 0.05 s to resolve the 2.2 Hz drive-train mode, got {dt!r}")
    output_dt = check_positive("output_dt", output_dt)
    every = round(output_dt / dt)
    if every < 1 or abs(every * dt - output_dt) > 1e-9 * output_dt:
        raise ValueError(f"output_dt must be a positive multiple of dt = {dt:g} s, got {output_dt!r}")
    tau_z = check_positive("tau_premise", tau_premise)
    tau_a = p.tau_T_g_act if tau_T_g_act is None else check_positive("tau_T_g_act", tau_T_g_act)
    limit = check_positive("rotor_speed_limit", rotor_speed_limit)
    beta_hi = check_finite("beta_max", beta_max)
    if beta_hi <= p.beta_min:
        raise ValueError(f"beta_max must exceed beta_min = {p.beta_min!r} rad, got {beta_max!r}")
    refs = References.per_unit(p) if references is None else references
    if not isinstance(refs, References):
        raise ValueError(f"references must be a References, got {type(refs).__name__}")
    faults = tuple(grid_faults)
    for f in faults:
        if not isinstance(f, GridFault):
            raise ValueError(f"grid_faults must hold GridFault objects, got {type(f).__name__}")
    n_steps = check_size("simulation steps", math.ceil(duration / dt - 1e-9), MAX_SIM_STEPS,
                         f"duration / dt = {duration:g} s / {dt:g} s")
    if output_dt > duration:
        raise ValueError(f"output_dt must not exceed duration = {duration:g} s (one sample only), got {output_dt!r}")

    # ---------------------------------------------------------------- initial state
    v0 = wind_at(0.0) if initial_wind is None else check_positive("initial_wind", initial_wind)
    w0 = refs.at(0.0)
    op = operating_point(aero, v0, w0[0], w0[1])
    if op.pitch > beta_hi:
        raise ValueError(
            f"beta_max = {beta_hi:.6g} rad ({math.degrees(beta_hi):.4g} deg) lies below the pitch of the initial "
            f"steady state, {op.pitch:.6g} rad ({math.degrees(op.pitch):.4g} deg) at {v0:g} m/s: the run would "
            "start with a pitch jump that ignores the rate limit; raise beta_max or lower the initial wind"
        )
    n, kS, dS, Jr, Jg, R = p.n_G, p.k_S, p.d_S, p.J_r, p.J_g, p.R
    x = [op.rotor_speed, op.rotor_speed * n, op.generator_torque / (kS * n), op.generator_torque]
    z = float(v0)
    u0 = (op.pitch, op.generator_torque)
    xc = [float(a) for a in controller.initial_state(tuple(x), u0, z, w0)]
    nc = len(xc)
    if nc != len(getattr(controller, "state_names", ())):
        raise ValueError(
            f"controller.initial_state returned {nc} states but controller.state_names has "
            f"{len(getattr(controller, 'state_names', ()))}"
        )

    # ---------------------------------------------------------------- constants
    perf = aero.performance
    cq = PiecewiseBicubic(perf.tsr, perf.pitch, perf.cq)
    tsr_lo, tsr_hi = cq.x_range
    pit_lo, pit_hi = cq.y_range
    k_aero = 0.5 * p.rho * math.pi * R**3
    coef = plant_coefficients(p, tau_a)
    inv_n = coef[6]
    T_max = p.T_g_max
    beta_lo = p.beta_min
    d_beta = p.beta_rate_max * dt
    d_T = p.T_g_rate_max * dt
    omega_max = limit * p.omega_r_rated
    deriv = controller.derivatives

    def rhs(ts, s, beta, T_d, w, u_cmd, u_app, hold_T):
        w_r, w_g, dth, T_g, zz = s[0], s[1], s[2], s[3], s[4]
        v = wind_at(ts)
        lam = w_r * R / v
        if not (tsr_lo <= lam <= tsr_hi and pit_lo <= beta <= pit_hi):
            raise _OutsideTable(lam, beta, ts)
        T_r = k_aero * v * v * cq(lam, beta)
        dw_r, dw_g, ddth, dT = plant_rhs(coef, w_r, w_g, dth, T_g, T_r, T_d)
        if hold_T or (T_g <= 0.0 and dT < 0.0) or (T_g >= T_max and dT > 0.0):
            dT = 0.0
        out = [dw_r, dw_g, ddth, dT, (v - zz) / tau_z]
        out.extend(deriv(ts, s[5:], (w_r, w_g, dth, T_g), zz, w, u_cmd, u_app))
        return out

    # ---------------------------------------------------------------- recording
    rec = {k: [] for k in COLUMNS}
    ref_out = controller.reference_output

    def record(t, s, beta, T_d, w, u_cmd):
        w_r, w_g, dth, T_g, zz = s[0], s[1], s[2], s[3], s[4]
        v = wind_at(t)
        lam = w_r * R / v
        yr = ref_out(t, s[5:], w)
        rec["time"].append(t)
        rec["wind_speed"].append(v)
        rec["premise"].append(zz)
        rec["rotor_speed"].append(w_r)
        rec["generator_speed"].append(w_g)
        rec["torsion_angle"].append(dth)
        rec["generator_torque"].append(T_g)
        rec["generator_torque_ref"].append(w[1])
        rec["generator_torque_ref_model"].append(yr[1])
        rec["generator_torque_demand"].append(T_d)
        rec["rotor_speed_ref"].append(w[0])
        rec["rotor_speed_ref_model"].append(yr[0])
        rec["pitch_deg"].append(math.degrees(beta))
        rec["pitch_command_deg"].append(math.degrees(u_cmd[0]))
        inside = tsr_lo <= lam <= tsr_hi and pit_lo <= beta <= pit_hi  # outside: the run diverges here
        rec["rotor_torque"].append(k_aero * v * v * cq(lam, beta) if inside else math.nan)
        rec["tip_speed_ratio"].append(lam)
        rec["shaft_torque"].append(n * n * (kS * dth + dS * (w_r - w_g * inv_n)))
        rec["electrical_power"].append(p.eta_el * T_g * w_g)

    def state_dict(s, beta, T_d):
        names = PLANT_STATE_NAMES + tuple(controller.state_names)
        out = dict(zip(names, (float(a) for a in s)))
        out["pitch"] = float(beta)
        out["generator_torque_demand"] = float(T_d)
        return out

    # ---------------------------------------------------------------- main loop
    s = x + [z] + xc
    beta, T_d = u0
    message = "ok"
    diverged_at = None
    h2, h6 = dt / 2.0, dt / 6.0
    nst = len(s)
    rng = range(nst)
    fault_times = [(f.start, f.end, f.mode) for f in faults if f.mode != "keep-limits"]
    for k in range(n_steps + 1):
        t = k * dt
        w = refs.at(t)
        u_cmd = controller.command(t, s[5:], (s[0], s[1], s[2], s[3]), s[4], w)
        in_fault = hold_T = False
        for a, b, mode in fault_times:
            if a <= t < b:
                in_fault = True
                if mode == "remove-torque":
                    hold_T = True
                    s[3] = 0.0
        # pitch: rate limit, then saturation
        b_new = min(max(u_cmd[0], beta - d_beta), beta + d_beta)
        beta = min(max(b_new, beta_lo), beta_hi)
        # torque demand: rate limit (not in a fault), then saturation
        if in_fault:
            T_d = u_cmd[1]
        else:
            T_new = min(max(u_cmd[1], T_d - d_T), T_d + d_T)
            T_d = min(max(T_new, 0.0), T_max)
        if not (math.isfinite(beta) and math.isfinite(T_d)):
            message = f"non-finite controller command {tuple(u_cmd)} at t = {t:.4g} s"
            diverged_at = t
            break
        u_app = (beta, T_d)
        lam_t = s[0] * R / wind_at(t)
        outside = _table_exit(lam_t, beta, tsr_lo, tsr_hi, pit_lo, pit_hi, t)
        if k % every == 0 or outside:
            record(t, s, beta, T_d, w, u_cmd)
        if outside:
            message, diverged_at = outside, t
            break
        if k == n_steps:
            break
        try:
            k1 = rhs(t, s, beta, T_d, w, u_cmd, u_app, hold_T)
            s2 = [s[i] + h2 * k1[i] for i in rng]
            k2 = rhs(t + h2, s2, beta, T_d, w, u_cmd, u_app, hold_T)
            s3 = [s[i] + h2 * k2[i] for i in rng]
            k3 = rhs(t + h2, s3, beta, T_d, w, u_cmd, u_app, hold_T)
            s4 = [s[i] + dt * k3[i] for i in rng]
            k4 = rhs(t + dt, s4, beta, T_d, w, u_cmd, u_app, hold_T)
        except _OutsideTable as exc:
            lam, b_out, ts = exc.args
            message = _table_exit(lam, b_out, tsr_lo, tsr_hi, pit_lo, pit_hi, ts)
            diverged_at = ts
            break
        s = [s[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]) for i in rng]
        if s[3] < 0.0:
            s[3] = 0.0
        elif s[3] > T_max:
            s[3] = T_max
        t1 = t + dt
        if not all(math.isfinite(a) for a in s):
            message = f"non-finite state at t = {t1:.4g} s"
            diverged_at = t1
            break
        if s[0] > omega_max or s[0] <= 0.0:
            message = (
                f"rotor speed {s[0]:.4g} rad/s ({s[0] / p.omega_r_rated:.3f} p.u.) at t = {t1:.4g} s left the "
                f"allowed range (0, {limit:g}] p.u."
            )
            diverged_at = t1
            break
    diverged = diverged_at is not None
    if diverged:
        message = "simulation diverged: " + message
    info = {
        "dt": dt, "output_dt": output_dt, "duration": duration, "tau_premise": tau_z,
        "tau_T_g_act": tau_a, "controller": type(controller).__name__,
        "wind": series.name if series is not None else f"constant {v0:g} m/s",
        "grid_faults": [(f.start, f.end, f.mode) for f in faults],
        "initial_operating_point": op,
    }
    result = SimulationResult(
        rec, diverged=diverged, diverged_at=diverged_at, message=message,
        final_state=state_dict(s, beta, T_d), info=info,
    )
    if diverged and raise_on_divergence:
        exc = SimulationDiverged(f"{message}; state: {result.final_state}")
        exc.result = result
        raise exc
    return result
