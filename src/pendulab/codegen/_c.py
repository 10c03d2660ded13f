"""C99 emitter for one sampled loop: sensors/estimators -> controller -> actuator map.

The emitter reads the *packed* arrays the compiled engine runs (:func:`pendulab.sim.engine.pack`
and each controller's ``pack``), so the generated C and the Python reference are written from
the same numbers; each block below restates, line by line and in the same order of operations,
the corresponding code of :mod:`pendulab.sim._engine` (``sense``, ``controller_step``,
``actuate``).
"""

# ruff: noqa: E501  (C templates: lines are as long as the C they emit)
from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .. import layout as L
from ._filters import filter_steps
from ._lit import _C_KEYWORDS, _IDENT, CodegenError, c_identifier, ctype, fn, lit

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["CodegenError", "LoopSpec", "emit_header", "emit_source", "emit_harness", "c_identifier"]

@dataclass
class LoopSpec:
    """Everything the emitter needs, resolved to numbers (built by :func:`pendulab.codegen.generate`)."""

    name: str
    description: str
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    state_docs: tuple[str, ...]
    input_name: str
    input_unit: str
    dt: float
    ckind: int
    cpar: np.ndarray
    cfg: np.ndarray
    smode: np.ndarray
    spar: np.ndarray
    controller_repr: str
    float_type: str
    registers: list[dict] = field(default_factory=list)
    gains: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def check_spec(spec: LoopSpec) -> None:
    """Refuse what cannot be generated (one line naming the element)."""
    for s in spec.state_names:
        if not _IDENT.match(s) or s in _C_KEYWORDS:
            raise CodegenError(f"state {s!r}: not usable as a C identifier")
    bits = spec.cfg[L.PWM_BITS]
    if spec.float_type == "float32" and bits > 23:
        raise CodegenError(f"actuator.pwm_bits = {bits:g}: {2 ** bits - 1:.0f} PWM levels cannot be "
                           "quantized exactly in float32 (24-bit significand); use --float float64")
    if spec.ckind == L.C_NONE:
        raise CodegenError("controller: the scenario has no controller (type = none): nothing to generate")
    if spec.ckind not in (L.C_STATE_FEEDBACK, L.C_PID, L.C_RST, L.C_LTI, L.C_SUPERVISOR):
        raise CodegenError(f"controller kind {spec.ckind}: no C translation")


def _arr(vals: npt.ArrayLike, ft: str) -> str:
    return "{" + ", ".join(lit(v, ft) for v in np.ravel(vals)) + "}"


# ------------------------------------------------------------------------------ pieces
def _sf_fields(n: int) -> list[tuple[str, str]]:
    return [(f"K[{n}]", "state-feedback gains, u per unit of each state"),
            (f"x_ref[{n}]", "state set point (SI units of each state)"),
            ("Ki", "integral gain (0: no integral action)"),
            ("int_ref", "reference of the integrated state")]


def _sf_values(cpar: np.ndarray, off: int) -> dict:
    n = int(cpar[off + L.SF_N])
    k0 = off + L.SF_K
    return {"K": cpar[k0:k0 + n], "x_ref": cpar[k0 + n:k0 + 2 * n],
            "Ki": cpar[off + L.SF_KI], "int_ref": cpar[off + L.SF_INT_REF],
            "int_idx": int(cpar[off + L.SF_INT_IDX]), "wrap_idx": int(cpar[off + L.SF_WRAP])}


