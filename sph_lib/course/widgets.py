"""Slider explorers for the notebooks: a figure drawn once, redrawn in place by ipywidgets.

Every explorer is an :class:`Explorer`: a matplotlib figure built once with its artists, a row
of sliders, and an update function that changes the artists' data (never building a new figure)
and returns a status line. The static parts (axes, ticks, labels, legend) are drawn once and
kept as a background; an update restores it and draws only the artists that changed (blitting;
the background is drawn again only when an update moves an axis's limits), then the picture
goes as PNG into an ``ipywidgets.Image``. So it is swapped in place: no
flicker, no pile of figures, a few tens of milliseconds per update, and it survives HTML export
as widget state. Sliders use ``continuous_update=False``: the plot follows each step of the keys
and each release of the mouse, so a drag cannot queue up a backlog of redraws.
"""

from __future__ import annotations

import html
import io
import math
import re
import textwrap
import time
from collections.abc import Callable, Mapping, Sequence
from html import escape
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any

import ipywidgets as widgets
import matplotlib as mpl
import numpy as np
from matplotlib.animation import HTMLWriter
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.patches import Polygon
from matplotlib.ticker import FormatStrFormatter
from PIL import Image

from ..density import density, edge_zone, shepard_density
from ..hydro import ShockTubeRun, l1_errors, run_shock_tube
from ..interpolation import GRADIENT_FORMS, gradient, interpolate
from ..kernels import KERNELS, M4, get_kernel
from ..neighbours import find_neighbours
from ..particles import (
    jittered_positions,
    nearest_neighbour_distances,
    smoothing_length,
    uniform_positions,
)
from ..plotting import OKABE_ITO, SHOCK_TUBE_PANELS
from ..riemann import exact_riemann
from .alt_text import describe_figure

__all__ = [
    "DENSITY_N_OPTIONS",
    "DISSIPATION",
    "FIELDS",
    "INTERPOLATION_N_OPTIONS",
    "TREATMENTS",
    "Explorer",
    "PrecomputedSweep",
    "density_explorer",
    "interpolation_explorer",
    "kernel_explorer",
    "particles_explorer",
    "precomputed_sweep",
    "shock_tube_explorer",
    "shock_tube_runs",
]

DENSITY_N_OPTIONS = (10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000)
"""Values of n offered by the density explorer's slider."""

_SLIDER_STYLE = {"description_width": "initial"}
_HIDDEN = "position:absolute;width:1px;height:1px;overflow:hidden;clip:rect(0 0 0 0)"


class Explorer:
    """A figure and its sliders; moving a slider redraws the figure in place.

    Parameters
    ----------
    title : str
        What the explorer shows; also its plain-text representation.
    figure : matplotlib.figure.Figure
        The figure, built once, with the artists that ``update`` changes.
    controls : Mapping[str, ipywidgets.ValueWidget]
        The sliders, by the name of the argument of ``update`` they set.
    update : callable
        ``update(**values) -> str``: changes the artists for the controls' values and returns
        a status line (HTML) shown under the figure.
    dynamic : sequence of matplotlib.artist.Artist
        The artists ``update`` changes; everything else is drawn once, as the background.
    dpi : int, default 100
        Resolution of the rendered picture.
    """

    def __init__(
        self,
        title: str,
        figure: Figure,
        controls: Mapping[str, widgets.ValueWidget],
        update: Callable[..., str],
        dynamic: Sequence[Artist],
        dpi: int = 100,
    ) -> None:
        self.title = title
        self.figure = figure
        self.controls = dict(controls)
        self.dpi = dpi
        self._update = update
        self._dynamic = list(dynamic)
        self._busy = False
        figure.set_dpi(dpi)
        for artist in self._dynamic:
            artist.set_animated(True)  # left out of the full draw: drawn per update
        self._canvas = FigureCanvasAgg(figure)
        self._canvas.draw()  # the background: axes, ticks, labels, legend, layout
        self._background = self._canvas.copy_from_bbox(figure.bbox)
        self._drawn_limits = self._limits()
        figure.set_layout_engine("none")  # keep the layout the background was drawn with
        width = int(figure.get_figwidth() * dpi)
        self.image = widgets.Image(format="png", layout=widgets.Layout(max_width=f"{width}px"))
        self.status = widgets.HTML()
        # ipywidgets' Image has no alt text: the description rides along, hidden, and the
        # report template makes it the picture's alt (report_template/sph_report)
        self.alt_text = widgets.HTML()
        self.widget = widgets.VBox(
            [widgets.HBox(list(self.controls.values())), self.image, self.status, self.alt_text]
        )
        self.last_compute_seconds = 0.0
        self.last_render_seconds = 0.0
        for control in self.controls.values():
            control.observe(self._on_change, names="value")
        self.refresh()

    def values(self) -> dict[str, Any]:
        """Return the current value of every control.

        Returns
        -------
        dict
            Control name to value.
        """
        return {name: control.value for name, control in self.controls.items()}

    def refresh(self) -> None:
        """Recompute and redraw for the controls' current values."""
        self._busy = True  # an update may adjust a control (a slider's max); do not recurse
        try:
            start = time.perf_counter()
            text = self._update(**self.values())
            computed = time.perf_counter()
            png = self.render()
            self.last_compute_seconds = computed - start
            self.last_render_seconds = time.perf_counter() - computed
        finally:
            self._busy = False
        self.image.value = png
        self.status.value = text
        self.alt_text.value = (
            f'<span class="sph-figure-alt" aria-hidden="true" style="{_HIDDEN}">'
            f"{escape(describe_figure(self.figure))}</span>"
        )

    def render(self) -> bytes:
        """Draw the changed artists over the background and return the picture as PNG.

        Returns
        -------
        bytes
            The PNG file's bytes.
        """
        if self._limits() != self._drawn_limits:  # an update moved an axis: new ticks
            self._canvas.draw()
            self._background = self._canvas.copy_from_bbox(self.figure.bbox)
            self._drawn_limits = self._limits()
        self._canvas.restore_region(self._background)
        for artist in self._dynamic:
            self.figure.draw_artist(artist)
        pixels = np.asarray(self._canvas.buffer_rgba())
        buffer = io.BytesIO()
        Image.fromarray(pixels[..., :3]).save(buffer, format="png", compress_level=1)
        return buffer.getvalue()

    def _limits(self) -> list[tuple[float, ...]]:
        return [(*ax.get_xlim(), *ax.get_ylim()) for ax in self.figure.axes]

    def set(self, **values: Any) -> None:
        """Move several controls at once and redraw once, as a script or a test would.

        Parameters
        ----------
        **values
            Control name to new value.

        Raises
        ------
        ValueError
            If a name is not one of the controls.
        """
        unknown = sorted(set(values) - set(self.controls))
        if unknown:
            raise ValueError(f"controls must be among {sorted(self.controls)}, got {unknown}")
        self._busy = True
        try:
            for name, value in values.items():
                self.controls[name].value = value
        finally:
            self._busy = False
        self.refresh()

    def _on_change(self, _change: Mapping[str, Any]) -> None:
        if not self._busy:
            self.refresh()

    def _repr_mimebundle_(self, **kwargs: Any) -> dict[str, Any]:
        bundle = self.widget._repr_mimebundle_(**kwargs)
        # a short, stable text instead of the widget tree's repr, so saved outputs compare
        bundle["text/plain"] = f"{self.title} (sliders: {', '.join(self.controls)})"
        return bundle

    def __repr__(self) -> str:
        return f"<Explorer: {self.title}>"


