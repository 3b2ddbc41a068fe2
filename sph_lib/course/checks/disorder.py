"""The checks of lessons 07 (disorder and noise) and 08 (adaptive smoothing lengths)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ...adaptive import adaptive_smoothing_lengths
from ...density import density
from ...kernels import M4
from ...particles import (
    jittered_positions,
    random_positions,
    smoothing_length,
    uniform_positions,
)
from .engine import (
    _DENSITY_SUMS,
    CheckFailed,
    _call,
    _close,
    _distinct,
    _number,
    _numbers,
    _passed,
    _refuse_shortcuts,
)

__all__ = ["check_adaptive_h", "check_bias_and_scatter", "check_drho_dh", "check_seed_bias"]


def _periodic_density(x: np.ndarray, h: float, *, self_term: bool = True) -> np.ndarray:
    """rho_i of unit masses in the periodic box [0, 1), by the minimum-image convention."""
    r = x[:, None] - x[None, :]
    r -= np.round(r)
    rho = M4(r, h).sum(axis=1)
    return rho if self_term else rho - float(M4(0.0, h))


def _bias_and_scatter(rho: np.ndarray, ddof: int = 0) -> tuple[float, float]:
    error = rho / rho.size - 1.0
    return float(np.mean(error)), float(np.std(error, ddof=ddof))


def check_bias_and_scatter(my_bias_and_scatter: Callable[[Any, float], Any]) -> None:
    """Check ``my_bias_and_scatter(x, eta)``: h in spacings, bias and scatter of rho/n - 1.

    The exercise's h = eta * MEAN_i MIN_j |x_i - x_j| (the plain nearest-neighbour distances,
    not periodic ones), unit masses, the periodic box [0, 1) (minimum image), then the mean
    (bias) and the standard deviation (scatter) of rho_i/n - 1 over all particles, as
    fractions (not percent). Relative tolerance 1e-6 (absolute 1e-9). np.std with ddof 0 or 1
    both pass: at n >= 120 they differ by 0.4 % at most, far more than 1e-6, so both are
    accepted by name, not by the tolerance. h is checked first. The library's density sums
    are refused; sph.smoothing_length and the kernel are allowed.

    Parameters
    ----------
    my_bias_and_scatter : callable
        The student's function of the positions and eta, returning three numbers.

    Raises
    ------
    CheckFailed
        At the first particle set where an answer is off, naming the slip when it is a common
        one (h = eta/n, h from periodic distances, the self term left out, the rms for the
        scatter, open walls, r - floor(r) for the wrap, percent).
    """
    _refuse_shortcuts(
        my_bias_and_scatter,
        _DENSITY_SUMS,
        "write the periodic sum over j yourself",
        ("sph.smoothing_length", "sph.cubic_spline", "sph.M4"),
    )
    cases = [
        ("jittered", jittered_positions(200, 0.3, seed=0), 1.0),
        ("jittered", jittered_positions(300, 0.45, seed=1), 1.5),
        ("jittered", jittered_positions(150, 0.1, seed=2), 2.0),
        ("random", random_positions(200, seed=3), 1.2),
        ("random", random_positions(120, seed=4), 3.0),
    ]

    def close(value: float, expected: float) -> bool:
        return math.isclose(value, expected, rel_tol=1e-6, abs_tol=1e-9)

    for kind, x, eta in cases:
        n = x.size
        call = f"{my_bias_and_scatter.__name__}(<{n} {kind} positions>, {eta:g})"
        got = _numbers(
            _call(my_bias_and_scatter, x.copy(), eta, shown=f"<{n} {kind} positions>, {eta:g}"),
            3,
            call,
            "three numbers (h in spacings, bias, scatter)",
        )
        h = smoothing_length(x, eta)
        spacings, my_bias, my_scatter = got
        if not close(spacings, h * n):
            r = np.abs(x[:, None] - x[None, :])
            r = np.minimum(r, 1 - r)
            np.fill_diagonal(r, np.inf)
            periodic_h = eta * float(np.mean(r.min(axis=1)))
            if close(spacings, h):
                slip = "that is h itself; give h in spacings, h n"
            elif close(spacings, eta):
                slip = "that is eta, the h of a lattice; disorder shortens the nearest distances"
            elif close(spacings, periodic_h * n):
                slip = (
                    "that is with periodic nearest-neighbour distances; the exercise's h uses "
                    "the plain ones, sph.smoothing_length(x, eta)"
                )
            else:
                slip = "h = eta * MEAN_i MIN_j |x_i - x_j|, in spacings h n"
            raise CheckFailed(
                f"{call} returned h = {spacings:.8g} spacings; expected {h * n:.8g}: {slip} "
                "(h is checked first: bias and scatter depend on it)"
            )
        bias, scatter = _bias_and_scatter(_periodic_density(x, h))
        scatters = (scatter, _bias_and_scatter(_periodic_density(x, h), ddof=1)[1])
        if close(my_bias, bias) and any(close(my_scatter, s) for s in scatters):
            continue
        r = x[:, None] - x[None, :]
        floor_wrap = _bias_and_scatter(M4(r - np.floor(r), h).sum(axis=1))
        no_self = _bias_and_scatter(_periodic_density(x, h, self_term=False))
        open_walls = _bias_and_scatter(density(x, h))
        if close(my_bias, 100 * bias) or close(my_scatter, 100 * scatter):
            slip = "that is in percent: return fractions (0.088, not 8.8)"
        elif close(my_bias, no_self[0]):
            slip = "the j = i term m W(0) is missing: each particle is its own neighbour"
        elif close(my_bias, bias) and close(my_scatter, math.hypot(bias, scatter)):
            slip = "your scatter is the rms, which holds the bias too: take the standard deviation"
        elif close(my_bias, floor_wrap[0]):
            slip = (
                "r - floor(r) puts every separation in [0, 1), so a neighbour just to the left "
                "lands near 1: the nearest image is r - round(r)"
            )
        elif close(my_bias, open_walls[0]):
            slip = "that is with open walls: wrap the separations, r - round(r), for periodic ones"
        else:
            slip = (
                "bias is the mean and scatter the standard deviation of rho_i/n - 1 (np.std "
                "with ddof 0 or 1 both pass)"
            )
        raise CheckFailed(
            f"{call} returned bias {my_bias:.8g}, scatter {my_scatter:.8g}; expected "
            f"{bias:.8g} and {scatter:.8g} (h = {h * n:.4f} spacings): {slip}"
        )
    _passed(
        f"h in spacings, bias and scatter are right for {len(cases)} jittered and random sets, "
        "to 1e-6."
    )


def _seed_biases(make: Callable[[int], np.ndarray], h_n: float, seeds: range) -> np.ndarray:
    """The bias of rho_i/N - 1 of each seed's set, h = h_n / N, periodic."""
    biases = []
    for seed in seeds:
        x = make(seed)
        biases.append(np.mean(density(x, h_n / x.size, boundary="periodic") / x.size - 1.0))
    return np.array(biases)


