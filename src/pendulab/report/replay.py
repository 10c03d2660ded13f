"""HOOK — each seed's controller replayed *as printed* next to the corrected design.

Issue 12, item 1 (the simulation side) fills :func:`replay`: for a seed it runs the document's
own controller exactly as printed (gains, units, sample time, filters, saturation, firmware
quirks; scenario files ``examples/seeds/*-as-printed.toml``) and the corrected design on the
nonlinear plant, and returns one overlay figure (same axes, every axis with its unit) and one
line saying what happens and why. The report shows it in each chapter's "Replayed as printed"
part and the outcome line in the closing note; until then both say it is not replayed yet.

Contract (what :mod:`pendulab.report.build` relies on):

* ``replay(seed, runs)`` returns a :class:`Replay` or ``None``; *runs* are the chapter's
  already simulated :class:`~pendulab.report.simulation.SimRun` (reuse them if the scenarios
  are among the seed's examples);
* it must not raise for a seed it does not cover (return ``None``);
* ``Replay.png`` is a complete PNG; ``Replay.outcome`` is one line of plain text.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Replay", "replay"]


@dataclass(frozen=True)
class Replay:
    """The as-printed replay of one seed.

    Attributes
    ----------
    png : bytes
        Overlay of the as-printed and corrected runs (same axes and units).
    outcome : str
        One line: what the printed controller does on the nonlinear plant and why.
    printed_scenario, corrected_scenario : str
        Scenario file names (``examples/seeds/...``).
    caption : str
        Figure caption.
    """

    png: bytes
    outcome: str
    printed_scenario: str = ""
    corrected_scenario: str = ""
    caption: str = ""


def replay(seed: str, runs) -> Replay | None:
    """The seed's controller replayed as printed vs corrected, or None (not implemented yet)."""
    del seed, runs
    return None
