"""Scenario files: one TOML file describes one experiment.

.. code-block:: toml

    name = "cartpole-lqr"
    [plant]                # kind, optional preset/form/input, parameter overrides
    kind = "cartpole"
    params = { m = 0.2 }
    [controller]           # state-feedback | lqr | dlqr | place | pid | rst | swing-up | none
    type = "dlqr"          # lqr, place: continuous designs; dlqr: discrete on the ZOH model
    Q = [1, 0, 10, 0]      # diagonal, or a matrix (list of rows)
    R = 1
    [actuator]             # u_max, dead_zone, dead_zone_comp, pwm_bits, bridge_drop, current_limit
    u_max = 10
    [[sensors]]            # encoder | fd-velocity | gyro | imu
    type = "encoder"
    state = "theta"
    ppr = 1000
    [[disturbances]]       # pulse | step | sine | random | kick
    kind = "kick"
    t0 = 1.0
    state = "theta_dot"
    amplitude = 0.5
    [initial]              # absolute initial state by name (others 0 / equilibrium)
    theta = 0.2
    [run]                  # dt, duration, substeps, log_every, delay, angle, angle_ref,
    dt = 0.001             # angle_limit, seed
    duration = 2
    [sweep]                # Monte Carlo (pendulab sweep)
    trials = 10000
    initial = { theta = { uniform = [-0.3, 0.3] } }
    params = { m = { scale_uniform = [0.8, 1.2] } }

Every key is checked on load; errors name the key, e.g.
``controller.Q: expected 4 values for 4 states, got 3``.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import PendulabError, ScenarioError
from .engine import (
    IMU,
    Actuator,
    Disturbance,
    Encoder,
    FDVelocity,
    Gyro,
    RunSettings,
    Stepper,
)

if TYPE_CHECKING:
    from ..controllers import PID, Controller
    from ..design.statefeedback import StateFeedbackDesign
    from ..plants.base import Plant
    from .engine import SimResult

__all__ = ["Scenario", "load_scenario", "parse_scenario", "apply_overrides"]

_TOP = {"name", "description", "plant", "controller", "actuator", "sensors", "disturbances",
        "initial", "run", "sweep", "outputs"}


def _keys(where: str, table: dict, allowed: set[str]) -> None:
    import difflib

    for k in table:
        if k not in allowed:
            close = difflib.get_close_matches(k, sorted(allowed), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ScenarioError(f"{where}{k}: unknown key{hint} (valid: {', '.join(sorted(allowed))})")


def _num(where: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ScenarioError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def _vector(where: str, v: Any, n: int, what: str) -> np.ndarray:
    if isinstance(v, int | float) and not isinstance(v, bool):
        v = [v]
    if not isinstance(v, list):
        raise ScenarioError(f"{where}: expected a list of {n} numbers, got {v!r}")
    if len(v) != n:
        raise ScenarioError(f"{where}: expected {n} values for {n} {what}, got {len(v)}")
    return np.array([_num(f"{where}[{i}]", x) for i, x in enumerate(v)])


def _matrix(where: str, v: Any, n: int, what: str) -> np.ndarray:
    """A diagonal (list of n) or a full n x n matrix (list of rows)."""
    if isinstance(v, list) and v and all(isinstance(r, list) for r in v):
        if len(v) != n or any(len(r) != n for r in v):
            raise ScenarioError(f"{where}: expected a {n}x{n} matrix for {n} {what}")
        M = np.array([[_num(f"{where}[{i}][{j}]", x) for j, x in enumerate(r)] for i, r in enumerate(v)])
    else:
        M = np.diag(_vector(where, v, n, what))
    if not np.allclose(M, M.T):
        raise ScenarioError(f"{where}: must be symmetric")
    ev = np.linalg.eigvalsh(M)
    if ev.min() < -1e-12 * max(1.0, ev.max()):
        raise ScenarioError(f"{where}: must be positive semi-definite (eigenvalue {ev.min():.3g})")
    return M


@dataclass
class Scenario:
    """A loaded, validated experiment (ready to simulate)."""

    name: str
    description: str
    plant: Any
    controller: Any
    x0: np.ndarray
    run: RunSettings
    actuator: Actuator
    sensors: tuple
    disturbances: tuple
    sweep: dict = field(default_factory=dict)
    outputs: dict = field(default_factory=dict)
    data: dict = field(default_factory=dict)
    design: dict = field(default_factory=dict)
    #: equilibrium the controller was designed about (None: the plant's default)
    at: str | None = None

    def simulate(self) -> SimResult:
        """One run of this scenario (compiled engine)."""
        from .engine import simulate

        return simulate(self.plant, self.controller, self.x0, run=self.run, actuator=self.actuator,
                        sensors=self.sensors, disturbances=self.disturbances, name=self.name)

    def stepper(self) -> Stepper:
        """A :class:`~pendulab.sim.engine.Stepper` for real-time use."""
        import dataclasses

        run = dataclasses.replace(self.run, duration=max(self.run.duration, 1e9))
        return Stepper(self.plant, self.controller, self.x0, run=run, actuator=self.actuator,
                       sensors=self.sensors, disturbances=self.disturbances)


def apply_overrides(data: dict, overrides: list[str] | dict[str, Any] | None) -> dict:
    """Apply ``key.sub=value`` overrides (values parsed as TOML, else kept as strings).

    A bare key is a plant parameter, as in every other command: ``m=0.3`` means
    ``plant.params.m=0.3``; a dotted key names any scenario key (``run.dt=0.002``).
    """
    import copy

    data = copy.deepcopy(data)
    items = overrides.items() if isinstance(overrides, dict) else []
    if isinstance(overrides, list):
        parsed = []
        for item in overrides:
            key, sep, raw = item.partition("=")
            if not sep or not key.strip():
                raise ScenarioError(f"override {item!r}: expected KEY=VALUE")
            try:
                val = tomllib.loads(f"v = {raw}")["v"]
            except tomllib.TOMLDecodeError:
                val = raw
            parsed.append((key.strip(), val))
        items = parsed
    for key, val in items:
        node = data
        if "." not in key:
            key = f"plant.params.{key}"
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ScenarioError(f"override {key}: {p} is not a table")
        node[parts[-1]] = val
    return data


def load_scenario(path: str | Path, overrides: list[str] | dict | None = None) -> Scenario:
    """Read and validate a scenario TOML file (with optional ``--set`` style overrides)."""
    p = Path(path)
    if not p.is_file():
        raise ScenarioError(f"scenario file not found: {p}")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{p}: invalid TOML: {exc}") from None
    data.setdefault("name", p.stem)
    return parse_scenario(apply_overrides(data, overrides))


def _plant(data: dict) -> Plant:
    from ..plants.registry import get_plant

    t = data.get("plant")
    if not isinstance(t, dict) or "kind" not in t:
        raise ScenarioError("plant.kind: required (e.g. kind = \"cartpole\")")
    _keys("plant.", t, {"kind", "preset", "form", "input", "params"})
    params = t.get("params", {})
    if not isinstance(params, dict):
        raise ScenarioError("plant.params: expected a table of parameter = value")
    ov = {k: _num(f"plant.params.{k}", v) for k, v in params.items()}
    try:
        return get_plant(t["kind"], preset=t.get("preset"), overrides=ov, form=t.get("form"),
                         input=t.get("input"))
    except PendulabError as exc:
        raise ScenarioError(f"plant: {exc}") from None


_SF_TYPES = ("state-feedback", "lqr", "dlqr", "place")


def _design_state_feedback(where: str, c: dict, plant: Plant, dt: float) -> StateFeedbackDesign:
    """The design result of a ``state-feedback | lqr | dlqr | place`` table (pendulab.design).

    ``lqr`` and ``place`` are continuous-time designs on the linear model (the gain is then run
    sampled at ``run.dt``); ``dlqr`` is the discrete LQR on the ZOH model at ``run.dt``.
    """
    from ..design import statefeedback as sfd
    from ..design.discretize import zoh

    n = len(plant.state_names)
    kind = c.get("type")
    if "discrete" in c:
        raise ScenarioError(f"{where}discrete: removed; say type = \"dlqr\" (discrete LQR on the ZOH "
                            "model at run.dt) or type = \"lqr\" (continuous)")
    at = c.get("at")
    try:  # numpy matrices: loading a scenario does not import python-control
        A, B = plant.linear_matrices(at)[:2]
        x_eq = plant.equilibrium(at)[0]
    except PendulabError as exc:
        raise ScenarioError(f"{where}at: {exc}") from None
    meta: dict[str, Any] = {"x_eq": np.asarray(x_eq, dtype=float),
                            "state_names": tuple(plant.state_names)}
    try:
        if kind == "state-feedback":
            K = _vector(f"{where}K", c.get("K"), n, "states")
            return sfd.StateFeedbackDesign(K=K.reshape(1, -1), method="given", dt=dt,
                                           poles=np.linalg.eigvals(A - B @ K.reshape(1, -1)),
                                           **meta)
        if kind in ("lqr", "dlqr"):
            Q = _matrix(f"{where}Q", c.get("Q", [1.0] * n), n, "states")
            R = np.atleast_2d(_num(f"{where}R", c.get("R", 1.0)))
            if R[0, 0] <= 0:
                raise ScenarioError(f"{where}R: must be > 0, got {R[0, 0]}")
            if kind == "dlqr":
                Ad, Bd = zoh(A, B, dt)
                return dataclasses.replace(sfd.dlqr(Ad, Bd, Q, R, dt=dt), **meta)
            return dataclasses.replace(sfd.lqr(A, B, Q, R), **meta)
        if kind == "place":
            poles = c.get("poles")
            if not isinstance(poles, list) or len(poles) != n:
                raise ScenarioError(f"{where}poles: expected {n} poles (strings like \"-3+2j\" allowed)")
            pl = [complex(str(p).replace(" ", "")) for p in poles]
            return dataclasses.replace(sfd.place(A, B, pl), **meta)
        raise ScenarioError(f"{where}type: expected one of {', '.join(_SF_TYPES)}, got {kind!r}")
    except PendulabError as exc:
        if isinstance(exc, ScenarioError):
            raise
        raise ScenarioError(f"{where.rstrip('.')}: {exc}") from None


def _design_info(d: StateFeedbackDesign, plant: Plant, at: str | None) -> dict[str, Any]:
    """What the scenario's design did (for reports and ``simulate --json``)."""
    A, B = plant.linear_matrices(at)[:2]
    K = np.atleast_2d(d.K)
    method = {"dlqr": f"dlqr on the ZOH model at dt = {d.dt} s", "lqr": "continuous lqr",
              "given": "gains as given"}.get(d.method, f"continuous pole placement ({d.method})")
    info: dict[str, Any] = {"method": method, "x_eq": np.asarray(d.x_eq).tolist(), "K": K[0].tolist(),
                            "closed_loop_poles": [complex(p) for p in np.linalg.eigvals(A - B @ K)]}
    if d.method in ("lqr", "dlqr"):
        info["design_poles"] = [complex(p) for p in d.poles]
    return info


