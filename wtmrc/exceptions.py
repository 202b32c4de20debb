"""Exceptions of ``wtmrc``.

They subclass the built-in exceptions, as python-control's do, so that
``except ValueError`` or ``except RuntimeError`` still catches them.
"""

from __future__ import annotations

__all__ = ["SynthesisError", "VerificationError", "SimulationDiverged", "EstimatorLostTrack", "CampaignInterrupted",
           "WorkerDied", "ClusterUnavailable", "OutputError", "TurbineFileError", "UnknownGroupError",
           "DisconFileError", "DisconInputError", "DisconFailed", "ExportError",
           "OpenFASTNotFound", "OpenFASTFailed", "OpenFASTCaseError"]


class SynthesisError(RuntimeError):
    """An LMI problem was infeasible, or the solver could not certify it.

    Attributes
    ----------
    status : str
        The solver status reported by cvxpy (for example ``"infeasible"``,
        ``"optimal_inaccurate"``, ``"solver_error"``).
    culprit : str or None
        The constraint family whose removal makes the problem feasible, when
        that was determined (for example ``"alpha_max"`` or ``"hinf"``).
    """

    def __init__(self, message: str, *, status: str, culprit: str | None = None):
        super().__init__(message)
        self.status = status
        self.culprit = culprit


class VerificationError(RuntimeError):
    """A solved design failed its independent numerical verification."""


class SimulationDiverged(RuntimeError):
    """A closed-loop simulation left the physically meaningful range."""


class EstimatorLostTrack(SimulationDiverged):
    """An estimator's wind estimate left the range of the rotor-performance table.

    Attributes
    ----------
    time : float
        Time of the sample, s.
    estimator : str
        Class name of the estimator.
    wind_speed, rotor_speed : float
        The estimates that left the range (m/s, rad/s).
    """

    def __init__(self, message: str, *, time: float, estimator: str, wind_speed: float, rotor_speed: float):
        super().__init__(message)
        self.time = float(time)
        self.estimator = estimator
        self.wind_speed = float(wind_speed)
        self.rotor_speed = float(rotor_speed)


class CampaignInterrupted(KeyboardInterrupt):
    """A Monte Carlo campaign was interrupted (Ctrl-C); says how many runs were kept and where.

    Attributes
    ----------
    finished, total : int
        Runs finished (and, with a run log, kept) and runs of the campaign.
    """

    def __init__(self, message: str, *, finished: int = 0, total: int = 0):
        super().__init__(message)
        self.finished = finished
        self.total = total


class WorkerDied(RuntimeError):
    """A worker process of a Monte Carlo campaign died (killed, out of memory, failed to start)."""


class ClusterUnavailable(RuntimeError):
    """The Dask scheduler of a Monte Carlo campaign did not answer, had no worker, or its workers lack wtmrc."""


class OutputError(OSError):
    """Writing an output file failed (disk full, folder removed, ...); names the file."""


class TurbineFileError(ValueError):
    """A turbine file is malformed: the message names the file, the key, the value and what is allowed."""


class DisconFileError(ValueError):
    """A ROSCO ``DISCON.IN`` file lacks what is read from it: the message names the file and the entry."""


class UnknownGroupError(ValueError):
    """A figure group that :data:`GROUPS` does not have."""


class ExportError(ValueError):
    """Exporting a controller as a DISCON library failed: no C compiler, a failed compile, a controller the
    C port does not support, or a parameter file that does not read back; the message says which and what
    to do."""


class DisconInputError(ValueError):
    """A DISCON controller library or its parameter file cannot be used: a missing file, a file that is
    not a shared library, a library without a ``DISCON`` entry point, or a parameter file the library
    rejects at its first call (the message is then the library's own)."""


class DisconFailed(RuntimeError):
    """A DISCON controller library stopped a run: it returned ``aviFAIL < 0`` after its first call.

    Attributes
    ----------
    time : float
        Simulation time of the failing call, s.
    """

    def __init__(self, message: str, *, time: float):
        super().__init__(message)
        self.time = float(time)


class OpenFASTNotFound(RuntimeError):
    """No OpenFAST executable: none in ``WTMRC_OPENFAST``, on ``PATH`` or in the cache that
    ``python3 dev.py openfast`` builds (the message names that command), or one that is not OpenFAST 5."""


class OpenFASTFailed(RuntimeError):
    """An OpenFAST run ended with an error (a non-zero exit, an error of ``FAST_Solution``, no output
    file); the message holds the last lines of its log.

    Attributes
    ----------
    log : pathlib.Path
        The run's log (OpenFAST's standard output and error).
    """

    def __init__(self, message: str, *, log):
        super().__init__(message)
        self.log = log


class OpenFASTCaseError(ValueError):
    """An OpenFAST case cannot be written or read: a model file without the key to edit, a step that does
    not divide the controller's interval, a missing controller file, an output file that does not read."""