def _params(spec: LoopSpec) -> tuple[list[tuple[str, str, str]], dict]:
    """(C type, field declarator, doc) of the params struct and default values by field."""
    R = ctype(spec.float_type)
    c = spec.cpar
    n = len(spec.state_names)
    fields: list[tuple[str, str, str]] = []
    vals: dict = {}
    k = spec.ckind
    if k in (L.C_STATE_FEEDBACK, L.C_SUPERVISOR):
        if k == L.C_SUPERVISOR:
            sup = [("k", "swing-up gain"), ("npow", "exponent n of the sigma-n law"),
                   ("J", "inertia of the energy law"), ("mgl", "m g l of the energy law"),
                   ("u_swing_max", "swing-up command limit (0: none)"),
                   ("b_sign", "sign of the input's effect on theta_dot"),
                   ("on", "switch to the stabilizer when |wrap(theta)| < on, rad"),
                   ("off", "back to swing-up when |wrap(theta)| > off, rad")]
            slots = [L.SUP_K, L.SUP_NPOW, L.SUP_J, L.SUP_MGL, L.SUP_UMAX, L.SUP_BSIGN, L.SUP_ON,
                     L.SUP_OFF]
            for (nm, doc), slot in zip(sup, slots, strict=True):
                fields.append((R, nm, doc))
                vals[nm] = c[slot]
            sf = _sf_values(c, L.SUP_SF)
        else:
            sf = _sf_values(c, 0)
        for decl, doc in _sf_fields(n):
            fields.append((R, decl, doc))
        vals.update({x: sf[x] for x in ("K", "x_ref", "Ki", "int_ref")})
    elif k == L.C_PID:
        for nm, doc, v in (("Kp", "proportional gain", c[L.PID_KP]),
                           ("Ki", "integral gain, 1/s", c[L.PID_KI]),
                           ("Kd", "derivative gain, s", c[L.PID_KD]),
                           ("Tf", "derivative filter, s", c[L.PID_TF]),
                           ("setpoint", "set point of the measured state", c[L.PID_SETPOINT]),
                           ("umin", "lower output limit", c[L.PID_UMIN]),
                           ("umax", "upper output limit", c[L.PID_UMAX]),
                           ("error_scale", "firmware error units per SI unit", c[L.PID_ESCALE]),
                           ("output_scale", "applied input per firmware output unit", c[L.PID_OSCALE]),
                           ("dt_scale", "firmware time units per second", c[L.PID_DTSCALE]),
                           ("i_clamp", "limit of the integral of e (0: none)", c[L.PID_ICLAMP]),
                           ("d_clamp", "limit of de/dt (0: none)", c[L.PID_DCLAMP]),
                           ("i_band", "integrate only while |e| < i_band (0: always)", c[L.PID_IBAND]),
                           ("e_dead", "dead zone: u = 0 if |e| < e_dead and |u| < u_dead", c[L.PID_EDEAD]),
                           ("u_dead", "dead zone output threshold", c[L.PID_UDEAD]),
                           ("dt_quantum", "firmware clock tick, s (0: dt exact)", c[L.PID_DTQ]),
                           ("bumpless", "1: no derivative kick on the first sample", c[L.PID_BUMPLESS]),
                           ("anti_windup", "1: conditional integration while saturated", c[L.PID_ANTIWINDUP])):
            fields.append((R, nm, doc))
            vals[nm] = v
    elif k == L.C_RST:
        nr, ns, nt = int(c[L.RST_NR]), int(c[L.RST_NS]), int(c[L.RST_NT])
        fields += [(R, f"R[{nr}]", "R(q^-1), ascending powers of q^-1"),
                   (R, f"S[{ns}]", "S(q^-1), S[0] != 0"), (R, f"T[{nt}]", "T(q^-1)"),
                   (R, "setpoint", "reference r of the measured state")]
        o = L.RST_COEF
        vals.update(R=c[o:o + nr], S=c[o + nr:o + nr + ns], T=c[o + nr + ns:o + nr + ns + nt],
                    setpoint=c[L.RST_SETPOINT])
    elif k == L.C_LTI:
        nc = int(c[L.LTI_NC])
        oa, ob = L.LTI_AC, L.LTI_AC + nc * nc
        oc, od = ob + nc * n, ob + nc * n + nc
        fields += [(R, f"Ac[{nc}][{nc}]", "controller state matrix"),
                   (R, f"Bc[{nc}][{n}]", "controller input matrix (input e = y - x_ref)"),
                   (R, f"Cc[{nc}]", "controller output row"), (R, f"Dc[{n}]", "feed-through row"),
                   (R, f"x_ref[{n}]", "state set point")]
        vals.update(Ac=c[oa:ob], Bc=c[ob:oc], Cc=c[oc:od], Dc=c[od:od + n], x_ref=c[od + n:od + 2 * n])
    return fields, vals


def _state_fields(spec: LoopSpec) -> list[tuple[str, str, str]]:
    R = ctype(spec.float_type)
    out: list[tuple[str, str, str]] = []
    for i, s in enumerate(spec.state_names):
        m = spec.smode[i]
        if m == L.SENS_FD:
            out.append((R, f"{s}_fd[{L.SST_SIZE}]", f"finite-difference velocity memory of {s} "
                        "(previous position, filtered velocity, count, started)"))
        elif m == L.SENS_IMU_ANGLE:
            out.append((R, f"imu_cf[{L.SST_SIZE}]", f"complementary-filter memory (estimate of {s}, rad; "
                        "started)"))
    k = spec.ckind
    c = spec.cpar
    if k == L.C_STATE_FEEDBACK:
        out.append((R, "z", "integral of the integrated state's error"))
    elif k == L.C_SUPERVISOR:
        out += [("int", "mode", "0 stabilizer, 1 swing-up"), (R, "z", "stabilizer integral state")]
    elif k == L.C_PID:
        out += [(R, "pid_i", "integral term"), (R, "pid_d", "filtered derivative term"),
                (R, "pid_e_prev", "previous error"), ("int", "pid_started", "0 until the first sample"),
                (R, "pid_k", "samples since the start (the firmware clock)"),
                (R, "pid_stamp", "firmware time stamp of the previous sample, s")]
    elif k == L.C_RST:
        nr, ns, nt = int(c[L.RST_NR]), int(c[L.RST_NS]), int(c[L.RST_NT])
        out += [(R, f"yh[{nr}]", "y(k), y(k-1), ..."), (R, f"uh[{ns}]", "u(k-1), u(k-2), ..."),
                (R, f"rh[{nt}]", "r(k), r(k-1), ...")]
    elif k == L.C_LTI:
        out.append((R, f"xc[{int(c[L.LTI_NC])}]", "controller state"))
    return out