def _pid(c: dict, fw: tuple[str, ...], out: str, run: RunSettings, umax: float) -> PID:
    from .. import controllers as C

    return C.PID(
        Kp=_num("controller.Kp", c.get("Kp", 0.0)), Ki=_num("controller.Ki", c.get("Ki", 0.0)),
        Kd=_num("controller.Kd", c.get("Kd", 0.0)), Tf=_num("controller.Tf", c.get("Tf", 0.0)),
        dt=run.dt, output=out, setpoint=_num("controller.setpoint", c.get("setpoint", 0.0)),
        umin=float(c.get("umin", -umax)), umax=float(c.get("umax", umax)),
        wrap=bool(c.get("wrap", False)), bumpless=bool(c.get("bumpless", True)),
        anti_windup=bool(c.get("anti_windup", True)),
        **{k: _num(f"controller.{k}", c[k]) for k in fw if k in c},
    )


def _controller(
    data: dict, plant: Plant, run: RunSettings, actuator: Actuator
) -> tuple[Controller | None, dict[str, Any]]:
    from .. import controllers as C
    from ..design.swingup import swingup

    c = data.get("controller", {"type": "none"})
    if not isinstance(c, dict):
        raise ScenarioError("controller: expected a table")
    kind = c.get("type", "none")
    n = len(plant.state_names)
    x_ref = None
    if "x_ref" in c:
        x_ref = _vector("controller.x_ref", c["x_ref"], n, "states")
    if kind == "none":
        return None, {"type": "none"}
    if kind in _SF_TYPES:
        _keys("controller.", c, {"type", "K", "Q", "R", "poles", "at", "discrete", "x_ref", "wrap"})
        d = _design_state_feedback("controller.", c, plant, run.dt)
        info = {"type": kind, **_design_info(d, plant, c.get("at"))}
        # regulate about the design equilibrium unless the table says otherwise
        return d.controller(run.dt if d.dt is None else None, x_ref=x_ref, wrap=c.get("wrap")), info
    if kind == "pid":
        fw = ("error_scale", "output_scale", "dt_scale", "i_clamp", "d_clamp", "i_band", "e_dead",
              "u_dead", "dt_quantum")
        _keys("controller.", c, {"type", "Kp", "Ki", "Kd", "Tf", "output", "setpoint", "umin",
                                 "umax", "wrap", "bumpless", "anti_windup", *fw})
        umax = actuator.u_max or math.inf
        out = c.get("output", plant.output_names[0])
        if out not in plant.state_names:
            raise ScenarioError(f"controller.output: {out!r} is not a state of {plant.kind}")
        try:
            pid = _pid(c, fw, out, run, umax)
        except PendulabError as exc:
            raise ScenarioError(f"controller: {exc}") from None
        info = {"type": "pid", "Kp": pid.Kp, "Ki": pid.Ki, "Kd": pid.Kd, "Tf": pid.Tf}
        info.update({k: getattr(pid, k) for k in fw if k in c})
        return pid, info
    if kind == "rst":
        _keys("controller.", c, {"type", "R", "S", "T", "output", "setpoint", "wrap"})
        out = c.get("output", plant.output_names[0])
        if out not in plant.state_names:
            raise ScenarioError(f"controller.output: {out!r} is not a state of {plant.kind}")
        for k in ("R", "S", "T"):
            if not isinstance(c.get(k), list) or not c[k]:
                raise ScenarioError(f"controller.{k}: expected a list of coefficients in q^-1")
        r = C.RST(R=c["R"], S=c["S"], T=c["T"], dt=run.dt, output=out,
                  setpoint=float(c.get("setpoint", 0.0)), wrap=bool(c.get("wrap", False)))
        return r, {"type": "rst", "R": list(r.R), "S": list(r.S), "T": list(r.T)}
    if kind == "swing-up":
        _keys("controller.", c, {"type", "law", "k", "n", "on", "off", "u_max", "J", "mgl",
                                 "stabilizer", "use_cos"})
        st = c.get("stabilizer")
        if not isinstance(st, dict):
            raise ScenarioError(f"controller.stabilizer: required table (type = {' | '.join(_SF_TYPES)})")
        d = _design_state_feedback("controller.stabilizer.", st, plant, run.dt)
        info = _design_info(d, plant, st.get("at"))
        stab = d.controller(run.dt if d.dt is None else None, x_ref=x_ref)
        if x_ref is None:
            stab = dataclasses.replace(stab, x_ref=None)  # caught upright, whatever the design point
        try:
            sd = swingup(
                plant, stab, law=c.get("law", "energy"), k=_num("controller.k", c.get("k", 1.0)),
                n=_num("controller.n", c.get("n", 5.0)),
                u_max=_num("controller.u_max", c.get("u_max", actuator.u_max)),
                on=_num("controller.on", c.get("on", 0.2)), off=_num("controller.off", c.get("off", 0.3)),
                J=_num("controller.J", c["J"]) if "J" in c else None,
                mgl=_num("controller.mgl", c["mgl"]) if "mgl" in c else None,
                use_cos=bool(c["use_cos"]) if "use_cos" in c else None,
            )
        except PendulabError as exc:
            raise ScenarioError(f"controller: {exc}") from None
        sup = sd.controller(run.dt)
        info.update({"type": "swing-up", "law": sup.law, "k": sup.k, "J": sup.J, "mgl": sup.mgl,
                     "b_sign": sup.b_sign, "window": [sup.on, sup.off]})
        return sup, info
    raise ScenarioError(
        f"controller.type: unknown {kind!r} (valid: none, {', '.join(_SF_TYPES)}, pid, rst, swing-up)"
    )


