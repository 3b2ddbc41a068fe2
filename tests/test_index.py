"""The one sorted particle index and the keyword-only API (sph_lib/index.py).

The index is built once per particle set and taken by every sum; a public function that is
given positions builds one and then calls only private functions on checked arrays, so it
checks and sorts x once. Results with an index equal the results with the positions, bit for
bit, and a slip of a positional argument is a TypeError, never another parameter's value.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import sph_lib as sph
from sph_lib import index as index_module


def shuffled_jitter(n=300, seed=3):
    x = sph.jittered_positions(n, 0.3, seed=seed)
    return x[np.random.default_rng(seed).permutation(n)]


@pytest.mark.parametrize("boundary", ["open", "mirror", "periodic"])
def test_an_index_gives_the_same_numbers_as_the_positions(boundary):
    x = shuffled_jitter()
    h = sph.smoothing_length(x, 1.2)
    m = np.random.default_rng(1).uniform(0.5, 1.5, x.size)
    index = sph.ParticleIndex(x, boundary=boundary)
    options = {} if boundary == "open" else {"boundary": boundary}
    solved = sph.adaptive_smoothing_lengths(x, m=m, eta=1.2, **options)
    from_index = sph.adaptive_smoothing_lengths(index, m=m, eta=1.2)
    np.testing.assert_array_equal(from_index.h, solved.h)
    np.testing.assert_array_equal(from_index.rho, solved.rho)
    for hh in (h, solved.h):
        rho = sph.density(x, hh, m=m, **options)
        np.testing.assert_array_equal(sph.density(index, hh, m=m), rho)
        A = np.sin(2 * np.pi * x)
        np.testing.assert_array_equal(
            sph.interpolate(index, hh, A, m=m, rho=rho),
            sph.interpolate(x, hh, A, m=m, rho=rho, **options),
        )
        for form in sph.GRADIENT_FORMS:
            np.testing.assert_array_equal(
                sph.gradient(index, hh, A, m=m, rho=rho, form=form),
                sph.gradient(x, hh, A, m=m, rho=rho, form=form, **options),
            )
    np.testing.assert_array_equal(
        sph.shepard_density(index, h, m=m), sph.shepard_density(x, h, m=m, **options)
    )
    np.testing.assert_array_equal(sph.neighbour_counts(index, h), sph.neighbour_counts(x, h))


def test_the_index_keeps_order_inverse_and_ghosts_with_parents():
    x = shuffled_jitter(50)
    index = sph.ParticleIndex(x, boundary="mirror", box=(0.0, 1.0))
    np.testing.assert_array_equal(index.sorted, np.sort(x))
    np.testing.assert_array_equal(x[index.order], index.sorted)
    np.testing.assert_array_equal(index.sorted[index.inverse], x)
    sources = index.sources(0.1)
    real = sources.x[sources.real]
    np.testing.assert_array_equal(real, index.sorted)
    ghosts = np.r_[sources.x[: sources.real.start], sources.x[sources.real.stop :]]
    parents = np.r_[sources.parent[: sources.real.start], sources.parent[sources.real.stop :]]
    # a mirror ghost is its parent reflected across the nearer wall
    mirrored = np.where(ghosts < 0, -index.sorted[parents], 2.0 - index.sorted[parents])
    np.testing.assert_array_equal(ghosts, mirrored)
    np.testing.assert_array_equal(
        ghosts, sph.ghost_positions(x, 0.1, boundary="mirror")[np.argsort(ghosts, kind="stable")]
    )
    assert np.all(np.diff(sources.x) >= 0)
    assert index.sources(0.05) is sources  # a smaller reach is served by the ghosts there are
    periodic = sph.ParticleIndex(x, boundary="periodic").sources(0.1)
    shifts = periodic.x - index.sorted[periodic.parent]
    assert set(np.round(shifts, 12)) <= {-1.0, 0.0, 1.0}


def test_a_moved_index_resorts_from_its_last_order():
    x = shuffled_jitter(2000)
    index = sph.ParticleIndex(x, boundary="periodic")
    moved_x = np.clip(x + np.random.default_rng(5).normal(0, 3e-4, x.size), 0.0, 1.0)
    moved = index.moved(moved_x)
    fresh = sph.ParticleIndex(moved_x, boundary="periodic")
    np.testing.assert_array_equal(moved.sorted, fresh.sorted)
    np.testing.assert_array_equal(moved.x[moved.order], moved.sorted)
    assert moved.boundary == "periodic" and moved.box == (0.0, 1.0)
    h = sph.smoothing_length(moved_x, 1.2)
    np.testing.assert_allclose(sph.density(moved, h), sph.density(fresh, h), rtol=1e-13)
    with pytest.raises(ValueError, match=r"^x must hold one position per particle \(2000\), got 3"):
        index.moved([0.1, 0.2, 0.3])


def test_an_index_refuses_what_it_cannot_be():
    index = sph.ParticleIndex([0.2, 0.5, 0.8], boundary="periodic")
    with pytest.raises(ValueError, match=r"^boundary='mirror' differs from the index's"):
        sph.density(index, 0.1, boundary="mirror")
    with pytest.raises(ValueError, match=r"^box=\(0.0, 2.0\) differs from the index's"):
        sph.density(index, 0.1, box=(0.0, 2.0))
    with pytest.raises(ValueError, match=r"^x must lie in box \[0.0, 1.0\]"):
        sph.ParticleIndex([0.5, 1.5], boundary="mirror")
    with pytest.raises(ValueError, match=r"^boundary must be one of"):
        sph.ParticleIndex([0.5, 0.7], boundary="wrap")
    with pytest.raises(ValueError, match=r"^x must be finite"):
        sph.ParticleIndex([0.5, np.nan])
    # the index's positions are its own copy, and read-only
    x = np.array([0.3, 0.1])
    own = sph.ParticleIndex(x)
    x[0] = 0.9
    assert own.x.tolist() == [0.3, 0.1]
    with pytest.raises(ValueError):
        own.x[0] = 0.5


def test_one_solve_checks_and_sorts_x_once(monkeypatch):
    """The h solve, interpolation and the gradient sort the positions once, in the index."""
    x = shuffled_jitter(500)
    h = sph.smoothing_length(x, 1.2)
    calls = {"argsort": 0, "checks": 0}
    argsort, as_positions = np.argsort, index_module.as_positions

    def counting_argsort(*args, **kwargs):
        calls["argsort"] += 1
        return argsort(*args, **kwargs)

    def counting_positions(*args, **kwargs):
        calls["checks"] += 1
        return as_positions(*args, **kwargs)

    monkeypatch.setattr(np, "argsort", counting_argsort)
    monkeypatch.setattr(index_module, "as_positions", counting_positions)
    for call in (
        lambda: sph.adaptive_smoothing_lengths(x, eta=1.2, boundary="periodic"),
        lambda: sph.gradient(x, h, x, form="linear", boundary="mirror"),
        lambda: sph.interpolate(x, h, x, correction="linear"),
        lambda: sph.shepard_density(x, h),
    ):
        calls.update(argsort=0, checks=0)
        call()
        assert calls == {"argsort": 1, "checks": 1}


SLIPS = [  # the call a reader might write, and what it would have meant before
    (lambda x: sph.adaptive_smoothing_lengths(x, 1.5), "m = 1.5, not eta"),
    (lambda x: sph.density(x, 0.1, 2.0), "m"),
    (lambda x: sph.shepard_density(x, 0.1, 2.0), "m"),
    (lambda x: sph.density_bruteforce(x, 0.1, 2.0), "m"),
    (lambda x: sph.interpolate(x, 0.1, x, 1.0), "m"),
    (lambda x: sph.gradient(x, 0.1, x, 1.0, 100.0), "m, rho"),
    (lambda x: sph.sweep_eta(x, [1.0], 2.0), "m"),
    (lambda x: sph.ghost_positions(x, 0.1, "periodic"), "boundary"),
    (lambda x: sph.newton_update(0.1, 10.0, -1.0, 1.2), "eta"),
    (lambda x: sph.cubic_spline(x, 0.1, 3), "dim"),
    (lambda x: sph.M4(x, 0.1, 2), "dim"),
    (lambda x: sph.matched_eta("M6", 1.2, "M5"), "reference"),
    (lambda x: sph.equal_mass_positions(lambda u: 1 + 0 * u, 10, (0.0, 2.0)), "box"),
]


@pytest.mark.parametrize("slip", range(len(SLIPS)))
def test_a_positional_slip_is_a_type_error(slip):
    call, _ = SLIPS[slip]
    with pytest.raises(TypeError, match=r"positional argument"):
        call(sph.uniform_positions(20))


def test_after_the_positions_and_h_everything_is_keyword_only():
    """No public function takes m, eta, rho, kernel, ... by position (where a slip is possible)."""
    slippery = {"m", "eta", "rho", "kernel", "boundary", "box", "dim", "reference", "volumes"}
    allowed = {  # the data a function is about, in the order it reads
        ("smoothing_length", "eta"),
        ("matched_eta", "kernel"),
        ("matched_eta", "eta"),
        ("edge_zone", "rho"),
        ("newton_update", "rho"),
        ("get_kernel", "kernel"),
        ("kernel_width", "kernel"),
    }
    found = []
    for name in sph.__all__:
        obj = getattr(sph, name)
        if not callable(obj) or isinstance(obj, type):  # result containers
            continue
        try:
            parameters = inspect.signature(obj).parameters.values()
        except (TypeError, ValueError):
            continue
        for p in parameters:
            if p.name in slippery and p.kind is p.POSITIONAL_OR_KEYWORD:
                if (name, p.name) not in allowed and obj.__module__.split(".")[-1] not in {
                    "hydro",
                    "riemann",
                    "plotting",
                }:
                    found.append(f"{name}({p.name})")
    assert not found, found


def test_the_eta_slip_of_the_old_signature_now_reads_right():
    x = sph.jittered_positions(200, 0.3, seed=2)
    assert not np.allclose(
        sph.adaptive_smoothing_lengths(x, eta=1.5).h, sph.adaptive_smoothing_lengths(x).h
    )
    np.testing.assert_array_equal(
        sph.adaptive_smoothing_lengths(x, eta=1.5).h,
        sph.adaptive_smoothing_lengths(x, m=1.0, eta=1.5).h,
    )


def test_sweep_rows_are_dataclasses():
    sweep = sph.sweep_eta(sph.uniform_positions(100), [1.2, 2.0])
    rows = sweep.edge_and_interior()
    assert [row.eta for row in rows] == [1.2, 2.0]
    assert rows[1].rho_edge == pytest.approx(66.6667, abs=1e-4)
    assert rows[1].rho_interior == pytest.approx(100.0, abs=1e-9)
    assert rows[0].h == pytest.approx(0.012, rel=1e-12)
