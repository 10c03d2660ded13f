"""The report's own figures: what a seed document printed next to what pendulab computes.

Each function takes ``ax=None`` (or ``fig=None`` for two panels) and returns the matplotlib
``Figure`` (matplotlib's convention; no backend is selected, the figure is drawn with the Agg
canvas by :func:`png`). Every axis carries its quantity and unit, one quantity per axis. The
numbers come from :mod:`pendulab.reproduction` (printed values from its registry) and from the
plant library; nothing is typed in here.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["FIGURES", "png", "figure_000", "figure_001", "figure_002", "figure_003",
           "figure_004"]

PRINTED: dict[str, Any] = dict(color="#b3261e", marker="X", s=70, zorder=5)
COMPUTED: dict[str, Any] = dict(color="#1d4f91", marker="o", s=40, zorder=5)


def _new(n: int = 1, width: float = 7.2, height: float = 3.3,
         fig: Figure | None = None) -> tuple[Figure, list[Axes]]:
    """A figure with *n* panels side by side (on *fig* when given)."""
    from matplotlib.figure import Figure

    if fig is None:
        fig = Figure(figsize=(width, height), layout="constrained")
    axes = [fig.add_subplot(1, n, i + 1) for i in range(n)]
    return fig, axes


def png(fig: Figure, dpi: int = 90) -> bytes:
    """The figure as PNG bytes (Agg canvas; no pyplot, no global backend)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _step(num: npt.ArrayLike, den: npt.ArrayLike, t: np.ndarray, unit: float = 1.0) -> np.ndarray:
    """Step response of num/den at times *t* (s), computed in the time unit 1/unit."""
    import control

    num = np.atleast_1d(np.asarray(num, dtype=float))
    den = np.atleast_1d(np.asarray(den, dtype=float))
    n = den.size - 1
    ns = num * unit ** np.arange(num.size - 1, -1, -1) / unit**n
    ds = den * unit ** np.arange(n, -1, -1) / unit**n
    return np.asarray(control.step_response(control.tf(ns / ds[0], ds / ds[0]), t * unit).outputs)


def figure_000(fig: Figure | None = None) -> Figure:
    """Table 8's PID on eq. (184): the step response the printed gains give, and Table 8."""
    from ..reproduction import printed
    from ..reproduction._tools import pid_polys
    from ..reproduction.seed000 import eq184, table8_gains

    fig, (ax,) = _new(fig=fig)
    nc, _ = pid_polys(*table8_gains())
    ng, dg = eq184(exact_zero=True)
    nL = np.polymul(nc, ng[:-1])  # the integrator cancels the zero at s = 0
    char = np.polyadd(dg, nL)
    t = np.linspace(0.0, 0.012, 1500)
    y = _step(nL, char, t, unit=1e3)
    k = int(np.argmax(y))
    ax.plot(1e3 * t, y, color=COMPUTED["color"], label="Table 8 gains on eq. (184), computed")
    ax.axhspan(0.98, 1.02, color="0.85", alpha=0.6, lw=0, label="±2 % band")
    ax.scatter([1e3 * t[k]], [y[k]], **COMPUTED, label=f"computed peak: {100 * (y[k] - 1):.1f} % "
               f"at {1e3 * t[k]:.2f} ms")
    os_pr = float(printed("000.table8.overshoot").value)
    tp_pr = float(printed("000.table8.peak").value)
    ax.scatter([1e3 * tp_pr], [1 + os_pr / 100], **PRINTED,
               label=f"Table 8 as printed: {os_pr:g} % at {1e3 * tp_pr:g} ms")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("θp / θref (rad/rad)")
    ax.set_title("000: Table 8's PID, printed response vs the one its gains give", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="lower right")
    return fig


