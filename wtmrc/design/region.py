"""The LMI region of the closed-loop poles: a vertical strip and a cone.

:class:`~wtmrc.design.DRegion` is the paper's D-region ``{alpha_min < -Re z < alpha_max} ∩ cone(theta)``
with its Chilali-Gahinet matrices ``(L, M)``, which the synthesis
(:mod:`wtmrc.design`), the verification (:mod:`wtmrc.design`), the wind
observer (:mod:`wtmrc.measure`) and the figure of the region all use.

The class is documented with :mod:`wtmrc.design`, which re-exports it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wtmrc._validation import check_in_range, check_positive

__all__ = ["DRegion"]


@dataclass(frozen=True)
class DRegion:
    """LMI region ``{alpha_min < -Re z < alpha_max} ∩ cone(theta)``.

    Parameters
    ----------
    alpha_min : float
        Minimum decay rate, 1/s (``>= 0``): all poles have ``Re z < -alpha_min``.
    alpha_max : float
        Maximum decay rate, 1/s (``> alpha_min``; ``inf`` for no bound):
        ``Re z > -alpha_max``.
    theta : float
        Half angle of the cone, rad, in ``(0, pi/2]``, measured from the
        negative real axis: poles satisfy ``|Im z| <= tan(theta) |Re z|``,
        i.e. damping ratio ``>= cos(theta)``. This is exactly the cone LMI of
        the paper (``sin(theta)`` on the diagonal blocks, ``cos(theta)`` off the
        diagonal), which is Chilali and Gahinet's sector form. The paper's
        ``theta = 1.51 rad`` therefore asks for damping ``>= cos(1.51) = 0.0608``.
    """

    alpha_min: float
    alpha_max: float = math.inf
    theta: float = math.pi / 2

    def __post_init__(self):
        a_min = check_positive("alpha_min", self.alpha_min, allow_zero=True)
        if self.alpha_max is None:
            raise ValueError("alpha_max is missing; use math.inf for no upper bound")
        try:
            a_max = float(self.alpha_max)
        except (TypeError, ValueError):
            raise ValueError(f"alpha_max must be a number, got {self.alpha_max!r}") from None
        if math.isnan(a_max) or a_max <= 0:
            raise ValueError(f"alpha_max must be > 0, got {self.alpha_max!r}")
        if a_min >= a_max:
            raise ValueError(
                f"alpha_min must be smaller than alpha_max, got alpha_min = {a_min:g} "
                f">= alpha_max = {a_max:g}"
            )
        theta = check_in_range("theta", self.theta, 0.0, math.pi / 2, low_open=True, unit="rad")
        object.__setattr__(self, "alpha_min", a_min)
        object.__setattr__(self, "alpha_max", a_max)
        object.__setattr__(self, "theta", theta)

    # ---------------------------------------------------------------- facts
    @property
    def min_damping(self) -> float:
        """Smallest damping ratio inside the cone, ``cos(theta)``."""
        return math.cos(self.theta)

    @property
    def families(self) -> tuple[str, ...]:
        """Region constraint families that actually constrain something."""
        fam = ["alpha_min"]
        if math.isfinite(self.alpha_max):
            fam.append("alpha_max")
        if self.theta < math.pi / 2:
            fam.append("cone")
        return tuple(fam)

    def strip(self) -> tuple[np.ndarray, np.ndarray]:
        """``(L, M)`` of the vertical strip: ``L = diag(2 a_min, -2 a_max)``, ``M = diag(1, -1)``."""
        return np.diag([2 * self.alpha_min, -2 * self.alpha_max]), np.diag([1.0, -1.0])

    def cone(self) -> tuple[np.ndarray, np.ndarray]:
        """``(L, M)`` of the cone: ``L = 0``, ``M = [[sin t, cos t], [-cos t, sin t]]``."""
        s, c = math.sin(self.theta), math.cos(self.theta)
        return np.zeros((2, 2)), np.array([[s, c], [-c, s]])

    def lmi_matrices(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Chilali-Gahinet ``(L, M)`` per family (the solver and the figure use these)."""
        out = {"alpha_min": (np.array([[2 * self.alpha_min]]), np.array([[1.0]]))}
        if math.isfinite(self.alpha_max):
            out["alpha_max"] = (np.array([[-2 * self.alpha_max]]), np.array([[-1.0]]))
        if self.theta < math.pi / 2:
            out["cone"] = self.cone()
        return out

    def characteristic(self, z) -> dict[str, np.ndarray]:
        """Largest eigenvalue of ``L + z M + conj(z) M^T`` per family (negative: inside).

        ``z`` may be an array; the result has its shape. This is the region's
        characteristic function in Chilali and Gahinet's sense, evaluated from
        the same ``(L, M)`` the LMIs use.
        """
        z = np.asarray(z, dtype=complex)
        out = {}
        for name, (L, M) in self.lmi_matrices().items():
            F = L[None] + z.reshape(-1, 1, 1) * M[None] + np.conj(z).reshape(-1, 1, 1) * M.T[None]
            out[name] = np.linalg.eigvalsh(F)[:, -1].reshape(z.shape)
        return out

    def slack(self, eigenvalues) -> dict[str, np.ndarray]:
        """Signed distance-like slack per family (positive strictly inside).

        ``alpha_min``: ``-Re z - alpha_min``; ``alpha_max``: ``alpha_max + Re z``;
        ``cone``: ``sin(theta) (-Re z) - cos(theta) |Im z|`` (the distance to
        the cone's edge).
        """
        z = np.asarray(eigenvalues, dtype=complex)
        out = {"alpha_min": -z.real - self.alpha_min}
        if math.isfinite(self.alpha_max):
            out["alpha_max"] = self.alpha_max + z.real
        if self.theta < math.pi / 2:
            out["cone"] = math.sin(self.theta) * (-z.real) - math.cos(self.theta) * np.abs(z.imag)
        return out

    def contains(self, eigenvalues, tol: float = 0.0) -> np.ndarray:
        """Boolean array: every slack of the eigenvalue ``> tol`` (strictly inside for ``tol = 0``).

        A point on the boundary (e.g. the reference pole ``-0.1`` against
        ``alpha_min = 0.1``) is *not* inside, as the strict LMIs demand.
        """
        slacks = self.slack(eigenvalues)
        inside = np.ones(np.shape(eigenvalues), dtype=bool)
        for s in slacks.values():
            inside &= s > tol
        return inside