def _sensors(data: dict, plant: Plant, run: RunSettings) -> tuple:
    out: list[Encoder | FDVelocity | Gyro | IMU] = []
    for i, s in enumerate(data.get("sensors", [])):
        w = f"sensors[{i}]."
        if not isinstance(s, dict) or "type" not in s:
            raise ScenarioError(f"{w}type: required (encoder, fd-velocity, gyro, imu)")
        t = s["type"]
        args = {k: v for k, v in s.items() if k != "type"}
        try:
            if t == "encoder":
                _keys(w, args, {"state", "ppr", "quadrature", "scale", "noise", "zero_offset",
                                "calibrated_at"})
                out.append(Encoder(**args))
            elif t == "fd-velocity":
                _keys(w, args, {"state", "source", "every", "T"})
                out.append(FDVelocity(**args))
            elif t == "gyro":
                _keys(w, args, {"state"})
                out.append(Gyro(**args))
            elif t == "imu":
                _keys(w, args, {"theta", "theta_dot", "base_velocity", "base_scale", "d", "acc_noise",
                                "gyro_noise", "gyro_bias", "bias_compensation", "T", "g",
                                "angle_offset", "increment_offset", "increment_scale", "theta0"})
                out.append(IMU(**args))
            else:
                raise ScenarioError(f"{w}type: unknown {t!r} (valid: encoder, fd-velocity, gyro, imu)")
        except ScenarioError:
            raise
        except (PendulabError, TypeError) as exc:
            raise ScenarioError(f"{w.rstrip('.')}: {exc}") from None
    return tuple(out)