def figure_001(fig: Figure | None = None) -> Figure:
    """No-load wheel speed against motor voltage: the model and 001's printed speeds."""
    from ..reproduction import printed
    from ..reproduction.seed001 import RPM, _noload_speed, _plant

    fig, (ax,) = _new(fig=fig)
    plant = _plant()
    V = np.linspace(1.0, 12.0, 23)
    w = np.array([_noload_speed(plant, v) for v in V]) / RPM
    ax.plot(V, w, color=COMPUTED["color"], label=f"model (Am = {plant.params.Am:g} N·m·s/rad)")
    v10 = float(printed("001.s44.motor_V").value)
    ax.scatter([float(printed("001.s44.supply").value)],
               [float(printed("001.table2.noload_rpm_acq").value)], **PRINTED,
               label="Table 2: 1100 rpm measured at 12 V")
    ax.scatter([v10], [float(printed("001.s44.max_rpm").value)], color=PRINTED["color"],
               marker="P", s=70, zorder=5, label="§4.4: ≈880 rpm at 10.06 V")
    ax.scatter([v10], [_noload_speed(plant, v10) / RPM], **COMPUTED, label="model at 10.06 V")
    ax.set_xlabel("motor voltage (V)")
    ax.set_ylabel("no-load wheel speed (rpm)")
    ax.set_title("001: no-load speed, printed vs the model (its empirical brush friction Am)",
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper left")
    return fig


def figure_002(fig: Figure | None = None) -> Figure:
    """Step responses of eq. (51) (analytic gains) and eq. (52) (tuned), with 002's readings."""
    from ..design.pid import pid_analytic
    from ..reproduction import printed
    from ..reproduction._tools import pid_polys
    from ..reproduction.seed002 import eq40, tuned_gains

    fig, (a1, a2) = _new(2, width=9.0, fig=fig)
    ng, dg = eq40()
    t = np.linspace(0.0, 0.3, 1500)
    pr = {k: float(printed(f"002.{k}").value) for k in (
        "eq48.Kp", "s413.Ki", "eq49.Kd", "s413.peak", "s413.peak_time", "s413.plateau",
        "s413.settled", "s414.overshoot", "s414.peak_time", "s414.settling")}

    def resp(Kp: float, Ki: float, Kd: float) -> np.ndarray:
        nc, dc = pid_polys(Kp, Ki, Kd)
        nL = np.polymul(nc, ng)
        return _step(nL, np.polyadd(np.polymul(dc, dg), nL), t)

    y_pr = resp(pr["eq48.Kp"], pr["s413.Ki"], pr["eq49.Kd"])
    d = pid_analytic((ng, dg), overshoot=float(printed("002.s412.overshoot").value),
                     settling=float(printed("002.s412.settling").value), Ki=pr["s413.Ki"])
    y_ok = resp(d.gains.Kp, d.gains.Ki, d.gains.Kd)
    a1.plot(t, y_pr, color=COMPUTED["color"], label="printed gains (50): eq. (51), computed")
    a1.plot(t, y_ok, color="#6b8e23", ls="--", label="the method applied to G(s1) (pendulab)")
    a1.scatter([pr["s413.peak_time"]], [pr["s413.peak"]], **PRINTED, label="§4.1.3: peak 1.06 at 0.01 s")
    a1.scatter([pr["s413.settled"]], [pr["s413.plateau"]], color=PRINTED["color"], marker="P",
               s=70, zorder=5, label="'stabilizes at 1.02' (a 49 s tail, final value 1)")
    a1.set_title("002: analytic design, eq. (51)", fontsize=10)
    Kp, Ki, Kd = tuned_gains()
    y_t = resp(Kp, Ki, Kd)
    k = int(np.argmax(y_t))
    a2.plot(t, y_t, color=COMPUTED["color"], label="tuned gains: eq. (52), computed")
    a2.scatter([t[k]], [y_t[k]], **COMPUTED, label=f"computed peak {100 * (y_t[k] - 1):.1f} % at "
               f"{t[k]:.3f} s")
    a2.scatter([pr["s414.peak_time"]], [1 + pr["s414.overshoot"] / 100], **PRINTED,
               label="§4.1.4: 13 % at 0.025 s")
    a2.axvline(pr["s414.settling"], color=PRINTED["color"], lw=1, ls=":",
               label="§4.1.4: settled at 0.18 s")
    a2.set_title("002: software-tuned design, eq. (52)", fontsize=10)
    for a in (a1, a2):
        a.axhspan(0.98, 1.02, color="0.85", alpha=0.6, lw=0)
        a.set_xlabel("time (s)")
        a.set_ylabel("θ / θref (rad/rad)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="lower right")
    return fig


def figure_003(fig: Figure | None = None) -> Figure:
    """z-plane: the printed RST's closed-loop poles, the correct RST's, and P(z)'s."""
    from ..design.rst import closed_loop_polynomial, rst_place
    from ..reproduction.seed003 import printed_rst

    fig, (a1, a2) = _new(2, width=9.0, fig=fig)
    pr = printed_rst()
    bad = np.roots(closed_loop_polynomial(pr["A"], pr["B"], pr["R"], pr["S"]))
    good = rst_place(pr["A"], pr["B"], pr["P"], aux_poles=[0.2]).closed_loop_poles
    want = np.roots(pr["P"])
    th = np.linspace(0, 2 * np.pi, 300)
    for a, lim in ((a1, 1.15 * float(np.max(np.abs(bad)))), (a2, 1.3)):
        a.plot(np.cos(th), np.sin(th), color="0.4", lw=1, label="unit circle")
        a.scatter(bad.real, bad.imag, **PRINTED, label="printed R, S (7.25) with the printed A, B")
        a.scatter(good.real, good.imag, **COMPUTED, label="correct RST (aux. pole 0.2)")
        a.scatter(want.real, want.imag, color="#6b8e23", marker="+", s=90, zorder=6,
                  label="P(z) (7.11)")
        a.set_xlim(-lim, lim)
        a.set_ylim(-lim, lim)
        a.set_aspect("equal")
        a.set_xlabel("Re z (–)")
        a.set_ylabel("Im z (–)")
        a.grid(alpha=0.3)
    a1.set_title("003: closed-loop poles, full view", fontsize=10)
    a2.set_title("near the unit circle", fontsize=10)
    a2.legend(fontsize=7, loc="lower left")
    return fig


def figure_004(ax: Any = None) -> Figure:
    """eq. (28) entries recomputed from Table 3 and from the SRV02 high-gear set, over printed."""
    from ..reproduction import printed
    from ..reproduction.seed004 import _entries, _plant

    if ax is None:
        fig, (ax,) = _new()
    else:
        fig = ax.figure
    keys = ("A32", "A42", "A33", "A43", "B3", "B4")
    pub = np.array([float(printed(f"004.eq28.{k}").value) for k in keys])
    t3 = {k: float(printed(f"004.table3.{k}").value) for k in ("Kg", "Beq", "Jeq")}
    e_t3 = _entries(_plant(**t3))
    e_hi = _entries(_plant())
    x = np.arange(len(keys))
    ax.bar(x - 0.2, [e_t3[k] / p for k, p in zip(keys, pub, strict=True)], width=0.4,
           color=PRINTED["color"], label="Table 3 (Kg = 14, Beq = 1.5e-3, Jeq = 9.31e-4)")
    ax.bar(x + 0.2, [e_hi[k] / p for k, p in zip(keys, pub, strict=True)], width=0.4,
           color=COMPUTED["color"], label="SRV02 high gear (the preset)")
    ax.axhline(1.0, color="0.3", lw=1)
    ax.set_xticks(x, [f"{k}" for k in keys])
    ax.set_xlabel("entry of eq. (28)")
    ax.set_ylabel("recomputed / printed (–)")
    ax.set_title("004: eq. (28) from its own Table 3 vs from the SRV02 high-gear set", fontsize=10)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7.5)
    return fig


#: seed -> (figure function, caption)
FIGURES: dict[str, tuple[Callable[..., Any], str]] = {
    "000": (figure_000, "Table 8's printed step-response figures (red) against the response its "
            "printed gains give on eq. (184) (blue), computed exactly in milliseconds."),
    "001": (figure_001, "001's printed speeds (red) against the model's no-load speed: 001's "
            "empirical brush friction Am makes the model slower than the motor it measured."),
    "002": (figure_002, "Left: eq. (51) with the printed analytic gains (blue) and 002's reading "
            "of Fig. 19 (red); green, dashed: the analytic method applied to the plant G(s1) — it "
            "places a pole at s1 exactly but, as the method does not control the third pole, that "
            "one is slow. Right: the software-tuned loop eq. (52) and 002's reading of Fig. 20."),
    "003": (figure_003, "The printed RST (7.25) on the printed plant (7.12) puts two poles at "
            "|z| ≈ 9 (red): unstable. The correct solution of the Diophantine equation (blue) "
            "places P(z) (green) and the auxiliary pole."),
    "004": (figure_004, "Every entry of eq. (28) recomputed by the plant library, divided by "
            "the printed value: Table 3's set (red) misses every entry, the SRV02 high-gear set "
            "(blue) reproduces all six (see the rows)."),
}