def check_seed_bias(my_seed_bias: Callable[[Any, float, Any], Any]) -> None:
    """Check ``my_seed_bias(make, h_n, seeds)``: the mean bias over seeds and its standard error.

    ``make(seed)`` returns one particle set; each set's bias is the mean of rho_i/N - 1 at
    h = h_n / N (periodic, ``sph.density`` allowed); the answer is the mean of those biases
    and their standard error, std(ddof=1) / sqrt(number of seeds). Relative tolerance 1e-9.

    Parameters
    ----------
    my_seed_bias : callable
        The student's function of a set maker, h in spacings and the seeds.

    Raises
    ------
    CheckFailed
        Naming the slip: ddof = 0, the standard deviation for the standard error, the spread
        of the pooled particles, percent.
    """
    cases = [
        ("random", lambda seed: random_positions(400, seed=seed), 1.2, range(6)),
        ("jittered, a = 0.3", lambda seed: jittered_positions(300, 0.3, seed=seed), 2.0, range(3)),
        ("random", lambda seed: random_positions(250, seed=seed), 3.0, range(10, 14)),
    ]
    for kind, make, h_n, seeds in cases:
        shown = f"<{kind}, N = {make(0).size}>, {h_n:g}, {seeds}"
        call = f"{my_seed_bias.__name__}({shown})"
        got = _numbers(
            _call(my_seed_bias, make, h_n, seeds, shown=shown),
            2,
            call,
            "two numbers (the mean bias and its standard error)",
        )
        biases = _seed_biases(make, h_n, seeds)
        k = biases.size
        mean, error = float(biases.mean()), float(biases.std(ddof=1) / math.sqrt(k))
        if not _close(got[0], mean, 1e-9):
            slip = ""
            if _close(got[0], 100 * mean, 1e-9):
                slip = ": that is in percent; return fractions"
            raise CheckFailed(
                f"{call} gave the mean bias {got[0]:.10g}; expected {mean:.10g}{slip}"
            )
        if not _close(got[1], error, 1e-9):
            errors = {
                "you used np.std with ddof=0: the standard error over k seeds takes ddof=1": float(
                    biases.std() / math.sqrt(k)
                ),
                "that is the standard deviation of the seeds' biases; the standard error divides "
                "it by sqrt(number of seeds)": float(biases.std(ddof=1)),
                "that is the standard error in percent; return fractions": 100 * error,
            }
            x = [make(seed) for seed in seeds]
            pooled = np.concatenate(
                [density(xs, h_n / xs.size, boundary="periodic") / xs.size - 1.0 for xs in x]
            )
            errors[
                "that is the spread of all particles pooled, over sqrt(all particles): the "
                "particles of one set are not independent, the seeds are"
            ] = float(pooled.std(ddof=1) / math.sqrt(pooled.size))
            slip = next((name for name, value in errors.items() if _close(got[1], value, 1e-6)), "")
            raise CheckFailed(
                f"{call} gave the standard error {got[1]:.10g}; expected {error:.10g}"
                f"{': ' + slip if slip else ': std of the per-seed biases (ddof=1) / sqrt(k)'}"
            )
    _passed(
        f"your mean bias and its standard error over seeds are right for {len(cases)} sets "
        "of seeds, to 1e-9."
    )