def _int_slider(name: str, value: int, low: int, high: int) -> widgets.IntSlider:
    return widgets.IntSlider(
        value=value,
        min=low,
        max=high,
        description=name,
        continuous_update=False,
        style=_SLIDER_STYLE,
    )


def _choice_slider(name: str, options: Sequence[Any], value: Any) -> widgets.SelectionSlider:
    return widgets.SelectionSlider(
        options=options, value=value, description=name, continuous_update=False, style=_SLIDER_STYLE
    )


def _float_slider(
    name: str, value: float, low: float, high: float, step: float
) -> widgets.FloatSlider:
    return widgets.FloatSlider(
        value=value,
        min=low,
        max=high,
        step=step,
        description=name,
        readout_format=".2f",
        continuous_update=False,
        style=_SLIDER_STYLE,
    )


def _style_axes(ax: Any, title: str, xlabel: str, ylabel: str) -> None:
    ax.set_title(title, fontsize=13)
    ax.set_xlabel(xlabel, fontsize=12)
    ax.set_ylabel(ylabel, fontsize=12)
    ax.tick_params(labelsize=11)
    ax.grid(alpha=0.3)


def particles_explorer(
    n: int = 20, eta: float = 1.2, particle: int | None = None, *, show_neighbours: bool = False
) -> Explorer:
    """Particles in (0, 1), one of them picked, its kernel and its 2h reach (notebooks 01, 03).

    Sliders for n, eta and the picked particle. The figure shows the particles, the picked
    one's kernel :math:`W(|x - x_i|, h) / W(0, h)` and the band :math:`|x - x_i| \\leq 2h` of
    the exercise's neighbour search; with ``show_neighbours`` the neighbours are highlighted
    with their kernel weights and counted, next to the count deep inside a lattice (the
    formula is exercise 2 of notebook 03, so the text gives only the number).

    Parameters
    ----------
    n : int, default 20
        Initial number of particles (slider 2 to 60).
    eta : float, default 1.2
        Initial eta (slider 0.3 to 3).
    particle : int, optional
        Initial picked particle; the middle one by default.
    show_neighbours : bool, default False
        Highlight and count the neighbours of the picked particle.

    Returns
    -------
    Explorer
        Display it in a notebook cell.
    """
    controls = {
        "n": _int_slider("n", n, 2, 60),
        "eta": _float_slider("eta", eta, 0.3, 3.0, 0.05),
        "particle": _int_slider("particle i", n // 2 if particle is None else particle, 0, n - 1),
    }
    figure = Figure(figsize=(9.5, 3.8), layout="constrained")
    ax = figure.add_subplot()
    span = ax.axvspan(0, 0, color=OKABE_ITO[5], alpha=0.18, label="reach $|x - x_i| \\leq 2h$")
    (kernel_line,) = ax.plot(
        [], [], color=OKABE_ITO[0], lw=2, label="$W(|x - x_i|, h)\\,/\\,W(0, h)$"
    )
    stems = ax.vlines([], [], [], color=OKABE_ITO[0], lw=1.5)
    (others,) = ax.plot([], [], "o", color="0.45", ms=7, label="particles")
    (friends,) = ax.plot([], [], "s", color=OKABE_ITO[2], ms=8, label="neighbours of $i$")
    (picked,) = ax.plot([], [], "D", color=OKABE_ITO[1], ms=10, label="particle $i$")
    (bracket,) = ax.plot([], [], "|-", color="0.2", lw=1.5, ms=10)
    label = ax.text(0, -0.2, "", ha="center", va="top", fontsize=11)
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.35, 1.2)
    ax.axhline(0, color="0.7", lw=0.8, zorder=0)
    title = (
        "Neighbours of particle $i$: $|x_j - x_i| \\leq 2h$"
        if show_neighbours
        else ("Particles in (0, 1) and the reach of particle $i$")
    )
    _style_axes(
        ax, title, "position x (dimensionless, box [0, 1])", "kernel weight (dimensionless)"
    )
    if not show_neighbours:
        friends.set_visible(False)
        friends.set_label("_nolegend_")  # not drawn, so not in the legend either
        stems.set_visible(False)
    ax.legend(loc="upper right", fontsize=9, ncol=2, framealpha=0.9)

    def update(n: int, eta: float, particle: int) -> str:
        controls["particle"].max = n - 1
        i = min(particle, n - 1)
        controls["particle"].value = i
        x = uniform_positions(n)
        spacing = float(np.mean(nearest_neighbour_distances(x)))
        h = smoothing_length(x, eta)
        reach = M4.support * h
        centre = x[i]
        span.set_x(centre - reach)
        span.set_width(2 * reach)
        grid = np.linspace(centre - reach, centre + reach, 201)
        kernel_line.set_data(grid, M4.shape(np.abs(grid - centre) / h))
        others.set_data(x, np.zeros(n))
        picked.set_data([centre], [0.0])
        bracket.set_data([centre, centre + reach], [-0.12, -0.12])
        label.set_position((centre + reach / 2, -0.17))
        label.set_text("2h")
        text = (
            f"n = {n}: mean nearest-neighbour distance {spacing:.4g}; "
            f"h = &eta; &times; {spacing:.4g} = {h:.4g}; reach 2h = {reach:.4g}"
        )
        if show_neighbours:
            j = find_neighbours(x, centre, h)
            weights = M4.shape(np.abs(x[j] - centre) / h)
            friends.set_data(x[j], np.zeros(j.size))
            stems.set_segments([[(xj, 0.0), (xj, w)] for xj, w in zip(x[j], weights, strict=True)])
            expected = 2 * math.floor(2 * eta) + 1
            text += (
                f"<br>particle {i} has <b>{j.size}</b> neighbours, itself included "
                f"(deep inside a lattice: {expected})"
            )
        return text

    dynamic = [span, kernel_line, stems, others, friends, picked, bracket, label]
    if not show_neighbours:
        dynamic = [a for a in dynamic if a not in (friends, stems)]
    plain = "Neighbours of particle i" if show_neighbours else "Particles and the reach of one"
    return Explorer(plain, figure, controls, update, dynamic)


