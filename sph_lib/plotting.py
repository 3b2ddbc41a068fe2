"""Figures: the exercise's Figure 1, density against position for several eta."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._validation import _describe
from .density import DensitySweep

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["LINE_STYLES", "MARKERS", "OKABE_ITO", "plot_density_sweep", "use_course_style"]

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


def plot_density_sweep(sweep: DensitySweep, ax: Axes | None = None) -> Axes:
    """Draw the exercise's Figure 1: :math:`\\rho` against x for each eta, with :math:`\\rho = n`.

    Parameters
    ----------
    sweep : DensitySweep
        Densities for several eta, from :func:`~sph_lib.sweep_eta` or
        :func:`~sph_lib.read_results`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure is made when omitted.

    Returns
    -------
    matplotlib.axes.Axes
        The axes, with title, labelled axes and a legend.

    Raises
    ------
    ValueError
        If ``sweep`` is not a consistent :class:`~sph_lib.DensitySweep` (as
        :func:`~sph_lib.write_results` checks it) or ``ax`` is not matplotlib axes.
    """
    from matplotlib.axes import Axes

    from .io import _checked_sweep

    sweep = _checked_sweep(sweep)
    if ax is not None and not isinstance(ax, Axes):
        raise ValueError(f"ax must be matplotlib Axes or None, got {_describe(ax)}")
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
    return ax