def _inputs(spec: LoopSpec) -> list[tuple[str, str, str]]:
    """(C type, field, doc with unit) of the input struct, in the harness's reading order."""
    R = ctype(spec.float_type)
    out = []
    for i, s in enumerate(spec.state_names):
        m = spec.smode[i]
        u = spec.state_units[i]
        if m == L.SENS_IDEAL:
            out.append((R, s, f"{spec.state_docs[i]}, {u} (measured directly)"))
        elif m == L.SENS_ENCODER:
            out.append(("long", f"{s}_counts", f"encoder count of {s} (x {lit(spec.spar[i, L.SP_Q], 'float64')} "
                        f"{u} per count; zero at the reference position)"))
        elif m == L.SENS_GYRO:
            out.append((R, f"{s}_gyro", f"raw rate-gyro reading of {s}, {u} (bias included)"))
        elif m == L.SENS_IMU_ANGLE:
            out += [(R, "imu_acc_f", "accelerometer specific force along the body's forward axis, m/s^2"),
                    (R, "imu_acc_u", "accelerometer specific force along the body's up axis, m/s^2"),
                    (R, "imu_gyro", f"raw gyro rate about the {s} axis, rad/s (bias included)")]
    return out


def _decl(fields: Iterable[tuple[str, str, str]]) -> str:
    return "".join(f"    {t} {d};  /* {doc} */\n" for t, d, doc in fields)


def _kind_name(k: int) -> str:
    return {L.C_STATE_FEEDBACK: "state feedback", L.C_PID: "PID", L.C_RST: "RST",
            L.C_LTI: "LTI (observer-based) controller", L.C_SUPERVISOR: "swing-up supervisor"}[k]


def emit_header(spec: LoopSpec) -> str:
    """``<name>.h``: types, constants, API, units and Modbus registers."""
    p = spec.name
    P = p.upper()
    ft = spec.float_type
    R = ctype(ft)
    n = len(spec.state_names)
    pf, _ = _params(spec)
    lines = [
        f"/* {p}.h -- generated by `pendulab codegen`; do not edit (regenerate instead).",
        " *",
        f" * Scenario: {spec.name}. {spec.description}".rstrip(),
        f" * Controller: {_kind_name(spec.ckind)}; reference implementation pendulab.controllers",
        f" *   {spec.controller_repr}",
        f" * Sample time: DT = {spec.dt!r} s ({1.0 / spec.dt:g} Hz), baked in as {P}_DT: call",
        f" * {p}_step() exactly once every {spec.dt * 1e3:g} ms.  Arithmetic: {R} ({ft}).",
        " * Compile as ISO C99 without -ffast-math (gcc -std=c99 keeps -ffp-contract=off, so no",
        " * fused multiply-adds change the rounding of the reference equations).",
        " *",
        " * Units: SI throughout (rad, rad/s, m, m/s, s); the command u is in the plant input's unit",
        f" * (input {spec.input_name!r}, unit {spec.input_unit}).",
        " *",
        " * States (index, name, unit, meaning) -- out->y[] holds the measurements/estimates:",
    ]
    for i, s in enumerate(spec.state_names):
        lines.append(f" *   {i}  {s:<12} {spec.state_units[i]:<7} {spec.state_docs[i]}")
    lines += [" *", " * Modbus holding registers (0-based; the pendulab live server's map v1: every real is a",
              " * float32 in two registers, high word first).  Inputs (writable gains) and outputs:"]
    for r in spec.registers:
        lines.append(f" *   {r['address']:>4}{'-' + str(r['address'] + 1) if r['registers'] == 2 else '':<5}"
                     f" {r['name']:<18} {r['type']} {r['access']:<2} {r['unit']:<5} {r['doc']}")
    for note in spec.notes:
        lines.append(f" * Note: {note}")
    lines += [" */", f"#ifndef {P}_H", f"#define {P}_H", "",
              "#ifdef __cplusplus", 'extern "C" {', "#endif", "",
              f"typedef {R} {p}_real;", "",
              f"#define {P}_DT {lit(spec.dt, ft)}  /* sample time, s */",
              f"#define {P}_RATE_HZ {1.0 / spec.dt!r}",
              f"#define {P}_N_STATES {n}", ""]
    for i, s in enumerate(spec.state_names):
        lines.append(f"#define {P}_{s.upper()} {i}")
    lines += ["", "/* Tunable coefficients (defaults from the scenario; the Modbus handler may write them). */",
              "typedef struct {", _decl(pf).rstrip("\n"), f"}} {p}_params;", "",
              "/* Filter and controller memory. */", "typedef struct {"]
    sf = _state_fields(spec) or [("int", "unused", "no memory")]
    lines += [_decl(sf).rstrip("\n"), f"}} {p}_state;", "", "/* Raw sensor readings of one sample. */",
              "typedef struct {"]
    ins = _inputs(spec) or [("int", "unused", "no inputs")]
    lines += [_decl(ins).rstrip("\n"), f"}} {p}_input;", "", "typedef struct {",
              f"    {R} y[{n}];  /* measurements / estimates fed to the controller (units above) */",
              f"    {R} u_cmd;  /* controller command, {spec.input_unit} */",
              f"    {R} u;  /* command after dead-zone map, saturation and PWM quantization, {spec.input_unit} */",
              "    long pwm;  /* signed PWM duty in counts (0 without PWM quantization) */",
              "    int saturated;  /* 1 when |u_cmd| exceeded the actuator limit */",
              "    int mode;  /* 0 stabilizer, 1 swing-up */",
              f"}} {p}_output;", "",
              "/* Default coefficients into *p and a reset of *s. */",
              f"void {p}_init({p}_params *p, {p}_state *s);",
              "/* Back to the initial memory (bumpless restart); coefficients unchanged. */",
              f"void {p}_reset({p}_state *s);",
              "/* One sample period: sensors -> estimators -> controller -> actuator map. */",
              f"void {p}_step(const {p}_params *p, {p}_state *s, const {p}_input *in, {p}_output *out);",
              "/* Write a gain register pair (address of its first word); returns 0, or -1 if the",
              " * address is not a writable gain of this controller. */",
              f"int {p}_write_register({p}_params *p, int address, float value);",
              "", "#ifdef __cplusplus", "}", "#endif", f"#endif /* {P}_H */", ""]
    return "\n".join(lines)


