"""001 — reaction-wheel pendulum: model, pole placement, motor, firmware, swing-up, costs."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from ._core import Comparison, claim, compare, printed
from ._tools import match_poles, poles

if TYPE_CHECKING:
    from ..plants.base import Plant
    from ..plants.reaction_wheel import ReactionWheel

__all__ = ["rows", "PRESET"]

SEED = "001"
PRESET = "reaction-wheel/bike-disc"
RPM = 2.0 * math.pi / 60.0  # rad/s per rpm


def rows() -> list[Comparison]:
    """Every row of seed 001."""
    return (model_rows() + motor_rows() + firmware_rows() + swingup_rows() + index_rows()
            + cost_rows())


def _plant(**overrides: float) -> ReactionWheel:
    from ..plants.registry import get_plant

    return cast("ReactionWheel", get_plant("reaction-wheel", preset=PRESET, overrides=overrides or None))


def model_rows() -> list[Comparison]:
    """Open-loop poles, the pole-placement gain, the 8.6° start, the saturation angle."""
    import control

    p = printed
    sys = _plant().linearize("upright")
    pa = [p(f"001.s41.Pa{i}") for i in (1, 2, 3)]
    got = match_poles([float(x.value) for x in pa], poles(sys.A))
    out = [compare(SEED, f"open-loop pole {x.value:g} (§4.1)", x, c.real)
           for x, c in zip(pa, got, strict=True)]
    pf = [p(f"001.s41.Pf{i}") for i in (1, 2, 3)]
    K = np.ravel(control.place(sys.A, sys.B, [float(x.value) for x in pf]))
    for i, c in enumerate(K):
        out.append(compare(SEED, f"pole-placement K[{i}] for Pf", p(f"001.s41.K{i + 1}"), c,
                           where=tuple(pf)))
    vmax = float(p("001.s41.umax").value)
    ok, final, sat = _stabilizes_from(float(p("001.s41.ic").value), vmax)
    out.append(claim(
        SEED, "published K from C.I. [8.6°, 0, 0] with the 10.06 V saturator: stabilizes (Fig. 9)",
        p("001.s41.stabilizes"), f"|θ| = {final:.2g} rad after 5 s, saturated {100 * sat:.0f} %",
        ok, where=(p("001.s41.ic"), p("001.s41.umax"), *(p(f"001.s41.K{i}") for i in (1, 2, 3))),
        note="nonlinear model, continuous-time loop (Δt = 0.1 ms) as in 001's Simulink model; "
        "saturated at first, as 001 says", why="the nonlinear model falls from 8.6°",
        tolerance="held, |θ| < 0.01 rad at the end"))
    k0 = abs(float(p("001.s41.K1").value))
    out.append(compare(
        SEED, "angle at which the stabilizer saturates (deg)", p("001.s41.saturation"),
        math.degrees(vmax / k0), where=(p("001.s41.K1"), p("001.s41.umax")),
        why=f"|u| = |K[0]|·|θ| reaches 10.06 V at {math.degrees(vmax / k0):.3f}° (for C.I. "
        "[θ0, 0, 0]): the stabilizer saturates almost at once; 11.45° (0.2 rad) is the switching "
        "window of eq. (26), not a saturation angle"))
    out.append(compare(
        SEED, "switching window 11.45° of eq. (26) vs the firmware's 0.20 rad (deg)",
        p("001.eq26.window"), math.degrees(float(p("001.fw.window").value)),
        rtol=0.0, atol=0.01, where=(p("001.fw.window"),), note="0.20 rad = 11.459°, printed truncated",
        tolerance="±0.01°"))
    return out


def _stabilizes_from(theta0_deg: float, vmax: float) -> tuple[bool, float, float]:
    """Nonlinear closed loop of the printed K from ``[θ0, 0, 0]``: held?, final |θ|, saturation."""
    from ..sim.scenario import parse_scenario

    K = [float(printed(f"001.s41.K{i}").value) for i in (1, 2, 3)]
    sc = parse_scenario({
        "name": "001-published-K", "plant": {"kind": "reaction-wheel", "preset": PRESET},
        "controller": {"type": "state-feedback", "K": K}, "actuator": {"u_max": vmax},
        "initial": {"theta": math.radians(theta0_deg)},
        "run": {"dt": 1e-4, "duration": 5.0, "log_every": 10},
    })
    r = sc.simulate()
    theta = np.asarray(r.x)[:, 0]
    final = float(abs(theta[-1]))
    held = bool(np.all(np.abs(theta) < 0.5) and final < 0.01)
    return held, final, float(r.metrics.get("saturation_fraction") or 0.0)


def motor_rows() -> list[Comparison]:
    """Table 2 (Ra, Kt from the two datasheet points), torques, supply and speed."""
    p = printed
    V = float(p("001.s44.supply").value)
    n = float(p("001.table2.n").value)
    I1, w1 = float(p("001.table2.noload_I").value), float(p("001.table2.noload_rpm").value) * RPM
    I2, w2 = float(p("001.table2.nominal_I").value), float(p("001.table2.nominal_rpm").value) * RPM
    # eq. (11) V = Ra I + n Kv w at the datasheet's no-load and nominal points (12 V)
    Ra, nKv = np.linalg.solve([[I1, w1], [I2, w2]], [V, V])
    Kv = nKv / n
    pts = (p("001.s44.supply"), p("001.table2.noload_I"), p("001.table2.noload_rpm"),
           p("001.table2.nominal_I"), p("001.table2.nominal_rpm"), p("001.table2.n"))
    plant = _plant()
    Kt, Ra_pl = plant.params.Kt, plant.params.Ra
    tau_nom = n * Kt * I2
    I_stall = V / Ra_pl
    tau_stall = n * Kt * I_stall
    KGF_CM = 9.80665e-2  # N·m per kgf·cm
    out = [
        compare(SEED, "Table 2 Ra from the two datasheet points (eq. 11) (Ω)", p("001.table2.Ra"), Ra,
                where=pts, rtol=1e-3),
        compare(SEED, "Table 2 Kt (= Kv) from the two datasheet points (N·m/A)", p("001.table2.Kt"), Kv,
                where=pts, rtol=3e-3),
        compare(SEED, "Table 2 Kv (= Kt) (V·s/rad)", p("001.table2.Kv"), Kv, where=pts, rtol=3e-3),
        compare(SEED, "Table 2 nominal torque n·Kt·I at 2.0 A, acquired column (N·m)",
                p("001.table2.torque_acq"), tau_nom, where=(p("001.table2.nominal_I"),)),
        compare(SEED, "Table 2 nominal torque, datasheet column (N·m)", p("001.table2.torque_ds"),
                tau_nom, why=f"the fitted Kt gives {tau_nom:.4f} N·m at 2 A (001 itself calls the "
                f"datasheet torque incompatible); 0.2941 N·m is 3.0 kgf·cm = {3 * KGF_CM:.4f} N·m, "
                "the datasheet's own unit"),
        claim(SEED, "Table 2 stall torque ≥ 7.0 (N·m), datasheet", p("001.table2.stall_torque"),
              tau_stall, tau_stall >= 7.0, shown="≥ 7.0",
              why=f"n·Kt·(12 V/Ra) = {tau_stall:.3f} N·m; 7.0 is kgf·cm = {7 * KGF_CM:.3f} N·m, "
              f"which the model matches within {abs(tau_stall / (7 * KGF_CM) - 1) * 100:.0f} %: the "
              "datasheet's unit was taken for N·m"),
        claim(SEED, "Table 2 stall current ≤ 9.5 A, datasheet", p("001.table2.stall_current"),
              I_stall, I_stall <= 9.5, shown="≤ 9.5", note=f"12 V/Ra = {I_stall:.2f} A",
              why=f"12 V/Ra = {I_stall:.2f} A"),
        compare(SEED, "motor supply 12 V − 1.74 V (L298N) − 0.20 V (cable) (V)",
                p("001.s44.motor_V"), V - float(p("001.s44.bridge_drop").value)
                - float(p("001.s44.cable_drop").value),
                where=(p("001.s44.supply"), p("001.s44.bridge_drop"), p("001.s44.cable_drop")),
                rtol=0.0, atol=1e-9),
    ]
    w_10 = _noload_speed(plant, float(p("001.s44.motor_V").value))
    out.append(compare(
        SEED, "no-load wheel speed at 10.06 V (rpm)", p("001.s44.max_rpm"), w_10 / RPM, rtol=0.05,
        where=(p("001.s44.motor_V"), p("001.s44.rpm_drop"), p("001.table2.noload_rpm_acq")),
        tolerance="5 % (approximate)",
        why=f"the model gives {w_10 / RPM:.0f} rpm at 10.06 V with 001's empirical brush friction "
        f"Am = {plant.params.Am:g} (and {_noload_speed(plant, V) / RPM:.0f} rpm at 12 V, where "
        "001 measured 1100 rpm: Am is too large for the measured 0.28 A no-load current); 880 is "
        "1100 − 220 rpm, the text's own estimate"))
    return out


def _noload_speed(plant: Plant, V: float) -> float:
    """Wheel speed (rad/s) at which the motor torque vanishes, from the generated dynamics
    (pendulum upright and at rest: the wheel's acceleration is then zero only with zero torque)."""
    from scipy.optimize import brentq

    def accel(w: float) -> float:
        return float(plant.dynamics(0.0, [0.0, 0.0, w], [V])[2])

    return float(brentq(accel, 1e-3, 1e4))


def firmware_rows() -> list[Comparison]:
    """PWM scale, encoder scales and speed resolution, the velocity filter."""
    from ..estimation.velocity import FirstOrderVelocityFilter
    from ..sim.engine import Encoder

    p = printed
    vmax = float(p("001.s44.motor_V").value)
    pwm = float(p("001.fw.pwm_max").value)
    quad = int(p("001.fw.half_quad").value)
    enc_p = Encoder("theta", ppr=float(p("001.s3.ppr_pend").value), quadrature=quad)
    enc_w = Encoder("phi", ppr=float(p("001.s3.ppr_wheel").value), quadrature=quad)
    dt = float(p("001.s5.dt").value)
    f = FirstOrderVelocityFilter(T=float(p("001.s51.T").value), h=dt)
    return [
        compare(SEED, "firmware PWM counts per volt 1023/10.06", p("001.fw.pwm_scale"), pwm / vmax,
                rtol=1e-5, where=(p("001.fw.pwm_max"), p("001.s44.motor_V"), p("001.fw.pwm_scale_comma")),
                note="line 176 writes it 101,6898: in C that is ConstVoltSwing/101 (integer "
                "division) followed by the comma operator, so register 304 reads the swing voltage "
                "0.7 % high and truncated to whole volts", tolerance="1e-5"),
        compare(SEED, "pendulum encoder scale (rad/count), 1000 ppr, half-quadrature",
                p("001.fw.enc_pend"), enc_p.quantum, rtol=1e-4,
                where=(p("001.s3.ppr_pend"), p("001.fw.half_quad")), note="2π/2000"),
        compare(SEED, "wheel encoder scale (rad/count), 88 ppr, half-quadrature",
                p("001.fw.enc_wheel"), enc_w.quantum, rtol=2e-3,
                where=(p("001.s3.ppr_wheel"), p("001.fw.half_quad")),
                why=f"2π/(2·88) = {enc_w.quantum:.5f}; 0.0355 is 177 counts per turn: the wheel "
                "speed reads 0.6 % low"),
        compare(SEED, "pendulum speed resolution, one count per 10 ms (rpm)", p("001.s5.res_pend"),
                float(p("001.fw.enc_pend").value) / dt / RPM, rtol=0.02,
                where=(p("001.fw.enc_pend"), p("001.s5.dt")), tolerance="2 % (\"até 3 rpm\")",
                note="the quantum of the finite-difference speed"),
        compare(SEED, "wheel speed resolution, one count per 10 ms (rpm)", p("001.s5.res_wheel"),
                float(p("001.fw.enc_wheel").value) / dt / RPM,
                where=(p("001.fw.enc_wheel"), p("001.s5.dt")),
                note=f"with the firmware's 0.0355; the exact 88-ppr quantum gives "
                f"{enc_w.quantum / dt / RPM:.1f} rpm"),
        compare(SEED, "firmware velocity-filter coefficient T/(T + h) (eq. 20)", p("001.fw.filter_a"),
                f.a, rtol=0.0, atol=5e-6, where=(p("001.s51.T"), p("001.s5.dt")),
                tolerance="to the printed digit"),
        compare(SEED, "firmware velocity-filter coefficient h/(T + h) (eq. 20)", p("001.fw.filter_b"),
                f.b, rtol=0.0, atol=5e-6, where=(p("001.s51.T"), p("001.s5.dt")),
                tolerance="to the printed digit",
                why=f"h/(T + h) = {f.b:.7f} rounds to 0.09091; the firmware truncates it to 0.09090, "
                "so the two weights sum to 0.99999 (a filter DC gain of 1 − 1e-5: negligible)"),
    ]


def _scenario_path() -> Path | None:
    path = Path(__file__).resolve().parents[3] / "examples" / "reaction-wheel-swingup-001-law.toml"
    return path if path.exists() else None


def swingup_rows() -> list[Comparison]:
    """eq. (24) with the printed Ksw = 0.031 and with the opposite sign; the experiment's −50."""
    from ..sim.scenario import load_scenario

    p = printed
    path = _scenario_path()
    if path is None:  # installed without the repository's examples
        return []
    ksw = float(p("001.s42.ksw").value)
    res = {}
    for k in (ksw, -ksw):
        r = load_scenario(path, [f"controller.k={k}"]).simulate()
        x0 = np.asarray(r.x)[:, 0]
        closest = float(np.min(np.abs((x0 + np.pi) % (2 * np.pi) - np.pi)))
        res[k] = (r.metrics["caught_at"], closest, float(r.t[-1]))
    caught, closest, T = res[ksw]
    caught_o, _, _ = res[-ksw]
    out = [
        claim(SEED, f"eq. (24) swing-up with the printed Ksw = +{ksw:g}: reaches upright (§4.2)",
              p("001.s42.swings_up"),
              "never caught" if caught is None else f"caught at {caught:.1f} s", caught is not None,
              where=(p("001.s42.ksw"),),
              why=f"with eq. (24)'s sign the law removes energy under the model's own convention: "
              f"in {T:.0f} s the pendulum comes no closer than {closest:.3f} rad to upright "
              "(it stays at the bottom)"),
        Comparison(SEED, f"eq. (24) with the opposite sign, Ksw = −{ksw:g}: caught upright at (s)",
                   "swings up", "never" if caught_o is None else float(caught_o),
                   "agrees" if caught_o is not None else "differs", None,
                   "the sign that adds energy swings the pendulum up and the stabilizer catches it "
                   "(pendulab's LQR inside ±0.2 rad)" if caught_o is not None else
                   "even the energy-adding sign does not swing up", "check", (), "caught"),
        claim(SEED, "the experiment's swing-up gain Ksw = −50 (§5) has the energy-adding sign",
              p("001.s5.ksw"), "negative" if caught_o is not None and caught is None else "?",
              bool(caught_o is not None and caught is None and float(p("001.s5.ksw").value) < 0),
              note="negative like the sign that works in simulation (if the rig and the model "
              "share their sign convention, which 001 does not state); −50 is in PWM counts/rad⁵ "
              "(firmware: gain·δ⁵ → counts), i.e. −0.49 V/rad⁵ — not the simulated 0.031 V/rad⁵",
              why="the experiment's sign is not the one that adds energy in the model",
              tolerance="sign"),
    ]
    return out


def index_rows() -> list[Comparison]:
    """§5.2: the IAE differences quoted from Table 3."""
    p = printed
    s0, s1 = float(p("001.table3.stab_raw").value), float(p("001.table3.stab_filt").value)
    w0, w1 = float(p("001.table3.swing_raw").value), float(p("001.table3.swing_filt").value)
    d_stab = 100 * (s0 - s1) / s0
    d_swing = 100 * (w1 - w0) / w0
    return [
        compare(SEED, "IAE reduction with the filter, stabilizer (%), from Table 3",
                p("001.s52.stab_diff"), d_stab, where=(p("001.table3.stab_raw"), p("001.table3.stab_filt")),
                note=f"(2009 − 976)/2009 = {d_stab:.2f} %"),
        compare(SEED, "IAE increase with the filter, swing-up (%), from Table 3",
                p("001.s52.swing_diff"), d_swing, rtol=0.01,
                where=(p("001.table3.swing_raw"), p("001.table3.swing_filt")),
                why=f"(3463 − 3278)/3278 = {d_swing:.2f} % on the same base as the 51.5 % "
                f"(relative to the filtered 3463 it would be {100 * (w1 - w0) / w1:.2f} %): "
                "neither gives 5.4 %"),
    ]


def cost_rows() -> list[Comparison]:
    """Table 4 totals and the §5.4 totals without the protoboard."""
    import csv
    from importlib import resources

    p = printed
    text = resources.files("pendulab").joinpath("data", "001_table4_costs.csv").read_text("utf-8")
    table = list(csv.DictReader(ln for ln in text.splitlines() if not ln.startswith("#")))
    brl = np.array([float(r["brl"]) for r in table])
    usd = np.array([float(r["usd"]) for r in table])
    board = [i for i, r in enumerate(table) if "Protoboard" in r["item"]]
    tot_brl, tot_usd = float(np.sum(brl)), float(np.sum(usd))
    nb_brl = tot_brl - float(brl[board[0]]) if board else math.nan
    nb_usd = tot_usd - float(usd[board[0]]) if board else math.nan
    return [
        compare(SEED, "Table 4 total (R$)", p("001.table4.total_brl"), tot_brl, rtol=0.0, atol=0.005,
                tolerance="to the cent", why=f"the nine rows add up to R$ {tot_brl:.2f}"),
        compare(SEED, "Table 4 total (US$)", p("001.table4.total_usd"), tot_usd, rtol=0.0,
                atol=0.005, tolerance="to the cent"),
        compare(SEED, "total without the protoboard (US$), §5.4", p("001.s54.usd"), nb_usd, rtol=0.01,
                tolerance="1 % (rounded)", note=f"US$ {nb_usd:.2f}, rounded up"),
        compare(SEED, "total without the protoboard (R$), §5.4", p("001.s54.brl"), nb_brl, rtol=0.01,
                tolerance="1 % (approximate)",
                why=f"Table 4 without the protoboard is R$ {nb_brl:.2f}; 550 is 110 × 5, a rounder "
                f"exchange rate than Table 4's {tot_brl / tot_usd:.2f} R$/US$"),
    ]