def kernel_explorer(h: float = 1.0) -> Explorer:
    """The M4 kernel :math:`W(r, h)` for a slider-chosen h; the area under it stays 1 (notebook 02).

    Parameters
    ----------
    h : float, default 1.0
        Initial smoothing length (slider 0.25 to 2).

    Returns
    -------
    Explorer
        Display it in a notebook cell.
    """
    controls = {"h": _float_slider("h", h, 0.25, 2.0, 0.05)}
    figure = Figure(figsize=(9.5, 4.0), layout="constrained")
    ax = figure.add_subplot()
    r = np.linspace(-4.5, 4.5, 1801)
    # the reference is drawn over the live curve (last of the dynamic artists, and on top in
    # the player's full frames), so it stays visible at h = 1
    (reference,) = ax.plot(
        r, M4(r, 1.0), color="0.15", ls="--", lw=1.3, zorder=3, label="$h = 1$ (reference)"
    )
    (line,) = ax.plot([], [], color=OKABE_ITO[0], lw=2.2, label="$W(r, h)$, 1D M4")
    area = ax.add_patch(Polygon(np.zeros((2, 2)), color=OKABE_ITO[0], alpha=0.2, lw=0))
    marks = ax.vlines(
        [], 0, 1, colors=OKABE_ITO[1], linestyles=":", lw=1.5, label="$r = \\pm h, \\pm 2h$"
    )
    ax.set_xlim(r[0], r[-1])
    ax.set_ylim(0, 1.05 * M4(0.0, 0.25))
    _style_axes(
        ax,
        "The M4 kernel: the shape scales with h, the area stays 1",
        "separation r (length, the unit of h)",
        "W(r, h) (1 / length)",
    )
    ax.legend(loc="upper right", fontsize=10)

    def update(h: float) -> str:
        values = M4(r, h)
        line.set_data(r, values)
        area.set_xy(np.column_stack([np.r_[r[0], r, r[-1]], np.r_[0.0, values, 0.0]]))
        marks.set_segments([[(s * h, 0), (s * h, ax.get_ylim()[1])] for s in (-2, -1, 1, 2)])
        integral = float(np.trapezoid(values, r))
        return (
            f"h = {h:.2f}: peak W(0, h) = 2/(3h) = {2 / (3 * h):.4f}; "
            f"area under W (trapezoid rule, {r.size} points) = {integral:.6f}"
        )

    dynamic = [line, area, marks, reference]
    return Explorer("The M4 kernel W(r, h)", figure, controls, update, dynamic)


TREATMENTS = ("open", "mirror", "periodic", "shepard", "shepard V=1/n")
"""Edge treatments of the density explorer: the three boundaries and Shepard, with the one-pass
volumes m_j / rho_j or the lattice volumes 1/n (notebook 06)."""