def _wrap_fn(p: str, ft: str) -> str:
    R = ctype(ft)
    return f"""/* Angle wrapped to [-pi, pi): Python's (a + pi) % (2 pi) - pi (the result of % takes the
 * divisor's sign), as pendulab.sim._engine.wrap (001 eq. 23). */
static {R} {p}_wrap({R} a)
{{
    const {R} two_pi = {lit(2.0 * np.pi, ft)};
    {R} r = {fn('fmod', ft)}(a + {lit(np.pi, ft)}, two_pi);
    if (r != {lit(0.0, ft)}) {{
        if (r < {lit(0.0, ft)}) r += two_pi;
    }} else {{
        r = {lit(0.0, ft)};
    }}
    return r - {lit(np.pi, ft)};
}}

/* sign(v) with sgn(0) = 0 */
static {R} {p}_sgn({R} v)
{{
    if (v > {lit(0.0, ft)}) return {lit(1.0, ft)};
    if (v < {lit(0.0, ft)}) return {lit(-1.0, ft)};
    return {lit(0.0, ft)};
}}
"""


def _sf_code(p: str, ft: str, sfv: dict, zexpr: str, n: int) -> str:
    """Body of 001's state feedback, as _engine._state_feedback."""
    R = ctype(ft)
    wrap_line = (f"        if (i == {sfv['wrap_idx']}) e = {p}_wrap(e);\n" if sfv["wrap_idx"] >= 0 else "")
    return f"""    {{
        /* u = -K (y - x_ref) - Ki z,  z(k) = z(k-1) + (y[{sfv['int_idx']}] - int_ref) DT */
        int i;
        u = {lit(0.0, ft)};
        for (i = 0; i < {n}; ++i) {{
            {R} e = y[i] - p->x_ref[i];
{wrap_line}            u -= p->K[i] * e;
        }}
        if (p->Ki != {lit(0.0, ft)}) {{
            {zexpr} += (y[{sfv['int_idx']}] - p->int_ref) * {p.upper()}_DT;
            u -= p->Ki * {zexpr};
        }}
    }}
"""


