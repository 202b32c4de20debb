"""The parallel-distributed-compensation (PDC) control law, written once.

A TS-PDC law blends local linear laws with the memberships of the TS model
(paper eq. ``TS_PDC_MRC_full_K_law``, in the deviation form the LMI design is
for)::

    u = u_0(z) + K_w(z) (w - w_0) - K(z) (x_bar - x_bar_0(z)),

    K(z) = sum_i h_i(z) K_i,   x_bar_0(z) = sum_i h_i(z) x_bar_0,i,   ...

with ``h_i`` the triangular memberships of :func:`wtmrc.plant.segment`
(:class:`wtmrc.plant.TriangularMemberships` with ``outside="saturate"``: the end
rule holds outside the rule range, as a controller on a measured premise must).
The operating-point offsets ``x_bar_0,i = [x_0,i, x_r,ss, 0]`` and ``u_0,i``
come from the TS model's own turbine (its operating points), never from a
default turbine; ``x_r,ss`` is the reference model's steady state for
``w_0`` (rated rotor speed and torque of that turbine). ``K_w`` is the
feedforward of the two-degree-of-freedom law (zero otherwise). With
``coordinates="absolute"`` all offsets are zero: the paper's equation taken
literally.

:class:`PDCLaw` holds the arrays; the synthesis (:meth:`wtmrc.design.PDCGains.gain`),
the combined controller (:meth:`wtmrc.design.MRCController.gain`) and the
simulator (:class:`wtmrc.control.MRCPDCController`, whose compiled kernel runs
:func:`law_command` on :meth:`PDCLaw.flat`) all use it.
"""

from __future__ import annotations

import numpy as np

from wtmrc._validation import as_vector, check_finite
from wtmrc.plant.memberships import TriangularMemberships, segment

__all__ = ["PDCLaw", "law_command", "FLAT_HEADER"]

#: Length of the header of :meth:`PDCLaw.flat`: ``[n_rules, n_bar, n_inputs, has_feedforward]``.
FLAT_HEADER = 4


class PDCLaw:
    """A PDC law: memberships, gain blend and operating-point offsets.

    Parameters
    ----------
    rules : array_like, shape (N,)
        Premise values of the rules, strictly increasing.
    K : array_like, shape (N, m, nb)
        Local gains ``K_i`` on ``x_bar``.
    K_w : array_like, shape (N, m, nw), optional
        Feedforward gains on ``w - w_0`` (default zeros, ``nw = 2``).
    x_bar0 : array_like, shape (N, nb), optional
        Offsets of ``x_bar`` per rule (default zeros: the absolute form).
    u0 : array_like, shape (N, m), optional
        Input offsets per rule (default zeros).
    w0 : array_like, shape (nw,), optional
        The reference signal the feedforward acts relative to (default zeros).

    Raises
    ------
    ValueError
        On shapes that do not fit, non-finite entries or rules not increasing.
    """

    def __init__(self, rules, K, *, K_w=None, x_bar0=None, u0=None, w0=None):
        self.memberships = TriangularMemberships(rules, outside="saturate")
        self.rules = self.memberships.centers
        n = self.rules.size
        K = np.array(K, dtype=float)
        if K.ndim != 3 or K.shape[0] != n:
            raise ValueError(f"K must have shape ({n}, m, nb) for {n} rules, got {K.shape}")
        _, m, nb = K.shape
        nw = 2 if K_w is None else np.shape(K_w)[-1]
        self.K = K
        self.K_w = self._array("K_w", K_w, (n, m, nw))
        self.x_bar0 = self._array("x_bar0", x_bar0, (n, nb))
        self.u0 = self._array("u0", u0, (n, m))
        self.w0 = self._array("w0", w0, (nw,))
        for name in ("K", "K_w", "x_bar0", "u0", "w0"):
            arr = getattr(self, name)
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} must contain only finite numbers")
            arr.flags.writeable = False
        self.has_feedforward = bool(np.any(self.K_w != 0.0))

    @staticmethod
    def _array(name, value, shape):
        if value is None:
            return np.zeros(shape)
        arr = np.array(value, dtype=float)
        if arr.shape != shape:
            raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
        return arr

    @classmethod
    def deviation(cls, rules, K, reference, operating_points, params, *, K_w=None, n_integrators=2) -> "PDCLaw":
        """The deviation form: offsets from the rules' operating points of one turbine.

        ``operating_points`` is a sequence of ``(x_0,i, u_0,i)`` (e.g. the TS
        model's ``x0`` and ``u0``), ``params`` that turbine's parameters
        (``w_0`` = rated rotor speed and generator torque), ``reference`` the
        reference model (``x_r,ss`` its steady state for ``w_0``).
        """
        w0 = np.array([params.omega_r_rated, params.T_g_rated])
        xr_ss = -np.linalg.solve(reference.A_r, reference.E_r @ w0)
        x_bar0 = [np.concatenate([np.asarray(x0, dtype=float), xr_ss, np.zeros(n_integrators)])
                  for x0, _ in operating_points]
        u0 = [np.asarray(u, dtype=float) for _, u in operating_points]
        return cls(rules, K, K_w=K_w, x_bar0=x_bar0, u0=u0, w0=w0)

    @classmethod
    def from_ts(cls, ts, K, reference, *, K_w=None) -> "PDCLaw":
        """The deviation form on a TS model's own operating points and turbine (``ts.model.params``)."""
        return cls.deviation(ts.rules, K, reference, list(zip(ts.x0, ts.u0)), ts.model.params, K_w=K_w)

    @property
    def n_rules(self) -> int:
        return int(self.rules.size)

    def weights(self, z) -> np.ndarray:
        """Membership weights ``h(z)`` (saturating outside the rule range)."""
        return self.memberships(z)

    def gain(self, weights) -> np.ndarray:
        """``sum_i h_i K_i`` for membership weights ``h`` (N,)."""
        h = as_vector("weights", weights, length=self.n_rules)
        return np.tensordot(h, self.K, axes=1)

    def gain_at(self, z) -> np.ndarray:
        """``K(z)``, the blended gain at premise ``z``."""
        return self.gain(self.weights(check_finite("z", z)))

    def offsets(self, z) -> tuple[np.ndarray, np.ndarray]:
        """``(x_bar_0(z), u_0(z))``, blended with the memberships."""
        h = self.weights(check_finite("z", z))
        return h @ self.x_bar0, h @ self.u0

    def command(self, z, x_bar, w) -> np.ndarray:
        """``u`` for premise ``z``, augmented state ``x_bar`` and reference ``w`` (through :func:`law_command`)."""
        x_bar = as_vector("x_bar", x_bar, length=self.K.shape[2])
        w = as_vector("w", w, length=self.w0.size)
        if self.K.shape[1] != 2 or self.w0.size != 2:
            h = self.weights(check_finite("z", z))
            return (h @ self.u0 + np.tensordot(h, self.K_w, axes=1) @ (w - self.w0)
                    - np.tensordot(h, self.K, axes=1) @ (x_bar - h @ self.x_bar0))
        k, f = segment(self.rules.tolist(), check_finite("z", z))
        return np.array(law_command(self.flat().tolist(), 0, k, f, x_bar.tolist(), 0, w[0], w[1]))

    def flat(self) -> np.ndarray:
        """The law as one float vector (the layout :func:`law_command` reads; two inputs, two references).

        ``[N, nb, m, has_ff, rules (N), K (N m nb), K_w (N m 2), x_bar0 (N nb), u0 (N m), w0 (2)]``.
        """
        n, m, nb = self.K.shape
        head = [float(n), float(nb), float(m), 1.0 if self.has_feedforward else 0.0]
        return np.concatenate([head, self.rules, self.K.ravel(), self.K_w.ravel(), self.x_bar0.ravel(),
                               self.u0.ravel(), self.w0])

    def __repr__(self) -> str:
        return f"PDCLaw(rules={self.rules.tolist()}, inputs={self.K.shape[1]}, states={self.K.shape[2]})"


