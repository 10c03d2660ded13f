"""The registered tasks: which plant, sensors, actuator, rates, start, limits and reward.

One :class:`Task` per Gymnasium id; the environments (:mod:`.pendulum`) read nothing else.  The
sensors and actuators follow the shipped example scenarios of each preset (004's encoders and
velocity smoothing on the Furuta pendulum, 000's IMU and Hall encoder on the drone, ...).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from ..sim.engine import IMU, Actuator, Encoder, FDVelocity, Gyro

__all__ = ["Task", "TASKS"]

Kind = Literal["balance", "swing-up", "damping"]


@dataclass(frozen=True)
class Task:
    """One environment id.

    ``angle`` is the plant's pendulum angle (``plant.swing_angle``); its reference is upright
    (0) except for ``damping`` (hanging, π).  ``start`` is the nominal start state's angle, and
    the start is drawn uniformly ``±start_spread`` around it in every state.
    """

    id: str
    kind: str
    preset: str | None
    task: Kind
    dt: float
    substeps: int
    u_max: float
    max_episode_steps: int
    angle_limit: float = 0.0  # balance: the episode ends beyond it (rad); 0: never
    base: str | None = None  # state whose |value| > base_limit ends the episode (cart track)
    base_limit: float = 0.0
    start_angle: float = 0.0
    start_spread: float = 0.05
    pwm_bits: int = 0
    bridge_drop: float = 0.0
    sensors: tuple = ()
    render_base: str | None = None  # state drawn as the base's horizontal position
    render_base_scale: float = 1.0
    params: dict = field(default_factory=dict)

    @property
    def angle_ref(self) -> float:
        """Reference of the pendulum angle: upright 0, hanging π (damping)."""
        return math.pi if self.task == "damping" else 0.0

    def actuator(self) -> Actuator:
        """The actuator model of the task."""
        return Actuator(u_max=self.u_max, pwm_bits=self.pwm_bits, bridge_drop=self.bridge_drop)


_FURUTA_SENSORS = (Encoder(state="theta", ppr=600), Encoder(state="alpha", ppr=600),
                   FDVelocity(state="theta_dot", source="theta", T=0.0283),
                   FDVelocity(state="alpha_dot", source="alpha", T=0.0283))
_WHEEL_SENSORS = (Encoder(state="theta", ppr=1000, quadrature=2),
                  FDVelocity(state="theta_dot", source="theta", T=0.005))
_DRONE_SENSORS = (Encoder(state="phi", ppr=660),
                  IMU(theta="theta", theta_dot="theta_dot", base_velocity="phi_dot", base_scale=0.034,
                      d=0.05, acc_noise=0.05, gyro_noise=0.002, gyro_bias=0.01,
                      bias_compensation=0.01, T=0.5),
                  Gyro(state="theta_dot"), FDVelocity(state="phi_dot", source="phi"))
_CHASSIS_SENSORS = (IMU(theta="theta", theta_dot="theta_dot", base_velocity="phi_dot",
                        base_scale=0.034, d=0.07, acc_noise=0.05, gyro_noise=0.002, T=0.75),)


def _tasks() -> dict[str, Task]:
    t = [
        Task("pendulab/CartPole-Balance-v0", "cartpole", None, "balance", 0.02, 4, 10.0, 500,
             angle_limit=0.2095, base="x", base_limit=2.4, render_base="x"),
        Task("pendulab/CartPole-SwingUp-v0", "cartpole", None, "swing-up", 0.02, 4, 10.0, 1000,
             base="x", base_limit=2.4, start_angle=math.pi, render_base="x"),
        Task("pendulab/Furuta-Balance-v0", "furuta", "furuta/srv02-high-gear", "balance", 0.005, 5,
             12.0, 1000, angle_limit=0.5, pwm_bits=10, sensors=_FURUTA_SENSORS,
             render_base="theta", render_base_scale=0.215),
        Task("pendulab/Furuta-SwingUp-v0", "furuta", "furuta/srv02-high-gear", "swing-up", 0.005, 5,
             12.0, 2000, start_angle=math.pi, pwm_bits=10, sensors=_FURUTA_SENSORS,
             render_base="theta", render_base_scale=0.215),
        Task("pendulab/ReactionWheel-Balance-v0", "reaction-wheel", "reaction-wheel/bike-disc",
             "balance", 0.002, 2, 10.06, 2500, angle_limit=0.5, sensors=_WHEEL_SENSORS),
        Task("pendulab/ReactionWheel-SwingUp-v0", "reaction-wheel", "reaction-wheel/bike-disc",
             "swing-up", 0.002, 2, 10.06, 5000, start_angle=math.pi, sensors=_WHEEL_SENSORS),
        Task("pendulab/Drone-Balance-v0", "two-wheeled", "two-wheeled/drone", "balance", 0.005, 20,
             10.8, 1000, angle_limit=0.8, pwm_bits=8, bridge_drop=0.5, sensors=_DRONE_SENSORS,
             render_base="phi", render_base_scale=0.034),
        Task("pendulab/VerticalChassis-Balance-v0", "two-wheeled", "two-wheeled/vertical-chassis",
             "balance", 0.005, 2, 6.96, 1000, angle_limit=0.8, pwm_bits=8,
             sensors=_CHASSIS_SENSORS, render_base="phi", render_base_scale=0.034),
        Task("pendulab/Crane-Damping-v0", "crane", "crane/printer-rail", "damping", 0.025, 5, 5.0,
             400, base="x", base_limit=0.5, start_angle=math.pi, start_spread=0.3,
             sensors=(Encoder(state="theta", ppr=1000),), render_base="x"),
    ]
    return {k.id: k for k in t}


#: every registered id -> its task
TASKS: dict[str, Task] = _tasks()