def check_drho_dh(my_drho_dh: Callable[[Any, float], Any]) -> None:
    """Check ``my_drho_dh(r, h)``: d rho/dh = -2/(3 h^2) sum_j [w(q_j) + q_j w'(q_j)], unit masses.

    ``r`` holds the separations x_j - x_i from one particle to every particle, its own 0 included.
    Relative tolerance 1e-9.

    Parameters
    ----------
    my_drho_dh : callable
        The student's derivative of equation (1) with respect to h, for unit masses.

    Raises
    ------
    CheckFailed
        At the first case that is off, naming the slip when it is a common one (the sign, the
        derivative of the prefactor 2/(3h) left out, the self term left out).
    """
    _refuse_shortcuts(
        my_drho_dh,
        ("adaptive.*", "hydro.*", "density.*"),
        "differentiate equation (1) with respect to h and sum the terms yourself",
        ("sph.M4 (its shape and shape_derivative)", "sph.cubic_spline"),
    )
    rng = np.random.default_rng(29)
    sigma = M4.normalisation(1)
    cases = []
    for _ in range(8):
        x = jittered_positions(int(rng.integers(20, 80)), float(rng.uniform(0, 0.45)), seed=7)
        i = int(rng.integers(0, x.size))
        cases.append((x - x[i], smoothing_length(x, float(rng.uniform(0.9, 3.0)))))
    for r, h in cases:
        call = f"{my_drho_dh.__name__}(<{r.size} separations>, {h:.6g})"
        got = _number(
            _call(my_drho_dh, r.copy(), h, shown=f"<{r.size} separations>, {h:.6g}"),
            call,
            "one number, d rho/dh",
        )
        q = np.abs(r) / h
        w, slope = M4.shape(q), q * M4.shape_derivative(q)
        expected = -sigma / h**2 * float(np.sum(w + slope))
        if _close(got, expected):
            continue
        if _close(got, -expected, rel_tol=1e-9):
            slip = "the sign is wrong: d(1/h)/dh and dq/dh = -q/h both bring a minus sign"
        elif _close(got, -sigma / h**2 * float(np.sum(slope)), rel_tol=1e-9):
            slip = "the derivative of the prefactor 2/(3h), -2/(3h^2) w(q), is missing"
        elif _close(got, -sigma / h**2 * float(np.sum(w)), rel_tol=1e-9):
            slip = "the term q w'(q) from dq/dh = -q/h is missing"
        elif _close(got, expected + sigma / h**2, rel_tol=1e-9):
            slip = "the j = i term is missing: its w(0) = 1 changes with h too"
        else:
            slip = "differentiate (2/(3h)) w(|r|/h) with respect to h for each j and sum"
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(f"{call} returned {shown}; expected {wanted}: {slip}")
    _passed(f"your d rho/dh matches -2/(3h^2) sum [w + q w'(q)] for {len(cases)} particles.")