def law_command(c, o, k, f, xb, xo, w0, w1):
    """``(u_0, u_1)`` of the PDC law in :meth:`PDCLaw.flat` layout (two inputs, two references).

    ``c[o:]`` is the flat law, ``(k, f)`` from :func:`wtmrc.plant.segment` at the
    premise, ``xb[xo:xo + nb]`` the augmented state ``x_bar``, ``(w0, w1)`` the
    reference. Plain arithmetic on indexables: the simulator's kernel compiles
    this same function (:mod:`wtmrc.sim.kernel`).
    """
    n = int(c[o])
    nb = int(c[o + 1])
    o_r = o + FLAT_HEADER
    o_k = o_r + n
    o_w = o_k + n * 2 * nb
    o_x = o_w + n * 4
    o_u = o_x + n * nb
    o_w0 = o_u + n * 2
    a = 1.0 - f
    two = f != 0.0
    k1 = k + 1 if two else k
    u0 = a * c[o_u + 2 * k] + (f * c[o_u + 2 * k1] if two else 0.0)
    u1 = a * c[o_u + 2 * k + 1] + (f * c[o_u + 2 * k1 + 1] if two else 0.0)
    if c[o + 3] != 0.0:
        dw0 = w0 - c[o_w0]
        dw1 = w1 - c[o_w0 + 1]
        q = o_w + 4 * k
        f0 = c[q] * dw0 + c[q + 1] * dw1
        f1 = c[q + 2] * dw0 + c[q + 3] * dw1
        if two:
            q = o_w + 4 * k1
            f0 = a * f0 + f * (c[q] * dw0 + c[q + 1] * dw1)
            f1 = a * f1 + f * (c[q + 2] * dw0 + c[q + 3] * dw1)
        u0 += f0
        u1 += f1
    # x_bar - x_bar_0(z), then the blended gain rows
    g0 = 0.0
    g1 = 0.0
    h0 = 0.0
    h1 = 0.0
    ka = o_k + k * 2 * nb
    kb = o_k + k1 * 2 * nb
    xa = o_x + k * nb
    xc = o_x + k1 * nb
    for j in range(nb):
        d = xb[xo + j] - ((a * c[xa + j] + f * c[xc + j]) if two else c[xa + j])
        g0 += c[ka + j] * d
        g1 += c[ka + nb + j] * d
        if two:
            h0 += c[kb + j] * d
            h1 += c[kb + nb + j] * d
    if two:
        return u0 - (a * g0 + f * h0), u1 - (a * g1 + f * h1)
    return u0 - g0, u1 - g1