def _controller_code(spec: LoopSpec) -> str:
    p, ft = spec.name, spec.float_type
    R = ctype(ft)
    c = spec.cpar
    n = len(spec.state_names)
    DT = f"{p.upper()}_DT"
    z0 = lit(0.0, ft)
    k = spec.ckind
    if k == L.C_STATE_FEEDBACK:
        return "    mode = 0;\n" + _sf_code(p, ft, _sf_values(c, 0), "s->z", n)
    if k == L.C_PID:
        idx = int(c[L.PID_IDX])
        wrap = f"        e = {p}_wrap(e);\n" if c[L.PID_WRAP] != 0.0 else ""
        fmin, fmax, fabs, floor = fn("fmin", ft), fn("fmax", ft), fn("fabs", ft), fn("floor", ft)
        return f"""    mode = 0;
    {{
        /* parallel PID on e = setpoint - y[{idx}] ({spec.state_names[idx]}), as
         * pendulab.controllers._kernels.pid_step (firmware options: error/output/time units,
         * clamps, integral band, dead zone, the firmware clock) */
        {R} e = p->setpoint - y[{idx}];
        {R} dt = {DT};
        {R} de, u_try;
        int integrate;
{wrap}        e = e * p->error_scale;
        if (p->dt_quantum > {z0}) {{  /* dt from the firmware's time stamps */
            {R} stamp = {floor}(s->pid_k * {DT} / p->dt_quantum + {lit(1e-9, ft)}) * p->dt_quantum;
            dt = stamp - s->pid_stamp;
            s->pid_stamp = stamp;
            s->pid_k += {lit(1.0, ft)};
        }}
        dt = dt * p->dt_scale;
        if (!s->pid_started) {{  /* bumpless start: no derivative kick on the first sample */
            if (p->bumpless != {z0}) s->pid_e_prev = e;
            s->pid_started = 1;
        }}
        de = e - s->pid_e_prev;
        if (p->d_clamp > {z0} && dt > {z0}) de = {fmin}({fmax}(de / dt, -p->d_clamp), p->d_clamp) * dt;
        /* derivative with first-order filter, backward Euler: D = Kd s / (Tf s + 1) */
        if (p->Tf + dt > {z0}) s->pid_d = (p->Tf * s->pid_d + p->Kd * de) / (p->Tf + dt);
        s->pid_e_prev = e;
        integrate = p->i_band <= {z0} || {fabs}(e) < p->i_band;
        u_try = (p->Kp * e + s->pid_i + p->Ki * dt * e + s->pid_d) * p->output_scale;
        /* conditional integration (clamping anti-windup) */
        if (p->anti_windup != {z0} && ((u_try > p->umax && e * p->Ki > {z0}) || (u_try < p->umin && e * p->Ki < {z0})))
            integrate = 0;
        if (integrate) {{
            {R} icl = {fabs}(p->Ki) * p->i_clamp;
            s->pid_i += p->Ki * dt * e;
            if (icl > {z0}) s->pid_i = {fmin}({fmax}(s->pid_i, -icl), icl);
        }}
        u = p->Kp * e + s->pid_i + s->pid_d;
        if (p->e_dead > {z0} && {fabs}(e) < p->e_dead && {fabs}(u) < p->u_dead) u = {z0};
        u = u * p->output_scale;
        if (u < p->umin) u = p->umin;  /* min(max(u, umin), umax) */
        if (u > p->umax) u = p->umax;
    }}
"""
    if k == L.C_RST:
        nr, ns, nt = int(c[L.RST_NR]), int(c[L.RST_NS]), int(c[L.RST_NT])
        idx = int(c[L.RST_IDX])
        wrap = (f"        yk = {p}_wrap(yk - p->setpoint) + p->setpoint;\n" if c[L.RST_WRAP] != 0.0 else "")
        ush = (f"""        for (j = {ns - 1}; j > 0; --j) s->uh[j] = s->uh[j - 1];
        s->uh[0] = u;
""" if ns > 1 else "")
        return f"""    mode = 0;
    {{
        /* S(q^-1) u = T(q^-1) r - R(q^-1) y  on y = y[{idx}] ({spec.state_names[idx]}) */
        {R} yk = y[{idx}];
        {R} acc = {z0};
        int j;
{wrap}        for (j = {nr - 1}; j > 0; --j) s->yh[j] = s->yh[j - 1];
        s->yh[0] = yk;
        for (j = {nt - 1}; j > 0; --j) s->rh[j] = s->rh[j - 1];
        s->rh[0] = p->setpoint;
        for (j = 0; j < {nt}; ++j) acc += p->T[j] * s->rh[j];
        for (j = 0; j < {nr}; ++j) acc -= p->R[j] * s->yh[j];
        for (j = 1; j < {ns}; ++j) acc -= p->S[j] * s->uh[j - 1];
        u = acc / p->S[0];
{ush}    }}
"""
    if k == L.C_LTI:
        nc, wi = int(c[L.LTI_NC]), int(c[L.LTI_WRAP])
        wrap = f"            if (i == {wi}) e[i] = {p}_wrap(e[i]);\n" if wi >= 0 else ""
        return f"""    mode = 0;
    {{
        /* xc(k+1) = Ac xc + Bc e,  u = Cc xc + Dc e,  e = y - x_ref */
        {R} e[{n}];
        {R} xn[{nc}];
        int i, j, l;
        for (i = 0; i < {n}; ++i) {{
            e[i] = y[i] - p->x_ref[i];
{wrap}        }}
        u = {z0};
        for (j = 0; j < {nc}; ++j) u += p->Cc[j] * s->xc[j];
        for (i = 0; i < {n}; ++i) u += p->Dc[i] * e[i];
        for (j = 0; j < {nc}; ++j) {{
            {R} acc = {z0};
            for (l = 0; l < {nc}; ++l) acc += p->Ac[j][l] * s->xc[l];
            for (i = 0; i < {n}; ++i) acc += p->Bc[j][i] * e[i];
            xn[j] = acc;
        }}
        for (j = 0; j < {nc}; ++j) s->xc[j] = xn[j];
    }}
"""
    # supervisor
    ti, tdi = int(c[L.SUP_THETA]), int(c[L.SUP_THETADOT])
    law = int(c[L.SUP_LAW])
    use_cos = c[L.SUP_USE_COS] != 0.0
    if law == 0:
        body = f"""            /* 001 eq. (24) with delta_s = |delta| (eq. 25):
             * u = -Ksw |delta|^n sgn(theta_dot cos theta) */
            u = -p->k * {fn('pow', ft)}({fn('fabs', ft)}(delta), p->npow) * {p}_sgn(thd * {fn('cos', ft)}(th));
"""
    else:
        cexpr = f"{fn('cos', ft)}(th)" if use_cos else lit(1.0, ft)
        body = f"""            /* Astrom-Furuta energy pumping: E = J w^2/2 + mgl (cos th - 1), target E = 0 (upright) */
            {R} E = {lit(0.5, ft)} * p->J * thd * thd + p->mgl * ({fn('cos', ft)}(th) - {lit(1.0, ft)});
            {R} cth = {cexpr};
            u = p->k * ({z0} - E) * {p}_sgn(p->b_sign * thd * cth);
            if (thd == {z0} && E < {z0}) u = p->u_swing_max;  /* at rest at the bottom: start the swing */
"""
    sfv = _sf_values(c, L.SUP_SF)
    return f"""    {{
        /* switching supervisor with hysteresis (001 eq. 26): stabilizer inside the window */
        {R} delta = {p}_wrap(y[{ti}]);
        {R} thd = y[{tdi}];
        if (s->mode == 0 && {fn('fabs', ft)}(delta) > p->off) {{
            s->mode = 1;
        }} else if (s->mode == 1 && {fn('fabs', ft)}(delta) < p->on) {{
            s->mode = 0;
        }}
        mode = s->mode;
        if (s->mode == 0) {{
{_sf_code(p, ft, sfv, "s->z", n)}        }} else {{
            {R} th = y[{ti}];
{body}            if (p->u_swing_max > {z0}) {{
                if (u < -p->u_swing_max) u = -p->u_swing_max;
                if (u > p->u_swing_max) u = p->u_swing_max;
            }}
        }}
    }}
"""


