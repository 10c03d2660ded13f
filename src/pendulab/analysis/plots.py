"""Matplotlib figures: step response, pole–zero map, Bode diagram, root locus.

matplotlib is imported only when a figure is made.  The figures are ``matplotlib.figure.Figure``
objects made without pyplot, so the library never switches the user's backend nor keeps global
figure state (save them with ``fig.savefig``; a notebook displays a returned Figure).  Each
``plot_*`` function takes ``ax=None`` (draw into an existing Axes, matplotlib's convention) and
returns the ``Figure``; :func:`save_figures` writes the four standard figures to a directory.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..errors import ParameterError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_step", "plot_pzmap", "plot_bode", "plot_rlocus", "save_figures"]

FigureFormat = Literal["png", "svg"]


def _axes(ax: Any, figsize: tuple[float, float]) -> tuple[Any, Any]:
    """``(fig, ax)``: the given Axes and its figure, or a new pyplot-free Figure with one Axes."""
    if ax is not None:
        return ax.figure, ax
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig, fig.add_subplot(1, 1, 1)


def plot_step(
    sys: Any, *, t_final: float | None = None, title: str = "Step response", ax: Any = None
) -> Figure:
    """Step response with the final value and, for a stable system, settling band and peak."""
    from .responses import step_response
    from .stepinfo import stepinfo

    r = step_response(sys, t_final=t_final)
    fig, ax = _axes(ax, (6.4, 4.0))
    if r.dt:
        ax.step(r.t, r.y, where="post", label="y")
    else:
        ax.plot(r.t, r.y, label="y")
    info = stepinfo(sys, on_unstable="flag")
    if info.stable and info.SteadyStateValue is not None:
        yf = info.SteadyStateValue
        band = info.settling_threshold * abs(yf)
        ax.axhline(yf, color="k", lw=0.8, ls="--", label="final value")
        ax.axhspan(yf - band, yf + band, color="0.85", zorder=0, label="settling band")
        if info.SettlingTime is not None:
            ax.axvline(info.SettlingTime, color="C2", lw=0.8, label="settling time")
        if info.PeakTime is not None and np.isfinite(info.PeakTime):
            ax.plot([info.PeakTime], [np.sign(yf) * info.Peak], "o", color="C3", label="peak")
    else:
        ax.set_title(f"{title} (unstable: does not settle)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("y")
    if info.stable:
        ax.set_title(title)
    ax.grid(True, alpha=0.4)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig


def plot_pzmap(sys: Any, *, title: str = "Pole-zero map", ax: Any = None) -> Figure:
    """Poles (×) and zeros (○) in the s- or z-plane (unit circle drawn for discrete)."""
    from ._lti import to_statespace
    from .margins import loop_polynomials, pole_table

    poles = np.array([p.pole for p in pole_table(sys)], dtype=complex)
    num, _ = loop_polynomials(sys)
    num = np.trim_zeros(num, "f")
    zeros = np.roots(num) if num.size > 1 else np.zeros(0, complex)
    fig, ax = _axes(ax, (5.0, 5.0))
    ss = to_statespace(sys)
    if ss.dt not in (0, None):
        th = np.linspace(0, 2 * np.pi, 400)
        ax.plot(np.cos(th), np.sin(th), "k:", lw=0.8)
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.plot(poles.real, poles.imag, "x", ms=9, mew=2, label="poles")
    if zeros.size:
        ax.plot(zeros.real, zeros.imag, "o", mfc="none", ms=9, mew=2, label="zeros")
    ax.set_xlabel("Re")
    ax.set_ylabel("Im")
    ax.set_title(title)
    ax.grid(True, alpha=0.4)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig


def plot_bode(sys: Any, *, title: str = "Bode diagram", axes: Any = None) -> Figure:
    """Magnitude (dB) and phase (deg) with the gain and phase crossovers marked; ``axes`` is an
    optional pair (magnitude, phase) of existing Axes."""
    from .margins import bode_data

    b = bode_data(sys)
    if axes is not None:
        a1, a2 = axes
        fig = a1.figure
    else:
        fig, a1 = _axes(None, (6.4, 5.0))
        a1.remove()
        a1, a2 = fig.subplots(2, 1, sharex=True)
    a1.semilogx(b.omega, b.magnitude_db)
    a1.axhline(0, color="k", lw=0.6)
    a1.set_ylabel("|G| [dB]")
    a2.semilogx(b.omega, b.phase_deg)
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("ω [rad/s]")
    m = b.margins
    if m.gain_crossover is not None:
        for a in (a1, a2):
            a.axvline(m.gain_crossover, color="C2", lw=0.8)
    if m.phase_crossover is not None:
        for a in (a1, a2):
            a.axvline(m.phase_crossover, color="C3", lw=0.8)
    a1.set_title(f"{title}: GM {m.gain_margin_db:.3g} dB, PM {m.phase_margin:.3g}°")
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.4)
    fig.tight_layout()
    return fig


def plot_rlocus(sys: Any, *, title: str = "Root locus", ax: Any = None) -> Figure:
    """Root-locus branches with open-loop poles (×) and zeros (○)."""
    from .margins import root_locus_data

    rl = root_locus_data(sys)
    fig, ax = _axes(ax, (5.5, 5.0))
    for j in range(rl.roots.shape[1]):
        br = rl.roots[:, j]
        ok = np.isfinite(br)
        ax.plot(br[ok].real, br[ok].imag, lw=1.2)
    ax.plot(rl.open_loop_poles.real, rl.open_loop_poles.imag, "kx", ms=9, mew=2)
    if rl.open_loop_zeros.size:
        ax.plot(rl.open_loop_zeros.real, rl.open_loop_zeros.imag, "ko", mfc="none", ms=9)
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("Re")
    ax.set_ylabel("Im")
    ax.set_title(title)
    ax.grid(True, alpha=0.4)
    fig.tight_layout()
    return fig


def save_figures(
    sys: Any,
    directory: str | Path,
    *,
    formats: tuple[FigureFormat, ...] = ("png",),
    prefix: str = "",
) -> list[Path]:
    """Write step, pole–zero, Bode and root-locus figures of *sys* into *directory*.

    Returns the paths written (``{prefix}step.png``, ``{prefix}pzmap.png``, ...).
    """
    for f in formats:
        if f not in ("png", "svg"):
            raise ParameterError(f"figure format must be 'png' or 'svg', got {f!r}")
    out_dir = Path(directory)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    for name, fn in (
        ("step", plot_step),
        ("pzmap", plot_pzmap),
        ("bode", plot_bode),
        ("rlocus", plot_rlocus),
    ):
        fig = fn(sys)
        for f in formats:
            p = out_dir / f"{prefix}{name}.{f}"
            fig.savefig(p, format=f, dpi=100)
            paths.append(p)
    return paths
