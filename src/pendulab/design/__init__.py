"""Controller design: PID, state feedback and observers, RST, swing-up, discretization.

Every design returns a result object whose ``controller(dt=...)`` makes the runtime controller
of :mod:`pendulab.controllers` (``StateFeedbackDesign`` -> ``StateFeedback``, ``PIDDesign`` ->
``PID``, ``RSTDesign`` -> ``RST``, ``SwingUpDesign`` -> ``SwingUpSupervisor``), and
:func:`summary` reports N̄, margins and the step response of a design on its model.
"""

from __future__ import annotations

from .discretize import METHODS, discretize
from .pid import PIDDesign, PIDGains, closed_loop_poles, phillips_harbor, pid_analytic, pid_spec, pid_tune
from .rst import (
    RSTDesign,
    closed_loop_polynomial,
    desired_polynomial,
    polynomial_roots,
    rst_from_continuous,
    rst_place,
    solve_diophantine,
    sylvester_matrix,
)
from .statefeedback import (
    StateFeedbackDesign,
    acker,
    controllability_matrix,
    dlqr,
    kalman_gain,
    lqr,
    lqr_integral,
    observability_matrix,
    observer_place,
    place,
    reference_gain,
)
from .summary import summary
from .swingup import SwingUpDesign, swingup

__all__ = [
    "PIDGains",
    "PIDDesign",
    "phillips_harbor",
    "pid_analytic",
    "pid_tune",
    "pid_spec",
    "closed_loop_poles",
    "StateFeedbackDesign",
    "SwingUpDesign",
    "swingup",
    "summary",
    "controllability_matrix",
    "observability_matrix",
    "place",
    "acker",
    "lqr",
    "dlqr",
    "lqr_integral",
    "reference_gain",
    "observer_place",
    "kalman_gain",
    "RSTDesign",
    "sylvester_matrix",
    "solve_diophantine",
    "rst_place",
    "rst_from_continuous",
    "desired_polynomial",
    "closed_loop_polynomial",
    "polynomial_roots",
    "discretize",
    "METHODS",
]