def _sensor_code(spec: LoopSpec) -> str:
    p, ft = spec.name, spec.float_type
    R = ctype(ft)
    cfg = spec.cfg
    out = ["    /* sensors, pass 1 (as pendulab.sim._engine.sense): positions and rates */\n"]
    for i, s in enumerate(spec.state_names):
        m = spec.smode[i]
        if m == L.SENS_ENCODER:
            off = spec.spar[i, L.SP_OFFSET]
            out.append(f"    y[{i}] = ({R})in->{s}_counts * {lit(spec.spar[i, L.SP_Q], ft)}"
                       + (f" + {lit(off, ft)}" if off else "")
                       + f";  /* quantum 2 pi scale/(ppr quadrature){' + zero error' if off else ''} */\n")
        elif m == L.SENS_GYRO:
            out.append(f"    y[{i}] = in->{s}_gyro - {lit(cfg[L.IMU_BIAS_COMP], ft)};  /* bias compensation */\n")
        elif m == L.SENS_IDEAL:
            out.append(f"    y[{i}] = in->{s};\n")
    out.append("    /* pass 2: derived velocities and the IMU estimate */\n")
    for i, s in enumerate(spec.state_names):
        m = spec.smode[i]
        if m == L.SENS_FD:
            src = int(spec.spar[i, L.SP_SRC])
            every = max(int(spec.spar[i, L.SP_EVERY]), 1)
            h = every * spec.dt
            out.append(f"    /* finite difference of {spec.state_names[src]} over h = {every} x DT = {h!r} s, "
                       f"then 001 eq. (20), a = T/(T + h) */\n"
                       f"    y[{i}] = {p}_fd_velocity_step(s->{s}_fd, y[{src}], {lit(h, ft)}, "
                       f"{lit(spec.spar[i, L.SP_A], ft)}, {lit(float(every), ft)});\n")
        elif m == L.SENS_IMU_ANGLE:
            al = cfg[L.IMU_ALPHA]
            # the firmware's front-end quirks (neutral by default), as pendulab.sim._engine.sense
            init = ""
            if cfg[L.IMU_HAS_X0]:
                init = (f"        if (s->imu_cf[{L.CF_STARTED}] == {lit(0.0, ft)}) {{  /* the initial estimate */\n"
                        f"            s->imu_cf[{L.CF_X}] = {lit(cfg[L.IMU_X0], ft)};\n"
                        f"            s->imu_cf[{L.CF_STARTED}] = {lit(1.0, ft)};\n        }}\n")
            aoff = f" + {lit(cfg[L.IMU_ANGLE_OFFSET], ft)}" if cfg[L.IMU_ANGLE_OFFSET] else ""
            inc = f"gyro * {p.upper()}_DT"
            if cfg[L.IMU_INC_SCALE] != 1.0:
                inc += f" * {lit(cfg[L.IMU_INC_SCALE], ft)}"
            if cfg[L.IMU_INC_OFFSET]:
                inc += f" + {lit(cfg[L.IMU_INC_OFFSET], ft)}"
            out.append(f"""    {{
        /* accelerometer angle from the body-axis specific force, gyro with bias compensation,
         * complementary filter alpha = T/(T + DT) = {al!r} */
        {R} gyro = in->imu_gyro - {lit(cfg[L.IMU_BIAS_COMP], ft)};
{init}        y[{i}] = {p}_complementary_step(s->imu_cf, {p}_accel_angle(in->imu_acc_f, in->imu_acc_u){aoff},
                                        {inc}, {lit(al, ft)});
    }}
""")
    return "".join(out)


