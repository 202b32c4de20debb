"""Units of the LMI problems: the diagonal scaling of the augmented model.

:class:`~wtmrc.design.Scaling` maps SI to the (per-unit) coordinates the LMIs are solved in
(``value_SI = unit * value_scaled``): the scaled stacks, the scaled
:class:`~wtmrc.design.AugmentedTS` and the gains in either unit.

The class is documented with :mod:`wtmrc.design`, which re-exports it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wtmrc._validation import as_vector
from wtmrc.design.mrc import AugmentedTS, ReferenceModel, augment

__all__ = ["Scaling"]


@dataclass(frozen=True, eq=False)
class Scaling:
    """Diagonal units of the augmented model: ``value_SI = unit * value_scaled``.

    Attributes
    ----------
    state : (nb,) ndarray
        Unit of each augmented state ``[x, x_r, x_I]``.
    input : (m,) ndarray
        Unit of each control input.
    disturbance : (p,) ndarray
        Unit of the reference signal ``w``.
    error : (q,) ndarray
        Unit of the tracking error ``epsilon`` (and of ``x_I`` per second).

    Notes
    -----
    The scaled model is ``A_s = T_x^-1 A T_x``, ``B_s = T_x^-1 B T_u``,
    ``E_s = T_x^-1 E T_w``, ``C_s = T_e^-1 C T_x``, ``F_s = T_e^-1 F T_w``; a gain
    ``u_s = -K_s x_s`` is ``K = T_u K_s T_x^-1`` in SI. Eigenvalues, the
    D-region and feasibility of the D-region LMIs do not depend on the scaling
    (in exact arithmetic); ``gamma`` does: it is the L2 gain from ``w`` to
    ``epsilon`` *in these units*.
    """

    state: np.ndarray
    input: np.ndarray
    disturbance: np.ndarray
    error: np.ndarray

    def __post_init__(self):
        for name in ("state", "input", "disturbance", "error"):
            vec = as_vector(f"scaling.{name}", getattr(self, name))
            if np.any(vec <= 0):
                raise ValueError(f"scaling.{name} must be > 0 everywhere, got {vec}")
            vec = vec.copy()
            vec.flags.writeable = False
            object.__setattr__(self, name, vec)

    @classmethod
    def identity(cls, aug: AugmentedTS) -> "Scaling":
        """No scaling (SI units)."""
        return cls(np.ones(aug.n_states), np.ones(aug.n_inputs),
                   np.ones(aug.n_disturbances), np.ones(aug.n_outputs))

    @classmethod
    def per_unit(cls, aug: AugmentedTS, *, state, input, output, reference=None,
                 disturbance=None) -> "Scaling":
        """Per-unit scaling from plant-state, input and output units.

        Parameters
        ----------
        state : (n,) array_like
            Unit of each plant state (e.g. its rated value).
        input : (m,) array_like
            Unit of each input.
        output : (q,) array_like
            Unit of each tracked output; used for the tracking error, the
            integrator states (``x_I`` in unit times s) and, by default, the
            reference states and the reference signal.
        reference, disturbance : array_like, optional
            Units of ``x_r`` (default ``output``, valid when ``C_r`` is
            diagonal) and of ``w`` (default the reference-state units, valid
            when ``E_r`` is diagonal).
        """
        state = as_vector("state", state, length=aug.n_plant)
        input = as_vector("input", input, length=aug.n_inputs)
        output = as_vector("output", output, length=aug.n_outputs)
        if reference is None:
            if aug.n_reference != aug.n_outputs:
                raise ValueError("reference units are required when l != q")
            reference = output
        reference = as_vector("reference", reference, length=aug.n_reference)
        if disturbance is None:
            if aug.n_disturbances != aug.n_reference:
                raise ValueError("disturbance units are required when p != l")
            disturbance = reference
        disturbance = as_vector("disturbance", disturbance, length=aug.n_disturbances)
        return cls(np.concatenate([state, reference, output]), input, disturbance, output)

    def check(self, aug: AugmentedTS) -> None:
        """Raise ``ValueError`` unless the sizes fit ``aug``."""
        want = {"state": aug.n_states, "input": aug.n_inputs,
                "disturbance": aug.n_disturbances, "error": aug.n_outputs}
        for name, size in want.items():
            if getattr(self, name).shape[0] != size:
                raise ValueError(
                    f"scaling.{name} has length {getattr(self, name).shape[0]}, "
                    f"the augmented model needs {size}"
                )

    def scale(self, aug: AugmentedTS) -> dict[str, np.ndarray]:
        """The scaled stacks ``A, B, E, C, F`` of ``aug``."""
        tx, tu, tw, te = self.state, self.input, self.disturbance, self.error
        return {
            "A": aug.A_bar * tx[None, None, :] / tx[None, :, None],
            "B": aug.B_bar * tu[None, None, :] / tx[None, :, None],
            "E": aug.E_bar * tw[None, None, :] / tx[None, :, None],
            "C": aug.C_bar * tx[None, None, :] / te[None, :, None],
            "F": aug.F_bar * tw[None, None, :] / te[None, :, None],
        }

    def scaled_model(self, aug: AugmentedTS) -> AugmentedTS:
        """``aug`` in these units: plant, reference model and integrators scaled."""
        n, l = aug.n_plant, aug.n_reference
        tx, tu, tw, te = self.state, self.input, self.disturbance, self.error
        tp, tr = tx[:n], tx[n:n + l]
        ref = aug.reference
        sref = ReferenceModel(
            A_r=ref.A_r * tr[None, :] / tr[:, None], E_r=ref.E_r * tw[None, :] / tr[:, None],
            C_r=ref.C_r * tr[None, :] / te[:, None], F_r=ref.F_r * tw[None, :] / te[:, None],
            state_names=ref.state_names)
        A = aug.A * tp[None, None, :] / tp[None, :, None]
        B = aug.B * tu[None, None, :] / tp[None, :, None]
        C = aug.C * tp[None, None, :] / te[None, :, None]
        E = aug.E_bar[:, :n, :] * tw[None, None, :] / tp[None, :, None]
        F = (ref.F_r[None] - aug.F_bar) * tw[None, None, :] / te[None, :, None]
        return augment((A, B, C), sref, E=E, F=F, rules=aug.rules,
                       integrator_names=aug.state_names[n + l:])

    def gain_to_si(self, K_scaled) -> np.ndarray:
        """``K = T_u K_s T_x^-1`` (works on stacks)."""
        K_scaled = np.asarray(K_scaled, dtype=float)
        return K_scaled * self.input[:, None] / self.state[None, :]

    def gain_to_scaled(self, K) -> np.ndarray:
        """``K_s = T_u^-1 K T_x`` (works on stacks)."""
        K = np.asarray(K, dtype=float)
        return K * self.state[None, :] / self.input[:, None]
