"""Write a run's trajectory (CSV, Parquet) and its figure (angle, other states, control, phase)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import OutputExistsError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .engine import SimResult
    from .scenario import Scenario

__all__ = ["write_outputs", "plot_run"]


def _unit(result: SimResult, i: int) -> str:
    units = getattr(result, "state_units", ()) or ()
    return units[i] if i < len(units) else ""


def plot_run(result: SimResult, ax: Any = None, *, title: str = "") -> Figure:
    """The figure of a run; returns the ``matplotlib.figure.Figure``.

    With ``ax=None``: the pendulum angle (true and measured/estimated), the other states grouped
    by unit (one quantity kind per axis: positions, angles, velocities, rates, current), the
    control (command and applied), and the phase portrait -- every axis labelled with its unit.
    With an ``ax``: only the angle panel, drawn into it (matplotlib's convention).
    No pyplot: the library never switches the user's backend.
    """
    names = tuple(result.state_names)
    angle = getattr(result, "angle", "") or names[0]
    ai = names.index(angle)
    rate = f"{angle}_dot"
    ri = names.index(rate) if rate in names else None
    au = _unit(result, ai) or "rad"

    def angle_panel(a: Any) -> None:
        a.plot(result.t, result.x[:, ai], label=f"{angle} (true)")
        a.plot(result.t, result.y[:, ai], lw=0.8, alpha=0.8, label=f"{angle} (measured/estimated)")
        a.set_ylabel(f"{angle} [{au}]")
        a.set_xlabel("t [s]")
        a.set_title("pendulum angle")
        a.legend(fontsize=8)
        a.grid(alpha=0.3)

    if ax is not None:
        angle_panel(ax)
        return ax.figure
    from matplotlib.figure import Figure

    groups: dict[str, list[int]] = {}
    for i, _s in enumerate(names):
        if i in (ai, ri):
            continue
        groups.setdefault(_unit(result, i) or "(no unit)", []).append(i)
    npanels = 3 + len(groups)
    ncols = 2
    nrows = (npanels + 1) // 2
    fig = Figure(figsize=(10, 3.1 * nrows))
    axs = fig.subplots(nrows, ncols, squeeze=False).ravel()
    angle_panel(axs[0])
    k = 1
    for unit, idx in groups.items():
        a = axs[k]
        for i in idx:
            a.plot(result.t, result.x[:, i], label=names[i])
        a.set_ylabel(f"{', '.join(names[i] for i in idx)} [{unit}]")
        a.set_title(f"states in {unit}")
        a.legend(fontsize=8)
        k += 1
    a = axs[k]
    iu = getattr(result, "input_unit", "") or ""
    a.plot(result.t, result.u_cmd, lw=0.8, label="command")
    a.plot(result.t, result.u, label="applied")
    if result.mode.any():
        a.fill_between(result.t, 0, 1, where=result.mode == 1, alpha=0.15,
                       transform=a.get_xaxis_transform(), label="swing-up active")
    a.set_title(f"control {result.input_name}")
    a.set_ylabel(f"{result.input_name} [{iu}]" if iu else result.input_name)
    a.legend(fontsize=8)
    k += 1
    a = axs[k]
    if ri is not None:
        a.plot(result.x[:, ai], result.x[:, ri], lw=0.8)
        a.set_xlabel(f"{angle} [{au}]")
        a.set_ylabel(f"{rate} [{_unit(result, ri) or 'rad/s'}]")
    a.set_title("phase portrait")
    for j, a in enumerate(axs):
        if j >= k + 1:
            a.set_visible(False)
            continue
        a.grid(alpha=0.3)
        if j != k:
            a.set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def write_outputs(sc: Scenario, result: SimResult, out: Path, *, force: bool = False) -> dict[str, str]:
    """Write CSV / Parquet / PNG for one run into *out*; returns name -> path.

    Raises
    ------
    OutputExistsError
        A file exists and ``force`` is false.
    """
    out.mkdir(parents=True, exist_ok=True)
    opts = {"csv": True, "parquet": True, "plots": True} | dict(sc.outputs)
    stem = sc.name
    files: dict[str, str] = {}
    targets = {"csv": out / f"{stem}.csv", "parquet": out / f"{stem}.parquet",
               "plot": out / f"{stem}.png"}
    if not force:
        existing = [str(p) for k, p in targets.items() if p.exists() and opts.get(
            "plots" if k == "plot" else k, True)]
        if existing:
            raise OutputExistsError(f"refusing to overwrite {', '.join(existing)}")
    df = result.to_pandas()
    if opts.get("csv", True):
        df.to_csv(targets["csv"], index=False)
        files["csv"] = str(targets["csv"])
    if opts.get("parquet", True):
        df.to_parquet(targets["parquet"], index=False)
        files["parquet"] = str(targets["parquet"])
    if opts.get("plots", True):
        plot_run(result, title=sc.name).savefig(targets["plot"], dpi=110)
        files["plot"] = str(targets["plot"])
    return files