def _filter_fns(spec: LoopSpec) -> str:
    """The filter steps this loop's sensors use (one C definition per filter kind)."""
    kinds = set()
    if L.SENS_FD in spec.smode:
        kinds.add("fd_velocity_step")
    if L.SENS_IMU_ANGLE in spec.smode:
        kinds |= {"complementary_step", "accel_angle"}
    return filter_steps(spec.name, spec.float_type, kinds) if kinds else ""


def _actuator_code(spec: LoopSpec) -> str:
    ft = spec.float_type
    p = spec.name
    R = ctype(ft)
    cfg = spec.cfg
    umax, dz, bits = cfg[L.U_MAX], cfg[L.DZ_COMP], int(cfg[L.PWM_BITS])
    z0 = lit(0.0, ft)
    fabs = fn("fabs", ft)
    out = [f"    /* actuator map (as pendulab.sim._engine.actuate): u_max = {umax:g}, dead-zone map {dz:g}, "
           f"PWM {bits} bits */\n", "    v = u;\n"]
    if umax > 0:
        U = lit(umax, ft)
        out.append(f"    out->saturated = {fabs}(u) > {U};\n")
        if dz > 0:
            out.append(f"""    if (v != {z0}) {{  /* dead-zone compensation: sign(v) (dz + min(|v|, umax) (umax - dz)/umax) */
        {R} av = {fabs}(v);
        if (av > {U}) av = {U};
        v = {p}_sgn(v) * ({lit(dz, ft)} + av * ({U} - {lit(dz, ft)}) / {U});
    }}
""")
        off = cfg[L.DZ_OFFSET]
        if off > 0:
            out.append(f"""    if (v != {z0}) {{  /* dead-zone compensation by an offset: sign(v) (|v| + offset) */
        v = {p}_sgn(v) * ({fabs}(v) + {lit(off, ft)});
        if ({fabs}(v) > {U}) out->saturated = 1;
    }}
""")
        out.append(f"    if ({fabs}(v) >= {U}) v = {p}_sgn(v) * {U};  /* saturation */\n")
        if bits > 0:
            levels = 2.0 ** bits - 1.0
            Lv = lit(levels, ft)
            out.append(f"""    {{  /* PWM quantization to 2^{bits} - 1 = {levels:.0f} levels over +-u_max (round half to even) */
        {R} q = {fn('rint', ft)}(v / {U} * {Lv});
        out->pwm = (long)q;
        v = q / {Lv} * {U};
    }}
""")
    return "".join(out)