def density_explorer(
    n: int = 100,
    eta: float = 1.2,
    *,
    treatment: str | None = None,
    kernel: str | None = None,
    jitter: float | None = None,
) -> Explorer:
    """The live density of equation (1), rho / n against x, with an edge zoom (notebook 04).

    Sliders for n and eta. The optional controls appear when given a starting value: an edge
    ``treatment`` selector (open, mirror or periodic ghosts, Shepard with one-pass or lattice
    volumes; notebook 06), a ``jitter`` slider for disordered particles (notebook 07) and a
    ``kernel`` selector (notebook 09).

    Parameters
    ----------
    n : int, default 100
        Initial number of particles; one of :data:`DENSITY_N_OPTIONS`.
    eta : float, default 1.2
        Initial eta (slider 0.5 to 3).
    treatment : str, optional
        Show the treatment selector, starting here; one of :data:`TREATMENTS`.
    kernel : str, optional
        Show the kernel selector, starting here; a name of ``sph_lib.KERNELS``.
    jitter : float, optional
        Show the jitter slider (0 to 0.45 spacings; seed 0), starting here. With it the
        particles are drawn as dots (no joining line), the y-range follows the data, and the
        status line gives h in spacings, the bias (mean of rho/n - 1) and the scatter (its
        standard deviation) apart.

    Returns
    -------
    Explorer
        Display it in a notebook cell.

    Raises
    ------
    ValueError
        If ``n``, ``treatment``, ``kernel`` or ``jitter`` is not one of the offered values.
    """
    if n not in DENSITY_N_OPTIONS:
        raise ValueError(f"n must be one of {DENSITY_N_OPTIONS}, got {n!r}")
    controls: dict[str, widgets.ValueWidget] = {
        "n": _choice_slider("n", DENSITY_N_OPTIONS, n),
        "eta": _float_slider("eta", eta, 0.5, 3.0, 0.05),
    }
    if treatment is not None:
        if treatment not in TREATMENTS:
            raise ValueError(f"treatment must be one of {TREATMENTS}, got {treatment!r}")
        controls["treatment"] = widgets.Dropdown(
            options=TREATMENTS, value=treatment, description="edges", style=_SLIDER_STYLE
        )
    if kernel is not None:
        kernel = get_kernel(kernel).name
        controls["kernel"] = widgets.Dropdown(
            options=tuple(KERNELS), value=kernel, description="kernel", style=_SLIDER_STYLE
        )
    if jitter is not None:
        if not 0.0 <= jitter <= 0.45:
            raise ValueError(f"jitter must be between 0 and 0.45, got {jitter!r}")
        controls["jitter"] = _float_slider("jitter", jitter, 0.0, 0.45, 0.05)
    jitter_control = jitter is not None
    treatment_control = treatment is not None
    figure = Figure(figsize=(11, 4.2), layout="constrained")
    whole, edge = figure.subplots(1, 2, width_ratios=[2.2, 1], sharey=True)
    field_points = np.linspace(0.0, 1.0, 2001)
    lines = {}
    for ax in (whole, edge):
        ax.axhline(1.0, color="0.35", ls=(0, (6, 3)), lw=1.2, label="$\\rho = n$ (expected)")
        (lines[ax, "field"],) = ax.plot(
            [], [], color=OKABE_ITO[5], lw=1.2, label="$\\rho(x)$ between particles"
        )
        (lines[ax, "particles"],) = ax.plot(
            [], [], color=OKABE_ITO[1], marker="o", ms=4, lw=1.5, label="$\\rho_i$ at the particles"
        )
        ax.set_ylim(0.0, 1.5)
    _style_axes(
        whole,
        "SPH density, equation (1)",
        "position x (dimensionless, box [0, 1])",
        "$\\rho / n$ (dimensionless)",
    )
    _style_axes(edge, "Zoom on the left edge", "$x\\,n$: particle spacings from the edge", "")
    whole.set_xlim(0, 1)
    edge.set_xlim(0, 12)
    if jitter_control:  # many disordered particles: dots and a thin field, no hairball
        for ax in (whole, edge):
            lines[ax, "particles"].set(linestyle="none", ms=3)
            lines[ax, "field"].set(lw=0.8)
        # the y-range moves with the data but the layout is fixed: tick labels of one width
        whole.yaxis.set_major_formatter(FormatStrFormatter("%.2f"))
        # below the axes, clear of the data
        where = {"loc": "upper left", "bbox_to_anchor": (0.0, -0.16), "ncol": 3, "fontsize": 9}
    else:
        where = {"loc": "lower center", "fontsize": 9, "framealpha": 0.9}
    # two legends, one shown at a time: with the field line, and without it when it is not
    # drawn (Shepard, or too many disordered particles); both redrawn with the data
    with_field = whole.legend(**where)
    handles = [h for h in whole.get_lines() if h is not lines[whole, "field"]]
    without_field = Legend(whole, handles, [h.get_label() for h in handles], **where)
    whole.add_artist(without_field)
    without_field.set_visible(False)

    def title_for(treatment: str) -> str:
        if treatment == "shepard":
            return "Shepard density, one pass: $V_j = m_j / \\rho_j$"
        if treatment == "shepard V=1/n":
            return "Shepard density, lattice volumes $V_j = 1/n$"
        if treatment_control:
            return f"SPH density, equation (1): {treatment} edges"
        return "SPH density, equation (1)"

    whole.title.set_text(title_for(treatment or "open"))

    def update(
        n: int, eta: float, treatment: str = "open", kernel: str = "M4", jitter: float = 0.0
    ) -> str:
        x = jittered_positions(n, jitter, seed=0) if jitter > 0 else uniform_positions(n)
        h = smoothing_length(x, eta)
        options = {"kernel": kernel}
        if treatment.startswith("shepard"):
            volumes = 1.0 / n if treatment == "shepard V=1/n" else None
            rho = shepard_density(x, h, volumes=volumes, **options) / n
        else:
            rho = density(x, h, boundary=treatment, **options) / n
        spacings = min(12, n // 2)  # the zoom: the first 12 spacings, at most half the box
        edge.set_xlim(0, spacings)
        zoom = field_points * spacings / n
        shown = int(np.searchsorted(x, (spacings + 1) / n)) + 1  # only those in the zoom
        marker = "o" if n <= 200 else ""
        shown_values = [rho]
        whole.title.set_text(title_for(treatment))
        field_drawn = False
        for ax, points, scale, count in ((whole, field_points, 1.0, n), (edge, zoom, n, shown)):
            if treatment.startswith("shepard"):  # Shepard normalises at the particles only
                lines[ax, "field"].set_data([], [])
            elif jitter_control and ax is whole and n > 200:  # 2 points a spacing: a hairball
                lines[ax, "field"].set_data([], [])
            else:
                field = density(x, h, at=points, boundary=treatment, **options) / n
                lines[ax, "field"].set_data(points * scale, field)
                shown_values.append(field)
                field_drawn = field_drawn or ax is whole
            lines[ax, "particles"].set_data(x[:count] * scale, rho[:count])
            if jitter_control:
                lines[ax, "particles"].set_marker("o")
            else:
                lines[ax, "particles"].set_marker(marker if ax is whole else "o")
        with_field.set_visible(field_drawn)
        without_field.set_visible(not field_drawn)
        if jitter_control:
            _follow_the_data(whole, shown_values)
            for ax in (whole, edge):
                lines[ax, "particles"].set_markersize(3 if n <= 1000 else 1.5)
        text = f"n = {n}, &eta; = {eta:.2f}, h = {h:.4g}"
        if jitter_control:
            text += f" = {h * n:.3f} spacings"
        if len(controls) > 2:
            text += f" ({kernel}, edges: {treatment}, jitter {jitter:.2f})"
        if jitter > 0:
            error = rho - 1.0
            return (
                text + f": over all particles, bias (mean of &rho;/n &minus; 1) "
                f"{100 * float(np.mean(error)):+.2f} %, scatter (std) "
                f"{100 * float(np.std(error)):.2f} %"
            )
        zone = edge_zone(x, rho)
        return (
            text + f": interior &rho;/n = {rho[n // 2]:.5f}, "
            f"edge &rho;/n = {rho[0]:.5f} (deficit 1 - edge/interior = "
            f"{round(100 * zone.depth, 1) + 0.0:.1f} %); "
            f"{zone.affected} particle(s) at each edge differ from the interior"
        )

    dynamic = [*lines.values(), whole.title, with_field, without_field]
    return Explorer("SPH density explorer", figure, controls, update, dynamic)


def _follow_the_data(ax: Any, values: Sequence[np.ndarray]) -> None:
    """Set the y-range to hold ``values`` (and 0.9 to 1.1), in steps of 0.25.

    The range stays as it is while it holds the data with at most one step to spare at
    either end: a new range means drawing the whole background again, several times the cost
    of a plain update, so it should not move at every step of a slider.
    """
    low = min(0.9, min(float(np.min(v)) for v in values))
    high = max(1.1, max(float(np.max(v)) for v in values))
    bottom = max(0.0, 0.25 * math.floor(low / 0.25 - 0.2))
    top = 0.25 * math.ceil(high / 0.25 + 0.2)
    now_bottom, now_top = ax.get_ylim()
    if bottom - 0.25 <= now_bottom <= low and high <= now_top <= top + 0.25:
        return
    ax.set_ylim(bottom, top)


INTERPOLATION_N_OPTIONS = (20, 50, 100, 200, 500, 1000)
"""Values of n offered by the interpolation explorer's slider."""

FIELDS: dict[str, tuple[Callable[[np.ndarray], np.ndarray], Callable[[np.ndarray], np.ndarray]]] = {
    "constant": (lambda x: np.ones_like(x), lambda x: np.zeros_like(x)),
    "linear": (lambda x: 1.0 + x, lambda x: np.ones_like(x)),
    "sine": (lambda x: np.sin(2 * np.pi * x), lambda x: 2 * np.pi * np.cos(2 * np.pi * x)),
}
"""The fields A(x) of the interpolation explorer, each with its derivative dA/dx."""


def interpolation_explorer(
    n: int = 50, eta: float = 1.2, field: str = "sine", form: str = "difference"
) -> Explorer:
    """A field, its SPH interpolant and its SPH gradient in one of four forms (notebooks 10 and 11).

    Particles on the lattice ``uniform_positions(n)``, mass 1/n and the known volumes 1/n
    (rho = 1), open walls; h = eta / n. Top: A and equation (10.2); bottom: dA/dx and the
    gradient form chosen, equations (11.1) to (11.4). The status line gives the largest gradient
    error inside (more than 2h from a wall) and at the first particle.

    Parameters
    ----------
    n : int, default 50
        Initial number of particles; one of :data:`INTERPOLATION_N_OPTIONS`.
    eta : float, default 1.2
        Initial eta (slider 0.8 to 3).
    field : str, default "sine"
        One of :data:`FIELDS`.
    form : str, default "difference"
        One of :data:`~sph_lib.GRADIENT_FORMS`.

    Returns
    -------
    Explorer
        Display it in a notebook cell.

    Raises
    ------
    ValueError
        If ``n``, ``field`` or ``form`` is not one of the offered values.
    """
    if n not in INTERPOLATION_N_OPTIONS:
        raise ValueError(f"n must be one of {INTERPOLATION_N_OPTIONS}, got {n!r}")
    if field not in FIELDS:
        raise ValueError(f"field must be one of {tuple(FIELDS)}, got {field!r}")
    if form not in GRADIENT_FORMS:
        raise ValueError(f"form must be one of {GRADIENT_FORMS}, got {form!r}")
    controls: dict[str, widgets.ValueWidget] = {
        "n": _choice_slider("n", INTERPOLATION_N_OPTIONS, n),
        "eta": _float_slider("eta", eta, 0.8, 3.0, 0.05),
        "field": widgets.Dropdown(
            options=tuple(FIELDS), value=field, description="field", style=_SLIDER_STYLE
        ),
        "form": widgets.Dropdown(
            options=GRADIENT_FORMS, value=form, description="gradient", style=_SLIDER_STYLE
        ),
    }
    figure = Figure(figsize=(10, 6.4), layout="constrained")
    top, bottom = figure.subplots(2, 1, sharex=True)
    grid = np.linspace(0.0, 1.0, 801)
    (exact,) = top.plot([], [], color="0.2", lw=1.6, label="A(x), exact")
    (estimate,) = top.plot(
        [], [], color=OKABE_ITO[1], marker="o", ms=4, lw=0, label="SPH interpolant (10.2)"
    )
    (slope,) = bottom.plot([], [], color="0.2", lw=1.6, label="dA/dx, exact")
    (slope_estimate,) = bottom.plot(
        [], [], color=OKABE_ITO[4], marker="s", ms=4, lw=0, label="SPH gradient"
    )
    top.set_ylim(-1.6, 2.9)
    bottom.set_ylim(-9.0, 9.0)
    bottom.set_xlim(0.0, 1.0)
    _style_axes(top, "A field and its SPH estimate (open walls)", "", "A (dimensionless)")
    _style_axes(
        bottom,
        "Its gradient; points beyond the axes are clipped",
        "position x (dimensionless, box [0, 1])",
        "dA/dx (1 / length)",
    )
    top.legend(loc="upper center", fontsize=9, framealpha=0.9, ncol=2)
    bottom.legend(loc="upper center", fontsize=9, framealpha=0.9, ncol=2)

    def update(n: int, eta: float, field: str, form: str) -> str:
        values, derivative = FIELDS[field]
        x = uniform_positions(n)
        h = eta / n
        a = interpolate(x, h, values(x), m=1.0 / n, rho=1.0)
        g = gradient(x, h, values(x), m=1.0 / n, rho=1.0, form=form)
        exact.set_data(grid, values(grid))
        estimate.set_data(x, a)
        slope.set_data(grid, derivative(grid))
        slope_estimate.set_data(x, g)
        error = np.abs(g - derivative(x))
        inside = (x > 2 * h) & (x < 1 - 2 * h)
        interior = float(error[inside].max()) if inside.any() else float("nan")
        return (
            f"n = {n}, &eta; = {eta:.2f}: h = {eta:.2f} spacings = {h:.4g}; {field} field, "
            f"{form} gradient: largest error inside {interior:.3g}, at the first particle "
            f"{error[0]:.3g} (1 / length); interpolant error at the first particle "
            f"{abs(a[0] - values(x[:1])[0]):.3g}"
        )

    dynamic = [exact, estimate, slope, slope_estimate]
    return Explorer("SPH interpolation explorer", figure, controls, update, dynamic)


# matplotlib's player takes Font Awesome icons from a CDN; offline they are blank. Plain glyphs
# (all in DejaVu Sans) instead, and no stylesheet link, so the player needs no network at all.
_PLAYER_ICONS = {
    "fa-minus": "\u2212",
    "fa-fast-backward": "\u21e4",
    "fa-step-backward": "\u2039",
    "fa-play fa-flip-horizontal": "\u25c0",
    "fa-pause": "\u2016",
    "fa-play": "\u25b6",
    "fa-step-forward": "\u203a",
    "fa-fast-forward": "\u21e5",
    "fa-plus": "+",
}


def _offline_player(html: str, name: str, description: str, caption: str) -> str:
    """matplotlib's ``to_jshtml`` player without its remote icon font, described and labelled.

    The frame gets ``description`` as its alt text, the player ``caption`` as a line above it,
    and the frame slider the name of the control it sweeps (``name``).
    """
    html = re.sub(r'<link rel="stylesheet"\s+href="https?://[^"]+">\s*', "", html)
    html = re.sub(
        r'<i class="fa ([^"]+)"></i>',
        lambda m: f'<span aria-hidden="true">{_PLAYER_ICONS.get(m[1], "?")}</span>',
        html,
    )
    text = escape(description, quote=True)
    html = re.sub(r'<img id="(_anim_img\w+)">', rf'<img id="\1" alt="{text}">', html)
    html = re.sub(
        r'(<input id="_anim_slider\w+" type="range")',
        rf'\1 aria-label="frame: {escape(name, quote=True)}"',
        html,
    )
    line = f'<p class="sph-player-caption">{escape(caption)}</p>\n'
    return html.replace('<div class="animation">', line + '<div class="animation">', 1)


def _plain_lines(status: str, width: int) -> list[str]:
    """An explorer's HTML status line as plain text, wrapped to ``width`` characters.

    A number keeps its unit: the space before a per cent sign does not break.
    """
    text = html.unescape(re.sub(r"<(?!br)[^>]+>", "", status)).replace(" %", "\u00a0%")
    return [
        wrapped
        for line in re.split(r"<br\s*/?>", text)
        for wrapped in textwrap.wrap(line, width) or [""]
    ]


def _shown(value: Any) -> str:
    return f"{value:g}" if isinstance(value, int | float) else str(value)


class PrecomputedSweep:
    """An explorer's figure for a list of values of one slider, as a self-contained HTML player.

    Made by :func:`precomputed_sweep`. In a notebook it shows matplotlib's JavaScript player
    (play, step, and a frame slider); in an exported HTML report it works without Python.

    Parameters
    ----------
    html : str
        The player's HTML.
    description : str
        What was swept, shown as plain text.
    """

    def __init__(self, html: str, description: str) -> None:
        self.html = html
        self.description = description

    def _repr_html_(self) -> str:
        return self.html

    def __repr__(self) -> str:
        return self.description


def precomputed_sweep(
    explorer: Explorer,
    name: str,
    values: Sequence[Any],
    *,
    also: Mapping[str, Sequence[Any]] | None = None,
    interval_ms: int = 600,
    dpi: int = 72,
) -> PrecomputedSweep:
    """Render ``explorer`` for each of ``values`` of one control into a playable animation.

    A saved slider cannot recompute without a Python kernel; this precomputes the frames with
    the explorer's own figure and update function (matplotlib's ``to_jshtml``), so the sweep
    plays in an HTML report on its own. The other controls keep their current values, and the
    explorer is redrawn as it was afterwards. Each frame's title gives the values used and the
    explorer's status line (the numbers it reports under the live figure), and all frames
    share one y-range per axes, wide enough for every frame, so that they compare.

    Parameters
    ----------
    explorer : Explorer
        The explorer to sweep.
    name : str
        The control to vary.
    values : sequence
        Its values, one frame each.
    also : mapping, optional
        Other controls that change together with ``name``: for each, one value per frame
        (e.g. each kernel at its own matched eta). Shown in the frame label too.
    interval_ms : int, default 600
        Time per frame when playing.
    dpi : int, default 72
        Resolution of the frames (lower keeps reports small).

    Returns
    -------
    PrecomputedSweep
        Display it in a notebook cell.

    Raises
    ------
    ValueError
        If ``name`` or a key of ``also`` is not one of the explorer's controls, ``values`` is
        empty, or a sequence of ``also`` does not hold one value per frame.
    """
    if name not in explorer.controls:
        raise ValueError(f"name must be one of {sorted(explorer.controls)}, got {name!r}")
    values = list(values)
    if not values:
        raise ValueError("values must hold at least one value, got none")
    linked = {key: list(column) for key, column in (also or {}).items()}
    for key, column in linked.items():
        if key not in explorer.controls or key == name:
            raise ValueError(
                f"also: keys must be other controls of {sorted(explorer.controls)}, got {key!r}"
            )
        if len(column) != len(values):
            raise ValueError(
                f"also[{key!r}] must hold {len(values)} values (one per frame), got {len(column)}"
            )
    base = explorer.values()
    figure = explorer.figure
    width = max(40, int(figure.get_figwidth() * 12))  # characters per title line, fontsize 10

    def heading(current: Mapping[str, Any], status: str) -> str:
        controls = "  ".join(f"{key} = {_shown(value)}" for key, value in current.items())
        return "\n".join([controls, *_plain_lines(status, width)])

    y_ranges = [ax.get_ylim() for ax in figure.axes]  # put back afterwards
    # a first pass: every frame's title, and y-ranges that hold every frame's data
    frames, ranges = [], [[np.inf, -np.inf] for _ in figure.axes]
    for k, value in enumerate(values):
        current = {**base, name: value, **{key: column[k] for key, column in linked.items()}}
        frames.append((current, heading(current, explorer._update(**current))))
        for limits, ax in zip(ranges, figure.axes, strict=True):
            low, high = ax.get_ylim()
            limits[0], limits[1] = min(limits[0], low), max(limits[1], high)
    lines = max(text.count("\n") for _, text in frames) + 1
    positions = [ax.get_position(original=True) for ax in figure.axes]
    title = figure.suptitle(
        "\n" * (lines - 1), fontsize=10, ha="left", x=0.01, multialignment="left"
    )
    figure.set_layout_engine("constrained")  # room for the title, then fixed for every frame
    figure.canvas.draw()
    figure.set_layout_engine("none")
    for artist in explorer._dynamic:
        artist.set_animated(False)  # full frames: every artist drawn by savefig

    def frame(k: int) -> None:
        current, text = frames[k]
        explorer._update(**current)
        for (low, high), ax in zip(ranges, figure.axes, strict=True):
            ax.set_ylim(low, high)  # one y-range for all frames
        title.set_text(text + "\n" * (lines - 1 - text.count("\n")))

    original_dpi = figure.dpi
    try:
        shown = ", ".join(_shown(v) for v in values)
        for key, column in linked.items():
            shown += f" (with {key} = {', '.join(_shown(v) for v in column)})"
        summary = f"{explorer.title}: precomputed sweep of {name} over {shown}"
        caption = f"{summary}, one frame each."
        figure.set_dpi(dpi)
        described = f"{caption} {describe_figure(figure)}"
        # matplotlib's own player (what FuncAnimation.to_jshtml writes), fed one savefig per
        # frame: the animation would draw every frame twice more before saving it
        with TemporaryDirectory() as folder, mpl.rc_context({"savefig.bbox": None}):
            path = Path(folder, "player.html")
            writer = HTMLWriter(fps=1000 / interval_ms, embed_frames=True, default_mode="once")
            with writer.saving(figure, str(path), dpi):
                for k in range(len(values)):
                    frame(k)
                    writer.grab_frame()
            html = path.read_text()
        player = _offline_player(html, name, described, caption)
    finally:
        figure.set_dpi(original_dpi)
        title.remove()
        for ax, position in zip(figure.axes, positions, strict=True):
            ax.set_position(position)  # the explorer's own layout back
        for ax, y_range in zip(figure.axes, y_ranges, strict=True):
            ax.set_ylim(y_range)
        for artist in explorer._dynamic:
            artist.set_animated(True)
        explorer._drawn_limits = []  # draw the background again at the next update
        explorer.set(**base)
    return PrecomputedSweep(player, summary)


DISSIPATION = {
    "viscosity and conductivity": {},
    "no viscosity": {"alpha": 0.0, "beta": 0.0},
    "no conductivity": {"alpha_u": 0.0},
}
"""The shock-tube explorer's dropdown: the keyword arguments of each run."""


def shock_tube_runs(
    n_left: int = 100, times: Sequence[float] = (0.0, 0.05, 0.1, 0.15, 0.2)
) -> dict[str, ShockTubeRun]:
    """Sod runs for each entry of :data:`DISSIPATION`, with snapshots at ``times`` (lesson 13).

    Parameters
    ----------
    n_left : int, default 100
        Particles left of the diaphragm (small, so the three runs take about a second).
    times : sequence of float
        Snapshot times; the last is the end time.

    Returns
    -------
    dict
        Dropdown label to run.
    """
    times = sorted(float(t) for t in times)
    return {
        label: run_shock_tube(n_left=n_left, t_end=times[-1], snapshots=times, **options)
        for label, options in DISSIPATION.items()
    }


def shock_tube_explorer(
    runs: Mapping[str, ShockTubeRun], t: float | None = None, dissipation: str | None = None
) -> Explorer:
    """The Sod shock tube in four panels, SPH against exact, with a time slider (lesson 13).

    A slider over the runs' snapshot times and a dropdown over the runs (viscosity and
    conductivity on, or one of them off). Nothing is computed on a slider move: the runs are
    made once, by :func:`shock_tube_runs`.

    Parameters
    ----------
    runs : Mapping[str, ShockTubeRun]
        Label to run; every run must have the same snapshot times.
    t : float, optional
        Initial time (default: the last snapshot).
    dissipation : str, optional
        Initial run (default: the first).

    Returns
    -------
    Explorer
        Display it in a notebook cell.

    Raises
    ------
    ValueError
        If the runs are empty or their snapshot times differ, or ``t`` or ``dissipation`` is
        not among them.
    """
    if not runs:
        raise ValueError("runs must hold at least one run, got none")
    labels = list(runs)
    times = [s.t for s in runs[labels[0]].snapshots]
    if not times or any([s.t for s in run.snapshots] != times for run in runs.values()):
        raise ValueError("runs must all have the same, non-empty list of snapshot times")
    t = times[-1] if t is None else t
    dissipation = labels[0] if dissipation is None else dissipation
    if t not in times:
        raise ValueError(f"t must be one of the snapshot times {times}, got {t!r}")
    if dissipation not in runs:
        raise ValueError(f"dissipation must be one of {labels}, got {dissipation!r}")
    controls: dict[str, widgets.ValueWidget] = {
        "t": _choice_slider("t", times, t),
        "dissipation": widgets.Dropdown(
            options=labels, value=dissipation, description="dissipation", style=_SLIDER_STYLE
        ),
    }
    figure = Figure(figsize=(11, 6.4), layout="constrained")
    axes = figure.subplots(2, 2, sharex=True).ravel()
    grid = np.linspace(-0.5, 0.5, 1001)
    exact_lines, particle_lines = [], []
    for k, (ax, (field, _, name)) in enumerate(zip(axes, SHOCK_TUBE_PANELS, strict=True)):
        values = np.concatenate([getattr(s, field) for r in runs.values() for s in r.snapshots])
        low, high = float(values.min()), float(values.max())
        pad = 0.06 * (high - low)
        ax.set_ylim(low - pad, high + pad)
        ax.set_xlim(-0.5, 0.5)
        (line,) = ax.plot([], [], color=OKABE_ITO[7], lw=1.5, label="exact")
        (points,) = ax.plot(
            [], [], ls="none", marker=".", ms=5, color=OKABE_ITO[1], label="SPH particles"
        )
        exact_lines.append(line)
        particle_lines.append(points)
        _style_axes(ax, name, "position x" if k >= 2 else "", name)
    axes[1].legend(loc="upper right", fontsize=9, framealpha=0.9)

    def update(t: float, dissipation: str) -> str:
        run = runs[dissipation]
        snap = next(s for s in run.snapshots if s.t == t)
        exact = exact_riemann(grid, t, run.left, run.right, gamma=run.gamma)
        for (field, attribute, _), line, points in zip(
            SHOCK_TUBE_PANELS, exact_lines, particle_lines, strict=True
        ):
            line.set_data(grid, getattr(exact, attribute))
            points.set_data(snap.x, getattr(snap, field))
        text = f"{dissipation}, t = {t:g}, {snap.x.size} particles"
        if t > 0:
            errors = l1_errors(run, snap)
            text += (
                f": L1 errors over -0.4 &lt; x &lt; 0.4: density {errors['rho']:.4f}, "
                f"velocity {errors['v']:.4f}, pressure {errors['p']:.4f}"
            )
        return text

    return Explorer(
        "Sod shock tube explorer", figure, controls, update, exact_lines + particle_lines
    )
