"""Protocol: from the former ``sim`` module."""

from __future__ import annotations

from typing import Protocol, Sequence, runtime_checkable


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

    Optional methods (not part of the protocol check; the simulator's Python loop
    calls them where a controller has them, e.g.
    :class:`wtmrc.control.discon.DisconController`):

    ``plant_inputs(t, u_applied, wind_speed)``
        Called just before each :meth:`command` with the input ``(beta, T_g_d)``
        applied over the previous step (``u0`` at ``t = 0``) and the hub-height wind
        speed at ``t`` (m/s), which :meth:`command` does not receive.
    ``finish(t)``
        Called once after the run with its last time (the end, or the time of a
        divergence), e.g. to tell a library the run is over and free its resources.
        If the run raised instead, ``close()`` is called where it exists.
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


class FlatLawController:
    """:meth:`Controller.command` and :meth:`Controller.derivatives` of a law on flat rows, written once.

    The built-in laws (:mod:`wtmrc.control.laws`) read the controller's parameter row and the
    simulator's state row ``s = [omega_r, omega_g, delta_theta, T_g, x_c..., z]``; this base class
    builds that row from the protocol's arguments, calls the law and returns ``dx_c/dt``, the part
    of the law's output that belongs to the controller's states. A subclass sets
    :attr:`law_command` and :attr:`law_derivatives` (the law's functions, as ``staticmethod``) and
    keeps its parameter row, a list of floats, in ``_cp``; it adds ``initial_state``,
    ``reference_output`` and ``state_names``.
    """

    law_command = None
    law_derivatives = None

    @staticmethod
    def state_row(xc, x_plant, z) -> list[float]:
        """The law's state row ``[x_plant (4), xc..., z]`` as Python floats."""
        return [float(a) for a in x_plant] + [float(a) for a in xc] + [float(z)]

    def command(self, t, xc, x_plant, z, refs):
        return self.law_command(self._cp, self.state_row(xc, x_plant, z), float(z), refs[0], refs[1])

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied):
        s = self.state_row(xc, x_plant, z)
        out = [0.0] * len(s)
        self.law_derivatives(self._cp, s, float(z), refs[0], refs[1], u_cmd[0], u_cmd[1], u_applied[0],
                             u_applied[1], out)
        return out[4:-1]
