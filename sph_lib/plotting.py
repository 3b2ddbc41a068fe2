"""Figures: the exercise's Figure 1, density against position for several eta."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ._validation import _as_real_number, _describe, ndim
from .density import DensitySweep

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .hydro import ShockTubeParticles, ShockTubeRun

__all__ = [
    "LINE_STYLES",
    "MARKERS",
    "OKABE_ITO",
    "plot_density_sweep",
    "plot_shock_tube",
    "use_course_style",
]

OKABE_ITO = (
    "#0072B2",  # blue
    "#D55E00",  # vermillion
    "#009E73",  # bluish green
    "#CC79A7",  # reddish purple
    "#E69F00",  # orange
    "#56B4E9",  # sky blue
    "#F0E442",  # yellow
    "#000000",  # black
)
"""Okabe & Ito (2008) colour-blind-safe palette, in the order the figures use it."""

MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
"""One marker per curve, so curves differ by more than colour alone."""

LINE_STYLES = ("-", "--", "-.", ":")


def use_course_style() -> None:
    """Set matplotlib defaults for the course's figures: readable fonts, Okabe-Ito colours, grid."""
    import matplotlib as mpl
    from cycler import cycler

    mpl.rcParams.update(
        {
            "figure.figsize": (8.0, 4.5),
            "figure.dpi": 100,
            "figure.constrained_layout.use": True,
            "font.size": 12,
            "axes.titlesize": 13,
            "axes.labelsize": 12,
            "legend.fontsize": 10,
            "axes.grid": True,
            "grid.alpha": 0.3,
            "axes.prop_cycle": cycler(color=OKABE_ITO),
            "lines.linewidth": 1.8,
        }
    )


