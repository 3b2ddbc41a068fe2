"""The exercise's neighbour search |r_ij| <= 2h, and the round-off decision at exactly 2h."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sph_lib as sph
from sph_lib.neighbours import ROUND_OFF, support_reach, support_window, within_support


def test_small_lattice_example():
    x = sph.uniform_positions(10)
    h = sph.smoothing_length(x, 1.0)
    np.testing.assert_array_equal(sph.find_neighbours(x, x[4], h), [2, 3, 4, 5, 6])
    np.testing.assert_array_equal(sph.find_neighbours(x, x[0], h), [0, 1, 2])


def test_indices_refer_to_unsorted_input_and_ascend():
    rng = np.random.default_rng(0)
    x = rng.random(300)
    h = sph.smoothing_length(x, 2.0)
    for i in range(0, 300, 7):
        found = sph.find_neighbours(x, x[i], h)
        assert np.all(np.diff(found) > 0)
        np.testing.assert_array_equal(found, np.flatnonzero(np.abs(x - x[i]) <= 2 * h))


def test_symmetric_and_include_self():
    rng = np.random.default_rng(1)
    x = rng.random(200)
    h = sph.smoothing_length(x, 1.5)
    lists = [set(sph.find_neighbours(x, xi, h).tolist()) for xi in x]
    for i, neighbours in enumerate(lists):
        assert i in neighbours
        for j in neighbours:
            assert i in lists[j]


@pytest.mark.parametrize("eta", [1, 2, 3, 4])
@pytest.mark.parametrize("n", [17, 50, 100, 333, 1000])  # 17 = 4 * 4 + 1: the smallest for eta 4
def test_lattice_count_is_four_eta_plus_one(n, eta):
    x = sph.uniform_positions(n)
    h = sph.smoothing_length(x, eta)
    counts = sph.neighbour_counts(x, h)
    inside = slice(2 * eta, n - 2 * eta)
    assert np.all(counts[inside] == 4 * eta + 1)
    # at the edge the particle has only its right-hand half
    assert counts[0] == 2 * eta + 1
    mid = n // 2
    assert len(sph.find_neighbours(x, x[mid], h)) == 4 * eta + 1


def test_round_off_at_exactly_2h_is_decided_not_left_to_chance():
    """Some lattices put the 2h neighbour just outside a strict test; ours counts it."""
    strict_misses = 0
    for n in range(5, 120):
        for eta in (1, 2, 3):
            x = np.linspace(0, 1, n)  # spacing 1/(n-1), also a lattice
            h = sph.smoothing_length(x, eta)
            mid = n // 2
            if mid - 2 * eta < 0 or mid + 2 * eta >= n:
                continue
            strict = np.count_nonzero(np.abs(x - x[mid]) <= 2 * h)
            strict_misses += strict != 4 * eta + 1
            assert len(sph.find_neighbours(x, x[mid], h)) == 4 * eta + 1
    assert strict_misses > 0, "expected a strict <= to drop a 2h neighbour somewhere"


def test_tolerance_is_far_below_any_spacing():
    x = sph.uniform_positions(10**6)
    h = sph.smoothing_length(x, 1.0)
    # a particle 2h + 1 % of a spacing away is not a neighbour
    outside = x[500_000] + 2 * h + 0.01 * h
    assert ROUND_OFF * (2 * h + 1.0) < 1e-3 * h
    assert len(sph.find_neighbours(np.append(x, outside), x[500_000], h)) == 5


@given(
    st.lists(st.floats(-1, 2, allow_nan=False), min_size=1, max_size=60),
    st.floats(1e-3, 1.0),
)
def test_counts_agree_with_the_plain_search(values, h):
    x = np.array(values)
    counts = sph.neighbour_counts(x, h)
    expected = [len(sph.find_neighbours(x, xi, h)) for xi in x]
    np.testing.assert_array_equal(counts, expected)


def test_the_pair_of_issue_9_is_counted_alike():
    x = np.array([0.47864700286975187, 0.5796853086437588])
    h = 0.05051915288700284  # x[1] - x[0] is 2h within round-off
    counts = sph.neighbour_counts(x, h)
    np.testing.assert_array_equal(counts, [len(sph.find_neighbours(x, xi, h)) for xi in x])
    assert counts[0] == counts[1]  # the relation is symmetric


def _ulps_away(value: float, steps: int) -> float:
    """``value`` moved by ``steps`` units in the last place (either way)."""
    direction = np.inf if steps > 0 else -np.inf
    for _ in range(abs(steps)):
        value = float(np.nextafter(value, direction))
    return value


@given(
    st.floats(-10, 10, allow_subnormal=False),
    st.floats(1e-6, 1.0),
    st.integers(-8, 8),
    st.integers(-8, 8),
    st.sampled_from([sph.M4, sph.M5, sph.M6, sph.WENDLAND_C2, sph.GAUSSIAN]),
    st.booleans(),
)
def test_property_counts_and_search_agree_at_the_support_edge(x0, h, up, down, kernel, nominal):
    """Pairs a few ulps either side of the support's edge: R h itself (R h (1 +- ulps)), or
    the reach with its round-off allowance, where a strict and a forgiving test part. The
    one support test decides, and neighbour_counts and find_neighbours agree with it."""
    scale = abs(x0) + kernel.support * h
    edge = kernel.support * h if nominal else support_reach(h, kernel, scale)
    x = np.array([x0, _ulps_away(x0 + edge, up), _ulps_away(x0 - edge, down)])
    counts = sph.neighbour_counts(x, h, kernel=kernel)
    search = [sph.find_neighbours(x, xi, h, kernel=kernel) for xi in x]
    np.testing.assert_array_equal(counts, [len(found) for found in search])
    for i, found in enumerate(search):  # symmetric: j sees i whenever i sees j
        for j in found:
            assert i in search[j]
    reach = support_reach(h, kernel, float(np.max(np.abs(x))))
    expected = within_support(x[:, None] - x[None, :], reach)
    np.testing.assert_array_equal(counts, expected.sum(axis=0))


@given(
    st.lists(st.floats(-1, 2, allow_nan=False), min_size=2, max_size=40),
    st.floats(1e-3, 0.3),
)
def test_property_support_window_is_exactly_the_support_test(values, h):
    xs = np.sort(np.array(values))
    reach = support_reach(h, sph.M4, float(np.max(np.abs(xs))))
    targets = np.r_[xs, xs + 2 * h, xs - 2 * h]  # particles and points at exactly 2h
    first, stop = support_window(xs, targets, reach, float(np.max(np.abs(targets))))
    for t, a, b in zip(targets, first, stop, strict=True):
        inside = np.flatnonzero(within_support(xs - t, reach))
        np.testing.assert_array_equal(np.arange(a, b), inside)
