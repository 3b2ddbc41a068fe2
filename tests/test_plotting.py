"""Figure 1: the full view, and the edge inset that makes the edge zone readable."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

import sph_lib as sph


@pytest.fixture()
def sweep():
    return sph.sweep_eta(sph.uniform_positions(100), [0.7, 1.2, 2.0, 3.0])


def test_figure_1_without_inset(sweep):
    ax = sph.plot_density_sweep(sweep)
    assert ax.child_axes == [] and len(ax.get_legend().get_texts()) == 5
    plt.close(ax.figure)


def test_edge_inset_shows_every_particle_of_the_edge(sweep):
    ax = sph.plot_density_sweep(sweep, edge_zoom=0.08)
    (inset,) = ax.child_axes
    assert inset.get_xlim() == (0.0, 0.08)
    curves = [line for line in inset.get_lines() if len(line.get_xdata()) > 2]
    assert len(curves) == 4
    for k, line in enumerate(curves):
        np.testing.assert_array_equal(line.get_xdata(), sweep.x[:8])  # (i + 1/2)/100 <= 0.08
        np.testing.assert_array_equal(line.get_ydata(), sweep.rho[:8, k])
    plt.close(ax.figure)


@pytest.mark.parametrize("width", [0.0, -0.1, 1.5])
def test_edge_zoom_outside_the_box_is_refused(sweep, width):
    with pytest.raises(ValueError, match=rf"edge_zoom must be in \(0, 1\], got {width}"):
        sph.plot_density_sweep(sweep, edge_zoom=width)