def plot_density_sweep(
    sweep: DensitySweep, ax: Axes | None = None, *, edge_zoom: float | None = None
) -> Axes:
    """Draw the exercise's Figure 1: :math:`\\rho` against x for each eta, with :math:`\\rho = n`.

    Parameters
    ----------
    sweep : DensitySweep
        Densities for several eta, from :func:`~sph_lib.sweep_eta` or
        :func:`~sph_lib.read_results`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure is made when omitted.
    edge_zoom : float, optional
        When given, an inset zooms on the left edge, 0 <= x <= ``edge_zoom``, with every
        particle marked (the edge zone is a few per cent of the box, too narrow to read in the
        full view).

    Returns
    -------
    matplotlib.axes.Axes
        The axes, with title, labelled axes and a legend (the inset, if any, in ``ax.child_axes``).

    Raises
    ------
    ValueError
        If ``edge_zoom`` is not in (0, 1], ``sweep`` is not a consistent
        :class:`~sph_lib.DensitySweep` (as :func:`~sph_lib.write_results` checks it) or
        ``ax`` is not matplotlib axes.
    """
    from matplotlib.axes import Axes

    from .io import _checked_sweep

    sweep = _checked_sweep(sweep)
    if ax is not None and not isinstance(ax, Axes):
        raise ValueError(f"ax must be matplotlib Axes or None, got {_describe(ax)}")
    if edge_zoom is not None:
        edge_zoom = _as_real_number(edge_zoom, "edge_zoom", "a number in (0, 1]")
        if not 0.0 < edge_zoom <= 1.0:
            raise ValueError(f"edge_zoom must be in (0, 1], got {edge_zoom!r}")
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8, 5), layout="constrained")
    expected = sweep.mass * sweep.n
    ax.axhline(
        expected,
        color="0.35",
        lw=1.2,
        ls=(0, (6, 3)),
        zorder=1,
        label=f"$\\rho = n\\,m$ = {expected:g} (expected)",
    )
    marker_every = max(1, sweep.n // 25)
    for k, (eta, h) in enumerate(zip(sweep.etas, sweep.smoothing_lengths, strict=True)):
        ax.plot(
            sweep.x,
            sweep.rho[:, k],
            color=OKABE_ITO[k % len(OKABE_ITO)],
            ls=LINE_STYLES[k % len(LINE_STYLES)],
            marker=MARKERS[k % len(MARKERS)],
            markevery=marker_every,
            ms=5,
            lw=1.8,
            label=f"$\\eta$ = {eta:g} (h = {h:.3g})",
        )
    ax.set_title(
        f"SPH density of n = {sweep.n} evenly spaced particles ({sweep.kernel.name} kernel)",
        fontsize=13,
    )
    ax.set_xlabel("position x (dimensionless, box [0, 1])", fontsize=12)
    ax.set_ylabel("density $\\rho$ (mass per unit length)", fontsize=12)
    ax.tick_params(labelsize=11)
    ax.set_xlim(0.0, 1.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=10, loc="lower center", framealpha=0.9)
    if edge_zoom is not None:
        _edge_inset(ax, sweep, edge_zoom)
    return ax


def _edge_inset(ax: Axes, sweep: DensitySweep, width: float) -> None:
    """Add an inset to ``ax`` that shows 0 <= x <= width, each particle marked."""
    inset = ax.inset_axes((0.30, 0.37, 0.40, 0.37))
    shown = sweep.x <= width
    inset.axhline(sweep.mass * sweep.n, color="0.35", lw=1.0, ls=(0, (6, 3)), zorder=1)
    for k in range(len(sweep.etas)):
        inset.plot(
            sweep.x[shown],
            sweep.rho[shown, k],
            color=OKABE_ITO[k % len(OKABE_ITO)],
            ls=LINE_STYLES[k % len(LINE_STYLES)],
            marker=MARKERS[k % len(MARKERS)],
            ms=4,
            lw=1.4,
        )
    inset.set_xlim(0.0, width)
    inset.set_title(f"left edge, 0 <= x <= {width:g}: every particle", fontsize=10)
    inset.tick_params(labelsize=9)
    inset.grid(alpha=0.3)
    ax.indicate_inset_zoom(inset, edgecolor="0.3")


SHOCK_TUBE_PANELS = (
    ("rho", "rho", "density $\\rho$"),
    ("v", "v", "velocity $v$"),
    ("p", "p", "pressure $P$"),
    ("u", "thermal_energy", "thermal energy $u$"),
)
"""(particle field, exact-solution attribute, axis label) of the four shock-tube panels."""


def plot_shock_tube(
    run: ShockTubeRun,
    axes: np.ndarray | None = None,
    particles: ShockTubeParticles | None = None,
    label: str = "SPH",
) -> np.ndarray:
    """Four panels (density, velocity, pressure, thermal energy): SPH particles against exact.

    Parameters
    ----------
    run : ShockTubeRun
        From :func:`~sph_lib.hydro.run_shock_tube` (supplies the states and gamma).
    axes : array of 4 Axes, optional
        Where to draw; a new 2 x 2 figure if omitted.
    particles : ShockTubeParticles, optional
        The snapshot to draw (default: the final state).
    label : str, default "SPH"
        Legend label of the particles.

    Returns
    -------
    numpy.ndarray
        The four axes.

    Raises
    ------
    ValueError
        If ``run`` or ``particles`` is not what :func:`~sph_lib.hydro.run_shock_tube` returns,
        ``axes`` is not four matplotlib Axes or ``label`` is not a string.
    """
    from matplotlib.axes import Axes

    from .hydro.shocks import _checked_snapshot
    from .riemann import exact_riemann

    snap = _checked_snapshot(run, particles)
    if not isinstance(label, str):
        raise ValueError(f"label must be a string, got {_describe(label)}")
    if axes is not None:
        given = np.asarray(axes, dtype=object).ravel() if ndim(axes) >= 0 else None
        if given is None or given.size != 4 or not all(isinstance(a, Axes) for a in given):
            raise ValueError(f"axes must be 4 matplotlib Axes or None, got {_describe(axes)}")
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True, layout="constrained")
    axes = np.asarray(axes).ravel()
    grid = np.linspace(-0.5, 0.5, 2001)
    exact = exact_riemann(grid, snap.t, run.left, run.right, gamma=run.gamma)
    for ax, (field, attribute, name) in zip(axes, SHOCK_TUBE_PANELS, strict=True):
        ax.plot(grid, getattr(exact, attribute), color=OKABE_ITO[7], lw=1.5, label="exact")
        ax.plot(
            snap.x,
            getattr(snap, field),
            ls="none",
            marker=".",
            ms=4,
            color=OKABE_ITO[1],
            label=label,
        )
        ax.set_ylabel(name)
        ax.set_title(f"{name}, t = {snap.t:g}")
    for ax in axes[2:]:
        ax.set_xlabel("position $x$")
    axes[0].legend(loc="upper right")
    return axes
