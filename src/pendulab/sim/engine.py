"""One closed-loop run: configuration objects, the compiled run, and an adaptive reference.

The plant dynamics come from the plant library's generated modules, the controller from
:mod:`pendulab.controllers`; nothing here restates any physics or control law.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .. import layout as L
from ..errors import ParameterError, PendulabError, unknown

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from ..controllers import Controller
    from ..plants.base import Plant

__all__ = [
    "Actuator",
    "Encoder",
    "FDVelocity",
    "Gyro",
    "IMU",
    "Disturbance",
    "RunSettings",
    "SimResult",
    "simulate",
    "simulate_reference",
    "pack",
    "Stepper",
]


def _pos(name: str, v: float, *, allow_zero: bool = False) -> float:
    if not isinstance(v, int | float) or not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        rel = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name} must be {rel}, got {v!r}")
    return float(v)


@dataclass(frozen=True)
class Actuator:
    """Actuator non-idealities, applied in this order to the controller's command.

    Parameters
    ----------
    u_max : float
        Saturation (symmetric), in the plant input's unit; 0 = none.
    dead_zone : float
        Physical dead band: commands with ``|u| < dead_zone`` produce nothing.
    dead_zone_comp : float
        Firmware compensation: a non-zero command is mapped to
        ``sign(u) (dz + |u| (u_max - dz)/u_max)`` (e.g. 001's PWM map 585..1023 of 1023).
    dead_zone_offset : float
        Firmware compensation by an added offset: a non-zero command becomes
        ``sign(u) (|u| + offset)`` before the saturation (002: ±200 of 255 PWM counts).
    pwm_bits : int
        PWM resolution; the command is rounded to ``2**bits - 1`` levels over ``±u_max``.
    bridge_drop : float
        H-bridge (and cable) voltage drop subtracted from ``|u|``.
    current_limit : float
        Armature current limit, A (0 = none); needs ``motor_R``, ``motor_ke`` and the speed
        state(s) whose difference is the motor output speed.
    """

    u_max: float = 0.0
    dead_zone: float = 0.0
    dead_zone_comp: float = 0.0
    dead_zone_offset: float = 0.0
    pwm_bits: int = 0
    bridge_drop: float = 0.0
    current_limit: float = 0.0
    motor_R: float = 0.0
    motor_ke: float = 0.0
    speed_state: str | None = None
    speed_state_minus: str | None = None

    def __post_init__(self) -> None:
        for f in ("u_max", "dead_zone", "dead_zone_comp", "dead_zone_offset", "bridge_drop",
                  "current_limit"):
            _pos(f"actuator.{f}", getattr(self, f), allow_zero=True)
        if self.dead_zone_offset and not self.u_max:
            raise ParameterError("actuator.dead_zone_offset needs actuator.u_max (the full scale)")
        if self.dead_zone_offset and self.dead_zone_comp:
            raise ParameterError("actuator: dead_zone_comp and dead_zone_offset are two ways of the "
                                 "same compensation; give one")
        if self.dead_zone_comp and not self.u_max:
            raise ParameterError("actuator.dead_zone_comp needs actuator.u_max (the full scale)")
        if self.u_max and self.dead_zone_comp >= self.u_max:
            raise ParameterError(
                f"actuator.dead_zone_comp ({self.dead_zone_comp}) must be < u_max ({self.u_max})"
            )
        if not isinstance(self.pwm_bits, int) or not 0 <= self.pwm_bits <= 32:
            raise ParameterError(f"actuator.pwm_bits must be an integer 0..32, got {self.pwm_bits!r}")
        if self.pwm_bits and not self.u_max:
            raise ParameterError("actuator.pwm_bits needs actuator.u_max (the full scale)")
        if self.current_limit and not (self.motor_R > 0 and self.speed_state):
            raise ParameterError(
                "actuator.current_limit needs motor_R > 0, motor_ke and speed_state"
            )


@dataclass(frozen=True)
class Encoder:
    """Incremental encoder on an angle (or position) state: quantum ``2π/(ppr·quadrature)``
    (times ``scale`` for a linear axis, e.g. the pulley radius), plus a zero error
    (:attr:`offset`: ``zero_offset``, and the error of a zero calibration at ``calibrated_at``)."""

    state: str
    ppr: float
    quadrature: int = 4
    scale: float = 1.0
    noise: float = 0.0
    zero_offset: float = 0.0
    calibrated_at: float | None = None

    def __post_init__(self) -> None:
        _pos("Encoder.ppr (pulses per revolution)", self.ppr)
        for f in ("zero_offset",) + (("calibrated_at",) if self.calibrated_at is not None else ()):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"Encoder.{f} must be a finite number (state units), got {v!r}")
        if self.quadrature not in (1, 2, 4):
            raise ParameterError(f"Encoder.quadrature must be 1, 2 or 4 edges per pulse, got "
                                 f"{self.quadrature!r}")
        _pos("Encoder.scale", self.scale)
        _pos("Encoder.noise (std, state units)", self.noise, allow_zero=True)

    @property
    def quantum(self) -> float:
        """Smallest measurable step, state units."""
        return 2.0 * math.pi * self.scale / (self.ppr * self.quadrature)

    @property
    def offset(self) -> float:
        """Zero error of the reading, state units: ``zero_offset`` plus, with ``calibrated_at``,
        the error of a firmware's zero calibration (004: the pendulum hanging at pi), which
        stores the quantized reading there as ``calibrated_at``."""
        off = float(self.zero_offset)
        if self.calibrated_at is not None:
            q = self.quantum
            err = float(self.calibrated_at) - round(self.calibrated_at / q) * q
            if abs(err) > 1e-9 * q:  # a whole number of counts calibrates exactly
                off += err
        return off


@dataclass(frozen=True)
class FDVelocity:
    """Velocity by finite difference of a measured position every ``every`` samples, then the
    first-order filter of 001 eq. (20) with time constant ``T`` (0: no filter)."""

    state: str
    source: str
    every: int = 1
    T: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.every, bool) or not isinstance(self.every, int) or self.every < 1:
            raise ParameterError(f"FDVelocity.every must be an integer >= 1 (samples), got {self.every!r}")
        _pos("FDVelocity.T (filter time constant, s)", self.T, allow_zero=True)


@dataclass(frozen=True)
class Gyro:
    """Rate gyro on an angular-velocity state (bias and noise from the IMU settings)."""

    state: str


@dataclass(frozen=True)
class IMU:
    """Accelerometer + gyro on the pendulum body feeding a complementary filter.

    The accelerometer sits ``d`` metres from the pivot along the body and measures the specific
    force (its own acceleration minus gravity) in body axes, so base accelerations fool it;
    the gyro has a bias and white noise; the filter is
    ``θ = α(θ + ω dt) + (1 − α) θ_acc``, ``α = T/(T + dt)`` (003 eq. 5.2–5.3).

    A firmware's front-end quirks, neutral by default: ``angle_offset`` (rad) added to the
    accelerometer angle (the board's mounting), the gyro increment taken as
    ``ω dt · increment_scale + increment_offset`` (002's firmware: dt in milliseconds and its
    93° added inside the integration), and ``theta0``, the estimate before the first sample
    (002: 0; default: the first estimate is the accelerometer angle).
    """

    theta: str
    theta_dot: str
    base_velocity: str
    base_scale: float = 1.0
    d: float = 0.05
    acc_noise: float = 0.0
    gyro_noise: float = 0.0
    gyro_bias: float = 0.0
    bias_compensation: float = 0.0
    T: float = 0.5
    g: float = 9.81
    angle_offset: float = 0.0
    increment_offset: float = 0.0
    increment_scale: float = 1.0
    theta0: float | None = None

    def __post_init__(self) -> None:
        _pos("IMU.d (distance from the pivot, m)", self.d, allow_zero=True)
        for f in ("angle_offset", "increment_offset") + (("theta0",) if self.theta0 is not None else ()):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"IMU.{f} must be a finite number (rad), got {v!r}")
        _pos("IMU.increment_scale", self.increment_scale)
        for f in ("acc_noise", "gyro_noise"):
            _pos(f"IMU.{f}", getattr(self, f), allow_zero=True)
        for f in ("gyro_bias", "bias_compensation", "base_scale"):
            v = getattr(self, f)
            if not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"IMU.{f} must be a finite number, got {v!r}")
        _pos("IMU.T (complementary-filter time constant, s)", self.T)
        _pos("IMU.g (gravity, m/s^2)", self.g)


DistKind = Literal["pulse", "step", "sine", "random", "kick"]
_DKIND = {"pulse": L.D_PULSE, "step": L.D_STEP, "sine": L.D_SINE, "random": L.D_RANDOM,
          "kick": L.D_KICK}


@dataclass(frozen=True)
class Disturbance:
    """A disturbance on the plant input (pulse, step, sine, seeded random), a ``kick``: an
    instantaneous change of ``state`` by ``amplitude`` at ``t0`` (a push on the pendulum), or,
    with ``on="output"``, a pulse/step/sine added to the measurement of ``state`` (000's
    Simulink model disturbs the measured angle)."""

    kind: DistKind
    t0: float = 0.0
    t1: float = 0.0
    amplitude: float = 0.0
    frequency: float = 0.0
    state: str | None = None
    on: Literal["input", "output"] = "input"

    def __post_init__(self) -> None:
        if self.kind not in _DKIND:
            raise unknown("disturbance kind", self.kind, tuple(_DKIND))
        if self.kind == "kick" and not self.state:
            raise ParameterError("disturbance kind 'kick' needs the state it changes")
        if self.on not in ("input", "output"):
            raise unknown("disturbance target", str(self.on), ("input", "output"))
        if self.on == "output":
            if not self.state:
                raise ParameterError("an output disturbance needs the measured state it adds to")
            if self.kind not in ("pulse", "step", "sine"):
                raise ParameterError(f"output disturbances are pulse, step or sine, got {self.kind!r}")
        if self.kind == "pulse" and self.t1 <= self.t0:
            raise ParameterError(f"pulse disturbance needs t1 > t0, got t0={self.t0}, t1={self.t1}")
        for f in ("t0", "t1", "amplitude", "frequency"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"disturbance.{f} must be a finite number, got {v!r}")
        _pos("disturbance.t0", self.t0, allow_zero=True)
        _pos("disturbance.frequency", self.frequency, allow_zero=True)


@dataclass(frozen=True)
class RunSettings:
    """Rates, duration and termination.

    Parameters
    ----------
    dt : float
        Control period, s.
    duration : float
        Simulated time, s.
    substeps : int
        RK4 steps per control period.
    log_every : int
        Log one sample every ``log_every`` control periods.
    delay : bool
        One-sample computation delay (the command computed at k is applied at k+1).
    angle : str, optional
        The state whose wrapped error defines the metrics and the fall; default the plant's
        own pendulum angle (``plant.swing_angle``: ``alpha`` for the Furuta pendulum).
    angle_ref : float, optional
        Its reference, rad; default the controller's set point of that state, else its value
        at the plant's default equilibrium (0 upright; pi for the hanging crane).
    angle_limit : float
        Stop when ``|wrap(angle - ref)|`` exceeds this (rad); 0 disables.
    seed : int
        Seed of every noise source.
    """

    dt: float = 1e-3
    duration: float = 5.0
    substeps: int = 1
    log_every: int = 1
    delay: bool = False
    angle: str | None = None
    angle_ref: float | None = None
    angle_limit: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        _pos("run.dt", self.dt)
        if not self.dt < 1.0:
            raise ParameterError(f"run.dt must be < 1 s (sample times are in seconds), got {self.dt!r}")
        _pos("run.duration", self.duration)
        _pos("run.angle_limit", self.angle_limit, allow_zero=True)
        if self.angle_ref is not None and not (isinstance(self.angle_ref, int | float)
                                               and math.isfinite(self.angle_ref)):
            raise ParameterError(f"run.angle_ref must be a finite angle in rad, got {self.angle_ref!r}")
        if not isinstance(self.substeps, int) or self.substeps < 1:
            raise ParameterError(f"run.substeps must be an integer >= 1, got {self.substeps!r}")
        if not isinstance(self.log_every, int) or self.log_every < 1:
            raise ParameterError(f"run.log_every must be an integer >= 1, got {self.log_every!r}")
        if self.duration < self.dt:
            raise ParameterError(f"run.duration ({self.duration}) must be >= run.dt ({self.dt})")


    def resolved(self, plant: Plant, controller: Controller | None = None) -> RunSettings:
        """These settings with ``angle`` / ``angle_ref`` filled in from the plant (and the
        controller's set point), as :func:`simulate` uses them."""
        import dataclasses

        angle = self.angle or plant.swing_angle[0]
        if angle not in plant.state_names:
            raise unknown("state (run.angle)", angle, plant.state_names)
        ref = self.angle_ref
        if ref is None:
            i = plant.state_names.index(angle)
            xr = getattr(controller, "x_ref", None)
            if xr is not None and len(xr) == len(plant.state_names):
                ref = float(xr[i])
            else:
                try:
                    ref = float(plant.equilibrium(None)[0][i])
                except PendulabError:
                    ref = 0.0
        return dataclasses.replace(self, angle=angle, angle_ref=ref)


Sensor = Encoder | FDVelocity | Gyro | IMU


@dataclass
class SimResult:
    """Trajectory and metrics of one run.

    Attributes
    ----------
    t : (N,) ndarray
        Sample times, s.
    x, y : (N, n) ndarray
        True states and measurements/estimates (the controller's input).
    u_cmd, u : (N,) ndarray
        Controller command and the input actually applied (after the actuator).
    mode : (N,) ndarray of int
        0 stabilizer, 1 swing-up.
    metrics : dict
        ``iae, ise, max_abs_angle, control_energy, saturation_fraction, fell_at, nonfinite_at,
        settling_time, final_abs_angle, caught_at, chatter_index, tail_saturation_fraction,
        drift_rate, holds, verdict`` (see :func:`metrics_dict`).
    """

    state_names: tuple[str, ...]
    input_name: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    u_cmd: np.ndarray
    u: np.ndarray
    mode: np.ndarray
    metrics: dict[str, Any]
    x_final: np.ndarray = field(default_factory=lambda: np.zeros(0))
    state_units: tuple[str, ...] = ()
    input_unit: str = ""
    angle: str = ""
    name: str = ""
    angle_ref: float = 0.0

    def plot(self, ax: Any = None, *, title: str | None = None) -> Figure:
        """Angle, other states (one quantity per axis, with units), control and phase portrait;
        returns the ``matplotlib.figure.Figure`` (drawn into ``ax``'s figure when given)."""
        from .outputs import plot_run

        return plot_run(self, ax=ax, title=self.name if title is None else title)

    def to_pandas(self) -> pd.DataFrame:
        """The trajectory as a ``pandas.DataFrame`` (columns ``t``, states, ``<state>_meas``,
        ``<input>_cmd``, ``<input>``, ``mode``)."""
        import pandas as pd

        cols: dict[str, np.ndarray] = {"t": self.t}
        for i, s in enumerate(self.state_names):
            cols[s] = self.x[:, i]
        for i, s in enumerate(self.state_names):
            cols[f"{s}_meas"] = self.y[:, i]
        cols[f"{self.input_name}_cmd"] = self.u_cmd
        cols[self.input_name] = self.u
        cols["mode"] = self.mode
        return pd.DataFrame(cols)


#: a run "holds" only if, over its last quarter, it saturates at most this fraction of samples,
SAT_TOL = 0.05
#: its mean |u(k) - u(k-1)| per sample stays below this fraction of u_max (no chatter),
CHATTER_TOL = 0.02
#: and its base rate (cart/wheel/arm speed) does not run away: averaged over the last eighth it
#: is below the plant's ``drift_tol``, or it changed sign, or it is decaying
#: (|last eighth| < DRIFT_DECAY |eighth before|) -- a base that keeps its speed or speeds up runs away
DRIFT_DECAY = 0.95


def metrics_dict(m: np.ndarray, cfg: np.ndarray | None = None,
                 state_names: Sequence[str] = ()) -> dict[str, object]:
    """Name the metrics vector of the kernel (None for 'never') and judge the run.

    ``settling_time`` is the last time the angle error was outside 2 % of its peak, or None
    ("not settled") when the run fell, or had not stayed inside the band for at least its final
    tenth.
    ``holds`` is True only if the run did not fall or blow up, its base rate does not run away
    (``plant.drift_tol``, :data:`DRIFT_DECAY`), and over its last quarter it neither saturates more than
    :data:`SAT_TOL` of the samples nor chatters (``chatter_index`` = mean |Δu| per sample /
    u_max above :data:`CHATTER_TOL`); ``verdict`` says which criterion failed.
    """

    def opt(v: float) -> float | None:
        return None if v < 0 else float(v)

    fell = opt(m[L.M_FELL_T])
    nonfinite = opt(m[L.M_NONFINITE_T])
    out: dict[str, object] = {
        "iae": float(m[L.M_IAE]),
        "ise": float(m[L.M_ISE]),
        "max_abs_angle": float(m[L.M_MAXABS]),
        "control_energy": float(m[L.M_ENERGY]),
        "saturation_fraction": float(m[L.M_SATFRAC]),
        "fell_at": fell,
        "nonfinite_at": nonfinite,
        "final_abs_angle": float(m[L.M_FINAL_ABS]),
        "caught_at": opt(m[L.M_UPRIGHT_T]),
    }
    dt = float(cfg[L.TS]) if cfg is not None else 0.0
    t_end = float(m[L.M_STEPS]) * dt
    # settled: inside the band from the last exit to the end, and for at least the run's final
    # tenth (a run still moving into the band at its end is "not settled", not "settled at T")
    settled = fell is None and nonfinite is None and (
        cfg is None or t_end - float(m[L.M_SETTLE_T]) >= max(0.1 * t_end, 0.5 * dt))
    out["settling_time"] = float(m[L.M_SETTLE_T]) if settled else None
    ntail = float(m[L.M_TAIL_N])
    umax = float(cfg[L.U_MAX]) if cfg is not None else 0.0
    scale = umax if umax > 0 else float(m[L.M_UABS_MAX])
    chatter = (float(m[L.M_TAIL_DU]) / ntail / scale) if ntail and scale > 0 else 0.0
    tail_sat = float(m[L.M_TAIL_SAT]) / ntail if ntail else 0.0
    out["chatter_index"] = chatter
    out["tail_saturation_fraction"] = tail_sat
    na, nb = float(m[L.M_DRIFT_NA]), float(m[L.M_DRIFT_NB])
    di = int(cfg[L.DRIFT_IDX]) if cfg is not None else -1
    va = float(m[L.M_DRIFT_A]) / na if na else 0.0
    vb = float(m[L.M_DRIFT_B]) / nb if nb else 0.0
    out["drift_rate"] = vb if di >= 0 and nb else None
    failed: list[str] = []
    if nonfinite is not None:
        failed.append(f"the state became non-finite at {nonfinite:.3f} s")
    if fell is not None:
        failed.append(f"fell at {fell:.3f} s")
    if not failed:
        name = state_names[di] if 0 <= di < len(state_names) else "the base rate"
        tol = float(cfg[L.DRIFT_TOL]) if cfg is not None else 0.0
        if di >= 0 and nb and abs(vb) > tol and va * vb > 0 and abs(vb) >= DRIFT_DECAY * abs(va):
            failed.append(f"drifts: {name} averages {vb:.3g} over the last eighth of the run "
                          f"({va:.3g} the eighth before)")
        if tail_sat > SAT_TOL:
            failed.append(f"saturates {100 * tail_sat:.0f} % of the last quarter")
        if chatter > CHATTER_TOL:
            failed.append(f"chatters: mean |du| per sample is {100 * chatter:.1f} % of "
                          f"{'u_max' if umax > 0 else 'max |u|'} over the last quarter")
    out["holds"] = not failed
    out["verdict"] = "holds" if not failed else "does not hold: " + "; ".join(failed)
    return out


@dataclass
class Packed:
    """Everything the compiled kernel takes, as arrays."""

    cfg: np.ndarray
    smode: np.ndarray
    spar: np.ndarray
    dist: np.ndarray
    ckind: int
    cpar: np.ndarray
    cst: np.ndarray


def pack(
    plant: Plant, controller: Controller | None, run: RunSettings, actuator: Actuator,
    sensors: Sequence[Sensor], disturbances: Sequence[Disturbance],
) -> Packed:
    """Translate configuration objects into the kernel's arrays (names resolved)."""
    names = plant.state_names
    run = run.resolved(plant, controller)

    def idx(name: str, what: str) -> int:
        if name not in names:
            raise unknown(f"state ({what})", name, names)
        return names.index(name)

    n = len(names)
    cfg = np.zeros(L.CFG_SIZE)
    cfg[L.TS] = run.dt
    cfg[L.NSUB] = run.substeps
    cfg[L.T_FINAL] = run.duration
    cfg[L.LOG_EVERY] = run.log_every
    cfg[L.DELAY] = float(run.delay)
    cfg[L.ANGLE_IDX] = idx(str(run.angle), "run.angle")
    cfg[L.ANGLE_LIMIT] = run.angle_limit
    cfg[L.ANGLE_REF] = run.angle_ref
    cfg[L.SEED] = run.seed
    nsteps = int(round(run.duration / run.dt))
    cfg[L.TAIL_K] = int(0.75 * nsteps)
    cfg[L.TAIL_MID_K] = int(0.875 * nsteps)
    drift = getattr(plant, "drift_rate", None)
    cfg[L.DRIFT_IDX] = names.index(drift) if drift in names else -1
    cfg[L.DRIFT_TOL] = float(getattr(plant, "drift_tol", 0.05))
    cfg[L.U_MAX] = actuator.u_max
    cfg[L.DZ_PLANT] = actuator.dead_zone
    cfg[L.DZ_COMP] = actuator.dead_zone_comp
    cfg[L.DZ_OFFSET] = actuator.dead_zone_offset
    cfg[L.PWM_BITS] = actuator.pwm_bits
    cfg[L.V_DROP] = actuator.bridge_drop
    cfg[L.I_LIMIT] = actuator.current_limit
    cfg[L.I_SPEED_IDX2] = -1.0
    if actuator.current_limit:
        cfg[L.I_R] = actuator.motor_R
        cfg[L.I_KE] = actuator.motor_ke
        cfg[L.I_SPEED_IDX] = idx(str(actuator.speed_state), "actuator.speed_state")
        if actuator.speed_state_minus:
            cfg[L.I_SPEED_IDX2] = idx(actuator.speed_state_minus, "actuator.speed_state_minus")
    smode = np.zeros(n, dtype=np.int64)
    spar = np.zeros((n, L.SP_SIZE))
    for s in sensors:
        i = idx(s.state if not isinstance(s, IMU) else s.theta, type(s).__name__)
        if smode[i] != L.SENS_IDEAL:
            raise ParameterError(f"state {names[i]!r} has two sensors")
        if isinstance(s, Encoder):
            smode[i] = L.SENS_ENCODER
            spar[i, L.SP_Q] = s.quantum
            spar[i, L.SP_STD] = s.noise
            spar[i, L.SP_OFFSET] = s.offset
        elif isinstance(s, FDVelocity):
            smode[i] = L.SENS_FD
            spar[i, L.SP_SRC] = idx(s.source, "FDVelocity.source")
            spar[i, L.SP_EVERY] = s.every
            h = s.every * run.dt
            spar[i, L.SP_A] = s.T / (s.T + h)  # 001 eq. (20): T/(T+h)
        elif isinstance(s, Gyro):
            smode[i] = L.SENS_GYRO
        elif isinstance(s, IMU):
            smode[i] = L.SENS_IMU_ANGLE
            cfg[L.IMU_ON] = 1.0
            cfg[L.IMU_THETA] = i
            cfg[L.IMU_THETADOT] = idx(s.theta_dot, "IMU.theta_dot")
            cfg[L.IMU_BASEVEL] = idx(s.base_velocity, "IMU.base_velocity")
            cfg[L.IMU_BASESCALE] = s.base_scale
            cfg[L.IMU_D] = s.d
            cfg[L.IMU_ACC_STD] = s.acc_noise
            cfg[L.IMU_GYRO_STD] = s.gyro_noise
            cfg[L.IMU_GYRO_BIAS] = s.gyro_bias
            cfg[L.IMU_BIAS_COMP] = s.bias_compensation
            cfg[L.IMU_ALPHA] = s.T / (s.T + run.dt)
            cfg[L.IMU_G] = s.g
            cfg[L.IMU_ANGLE_OFFSET] = s.angle_offset
            cfg[L.IMU_INC_OFFSET] = s.increment_offset
            cfg[L.IMU_INC_SCALE] = s.increment_scale
            cfg[L.IMU_HAS_X0] = float(s.theta0 is not None)
            cfg[L.IMU_X0] = s.theta0 if s.theta0 is not None else 0.0
            if s.T < run.dt:
                warnings.warn(
                    f"IMU complementary filter T = {s.T} s is shorter than the sample time "
                    f"{run.dt} s: alpha = {cfg[L.IMU_ALPHA]:.3f} trusts the accelerometer "
                    "(the 002 firmware's milliseconds-for-seconds mistake gives alpha = 0.07)",
                    stacklevel=2,
                )
    for i in range(n):
        if smode[i] == L.SENS_FD and smode[int(spar[i, L.SP_SRC])] in (L.SENS_FD, L.SENS_IMU_ANGLE):
            raise ParameterError(f"FDVelocity of {names[i]!r} must differentiate an encoder or ideal state")
    dist = np.zeros((max(len(disturbances), 1), L.DIST_COLS))
    for j, d in enumerate(disturbances):
        tgt = -1.0
        if d.kind == "kick" or d.on == "output":
            tgt = idx(str(d.state), "disturbance.state")
        dist[j] = [_DKIND[d.kind], d.t0, d.t1, d.amplitude, d.frequency, tgt,
                   1.0 if d.on == "output" else 0.0]
    cfg[L.N_DIST] = len(disturbances)
    cpar, cst = controller.pack(names) if controller is not None else (np.zeros(1), np.zeros(1))
    ckind = controller.kind if controller is not None else L.C_NONE
    if controller is not None and abs(controller.dt - run.dt) > 1e-12 * run.dt:
        raise ParameterError(
            f"controller sample time {controller.dt} s differs from run.dt {run.dt} s"
        )
    if ckind == L.C_SUPERVISOR:
        pass  # the supervisor starts in 'stabilize' and switches at once if outside the window
    return Packed(cfg, smode, spar, dist, ckind, cpar, cst)


def _check_rate(plant: Plant, run: RunSettings) -> None:
    """Warn when the control period breaks the sample-time rule for the plant's unstable pole
    (:func:`pendulab.sampling.warn_sample_time` on the default linearization)."""
    A = getattr(plant, "_pendulab_A_default", None)
    if A is None:
        try:
            A = plant.linear_matrices()[0]
        except PendulabError:  # a plant without the default equilibrium: no check
            A = np.zeros((0, 0))
        plant._pendulab_A_default = A
    if A.size:
        from ..sampling import warn_sample_time

        warn_sample_time(A, run.dt, stacklevel=4)


def _run_settings(run: RunSettings | None, controller: Controller | None, dt: float | None,
                  duration: float | None) -> RunSettings:
    if run is not None:
        if dt is not None or duration is not None:
            raise ParameterError("give either run=RunSettings(...) or dt/duration, not both")
        return run
    if dt is None:
        dt = getattr(controller, "dt", None) or 1e-3
    if duration is None:
        return RunSettings(dt=float(dt))
    return RunSettings(dt=float(dt), duration=float(duration))


def simulate(
    plant: Plant,
    controller: Controller | None,
    x0: Sequence[float] | np.ndarray,
    *,
    duration: float | None = None,
    dt: float | None = None,
    run: RunSettings | None = None,
    actuator: Actuator | None = None,
    sensors: Sequence[Sensor] = (),
    disturbances: Sequence[Disturbance] = (),
    name: str = "",
) -> SimResult:
    """Simulate the sampled-data closed loop with the compiled fixed-step engine.

    Parameters
    ----------
    plant : pendulab.plants.base.Plant
        The continuous nonlinear plant (its generated dynamics are integrated).
    controller : pendulab.controllers.Controller or None
        Discrete controller running every ``dt`` with zero-order hold (e.g.
        ``pendulab.lqr(sys, Q, R).controller(dt=0.001)``).
    x0 : sequence of float
        Initial state (absolute, SI units, the plant's state order).
    duration : float, optional
        Simulated time, s (default 5).
    dt : float, optional
        Control period, s (default the controller's ``dt``).
    run : RunSettings, optional
        All run settings at once (instead of ``dt``/``duration``): RK4 sub-steps, logging,
        computation delay, the metrics' angle and reference, the fall limit, the noise seed.
    actuator : Actuator, optional
        Saturation, dead zone, PWM, bridge drop, current limit.
    sensors : sequence of Encoder, FDVelocity, Gyro, IMU
        What the controller measures (default: the exact state).
    disturbances : sequence of Disturbance
    name : str
        Shown in the plot's title.

    Returns
    -------
    SimResult
        ``t``, ``x``, ``y``, ``u_cmd``, ``u``, ``mode``, ``metrics``; ``to_pandas()``, ``plot()``.

    Raises
    ------
    MissingExtraError
        numba is not installed (``pip install 'pendulab[sim]'``).
    """
    from .._jit import require_numba

    require_numba("simulation")
    from .kernels import kernel_module

    run = _run_settings(run, controller, dt, duration).resolved(plant, controller)
    actuator = actuator or Actuator()
    x = np.array(x0, dtype=float)
    n = len(plant.state_names)
    if x.shape != (n,):
        raise ParameterError(f"x0: expected {n} values for states {plant.state_names}, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise ParameterError(f"x0 must be finite, got {x.tolist()}")
    _check_rate(plant, run)
    pk = pack(plant, controller, run, actuator, sensors, disturbances)
    k = kernel_module(plant.generated.NAME)
    nsteps = int(round(run.duration / run.dt))
    nlog_max = nsteps // run.log_every + 2
    log_t = np.zeros(nlog_max)
    log_x = np.zeros((nlog_max, n))
    log_y = np.zeros((nlog_max, n))
    log_u = np.zeros((nlog_max, 2))
    log_m = np.zeros(nlog_max)
    metrics = np.zeros(L.M_SIZE)
    nlog = k.run(x, plant.param_vector, pk.cfg, pk.smode, pk.spar, pk.dist, pk.ckind, pk.cpar,
                 pk.cst.copy(), log_t, log_x, log_y, log_u, log_m, metrics)
    return SimResult(
        state_names=plant.state_names,
        input_name=plant.input_names[0],
        t=log_t[:nlog].copy(),
        x=log_x[:nlog].copy(),
        y=log_y[:nlog].copy(),
        u_cmd=log_u[:nlog, 0].copy(),
        u=log_u[:nlog, 1].copy(),
        mode=log_m[:nlog].astype(int),
        metrics=metrics_dict(metrics, pk.cfg, plant.state_names),
        x_final=x,
        **_units(plant, run, name),
    )


def _units(plant: Plant, run: RunSettings, name: str) -> dict:
    return {"state_units": tuple(plant.signal(s).unit for s in plant.state_names),
            "input_unit": plant.signal(plant.input_names[0]).unit, "angle": str(run.angle),
            "name": name, "angle_ref": float(run.angle_ref or 0.0)}


def simulate_reference(
    plant: Plant,
    controller: Controller | None,
    x0: Sequence[float] | np.ndarray,
    *,
    run: RunSettings | None = None,
    actuator: Actuator | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> SimResult:
    """High-accuracy check: adaptive DOP853 between samples, ideal sensors, same controller and
    actuator code as :func:`simulate` (called sample by sample)."""
    from scipy.integrate import solve_ivp

    from ..controllers._kernels import controller_step
    from ._engine import actuate

    run = (run or RunSettings()).resolved(plant, controller)
    actuator = actuator or Actuator()
    pk = pack(plant, controller, run, actuator, (), ())
    cst = pk.cst.copy()
    x = np.array(x0, dtype=float)
    nsteps = int(round(run.duration / run.dt))
    ts, xs, us = [], [], []
    u_hold = 0.0
    for k in range(nsteps + 1):
        t = k * run.dt
        u_cmd, _ = controller_step(pk.ckind, pk.cpar, cst, x, run.dt)
        u_hold, _ = actuate(u_cmd, pk.cfg)
        ts.append(t)
        xs.append(x.copy())
        us.append(u_hold)
        if k == nsteps:
            break
        sol = solve_ivp(lambda _t, xx, uu=u_hold: plant.dynamics(0.0, xx, uu), (t, t + run.dt), x,
                        method="DOP853", rtol=rtol, atol=atol)
        x = sol.y[:, -1]
    X = np.array(xs)
    U = np.array(us)
    return SimResult(plant.state_names, plant.input_names[0], np.array(ts), X, X.copy(), U, U,
                     np.zeros(len(ts), dtype=int), {}, x, **_units(plant, run, ""))


class Stepper:
    """The closed loop advanced piece by piece (real-time and live use).

    Same compiled kernel and state as :func:`simulate`; ``advance(n)`` runs ``n`` control
    periods and returns their log.  ``controller`` may be swapped (e.g. new gains) between
    calls with :meth:`set_controller`; the plant state, sensor filters and held input carry on.
    """

    def __init__(self, plant: Plant, controller: Controller | None, x0: Sequence[float] | np.ndarray,
                 *, run: RunSettings | None = None, actuator: Actuator | None = None,
                 sensors: Sequence[Sensor] = (), disturbances: Sequence[Disturbance] = ()) -> None:
        from .._jit import require_numba

        require_numba("the real-time loop")
        from .kernels import kernel_module

        self.plant = plant
        self.run = (run or RunSettings(duration=1e9)).resolved(plant, controller)
        self.actuator = actuator or Actuator()
        self.sensors = tuple(sensors)
        self.disturbances = tuple(disturbances)
        self._k = kernel_module(plant.generated.NAME)
        self._x0 = np.array(x0, dtype=float)
        self.controller = controller
        self._pk = pack(plant, controller, self.run, self.actuator, self.sensors, self.disturbances)
        self.reset()

    def reset(self, x0: Sequence[float] | None = None) -> None:
        """Back to t = 0 (at ``x0`` or the initial state), controller and filters reset."""
        if x0 is not None:
            self._x0 = np.array(x0, dtype=float)
        self.x = self._x0.copy()
        n = self.x.size
        pk = self._pk
        self.cst = pk.cst.copy()
        self.sst = np.zeros((1, n, L.SST_SIZE))
        self.hold = np.zeros((L.H_SIZE, 1))
        self.rng = np.zeros((1, L.RNG_SIZE if self._k.noisy(pk.cfg, pk.smode, pk.spar, pk.dist) else 1))
        self.metrics = np.zeros(L.M_SIZE)
        self.k = 0
        self.stopped = False
        self._ks = np.zeros(1, dtype=np.int64)
        self._k.init(self.x.reshape(n, 1), pk.cfg, pk.smode, pk.spar, pk.dist,
                     self.cst.reshape(1, -1), pk.cst, self.sst, self.hold, self.rng,
                     self.metrics.reshape(L.M_SIZE, 1), self._ks,
                     np.array([int(pk.cfg[L.SEED])]), np.ones(1, dtype=bool))

    def set_controller(self, controller: Controller | None) -> None:
        """Replace the controller parameters (same kind keeps its internal state)."""
        pk = pack(self.plant, controller, self.run, self.actuator, self.sensors, self.disturbances)
        if pk.ckind != self._pk.ckind or pk.cst.size != self.cst.size:
            self.cst = pk.cst.copy()
        self._pk = pk
        self.controller = controller

    def kick(self, state: str, amount: float) -> None:
        """An instantaneous push: add ``amount`` to ``state`` now."""
        self.x[self.plant.state_names.index(state)] += amount

    @property
    def t(self) -> float:
        """Current time, s."""
        return self.k * self.run.dt

    def advance(self, nsteps: int) -> dict[str, np.ndarray]:
        """Run ``nsteps`` control periods; returns ``t, x, y, u_cmd, u, mode`` of every sample."""
        n = self.x.size
        pk = self._pk
        cfg = pk.cfg.copy()
        cfg[L.LOG_EVERY] = 1
        log_t = np.zeros(nsteps)
        log_x = np.zeros((nsteps, n))
        log_y = np.zeros((nsteps, n))
        log_u = np.zeros((nsteps, 2))
        log_m = np.zeros(nsteps)
        self._ks[0] = self.k
        nlog, stopped = self._k.advance(
            self.x.reshape(n, 1), self.plant.param_vector.reshape(-1, 1), cfg, pk.smode, pk.spar,
            pk.dist, pk.ckind, pk.cpar, self.cst.reshape(1, -1), self.sst, self.hold, self.rng,
            self.metrics.reshape(L.M_SIZE, 1), self._ks, np.empty(0), np.empty((1, n)), nsteps,
            False, False, log_t, log_x, log_y, log_u, log_m, np.empty(0, dtype=bool),
        )
        self.k += nlog
        self.stopped = bool(stopped)
        return {"t": log_t[:nlog], "x": log_x[:nlog], "y": log_y[:nlog], "u_cmd": log_u[:nlog, 0],
                "u": log_u[:nlog, 1], "mode": log_m[:nlog].astype(int)}
