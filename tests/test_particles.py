"""Particle positions and the exercise's smoothing length h = eta * MEAN[MIN r_ij]."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sph_lib as sph


@pytest.mark.parametrize("n", [2, 3, 10, 100, 12345])
def test_uniform_positions(n):
    x = sph.uniform_positions(n)
    assert x.shape == (n,)
    assert 0 < x[0] < x[-1] < 1
    np.testing.assert_allclose(np.diff(x), 1 / n, rtol=1e-9)
    assert x[0] == pytest.approx(0.5 / n)
    assert x[-1] == pytest.approx(1 - 0.5 / n)


@pytest.mark.parametrize("n", [2, 7, 100, 10_000])
@pytest.mark.parametrize("eta", [0.5, 1.0, 1.2, 3.0])
def test_smoothing_length_on_the_lattice_is_eta_over_n(n, eta):
    assert sph.smoothing_length(sph.uniform_positions(n), eta) == pytest.approx(eta / n, rel=1e-12)


def brute_nearest(x):
    r = np.abs(x[:, None] - x[None, :])
    np.fill_diagonal(r, np.inf)
    return r.min(axis=1)


@given(
    st.lists(st.floats(0, 1, allow_nan=False), min_size=2, max_size=40, unique=True),
    st.floats(0.1, 5),
)
def test_smoothing_length_matches_its_definition(values, eta):
    x = np.array(values)
    np.testing.assert_allclose(sph.nearest_neighbour_distances(x), brute_nearest(x), rtol=0, atol=0)
    expected = eta * brute_nearest(x).mean()
    if expected < 1e-100 or np.max(np.abs(x)) > 1e12 * expected:  # outside the accepted range
        refused = r"^eta (does not fit these|is too small for the) positions"
        with pytest.raises(ValueError, match=refused):
            sph.smoothing_length(x, eta)
        return
    assert sph.smoothing_length(x, eta) == pytest.approx(expected, rel=1e-12)


def test_smoothing_length_does_not_need_sorted_input():
    rng = np.random.default_rng(3)
    x = rng.random(500)
    assert sph.smoothing_length(x, 1.2) == pytest.approx(sph.smoothing_length(np.sort(x), 1.2))


def test_duplicates_are_allowed_while_h_stays_positive():
    x = np.array([0.1, 0.1, 0.5, 0.9])
    # nearest distances: 0, 0, 0.4, 0.4
    assert sph.smoothing_length(x, 1.0) == pytest.approx(0.2)


def test_random_positions_never_touch_the_walls(monkeypatch):
    """A draw of exactly 0 from the generator (1 - 0 = 1, on the wall) stays inside (0, 1)."""
    import numpy as np

    import sph_lib as sph

    class Zeros:
        def random(self, n):
            return np.zeros(n)

    monkeypatch.setattr(np.random, "default_rng", lambda seed: Zeros())
    x = sph.random_positions(3, seed=0)
    assert np.all((x > 0) & (x < 1)) and x.max() == np.nextafter(1.0, 0.0)
