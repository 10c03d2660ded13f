"""What a design does on its model: closed-loop poles, stability, N̄, step response, margins.

:func:`summary` is what ``pendulab design`` prints and what a notebook user asks of a design:

* state feedback on ``(A, B, C, D)`` (continuous, or discrete with ``dt``): the poles of
  ``A - BK``; for one input, the reference gain ``N̄`` of one tracked output, the step response
  of ``u = -Kx + N̄ r`` (MATLAB ``stepinfo`` fields) and the margins of the loop broken at the
  plant input (``K (sI - A)⁻¹ B``);
* a PID or RST design: its own closed-loop poles, step response and margins.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import PendulabError

__all__ = ["summary"]


def _stepinfo_dict(sys: Any) -> dict[str, Any] | None:
    from ..analysis.stepinfo import stepinfo

    try:
        info = stepinfo(sys, on_unstable="flag")
    except PendulabError:
        return None
    return info.as_dict() if info.stable else None


def _state_feedback(system: Any, design: Any, output: str | int | None) -> dict[str, Any]:
    import control

    from ..analysis._lti import channel_index, to_statespace
    from ..analysis.margins import stability_margins
    from .statefeedback import reference_gain

    ss = to_statespace(system)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C, ss.D))
    dt = float(ss.dt) if ss.dt else None
    K = np.atleast_2d(np.asarray(design.K, dtype=float))
    poles = np.linalg.eigvals(A - B @ K)
    out: dict[str, Any] = {
        "K": K,
        "states": list(ss.state_labels),
        "inputs": list(ss.input_labels),
        "closed_loop_poles": poles,
        "stable": bool(np.all(np.abs(poles) < 1) if dt else np.all(np.real(poles) < 0)),
        "dt": dt,
    }
    m = B.shape[1]
    outputs = list(ss.output_labels)
    if m == 1 and (output is not None or len(outputs) == 1):
        o = channel_index(ss, output, "output")
        Co, Do = C[[o], :], D[[o], :]
        try:
            Nbar = reference_gain(A, B, Co, K, D=Do, dt=dt)
            cl = control.ss(A - B @ K, B @ Nbar, Co - Do @ K, Do @ Nbar, dt or 0)
            out["Nbar"] = Nbar
            out["reference_output"] = outputs[o]
            out["stepinfo"] = _stepinfo_dict(cl)
        except PendulabError:  # no reference scaling exists (a zero DC gain): no step response
            out["stepinfo"] = None
    if m == 1:
        loop = control.ss(A, B, K, np.zeros((1, 1)), dt or 0)  # broken at the plant input
        try:
            out["margins"] = stability_margins(loop).as_dict()
        except PendulabError:
            out["margins"] = None
    return out


def summary(system: Any, design: Any, *, output: str | int | None = None) -> dict[str, Any]:
    """Closed-loop poles, stability, N̄, step response and margins of ``design`` on ``system``.

    Parameters
    ----------
    system : control.StateSpace or control.TransferFunction
        The model the design was made for (discrete when the design is: ``dlqr`` on the ZOH
        model).  Ignored for PID and RST designs, which carry their own model.
    design : StateFeedbackDesign, PIDDesign or RSTDesign
    output : str or int, optional
        The tracked output for N̄ and the step response (state feedback with several outputs).

    Returns
    -------
    dict
        ``closed_loop_poles``, ``stable`` and, when they exist, ``Nbar``, ``reference_output``,
        ``stepinfo`` (MATLAB fields) and ``margins``.
    """
    from .pid import PIDDesign
    from .rst import RSTDesign
    from .statefeedback import StateFeedbackDesign

    if isinstance(design, StateFeedbackDesign):
        return _state_feedback(system, design, output)
    if isinstance(design, PIDDesign):
        return {
            "closed_loop_poles": design.closed_loop_poles,
            "stable": design.stable,
            "stepinfo": design.stepinfo.as_dict() if design.stepinfo else None,
            "margins": design.margins.as_dict() if design.margins else None,
        }
    if isinstance(design, RSTDesign):
        return {
            "closed_loop_poles": design.closed_loop_poles,
            "stable": design.stable,
            "stepinfo": _stepinfo_dict(design.closed_loop_tf()) if design.stable else None,
            "dt": design.dt,
        }
    raise TypeError(f"summary: expected a design result (StateFeedbackDesign, PIDDesign, RSTDesign), "
                    f"got {type(design).__name__}")
