"""Partial load: from the former ``baseline`` module."""

from __future__ import annotations


def partial_load_torque(omega_g: float, omega_g_ref: float, T_g_ref: float, c2: float,
                        slip_speed_ratio: float) -> float:
    """The NREL 5 MW baseline's region-2 / 2.5 torque relative to the references.

    ``T_g,ref * max(c_2 r**2, (r - r_s) / (1 - r_s))`` with ``r = omega_g / omega_g,ref`` and
    ``r_s = slip_speed_ratio`` (the report's value: :data:`wtmrc.plant.operating_strategy.SLIP_SPEED_RATIO`)
    (Jonkman et al. 2009, NREL/TP-500-38060, section 7.4; see :class:`PIBaseline`).
    The fallback torque limit of the PI baseline and of the MRC controllers
    (:class:`wtmrc.control.MRCPDCController`, ``partial_load``).
    """
    r = omega_g / omega_g_ref
    return T_g_ref * max(c2 * r * r, (r - slip_speed_ratio) / (1.0 - slip_speed_ratio))


#: Generator-speed band, in p.u. of the speed reference, of the MRC's torque-reference derating
#: (:func:`derated_torque_reference`): below its lower end the optimal-mode torque, above its upper
#: end the operator's reference, linear in between.
DERATING_BAND = (0.85, 0.90)


def derated_torque_reference(omega_g: float, omega_g_ref: float, T_g_ref: float, c2: float,
                             band: tuple[float, float] = DERATING_BAND) -> float:
    """The torque reference that a partial-load rotor can follow, for the MRC's reference model.

    With ``r = omega_g / omega_g,ref`` and ``(r_lo, r_hi) = band``::

        T_g,ref                                    for r >= r_hi
        T_g,ref * ((1 - f) c_2 r**2 + f),          f = (r - r_lo) / (r_hi - r_lo), r_lo < r < r_hi
        T_g,ref * c_2 r**2                          for r <= r_lo

    ``c_2 r**2`` is the optimal-mode law of the NREL 5 MW baseline in p.u. of the
    reference (:func:`wtmrc.plant.operating_strategy.optimal_mode_constant`, Jonkman et al. 2009, section 7.4), the
    torque at which the rotor neither stalls nor races in partial load; the band is
    the region 2.5 transition, put below the speed dips of full-load operation
    (which stay above 0.95 p.u. at 14-18 m/s) so that it leaves the full-load
    behaviour alone. Used by :class:`wtmrc.control.MRCPDCController` with
    ``derate=True`` (the book's ``mrc-2dof``).
    """
    r_lo, r_hi = band
    r = omega_g / omega_g_ref
    if r >= r_hi:
        return T_g_ref
    optimal = c2 * r * r
    if r <= r_lo:
        return T_g_ref * optimal
    f = (r - r_lo) / (r_hi - r_lo)
    return T_g_ref * ((1.0 - f) * optimal + f)