def parse_scenario(data: dict) -> Scenario:
    """Validate a scenario dictionary (as read from TOML) and build its objects."""
    _keys("", data, _TOP)
    plant = _plant(data)
    r = data.get("run", {})
    _keys("run.", r, {"dt", "duration", "substeps", "log_every", "delay", "angle", "angle_ref",
                      "angle_limit", "seed"})
    angle = r.get("angle")
    try:
        run = RunSettings(
            dt=float(r.get("dt", 1e-3)), duration=float(r.get("duration", 5.0)),
            substeps=int(r.get("substeps", 1)), log_every=int(r.get("log_every", 1)),
            delay=bool(r.get("delay", False)), angle=None if angle is None else str(angle),
            angle_ref=float(r["angle_ref"]) if "angle_ref" in r else None,
            angle_limit=float(r.get("angle_limit", 0.0)), seed=int(r.get("seed", 0)),
        )
        a = data.get("actuator", {})
        _keys("actuator.", a, {"u_max", "dead_zone", "dead_zone_comp", "dead_zone_offset", "pwm_bits",
                               "bridge_drop",
                               "current_limit", "motor_R", "motor_ke", "speed_state",
                               "speed_state_minus"})
        actuator = Actuator(**a)
    except PendulabError as exc:
        raise ScenarioError(str(exc)) from None
    if run.angle is not None and run.angle not in plant.state_names:
        raise ScenarioError(f"run.angle: {run.angle!r} is not a state of {plant.kind}")
    controller, design = _controller(data, plant, run, actuator)
    run = run.resolved(plant, controller)  # the plant's pendulum angle, the controller's set point
    sensors = _sensors(data, plant, run)
    dists = []
    for i, d in enumerate(data.get("disturbances", [])):
        try:
            _keys(f"disturbances[{i}].", d, {"kind", "t0", "t1", "amplitude", "frequency", "state", "on"})
            dists.append(Disturbance(**d))
        except (PendulabError, TypeError) as exc:
            raise ScenarioError(f"disturbances[{i}]: {exc}") from None
    x0 = np.zeros(len(plant.state_names))
    try:
        xe, _ = plant.equilibrium(None)
        x0[:] = xe
    except PendulabError:
        pass
    init = data.get("initial", {})
    _keys("initial.", init, set(plant.state_names))
    for k, v in init.items():
        x0[plant.state_names.index(k)] = _num(f"initial.{k}", v)
    sweep = data.get("sweep", {})
    if sweep:
        _keys("sweep.", sweep, {"trials", "seed", "batch", "initial", "params", "success_angle"})
        for k in sweep.get("initial", {}):
            if k not in plant.state_names:
                raise ScenarioError(f"sweep.initial.{k}: not a state of {plant.kind}")
        names = plant.params_type.field_names()
        for k in sweep.get("params", {}):
            if k not in names:
                raise ScenarioError(f"sweep.params.{k}: not a parameter of {plant.kind}")
    outs = data.get("outputs", {})
    _keys("outputs.", outs, {"csv", "parquet", "plots"})
    return Scenario(
        name=str(data.get("name", "scenario")), description=str(data.get("description", "")),
        plant=plant, controller=controller, x0=x0, run=run, actuator=actuator, sensors=sensors,
        disturbances=tuple(dists), sweep=sweep, outputs=outs, data=data, design=design,
        at=_design_at(data),
    )


def _design_at(data: dict) -> str | None:
    c = data.get("controller", {})
    if isinstance(c, dict) and isinstance(c.get("stabilizer"), dict):
        c = c["stabilizer"]
    return c.get("at") if isinstance(c, dict) else None
