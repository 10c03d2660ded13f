"""Runtime controllers: objects with ``step(y) -> u`` and ``reset()``.

The same objects run in the simulator (packed into the compiled kernel), in the live server
(``step`` sample by sample) and are what code generation translates.  Each one packs itself into
the flat arrays named in :mod:`pendulab.layout`; ``step`` calls
:func:`pendulab.controllers._kernels.controller_step`, the function the simulator's kernels
compile, so there is exactly one implementation.

Design results make these objects: ``pendulab.design.lqr(A, B, Q, R).controller(dt=0.001)``.
Each controller also names its operator-tunable gains (:meth:`Controller.tunables`) and returns
a copy with new values (:meth:`Controller.with_tunables`) -- what the live server's gain
registers and the generated firmware's ``write_register`` edit.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .. import layout as L
from ..errors import DimensionError, ParameterError, unknown

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["Controller", "StateFeedback", "PID", "RST", "LTIController", "SwingUpSupervisor"]


def _index(names: Sequence[str], name: str | int) -> int:
    if isinstance(name, int):
        if not 0 <= name < len(names):
            raise DimensionError(f"signal index {name} out of range for {len(names)} states")
        return name
    if name not in names:
        raise unknown("state", name, tuple(names))
    return list(names).index(name)


def _finite(label: str, arr: npt.ArrayLike) -> np.ndarray:
    a = np.asarray(arr, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{label} must be finite, got {a.tolist()}")
    return a


def _check_dt(dt: Any) -> float:
    if isinstance(dt, bool) or not isinstance(dt, int | float | np.floating) or not (
            math.isfinite(dt) and 0 < dt < 1):
        raise ParameterError(f"dt (sample time) must be in (0, 1) s, got {dt!r}")
    return float(dt)


class Controller:
    """Base class: subclasses implement :meth:`pack` (and :meth:`tunables` if they have gains)."""

    kind: int = L.C_NONE
    dt: float

    def pack(self, state_names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        """``(cpar, cst0)``: parameter and initial-state arrays for the compiled step."""
        raise NotImplementedError

    def bind(self, state_names: Sequence[str]) -> Controller:
        """Resolve signal names against a plant's states (needed before :meth:`step`)."""
        self._par, self._st0 = self.pack(state_names)
        self._st = self._st0.copy()
        self._n = len(state_names)
        return self

    def reset(self) -> None:
        """Back to the initial controller state (bumpless restart)."""
        self._st = self._st0.copy()

    def step(self, y: Sequence[float] | np.ndarray) -> float:
        """One sample: the measurement vector ``y`` (one value per plant state, the order given
        to :meth:`bind`) -> command ``u``."""
        from ._kernels import controller_step

        if not hasattr(self, "_par"):
            raise ParameterError(f"{type(self).__name__}: call bind(state_names) before step()")
        ya = np.array(y, dtype=float, ndmin=1)
        if ya.shape != (self._n,):
            raise DimensionError(
                f"{type(self).__name__}.step: expected a measurement vector of {self._n} values "
                f"(one per state given to bind), got shape {ya.shape}")
        u, self.last_mode = controller_step(self.kind, self._par, self._st, ya, self.dt)
        return float(u)

    def tunables(self, state_names: Sequence[str]) -> dict[str, float]:
        """The operator-editable gains and their values (the live server's gain registers):
        ``swing_gain``, ``K0..``, ``x_ref0..``, ``Kp``, ``Ki``, ``Kd``, ``setpoint``."""
        return {}

    def with_tunables(self, values: Mapping[str, float], state_names: Sequence[str]) -> Controller:
        """A copy with some :meth:`tunables` changed (unknown names raise)."""
        bad = [k for k in values if k not in self.tunables(state_names)]
        if bad:
            raise unknown(f"{type(self).__name__} gain", bad[0], tuple(self.tunables(state_names)))
        return self


