"""Constrained LMI synthesis of the MRC PDC controller, and its verification.

The public names of four modules, one concept each, under the one name that
the chapters, the design and the tests import (``from wtmrc.lmi import ...``):

==========================  ====================================================================
module                      what it holds
==========================  ====================================================================
``wtmrc.region``            :class:`DRegion`: the D-region and its Chilali-Gahinet ``(L, M)``
``wtmrc.scaling``           :class:`Scaling`: the units of the LMI problems (per unit)
``wtmrc.synthesis``         :func:`synthesize`, :func:`minimal_gamma` -> :class:`PDCGains`; the
                            formulations (:data:`FORMULATIONS`) and what their LMIs guarantee
``wtmrc.verification``      :func:`verify` -> :class:`Verification` (numpy only), :func:`analyse`
                            (gains fixed) -> :class:`AnalysisResult`, :func:`hinf_norm`,
                            :func:`check_controllable`
==========================  ====================================================================

Nothing here trusts the solver: :func:`verify` recomputes every LMI and every
closed-loop eigenvalue in numpy from the returned gains.
"""

from __future__ import annotations

from wtmrc.region import DRegion
from wtmrc.scaling import Scaling
from wtmrc import synthesis as _synthesis
from wtmrc.synthesis import (
    INPUT_BOUND_STAGE1_OPTIONS,  # noqa: F401 (not in __all__, importable as before)
    PDCGains,
    minimal_gamma,
    synthesize,
)
from wtmrc.verification import (
    AnalysisResult,
    EigenRow,
    LMIRow,
    Verification,
    _FixedGains,  # noqa: F401 (private, used by wtmrc.design)
    analyse,
    check_controllable,
    hinf_norm,
    verify,
)

#: Constraint families of the synthesis, in the order they are reported.
FAMILIES = _synthesis.FAMILIES
#: Synthesis formulations (see ``wtmrc.synthesis`` and the chapter *Constraint LMI optimisation*).
FORMULATIONS = _synthesis.FORMULATIONS
#: With ``input_ball``: the least input bound ``mu**2`` found is relaxed by this factor and the
#: synthesis re-solved as a feasibility problem strictly inside (see :func:`synthesize`).
INPUT_BOUND_BACKOFF = _synthesis.INPUT_BOUND_BACKOFF

__all__ = [
    "FAMILIES",
    "FORMULATIONS",
    "INPUT_BOUND_BACKOFF",
    "AnalysisResult",
    "DRegion",
    "EigenRow",
    "LMIRow",
    "PDCGains",
    "Scaling",
    "Verification",
    "analyse",
    "check_controllable",
    "hinf_norm",
    "minimal_gamma",
    "synthesize",
    "verify",
]
