"""000 — two-wheeled ground drone: motor bench tests (Tables 5–6), eq. (184), Table 8's PID."""

from __future__ import annotations

import math

import numpy as np

from ._core import Comparison, Printed, claim, compare, printed
from ._tools import pid_polys, stepinfo_scaled, unreduced_closed_loop

__all__ = ["rows", "PRESET", "eq184", "table8_gains"]

SEED = "000"
PRESET = "two-wheeled/drone"


def eq184(exact_zero: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """θp/U of eq. (184) as printed (``exact_zero``: its 9.125e-8 replaced by the exact 0)."""
    num = [printed(f"000.eq184.{k}").value for k in ("n2", "n1", "n0")]
    den = [1.0] + [printed(f"000.eq184.{k}").value for k in ("d3", "d2", "d1", "d0")]
    if exact_zero:
        num[-1] = 0.0
    return np.array(num, dtype=float), np.array(den, dtype=float)


def table8_gains() -> tuple[float, float, float]:
    """Kp, Ki, Kd of Table 8."""
    return tuple(float(printed(f"000.table8.{k}").value) for k in ("Kp", "Ki", "Kd"))  # type: ignore[return-value]


def rows() -> list[Comparison]:
    """Every row of seed 000."""
    return motor_rows() + model_rows() + design_rows()


def motor_rows() -> list[Comparison]:
    """§3.2.1: the 63.2 % reading, Table 5's k column, Table 6."""
    from ..identify.motor import TABLE5_TESTS, load_table5, table6_comparison

    p = printed
    out = [
        compare(SEED, "63.2 % of the final value at t = τ (first-order rise)", p("000.s3212.percent"),
                100.0 * (1.0 - math.exp(-1.0)), rtol=0.0, atol=0.05,
                note="1 − e⁻¹ = 63.21 %", tolerance="to the printed digit"),
        compare(SEED, "63.2 % of 1.78 V read on the scope (V)", p("000.s3212.reading"),
                p("000.s3212.percent").value / 100 * p("000.s3212.final_V").value,  # type: ignore[operator]
                rtol=0.0, atol=0.005, where=(p("000.s3212.final_V"),), tolerance="to the printed digit"),
    ]
    data = load_table5()
    U, I, w = data.get("voltage_V"), data.get("current_mA") * 1e-3, data.get("speed_rad_s")
    Ra = TABLE5_TESTS["locked_voltage"] / TABLE5_TESTS["locked_current"]
    for u, i, om in zip(U, I, w, strict=True):
        k_eq29 = (u - i * Ra) / om
        k_10V = (TABLE5_TESTS["locked_voltage"] - i * Ra) / om
        out.append(compare(
            SEED, f"Table 5 k at {u:g} V (eq. 29, V·s/rad)", p(f"000.table5.k_{u:g}V"), k_eq29,
            rtol=1e-4, where=(p("000.table6.Ra"),),
            why=f"eq. (29) with this row's U = {u:g} V gives {k_eq29:.4f}; the printed column is "
            f"(10 V − I·Ra)/ω = {k_10V:.4f}: U = 10 V was used on every row",
        ))
    B_pub = float(p("000.table6.B").value)
    for r in table6_comparison():
        key = {"tau_m": "tau_m"}.get(r.item, r.item)
        src = p(f"000.table6.{key}")
        if r.item == "tau_m":
            out.append(compare(SEED, "Table 6 τm, run-down test (s)", src, r.pendulab,
                               kind="input", note="measured input (§3.2.1.5), not recomputed",
                               tolerance="echoed"))
            continue
        if r.item == "J":
            tau = float(p("000.table6.tau_m").value)
            out.append(compare(
                SEED, "Table 6 J = τm·B (eq. 34, with Table 6's own τm and B) (kg·m²)", src,
                tau * B_pub, where=(p("000.table6.tau_m"), p("000.table6.B")),
                why=f"19e-6 follows from no combination of 000's numbers: eq. (34) with its own "
                f"τm = {tau:g} s and B = {B_pub:.5g} gives {tau * B_pub:.3g} kg·m²; with B recomputed "
                f"in rad/s (row above) τm·B = {r.pendulab:.3g} kg·m², implausible for a 37 mm gear "
                "motor (the whole drone body is estimated at 1.1e-3 kg·m²) — Table 5's speeds and "
                "τm = 2 s are themselves suspect (k implies ~8× the datasheet's stall torque), so "
                "no corrected J is claimed and the preset uses none (bm = 0)",
            ))
            continue
        where: tuple[Printed, ...] = ()
        if r.item == "Ra":
            where = (p("000.s3211.locked_V"), p("000.s3211.locked_I"))
        elif r.item == "La":
            where = (p("000.s3212.tau"), p("000.s3212.shunt"))
        reason = "" if r.reason.startswith("agrees") else r.reason
        out.append(compare(SEED, f"Table 6 {r.item} ({r.unit})", src, r.pendulab, why=reason,
                           where=where))
    return out


def model_rows() -> list[Comparison]:
    """The 5th-order model's poles, eq. (184)'s poles, zeros and its s³ coefficient."""
    from ..lti import tf_summary
    from ..plants.registry import get_plant

    p = printed
    plant = get_plant("two-wheeled", preset=PRESET)
    A = np.asarray(plant.linearize().A)
    ev = np.linalg.eigvals(A)
    scale = float(np.max(np.abs(ev)))
    at_origin = int(np.sum(np.abs(ev) < 1e-9 * scale))
    n_rhp = int(np.sum(ev.real > 1e-9 * scale))
    num, den = eq184()
    r184 = np.roots(den)
    rhp184 = sorted((float(z.real) for z in r184 if z.real > 0), reverse=True)
    theta = tf_summary(plant.transfer_functions()["theta"])
    n_pl = np.asarray(theta.num)  # monic denominator, like eq. (184)
    z_pub = -float(p("000.eq184.n0").value) / float(p("000.eq184.n1").value)
    t6 = get_plant("two-wheeled", preset=PRESET, overrides={
        "Ra": float(p("000.table6.Ra").value), "La": float(p("000.table6.La").value)})
    d_t6 = tf_summary(t6.transfer_functions()["theta"]).den
    return [
        compare(SEED, "5th-order model: poles at s = 0 (abstract)", p("000.abstract.origin_poles"),
                at_origin, why="the wheel angle is the only pure integrator; the back-EMF damps the "
                "wheel speed, so there is no second pole at 0 — 000's own eq. (162) has one too (its "
                "column of zeros), and the reduced eq. (184) none"),
        compare(SEED, "open-loop right-half-plane poles of the model (abstract)",
                p("000.abstract.rhp_poles"), n_rhp,
                note="right for the physics (the body falls); but see the next row: 000's own "
                "eq. (184) has three"),
        compare(SEED, "right-half-plane poles of eq. (184) (§4.5, its pole-zero map Fig. 18)",
                p("000.s45.rhp_poles"), len(rhp184),
                where=tuple(p(f"000.eq184.{k}") for k in ("d3", "d2", "d1", "d0")),
                why="Fig. 18 is eq. (184)'s pole-zero map and eq. (184)'s denominator has three "
                f"RHP roots ({', '.join(f'+{x:.4g}' for x in rhp184)}); one is what the corrected "
                "model has — eqs. (4)-(6) flip the back-EMF and inductance signs"),
        compare(SEED, "eq. (184) numerator constant (a zero at s = −9.125e-8/4.214e4 ≈ −2.2e-12)",
                p("000.eq184.n0"), float(n_pl[-1] / n_pl[-2] * p("000.eq184.n1").value),  # type: ignore[operator]
                atol=1e-6 * abs(float(p("000.eq184.n1").value)), where=(p("000.eq184.n1"),),
                note=f"the zero at {z_pub:.2g} is round-off of an exact zero at s = 0: a constant "
                "voltage leaves the body upright while the wheels roll", tolerance="zero within 1e-6 rad/s"),
        compare(SEED, "eq. (184) numerator s² coefficient (denominator monic)", p("000.eq184.n2"),
                float(n_pl[-3]) if n_pl.size >= 3 else 0.0,
                why="θp/U has relative degree 3 (U reaches θp through the current only: B has 1/La "
                "on the current row alone); 000's eqs. (168)-(169) put U in the θ̈p row, which gives "
                "the s² term and a spurious zero at −312.8"),
        compare(SEED, "eq. (184) s³ coefficient vs Table 6's Ra/La (1/s)", p("000.eq184.d3"),
                float(d_t6[1]), where=(p("000.table6.Ra"), p("000.table6.La")),
                why=f"with no pendulum damping the s³ coefficient is −trace A = Ra/La = {d_t6[1]:.4g} "
                "1/s with Table 6's Ra and La (pendulab's model at those values); 604.7 needs "
                f"a22 = +{d_t6[1] - float(p('000.eq184.d3').value):.3g} 1/s, the gravity term eq. "
                "(148) puts on θ̇p"),
    ]


def design_rows() -> list[Comparison]:
    """Table 8's closed loop on eq. (184), its claims and eq. (185)."""
    p = printed
    Kp, Ki, Kd = table8_gains()
    gains = tuple(p(f"000.table8.{k}") for k in ("Kp", "Ki", "Kd"))
    nc, dc = pid_polys(Kp, Ki, Kd)
    # the PID's integrator cancels eq. (184)'s zero at s = 0: the loop without that pair
    ng, dg = eq184(exact_zero=True)
    ng_red = ng[:-1]
    nL = np.polymul(nc, ng_red)
    char = np.polyadd(dg, nL)
    info = stepinfo_scaled(nL, char, 1e3)  # in milliseconds: the coefficients reach 1e12 in s
    ng_pr, dg_pr = eq184()
    hidden = np.roots(np.polyadd(np.polymul(dc, dg_pr), np.polymul(nc, ng_pr)))
    hidden = hidden[np.argmin(np.abs(hidden))]
    why = ("Table 8's gains on eq. (184) give {v} (step computed exactly, the PID's integrator "
           "cancelling eq. (184)'s zero at s = 0): the printed response figures do not follow "
           "from the printed gains")
    out = [
        compare(SEED, "Table 8 overshoot (%)", p("000.table8.overshoot"), float(info.Overshoot),
                where=gains, why=why.format(v=f"{info.Overshoot:.3g} %")),
        compare(SEED, "Table 8 undershoot (%)", p("000.table8.undershoot"), float(info.Undershoot),
                atol=0.05, where=gains, why=why.format(v=f"{info.Undershoot:.3g} % (no undershoot)")),
        compare(SEED, "Table 8 peak time (s)", p("000.table8.peak"), float(info.PeakTime),
                where=gains, why=why.format(v=f"{1e3 * info.PeakTime:.3g} ms") +
                "; 10 ms would break Table 7's own < 1 ms"),
        compare(SEED, "Table 8 TransientTime (s)", p("000.table8.transient"),
                float(info.TransientTime), where=gains,
                why=why.format(v=f"{1e3 * info.TransientTime:.3g} ms")),
        compare(SEED, "settled within 20 ms on the linear model (§4.5, Fig. 22)",
                p("000.s45.settled"), float(info.SettlingTime), rtol=0.1, where=gains,
                why=f"the 2 % settling time is {1e3 * info.SettlingTime:.3g} ms"),
        claim(SEED, "Table 7 requirements met: peak time < 1 ms, overshoot < 20 %",
              p("000.table7.peak"),
              f"peak {1e3 * info.PeakTime:.2g} ms, overshoot {info.Overshoot:.3g} %",
              bool(info.PeakTime < 1e-3 and info.Overshoot < 20.0), shown="< 1 ms, < 20 %",
              where=(p("000.table7.overshoot"), *gains),
              note="met by the printed gains — though not by Table 8's own printed 10 ms peak time",
              why="not met by the printed gains"),
        claim(SEED, "Table 8's PID controls eq. (184) (§4.5)", p("000.s45.controlled"),
              f"closed-loop pole at s = {hidden.real:.2g}", False, where=gains,
              why="the reference step settles, but the loop is not internally stable: the PID's "
              "integrator meets eq. (184)'s zero at s = 0 and stays a closed-loop pole at s ≈ 0 "
              f"({hidden.real:.2g}); a constant offset at the output (where 000 injects its "
              "disturbances) makes the control voltage ramp without bound"),
    ]
    N, D = unreduced_closed_loop(nc, dc, ng_pr, dg_pr)
    N, D = N / D[0], D / D[0]
    n0 = float(p("000.eq184.n0").value)
    d0 = float(p("000.eq184.d0").value)
    Kd185 = float(p("000.eq185.n9").value) / float(p("000.eq184.n2").value)
    Ki185 = float(p("000.eq185.n1").value) / (n0 * d0)
    why185 = (f"GC/(1+GC) computed unreduced (the way MATLAB prints it) from Table 8's gains; "
              f"(185)'s coefficients imply Kd ≈ {Kd185:.4g} and Ki ≈ {Ki185:.3g}, not Table 8's "
              f"{Kd:g} and {Ki:.4g}: (185) belongs to another tuning")
    out += [
        compare(SEED, "eq. (185) numerator s⁹ coefficient", p("000.eq185.n9"), float(N[0]),
                where=(*gains, p("000.eq184.n2")), why=why185),
        compare(SEED, "eq. (185) denominator s⁹ coefficient", p("000.eq185.d9"), float(D[1]),
                where=gains, why=why185),
        compare(SEED, "eq. (185) numerator s¹ coefficient", p("000.eq185.n1"), float(N[-2]),
                where=(*gains, p("000.eq184.n0"), p("000.eq184.d0")), why=why185),
    ]
    return out