def emit_source(spec: LoopSpec) -> str:
    """``<name>.c``."""
    p, ft = spec.name, spec.float_type
    R = ctype(ft)
    pf, vals = _params(spec)
    init = []
    for _t, decl, _doc in pf:
        nm = decl.split("[")[0]
        v = vals[nm]
        if np.ndim(v) == 0:
            init.append(f"    p->{nm} = {lit(v, ft)};")
        else:
            flat = np.ravel(v)
            shape = decl[len(nm):]
            dims = [int(d) for d in re.findall(r"\[(\d+)\]", shape)]
            init.append(f"    {{\n        static const {R} d_[{flat.size}] = {_arr(flat, ft)};")
            if len(dims) == 1:
                init.append(f"        int i_;\n        for (i_ = 0; i_ < {dims[0]}; ++i_) p->{nm}[i_] = d_[i_];\n    }}")
            else:
                init.append(f"        int i_, j_;\n        for (i_ = 0; i_ < {dims[0]}; ++i_)\n"
                            f"            for (j_ = 0; j_ < {dims[1]}; ++j_) p->{nm}[i_][j_] = d_[i_ * {dims[1]} + j_];\n    }}")
    reset = ["    memset(s, 0, sizeof(*s));"]
    # register writes
    wr = []
    for r in spec.registers:
        if "W" not in r["access"] or r["name"] not in spec.gains:
            continue
        nm = r["name"]
        m = re.match(r"^(K|x_ref)(\d+)$", nm)
        target = {"swing_gain": "p->k"}.get(nm)
        if m:
            target = f"p->{m.group(1)}[{m.group(2)}]"
        elif nm in ("Kp", "Ki", "Kd", "setpoint"):
            target = f"p->{nm}"
        if target:
            wr.append(f"    case {r['address']}: {target} = ({R})value; return 0;")
    wr_body = ("    switch (address) {\n" + "\n".join(wr) + "\n    default: return -1;\n    }\n") if wr else \
        "    (void)p;\n    (void)address;\n    (void)value;\n    return -1;\n"
    uses_in = bool(_inputs(spec))
    return f"""/* {p}.c -- generated by `pendulab codegen`; do not edit.  See {p}.h for units and registers.
 * Each block restates pendulab.sim._engine (sense, controller_step, actuate) in the same order of
 * operations; the sample time DT = {spec.dt!r} s is a compile-time constant.
 */
#include <math.h>
#include <string.h>
#include "{p}.h"

#if defined(__GNUC__)
#define {p.upper()}_UNUSED __attribute__((unused))
#else
#define {p.upper()}_UNUSED
#endif

static {R} {p}_wrap({R} a) {p.upper()}_UNUSED;
static {R} {p}_sgn({R} v) {p.upper()}_UNUSED;

{_wrap_fn(p, ft)}
{_filter_fns(spec)}
void {p}_reset({p}_state *s)
{{
{chr(10).join(reset)}
}}

void {p}_init({p}_params *p, {p}_state *s)
{{
{chr(10).join(init)}
    {p}_reset(s);
}}

int {p}_write_register({p}_params *p, int address, float value)
{{
{wr_body}}}

void {p}_step(const {p}_params *p, {p}_state *s, const {p}_input *in, {p}_output *out)
{{
    {R} *y = out->y;
    {R} u = {lit(0.0, ft)};
    {R} v;
    int mode = 0;
{'' if uses_in else '    (void)in;' + chr(10)}    out->pwm = 0;
    out->saturated = 0;
{_sensor_code(spec)}
    /* controller ({_kind_name(spec.ckind)}) */
{_controller_code(spec)}    out->u_cmd = u;
    out->mode = mode;
{_actuator_code(spec)}    out->u = v;
    (void)p;
}}
"""


def emit_harness(spec: LoopSpec) -> str:
    """A test main: reads one sample of raw inputs per line from stdin (whitespace-separated, in
    the order of the input struct), prints ``u_cmd u pwm saturated mode y...`` with %.17g."""
    p = spec.name
    ins = _inputs(spec)
    n = len(spec.state_names)
    reads: list[str] = []
    for t, d, _ in ins:
        reads.append(f"        in.{d} = ({t})vals[{len(reads)}];")
    nin = max(len(ins), 1)
    return f"""#include <stdio.h>
#include <stdlib.h>
#include "{p}.h"

int main(void)
{{
    {p}_params p;
    {p}_state s;
    {p}_input in;
    {p}_output out;
    double vals[{nin}];
    int k_, nsamp = 0;
    {p}_init(&p, &s);
    if (scanf("%d", &nsamp) != 1) return 1;
    for (k_ = 0; k_ < nsamp; ++k_) {{
        int i, got = 0;
        for (i = 0; i < {len(ins)}; ++i) got += scanf("%lf", &vals[i]);
        if (got < {len(ins)}) return 1;
{chr(10).join(reads)}
        {p}_step(&p, &s, &in, &out);
        printf("%.17g %.17g %ld %d %d", (double)out.u_cmd, (double)out.u, out.pwm, out.saturated, out.mode);
        for (i = 0; i < {n}; ++i) printf(" %.17g", (double)out.y[i]);
        printf("\\n");
    }}
    (void)vals;
    return 0;
}}
"""
