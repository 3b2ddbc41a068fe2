"""The shock-tube explorer of lesson 13: runs made once, a time slider, a dissipation dropdown."""

import functools

import numpy as np
import pytest

from sph_lib.course import widgets
from sph_lib.hydro import l1_errors

TIMES = (0.0, 0.1, 0.2)


@functools.cache
def runs():
    return widgets.shock_tube_runs(n_left=80, times=TIMES)


def test_runs_cover_the_dropdown_with_the_same_snapshots():
    made = runs()
    assert list(made) == list(widgets.DISSIPATION)
    for run in made.values():
        assert [s.t for s in run.snapshots] == list(TIMES)
    assert made["no viscosity"].settings["alpha"] == 0.0
    assert made["no conductivity"].settings["alpha_u"] == 0.0


def test_explorer_redraws_for_each_time_and_run():
    explorer = widgets.shock_tube_explorer(runs())
    assert explorer.values() == {"t": 0.2, "dissipation": "viscosity and conductivity"}
    first = explorer.image.value
    explorer.set(dissipation="no viscosity")
    errors = l1_errors(runs()["no viscosity"])
    assert f"density {errors['rho']:.4f}" in explorer.status.value
    assert explorer.image.value != first
    explorer.set(t=0.0)
    assert explorer.status.value.startswith("no viscosity, t = 0, 90 particles")
    points = explorer._dynamic[4]  # the density particles
    assert np.allclose(points.get_xdata(), runs()["no viscosity"].snapshots[0].x)


def test_precomputed_player_over_time():
    explorer = widgets.shock_tube_explorer(runs())
    player = widgets.precomputed_sweep(explorer, "t", list(TIMES))
    assert "precomputed sweep of t over 0, 0.1, 0.2" in repr(player)
    assert "<script" in player.html and "https://" not in player.html
    assert explorer.values()["t"] == 0.2


def test_bad_input():
    with pytest.raises(ValueError, match="runs must hold at least one run"):
        widgets.shock_tube_explorer({})
    with pytest.raises(ValueError, match=r"t must be one of the snapshot times"):
        widgets.shock_tube_explorer(runs(), t=0.05)
    with pytest.raises(ValueError, match=r"dissipation must be one of"):
        widgets.shock_tube_explorer(runs(), dissipation="none")
