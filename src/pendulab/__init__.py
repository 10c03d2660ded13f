"""pendulab: model, linearize, design, simulate, estimate and identify inverted pendulums.

.. code-block:: python

    import pendulab as pl
    p = pl.plant("furuta/srv02-high-gear")       # or pl.plant("cartpole", m=0.2)
    sys = p.linearize()                          # a named control.StateSpace about upright
    c = pl.lqr(sys, Q=[10, 100, 1, 1], R=1).controller(dt=0.005)
    r = pl.simulate(p, c, [0, 0.1, 0, 0], duration=3)
    r.metrics["iae"], r.plot()                   # measured on the pendulum angle (alpha)
    res = pl.Sweep("examples/cartpole-lqr-sweep.toml",
                   initial={"theta": pl.Uniform(-0.3, 0.3)},
                   params={"m": pl.ScaleUniform(0.8, 1.2)}).run(1000)

Angle convention (whole toolkit): for every inverted plant the pendulum angle is 0 when the
pendulum stands **upright**, and positive when the pendulum leans towards the positive direction
of the base's motion (cart/carriage +x, wheel roll forward, arm +theta).  The crane's rod angle
is also measured from upright, so its natural hanging equilibrium is ``theta = pi``.

Everything is imported lazily: ``import pendulab`` is cheap, and a missing optional extra
(``sim``: numba; ``cluster``: dask; ``live``: pymodbus, aiohttp) is reported in one line with
its ``pip install 'pendulab[...]'`` hint when first needed.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.2.0"

#: public name -> (module, attribute)
_EXPORTS: dict[str, tuple[str, str]] = {
    # plants
    "plant": ("pendulab.api", "plant"),
    "get_plant": ("pendulab.plants.registry", "get_plant"),
    "plant_kinds": ("pendulab.plants.registry", "plant_kinds"),
    "presets": ("pendulab.plants.registry", "presets"),
    # design
    "lqr": ("pendulab.api", "lqr"),
    "dlqr": ("pendulab.api", "dlqr"),
    "place": ("pendulab.api", "place"),
    "pidtune": ("pendulab.api", "pidtune"),
    "pid_analytic": ("pendulab.api", "pid_analytic"),
    "rst": ("pendulab.api", "rst"),
    "swingup": ("pendulab.design.swingup", "swingup"),
    "summary": ("pendulab.design.summary", "summary"),
    "discretize": ("pendulab.design.discretize", "discretize"),
    # analysis
    "stepinfo": ("pendulab.analysis.stepinfo", "stepinfo"),
    "stability_margins": ("pendulab.analysis.margins", "stability_margins"),
    # controllers (runtime)
    "StateFeedback": ("pendulab.controllers", "StateFeedback"),
    "PID": ("pendulab.controllers", "PID"),
    "RST": ("pendulab.controllers", "RST"),
    "LTIController": ("pendulab.controllers", "LTIController"),
    "SwingUpSupervisor": ("pendulab.controllers", "SwingUpSupervisor"),
    # simulation
    "simulate": ("pendulab.sim.engine", "simulate"),
    "RunSettings": ("pendulab.sim.engine", "RunSettings"),
    "Actuator": ("pendulab.sim.engine", "Actuator"),
    "Encoder": ("pendulab.sim.engine", "Encoder"),
    "FDVelocity": ("pendulab.sim.engine", "FDVelocity"),
    "Gyro": ("pendulab.sim.engine", "Gyro"),
    "IMU": ("pendulab.sim.engine", "IMU"),
    "Disturbance": ("pendulab.sim.engine", "Disturbance"),
    "load_scenario": ("pendulab.sim.scenario", "load_scenario"),
    "Sweep": ("pendulab.sim.sweep", "Sweep"),
    "Uniform": ("pendulab.sim.sweep", "Uniform"),
    "Normal": ("pendulab.sim.sweep", "Normal"),
    "ScaleUniform": ("pendulab.sim.sweep", "ScaleUniform"),
    # estimation
    "ComplementaryFilter": ("pendulab.estimation", "ComplementaryFilter"),
    "AngleBiasKalman": ("pendulab.estimation", "AngleBiasKalman"),
    "FirstOrderVelocityFilter": ("pendulab.estimation", "FirstOrderVelocityFilter"),
    "ExponentialSmoother": ("pendulab.estimation", "ExponentialSmoother"),
    # identification
    "SecondOrderIdentifier": ("pendulab.identify.second_order", "SecondOrderIdentifier"),
    "DCMotorIdentifier": ("pendulab.identify.motor", "DCMotorIdentifier"),
    # code generation
    "generate_code": ("pendulab.codegen", "generate_loop"),
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str) -> Any:  # lazy re-exports keep ``import pendulab`` fast
    try:
        mod, attr = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'pendulab' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(mod), attr)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