def _newton_one(
    x: np.ndarray,
    i: int,
    eta: float,
    *,
    self_term: bool = True,
    start: float | None = None,
    update: str = "newton",
    max_steps: int = 100,
    clamp: bool = True,
) -> tuple[float, int]:
    """The loop of 08's exercise 2, or one with a slip: h_i and the steps made.

    ``update`` is "newton" (the exercise), "flipped" (d rho/dh with the wrong sign) or
    "fixed" (the fixed-point update h <- eta / rho, no f'); ``self_term=False`` leaves j = i
    out; ``start`` another first h; ``max_steps`` stops early (1: one Newton step only);
    ``clamp=False`` takes the whole Newton step. Where f' = 0 the step is the largest allowed
    one, towards the root (to 0.8 h if f > 0, to 1.2 h if f < 0); without the clamp a step
    that leaves h > 0 ends the loop, with h as it is.
    """
    sigma = M4.normalisation(1)
    r = np.abs((np.delete(x, i) if not self_term else x) - x[i])
    h = smoothing_length(x, eta) if start is None else start
    for step in range(1, max_steps + 1):
        q = r / h
        rho = sigma / h * float(np.sum(M4.shape(q)))
        drho = -sigma / h**2 * float(np.sum(M4.shape(q) + q * M4.shape_derivative(q)))
        slope = (-drho if update == "flipped" else drho) + eta / h**2
        if update == "fixed":
            guess = eta / rho
        elif slope == 0:
            guess = 0.8 * h if rho > eta / h else 1.2 * h
        else:
            guess = h - (rho - eta / h) / slope
        new = min(max(guess, 0.8 * h), 1.2 * h) if clamp else guess
        if not new > 0:
            return new, step
        if abs(new - h) < 1e-10 * h:
            return new, step
        h = new
    return h, max_steps


def _flat_slope_case() -> tuple[np.ndarray, int, float]:
    """Positions, particle and eta where f' = d rho/dh + eta/h^2 is exactly 0 at the start.

    Nine particles on a dyadic grid, mean nearest-neighbour distance 1/16, eta = 1, so the
    first h is 1/16. Particle 4, at 0.5, has two neighbours at h/2 and none other within 2h:
    sum_j [w + q w'] = 1 + 2 (1/4) = 3/2 and d rho/dh = -(2/(3h^2)) 3/2 = -eta/h^2, with every
    number exact in floating point, whatever the order of the operations. f > 0 there, so
    the first step is to 0.8h; the root is h = 1/32.
    """
    x = np.array([10, 15, 20, 30, 32, 34, 44, 49, 54]) / 64  # gaps 5/64 and 1/32
    return x, 4, 1.0