@dataclass
class StateFeedback(Controller):
    """``u = -K (x - x_ref) - Ki ∫(x[int_state] - int_ref) dt``.

    Parameters
    ----------
    K : sequence of float
        Gains, one per state (units of u per unit of each state).
    dt : float
        Sample time, s.
    x_ref : sequence of float, optional
        Set point (default 0).
    Ki : float
        Integral gain on ``int_state`` (0: none).
    wrap : str, optional
        Angle state whose error is wrapped to [-pi, pi) (catch from either side).
    """

    K: Sequence[float] | np.ndarray
    dt: float
    x_ref: Sequence[float] | np.ndarray | None = None
    Ki: float = 0.0
    int_state: str | int | None = None
    int_ref: float = 0.0
    wrap: str | int | None = None
    kind: int = field(default=L.C_STATE_FEEDBACK, init=False, repr=False)

    def __post_init__(self) -> None:
        self.dt = _check_dt(self.dt)
        self.K = [float(v) for v in _finite("K", np.ravel(self.K))]
        if self.x_ref is not None:
            self.x_ref = [float(v) for v in _finite("x_ref", np.ravel(self.x_ref))]

    def block(self, state_names: Sequence[str]) -> np.ndarray:
        """The packed state-feedback block (also embedded by the supervisor), layout ``SF_*``."""
        n = len(state_names)
        if len(self.K) != n:
            raise DimensionError(f"K: expected {n} values for {n} states, got {len(self.K)}")
        xr = np.zeros(n) if self.x_ref is None else np.asarray(self.x_ref, dtype=float)
        if xr.size != n:
            raise DimensionError(f"x_ref: expected {n} values, got {xr.size}")
        ii = _index(state_names, self.int_state) if self.int_state is not None else 0
        wi = _index(state_names, self.wrap) if self.wrap is not None else -1
        b = np.zeros(L.sf_size(n))
        b[L.SF_N], b[L.SF_KI], b[L.SF_INT_IDX], b[L.SF_INT_REF], b[L.SF_WRAP] = (
            n, self.Ki, ii, self.int_ref, wi)
        b[L.SF_K:L.SF_K + n] = self.K
        b[L.SF_K + n:L.SF_K + 2 * n] = xr
        return b

    def pack(self, state_names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        return self.block(state_names), np.zeros(1)

    def tunables(self, state_names: Sequence[str]) -> dict[str, float]:
        n = len(state_names)
        xr = [0.0] * n if self.x_ref is None else list(self.x_ref)
        if len(self.K) != n or len(xr) != n:
            raise DimensionError(f"K, x_ref: expected {n} values each for {n} states")
        return {**{f"K{i}": float(self.K[i]) for i in range(n)},
                **{f"x_ref{i}": float(xr[i]) for i in range(n)}}

    def with_tunables(self, values: Mapping[str, float], state_names: Sequence[str]) -> StateFeedback:
        super().with_tunables(values, state_names)  # checks the names
        g = {**self.tunables(state_names), **{k: float(v) for k, v in values.items()}}
        n = len(state_names)
        return dataclasses.replace(self, K=[g[f"K{i}"] for i in range(n)],
                                   x_ref=[g[f"x_ref{i}"] for i in range(n)])


@dataclass
class PID(Controller):
    """Parallel PID with filtered derivative on one measured state, clamping anti-windup.

    ``C(s) = Kp + Ki/s + Kd s/(Tf s + 1)`` acting on ``e = setpoint - y[output]``; discretized with
    forward Euler for I and backward Euler for the filtered D, output limited to [umin, umax].

    The firmware options run a microcontroller's PID exactly as written (all neutral by
    default).  With ``e_fw = error_scale · e`` and ``dt_fw = dt_scale · dt_clock``:
    ``I += Ki e_fw dt_fw`` (only while ``|e_fw| < i_band``; ``|∫e_fw dt_fw| <= i_clamp``),
    ``D = Kd clip((e_fw - e_prev)/dt_fw, ±d_clamp)``, ``u_fw = Kp e_fw + I + D``, zeroed when
    ``|e_fw| < e_dead`` and ``|u_fw| < u_dead``, applied as ``u = output_scale · u_fw``.
    ``dt_clock`` is the control period, or -- with ``dt_quantum`` -- the difference of the
    firmware's time stamps ``floor(t/dt_quantum) dt_quantum`` (``millis()``: 0.001 s).

    Parameters
    ----------
    error_scale : float
        Firmware error units per SI unit (``180/pi`` for a PID on degrees).
    output_scale : float
        Applied input per firmware output unit (``7.4/255`` V per PWM count; negative when the
        firmware's positive output drives the input negative, as 002's "output > 0: backward").
    dt_scale : float
        Firmware time units per second (1000: dt in milliseconds, 002's firmware).
    i_clamp, d_clamp : float
        Limits of the integral of ``e_fw`` and of ``de_fw/dt_fw``, firmware units (002: 255);
        0: none.
    i_band : float
        Integrate only while ``|e_fw| < i_band`` (004's ``I_BAND_DEG``); 0: always.
    e_dead, u_dead : float
        004's dead zone: the output is 0 when ``|e_fw| < e_dead`` and ``|u_fw| < u_dead``.
    dt_quantum : float
        The firmware clock's tick, s (0: dt is the exact control period).
    bumpless : bool
        The first sample's derivative uses ``e(0)`` as the previous error (no kick); False
        starts from ``e(-1) = 0`` as a C firmware's zeroed globals do.
    anti_windup : bool
        Clamping anti-windup (no integration while the output is saturated in the direction
        the error pushes); the seeds' firmware has none (False).
    """

    Kp: float
    Ki: float
    Kd: float
    dt: float
    output: str | int
    Tf: float = 0.0
    setpoint: float = 0.0
    umin: float = -math.inf
    umax: float = math.inf
    wrap: bool = False
    error_scale: float = 1.0
    output_scale: float = 1.0
    dt_scale: float = 1.0
    i_clamp: float = 0.0
    d_clamp: float = 0.0
    i_band: float = 0.0
    e_dead: float = 0.0
    u_dead: float = 0.0
    dt_quantum: float = 0.0
    bumpless: bool = True
    anti_windup: bool = True
    kind: int = field(default=L.C_PID, init=False, repr=False)

    def __post_init__(self) -> None:
        self.dt = _check_dt(self.dt)
        if self.Tf < 0:
            raise ParameterError(f"Tf (derivative filter) must be >= 0 s, got {self.Tf}")
        if self.umin >= self.umax:
            raise ParameterError(f"umin must be < umax, got {self.umin} >= {self.umax}")
        self.Kp, self.Ki, self.Kd = (float(v) for v in _finite("PID gains", [self.Kp, self.Ki, self.Kd]))
        self.Tf = float(self.Tf)
        for nm in ("error_scale", "output_scale", "dt_scale"):
            v = getattr(self, nm)
            if isinstance(v, bool) or not isinstance(v, int | float) or not (math.isfinite(v) and v != 0):
                raise ParameterError(f"{nm} must be a finite non-zero number, got {v!r}")
            setattr(self, nm, float(v))
        if self.dt_scale < 0:
            raise ParameterError(f"dt_scale must be > 0 (time units per second), got {self.dt_scale}")
        for nm in ("i_clamp", "d_clamp", "i_band", "e_dead", "u_dead", "dt_quantum"):
            v = getattr(self, nm)
            if isinstance(v, bool) or not isinstance(v, int | float) or not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"{nm} must be a finite number >= 0 (0: off), got {v!r}")
            setattr(self, nm, float(v))
        if (self.e_dead > 0) != (self.u_dead > 0):
            raise ParameterError("e_dead and u_dead go together (004's dead zone needs both > 0)")

    def pack(self, state_names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        idx = _index(state_names, self.output)
        lo = -1e300 if self.umin == -math.inf else self.umin
        hi = 1e300 if self.umax == math.inf else self.umax
        par = np.zeros(L.PID_SIZE)
        par[L.PID_KP], par[L.PID_KI], par[L.PID_KD], par[L.PID_TF] = self.Kp, self.Ki, self.Kd, self.Tf
        par[L.PID_IDX], par[L.PID_SETPOINT], par[L.PID_UMIN], par[L.PID_UMAX] = idx, self.setpoint, lo, hi
        par[L.PID_WRAP] = float(self.wrap)
        par[L.PID_ESCALE], par[L.PID_OSCALE], par[L.PID_DTSCALE] = (
            self.error_scale, self.output_scale, self.dt_scale)
        par[L.PID_ICLAMP], par[L.PID_DCLAMP], par[L.PID_IBAND] = self.i_clamp, self.d_clamp, self.i_band
        par[L.PID_EDEAD], par[L.PID_UDEAD], par[L.PID_DTQ] = self.e_dead, self.u_dead, self.dt_quantum
        par[L.PID_BUMPLESS] = float(self.bumpless)
        par[L.PID_ANTIWINDUP] = float(self.anti_windup)
        return par, np.zeros(L.PIDS_SIZE)

    def tunables(self, state_names: Sequence[str]) -> dict[str, float]:
        return {"Kp": float(self.Kp), "Ki": float(self.Ki), "Kd": float(self.Kd),
                "setpoint": float(self.setpoint)}

    def with_tunables(self, values: Mapping[str, float], state_names: Sequence[str]) -> PID:
        super().with_tunables(values, state_names)
        gains: dict[str, Any] = {k: float(v) for k, v in values.items()}  # float fields, names checked
        return dataclasses.replace(self, **gains)


@dataclass
class RST(Controller):
    """Digital RST controller ``S(q⁻¹) u = T(q⁻¹) r − R(q⁻¹) y`` (Landau's notation).

    Coefficient lists are in powers of q⁻¹ from q⁰ upward; ``S[0]`` must be non-zero.
    """

    R: Sequence[float]
    S: Sequence[float]
    T: Sequence[float]
    dt: float
    output: str | int
    setpoint: float = 0.0
    wrap: bool = False
    kind: int = field(default=L.C_RST, init=False, repr=False)

    def __post_init__(self) -> None:
        for nm in ("R", "S", "T"):
            v = _finite(nm, getattr(self, nm))
            if v.size == 0:
                raise DimensionError(f"{nm}: needs at least one coefficient")
            setattr(self, nm, list(v))
        if self.S[0] == 0:
            raise ParameterError("S[0] must be non-zero (u(k) must be computable)")
        self.dt = _check_dt(self.dt)

    def pack(self, state_names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        idx = _index(state_names, self.output)
        nr, ns, nt = len(self.R), len(self.S), len(self.T)
        par = np.zeros(L.RST_COEF + nr + ns + nt)
        par[L.RST_NR], par[L.RST_NS], par[L.RST_NT], par[L.RST_IDX] = nr, ns, nt, idx
        par[L.RST_SETPOINT], par[L.RST_WRAP] = self.setpoint, float(self.wrap)
        par[L.RST_COEF:] = [*self.R, *self.S, *self.T]
        return par, np.zeros(nr + ns + nt)

    def tunables(self, state_names: Sequence[str]) -> dict[str, float]:
        return {"setpoint": float(self.setpoint)}

    def with_tunables(self, values: Mapping[str, float], state_names: Sequence[str]) -> RST:
        super().with_tunables(values, state_names)
        gains: dict[str, Any] = {k: float(v) for k, v in values.items()}  # float fields, names checked
        return dataclasses.replace(self, **gains)


@dataclass
class LTIController(Controller):
    """Discrete linear controller on the state-length measurement vector:
    ``xc(k+1) = Ac xc + Bc e``, ``u = Cc xc + Dc e``, ``e = y - x_ref`` (observer-based
    compensators, any discretized controller)."""

    Ac: np.ndarray
    Bc: np.ndarray
    Cc: np.ndarray
    Dc: np.ndarray
    dt: float
    x_ref: Sequence[float] | None = None
    wrap: str | int | None = None
    kind: int = field(default=L.C_LTI, init=False, repr=False)

    def __post_init__(self) -> None:
        self.dt = _check_dt(self.dt)

    def pack(self, state_names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        n = len(state_names)
        Ac = np.atleast_2d(_finite("Ac", self.Ac))
        nc = Ac.shape[0]
        Bc = np.asarray(_finite("Bc", self.Bc), dtype=float).reshape(nc, -1)
        Cc = np.ravel(_finite("Cc", self.Cc))
        Dc = np.ravel(_finite("Dc", self.Dc))
        if Ac.shape != (nc, nc) or Bc.shape[1] != n or Cc.size != nc or Dc.size != n:
            raise DimensionError(
                f"LTI controller sizes: Ac {Ac.shape}, Bc {Bc.shape}, Cc {Cc.size}, Dc {Dc.size} "
                f"do not fit nc={nc}, n={n}"
            )
        xr = np.zeros(n) if self.x_ref is None else _finite("x_ref", self.x_ref)
        wi = _index(state_names, self.wrap) if self.wrap is not None else -1
        head = np.zeros(L.LTI_AC)
        head[L.LTI_NC], head[L.LTI_N], head[L.LTI_WRAP] = nc, n, wi
        par = np.concatenate([head, Ac.ravel(), Bc.ravel(), Cc, Dc, xr])
        return par.astype(float), np.zeros(nc)


@dataclass
class SwingUpSupervisor(Controller):
    """Swing-up outside an angle window, the stabilizer inside, with hysteresis (001 eq. 26).

    Parameters
    ----------
    stabilizer : StateFeedback
        Used while ``|wrap(theta)| < on`` (and until it exceeds ``off``); the angle error is
        wrapped so the pendulum is caught from either side (001 eq. 23).
    law : {"energy", "sigma-n"}
        ``energy``: Åström–Furuta ``u = k (E0 - E) sgn(b theta_dot c(theta))`` with
        ``E = J theta_dot²/2 + mgl (cos theta - 1)``; ``sigma-n``: 001 eq. (24)
        ``u = -k |delta|^n sgn(theta_dot cos theta)``.
    u_max : float
        Limit of the swing-up command (the acceleration/torque limit), same unit as u.
    """

    stabilizer: StateFeedback
    theta: str | int
    theta_dot: str | int
    law: Literal["energy", "sigma-n"] = "energy"
    k: float = 1.0
    n: float = 5.0
    J: float = 1.0
    mgl: float = 1.0
    u_max: float = 0.0
    b_sign: float = 1.0
    use_cos: bool = True
    on: float = 0.2
    off: float = 0.3
    kind: int = field(default=L.C_SUPERVISOR, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.law not in ("energy", "sigma-n"):
            raise unknown("swing-up law", self.law, ("energy", "sigma-n"))
        if not 0 < self.on <= self.off <= math.pi:
            raise ParameterError(
                f"window: need 0 < on <= off <= pi rad, got on={self.on}, off={self.off}"
            )
        self.dt = self.stabilizer.dt

    def pack(self, state_names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        ti = _index(state_names, self.theta)
        tdi = _index(state_names, self.theta_dot)
        head = np.zeros(L.SUP_SF)
        head[L.SUP_THETA], head[L.SUP_THETADOT], head[L.SUP_ON], head[L.SUP_OFF] = (
            ti, tdi, self.on, self.off)
        head[L.SUP_LAW] = 0.0 if self.law == "sigma-n" else 1.0
        head[L.SUP_K], head[L.SUP_NPOW], head[L.SUP_J], head[L.SUP_MGL] = self.k, self.n, self.J, self.mgl
        head[L.SUP_UMAX], head[L.SUP_BSIGN], head[L.SUP_USE_COS] = (
            self.u_max, self.b_sign, float(self.use_cos))
        sf = self.stabilizer
        if sf.wrap is None:
            sf = dataclasses.replace(sf, wrap=ti)
        par = np.concatenate([head, sf.block(state_names)]).astype(float)
        return par, np.zeros(L.SUPS_SF + 1)

    def tunables(self, state_names: Sequence[str]) -> dict[str, float]:
        return {"swing_gain": float(self.k), **self.stabilizer.tunables(state_names)}

    def with_tunables(self, values: Mapping[str, float], state_names: Sequence[str]) -> SwingUpSupervisor:
        super().with_tunables(values, state_names)
        sf_vals = {k: v for k, v in values.items() if k != "swing_gain"}
        sf = self.stabilizer.with_tunables(sf_vals, state_names) if sf_vals else self.stabilizer
        return dataclasses.replace(self, stabilizer=sf, k=float(values.get("swing_gain", self.k)))
