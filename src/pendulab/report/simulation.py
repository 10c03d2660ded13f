"""The nonlinear closed-loop runs of a seed: its example scenarios, simulated and plotted.

A scenario belongs to a seed when its ``[plant] preset`` is the seed's preset, so adding an
example file to ``examples/`` adds it to the report; nothing here lists scenarios by hand.
"""

from __future__ import annotations

import dataclasses
import io
import tomllib
import warnings
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..sim.scenario import Scenario

__all__ = ["SimRun", "default_examples_dir", "scenarios_for", "run_scenario", "run_scenarios"]


@dataclass
class SimRun:
    """One simulated scenario, ready to show."""

    path: Path
    name: str
    description: str
    png: bytes
    metrics: dict[str, Any]
    design: dict[str, Any]
    controller: str
    non_idealities: list[str]
    warnings: list[str] = field(default_factory=list)
    seconds: float = 0.0
    overrides: tuple[str, ...] = ()


def default_examples_dir() -> Path | None:
    """``examples/`` of a source checkout (``src/pendulab/../../examples``), if present."""
    import pendulab

    cand = Path(pendulab.__file__).resolve().parents[2] / "examples"
    return cand if cand.is_dir() else None


def scenarios_for(preset: str, examples: Path | None) -> list[Path]:
    """Example scenario files whose plant preset is *preset*, sorted by file name."""
    if examples is None or not examples.is_dir():
        return []
    out = []
    for f in sorted(examples.glob("*.toml")):
        try:
            data = tomllib.loads(f.read_text(encoding="utf-8"))
        except (OSError, tomllib.TOMLDecodeError):
            continue
        if data.get("plant", {}).get("preset") == preset:
            out.append(f)
    return out


def _non_idealities(sc: Scenario) -> list[str]:
    """Human-readable list of what makes the run differ from the ideal linear loop."""
    items = []
    act = sc.actuator
    defaults = {f.name: f.default for f in dataclasses.fields(act)}
    parts = [f"{k} = {v:g}" for k, v in dataclasses.asdict(act).items()
             if isinstance(v, float | int) and not isinstance(v, bool) and v != defaults.get(k)]
    if parts:
        items.append("actuator: " + ", ".join(parts))
    for s in sc.sensors:
        items.append(f"sensor: {s!r}")
    for d in sc.disturbances:
        items.append(f"disturbance: {d!r}")
    r = sc.run
    items.append(f"sampled control: dt = {r.dt:g} s ({r.substeps} integration substeps)"
                 + (", one-sample delay" if r.delay else ""))
    return items


def run_scenario(path: Path, overrides: list[str] | None = None) -> SimRun:
    """Load, simulate and plot one scenario (warnings are recorded, not printed)."""
    import time

    from ..sim.outputs import plot_run
    from ..sim.scenario import load_scenario

    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sc = load_scenario(path, overrides=list(overrides or []))
        result = sc.simulate()
    buf = io.BytesIO()
    plot_run(result, title=f"{sc.name} (nonlinear, closed loop)").savefig(buf, format="png", dpi=110)
    msgs = list(dict.fromkeys(str(w.message) for w in caught))
    return SimRun(
        path=Path(path),
        name=sc.name,
        description=sc.description,
        png=buf.getvalue(),
        metrics=dict(result.metrics),
        design=dict(sc.design),
        controller=repr(sc.controller),
        non_idealities=_non_idealities(sc),
        warnings=msgs,
        seconds=time.perf_counter() - t0,
        overrides=tuple(overrides or ()),
    )


def run_scenarios(jobs: Iterable[tuple[str | Path, Iterable[str]]]) -> list[SimRun]:
    """:func:`run_scenario` for each ``(path, overrides)`` (a worker-process entry point)."""
    return [run_scenario(Path(p), list(ov)) for p, ov in jobs]