def check_adaptive_h(my_adaptive_h: Callable[[Any, int, float], Any]) -> None:
    """Check ``my_adaptive_h(x, i, eta)``: (h_i, steps) with h_i = eta / rho_i(h_i), open walls.

    Unit masses; start from the exercise's h, Newton-Raphson steps clamped to [0.8 h, 1.2 h],
    stop when a step changes h by less than 1e-10 h. h_i (one float, not an array of shape
    (1,)) must agree to 1e-8 relative with :func:`~sph_lib.adaptive.adaptive_smoothing_lengths`
    converged to 1e-12, and the number of steps (the last, small one included) with the same
    loop's to within one: counting the last step or not both pass. Two of the seven cases are
    there for the safeguards: a particle alone, far from a cluster (its h must grow about 18
    times: clamped, 20 steps; unclamped, 9), and one where f' = 0 exactly at the first step
    (:func:`_flat_slope_case`; that case runs with numpy's division by zero raising, so a
    loop that divides by f' = 0 is told to take the largest allowed step instead). The
    library's adaptive solver is refused; sph.smoothing_length, the kernel and the student's
    own my_drho_dh are allowed.

    Parameters
    ----------
    my_adaptive_h : callable
        The student's Newton-Raphson loop for particle ``i``, returning h_i and the steps made.

    Raises
    ------
    CheckFailed
        At the first case that is off, naming the slip when it is a common one (no iteration,
        a single Newton step, the fixed-point update without f', the self term left out, the
        sign of d rho/dh in f', no clamp, no f' = 0 guard, a miscounted loop).
    """
    _refuse_shortcuts(
        my_adaptive_h,
        ("adaptive.*", "hydro.*", "density.*"),
        "write the Newton-Raphson loop for one particle yourself",
        ("sph.smoothing_length", "sph.cubic_spline", "sph.M4", "your my_drho_dh"),
    )
    cases = [
        (uniform_positions(40), 20, 1.2),
        (jittered_positions(100, 0.3, seed=4), 50, 1.2),
        (jittered_positions(100, 0.3, seed=4), 0, 1.2),
        (jittered_positions(60, 0.2, seed=5), 31, 2.0),
        (jittered_positions(80, 0.45, seed=6), 7, 1.5),
        (np.append(0.4 * jittered_positions(40, 0.3, seed=8), 0.7), 40, 1.2),  # alone at 0.7
        _flat_slope_case(),
    ]
    flat = len(cases) - 1
    guard = (
        "f' = 0 at the first step here (no Newton step exists): take the largest allowed step "
        "instead, to 0.8h if f > 0 and to 1.2h if f < 0, rather than dividing by f'"
    )
    sigma = M4.normalisation(1)
    answers = []
    for k, (x, i, eta) in enumerate(cases):
        call = f"{my_adaptive_h.__name__}(<{x.size} positions>, {i}, {eta:g})"
        shown = f"<{x.size} positions>, {i}, {eta:g}"
        unclamped = ""
        if not _newton_one(x, i, eta, clamp=False)[0] > 0:
            unclamped = (
                "a Newton step without the clamp takes h below 0 here: clamp each step to "
                "[0.8h, 1.2h], as the exercise says"
            )
        slips = {Exception: unclamped} if unclamped else {}
        if k == flat:
            slips |= {ZeroDivisionError: guard, FloatingPointError: guard}
        with np.errstate(**({"divide": "raise", "invalid": "raise"} if k == flat else {})):
            got = _call(my_adaptive_h, x.copy(), i, eta, shown=shown, slips=slips)
        h, steps = _numbers(got, 2, call, "two numbers, h_i > 0 and the steps made")
        if not h > 0:
            hint = f" ({unclamped})" if unclamped else ""
            raise CheckFailed(f"{call} returned h_i = {h:.10g}; h_i must be > 0{hint}")
        answers.append((call, h, steps))
    expected_h = [
        float(adaptive_smoothing_lengths(x, m=1.0, eta=eta, tolerance=1e-12).h[i])
        for x, i, eta in cases
    ]
    counts = [_newton_one(x, i, eta)[1] for x, i, eta in cases]
    for (x, i, eta), (call, h, steps), expected, newton_steps in zip(
        cases, answers, expected_h, counts, strict=True
    ):
        if math.isclose(h, expected, rel_tol=1e-8):
            if abs(steps - newton_steps) <= 1:
                continue
            # a slip is named when it explains the counts of every case whose h_i is right
            right = [
                (c, a)
                for c, a, e in zip(cases, answers, expected_h, strict=True)
                if math.isclose(a[1], e, rel_tol=1e-8)
            ]

            def explains(right: list[Any] = right, **variant: Any) -> bool:
                return all(abs(a[2] - _newton_one(*c, **variant)[1]) <= 1 for c, a in right)

            if all(abs(a[2] - _newton_one(*c, start=c[2] / c[0].size)[1]) <= 1 for c, a in right):
                slip = "that is the count from h = eta/n; start from the exercise's h, eta times "
                slip += "the mean nearest-neighbour distance"
            elif all(
                abs(a[2] - u[1]) <= 1
                for c, a in right
                for u in [_newton_one(*c, clamp=False)]
                if u[0] > 0  # where the whole step leaves h > 0
            ):
                slip = (
                    "that is the count of the whole Newton step; clamp each step to "
                    "[0.8h, 1.2h], as the exercise says (np.clip(h - f/f', 0.8*h, 1.2*h))"
                )
            elif explains(update="flipped"):
                slip = "f' = d rho/dh + eta/h^2 is off (check the sign of d rho/dh)"
            elif explains(update="fixed"):
                slip = (
                    "that is the count of the fixed-point update h <- eta/rho (no f'); "
                    "Newton-Raphson divides f by f' = d rho/dh + eta/h^2"
                )
            elif steps > 3 * newton_steps + 2:
                slip = (
                    "h_i is right but found slowly, so f' is off: f' = d rho/dh + eta/h^2, and "
                    "d rho/dh has two terms (the prefactor 2/(3h) depends on h too)"
                )
            else:
                slip = (
                    "h_i is right, so the count is off: count each update once, the last small "
                    "one included (one more or less passes)"
                )
            raise CheckFailed(
                f"{call} found h_i = {h:.10g} in {steps:g} steps where Newton-Raphson needs "
                f"{newton_steps}: {slip}"
            )
        if math.isclose(h, smoothing_length(x, eta), rel_tol=1e-9):
            slip = "that is the starting h: iterate h <- h - f/f' until the step is below 1e-10 h"
        elif math.isclose(h, _newton_one(x, i, eta, max_steps=1)[0], rel_tol=1e-9):
            slip = "that is h after one Newton step: repeat the step until it is below 1e-10 h"
        elif math.isclose(h, _newton_one(x, i, eta, self_term=False)[0], rel_tol=1e-6):
            slip = "the j = i term is missing from rho (a particle is its own neighbour)"
        else:
            ratio = sigma * float(np.sum(M4.shape(np.abs(x - x[i]) / h))) / eta
            slip = f"there rho h / eta = {ratio:.6g}, not 1: check f, f' and the clamp"
        shown, wanted = _distinct(h, expected)
        raise CheckFailed(f"{call} returned h_i = {shown}; expected {wanted}: {slip}")
    _passed(f"your Newton-Raphson loop finds h_i = eta / rho_i for {len(cases)} particles to 1e-8.")
