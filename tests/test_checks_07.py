"""Lesson 07's checks: right answers pass, the common slips are named in one sentence."""

import numpy as np
import pytest

import sph_lib as sph
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed


def periodic_rho(x, h, self_term=True):
    r = x[:, None] - x[None, :]
    r -= np.round(r)
    rho = sph.cubic_spline(r, h).sum(axis=1)
    return rho if self_term else rho - float(sph.cubic_spline(0.0, h))


def periodic_nearest(x):
    r = np.abs(x[:, None] - x[None, :])
    r = np.minimum(r, 1 - r)
    np.fill_diagonal(r, np.inf)
    return float(np.mean(r.min(axis=1)))


def bias_and_scatter(x, eta, *, h=None, self_term=True, rms=False, ddof=0, unit=None):
    h = sph.smoothing_length(x, eta) if h is None else h
    error = periodic_rho(x, h, self_term) / x.size - 1
    scatter = np.sqrt(np.mean(error**2)) if rms else error.std(ddof=ddof)
    return (h * x.size if unit is None else unit(h, x.size)), error.mean(), scatter


def w_and_slope(q):
    w = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    dw = np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))
    return w, q * dw


def drho_dh(r, h, sign=1.0, prefactor=True, chain=True, self_term=True):
    q = np.abs(r) / h
    w, slope = w_and_slope(q)
    terms = (w if prefactor else 0) + (slope if chain else 0)
    total = np.sum(terms) - (0.0 if self_term else 1.0)  # w(0) = 1, 0 w'(0) = 0
    return sign * -2 / (3 * h**2) * total


def adaptive_h(
    x,
    i,
    eta,
    sign=1.0,
    self_term=True,
    iterate=True,
    start_eta_over_n=False,
    clamp=(0.8, 1.2),
    guard=True,
    steps=100,
):
    """07's exercise 3 done right, or with a slip: (h_i, Newton-Raphson steps made).

    ``clamp`` is the (lower, upper) limit of a step in units of h (None for either: no limit);
    ``guard=False`` divides by f' even where it is 0.
    """
    r = x - x[i] if self_term else np.delete(x, i) - x[i]
    h = eta / x.size if start_eta_over_n else sph.smoothing_length(x, eta)
    low, high = clamp or (None, None)
    for step in range(1, steps + 1 if iterate else 1):
        rho = np.sum(sph.cubic_spline(r, h))
        f, slope = rho - eta / h, sign * drho_dh(r, h) + eta / h**2
        if guard and slope == 0:
            new = 0.8 * h if f > 0 else 1.2 * h
        else:
            new = h - f / slope
        new = new if low is None else max(new, low * h)
        new = new if high is None else min(new, high * h)
        if abs(new - h) < 1e-10 * h:
            return float(new), step
        h = new
    return float(h), 0


def adaptive_h_python_floats(x, i, eta, guard=True):
    """07's exercise 3 in plain Python floats and loops, the guard written as a test of f'."""
    h = float(sph.smoothing_length(x, eta))
    count = 0
    while True:
        count += 1
        rho = sum(float(sph.cubic_spline(float(xj - x[i]), h)) for xj in x)
        f = rho - eta / h
        fprime = float(drho_dh(x - x[i], h)) + eta / h**2
        step = (0.8 * h if f > 0 else 1.2 * h) if guard and fprime == 0.0 else h - f / fprime
        step = min(max(step, 0.8 * h), 1.2 * h)
        if abs(step - h) < 1e-10 * h or count == 100:
            return step, count
        h = step


def adaptive_h_array_start(x, i, eta):
    """The slip of finding 07 ex3: h kept as an array of shape (1,) from the start."""
    r, h = x - x[i], np.atleast_1d(sph.smoothing_length(x, eta))
    for step in range(1, 101):
        rho = np.sum(sph.cubic_spline(r, h))
        new = h - (rho - eta / h) / (drho_dh(r, h) + eta / h**2)
        if abs(new - h) < 1e-10 * h:
            return new, step
        h = new
    return h, 100


def fixed_point_h(x, i, eta):
    """The slip of finding 07 ex3: h <- clip(eta / rho), no f'."""
    h = sph.smoothing_length(x, eta)
    for step in range(1, 101):
        new = np.clip(eta / np.sum(sph.cubic_spline(x - x[i], h)), 0.8 * h, 1.2 * h)
        if abs(new - h) < 1e-10 * h:
            return float(new), step
        h = new
    return float(h), 100


def test_right_answers_pass(capsys):
    checks.check_bias_and_scatter(bias_and_scatter)
    checks.check_bias_and_scatter(lambda x, eta: bias_and_scatter(x, eta, ddof=1))
    checks.check_bias_and_scatter(lambda x, eta: list(bias_and_scatter(x, eta)))
    checks.check_drho_dh(drho_dh)
    checks.check_adaptive_h(adaptive_h)
    checks.check_adaptive_h(lambda x, i, eta: np.array(adaptive_h(x, i, eta)))
    checks.check_adaptive_h(lambda x, i, eta: list(adaptive_h(x, i, eta)))
    checks.check_adaptive_h(adaptive_h_python_floats)
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 8 and all(line.startswith("Correct: ") for line in out)


def test_the_library_agrees_with_the_checks_by_hand():
    x = sph.jittered_positions(300, 0.3, seed=2)
    h = sph.smoothing_length(x, 1.2)
    assert np.allclose(periodic_rho(x, h), sph.density(x, h, boundary="periodic"), rtol=1e-12)
    r, step = x - x[100], 1e-6 * h
    numeric = (np.sum(sph.cubic_spline(r, h + step)) - np.sum(sph.cubic_spline(r, h - step))) / (
        2 * step
    )
    assert drho_dh(r, h) == pytest.approx(numeric, rel=1e-6)


@pytest.mark.parametrize(
    "answer, message",
    [
        (
            lambda x, eta: bias_and_scatter(x, eta, h=eta / x.size),
            r"returned h = 1 spacings; expected 0\.8\d+: that is eta, the h of a lattice; "
            r"disorder shortens the nearest distances \(h is checked first",
        ),
        (
            lambda x, eta: bias_and_scatter(x, eta, self_term=False),
            r"the j = i term m W\(0\) is missing",
        ),
        (lambda x, eta: bias_and_scatter(x, eta, rms=True), r"your scatter is the rms"),
        (
            lambda x, eta: (
                lambda h: (
                    h * x.size,
                    *(lambda e: (e.mean(), e.std()))(
                        sph.cubic_spline(x[:, None] - x[None, :], h).sum(axis=1) / x.size - 1
                    ),
                )
            )(sph.smoothing_length(x, eta)),
            r"that is with open walls",
        ),
        (
            lambda x, eta: tuple(
                100 * v if k else v for k, v in enumerate(bias_and_scatter(x, eta))
            ),
            r"that is in percent: return fractions",
        ),
        (
            lambda x, eta: (
                lambda h, r: (
                    h * x.size,
                    *(lambda e: (e.mean(), e.std()))(
                        sph.cubic_spline(r - np.floor(r), h).sum(axis=1) / x.size - 1
                    ),
                )
            )(sph.smoothing_length(x, eta), x[:, None] - x[None, :]),
            r"r - floor\(r\) puts every separation in \[0, 1\)",
        ),
        (
            lambda x, eta: bias_and_scatter(
                x, eta, h=eta * periodic_nearest(x), unit=lambda h, n: h * n
            ),
            r"that is with periodic nearest-neighbour distances",
        ),
        (
            lambda x, eta: bias_and_scatter(x, eta, unit=lambda h, n: h),
            r"returned h = 0\.00\d+ spacings; expected 0\.8\d+: that is h itself; give h in "
            r"spacings",
        ),
        (lambda x, eta: 0.1, r"must return three numbers \(h in spacings, bias, scatter\)"),
        (lambda x, eta: (1.0, "0.1", None), r"item 1 of three numbers.* returned the text '0.1'"),
    ],
)
def test_bias_and_scatter_names_the_slip(answer, message):
    with pytest.raises(CheckFailed, match=message):
        checks.check_bias_and_scatter(answer)


@pytest.mark.parametrize(
    "answer, message",
    [
        (lambda r, h: drho_dh(r, h, sign=-1.0), r"the sign is wrong"),
        (lambda r, h: drho_dh(r, h, prefactor=False), r"the derivative of the prefactor 2/\(3h\)"),
        (lambda r, h: drho_dh(r, h, chain=False), r"the term q w'\(q\) from dq/dh = -q/h"),
        (lambda r, h: drho_dh(r, h, self_term=False), r"the j = i term is missing"),
        (lambda r, h: 3 * drho_dh(r, h), r"expected -?\d.*: differentiate"),
    ],
)
def test_drho_dh_names_the_slip(answer, message):
    with pytest.raises(CheckFailed, match=message):
        checks.check_drho_dh(answer)


@pytest.mark.parametrize(
    "answer, message",
    [
        (lambda x, i, eta: adaptive_h(x, i, eta, iterate=False), r"that is the starting h"),
        (lambda x, i, eta: adaptive_h(x, i, eta, self_term=False), r"the j = i term is missing"),
        (
            lambda x, i, eta: adaptive_h(x, i, eta, sign=-1.0),
            r"found h_i = 0\.0299\d+ in \d+ steps where Newton-Raphson needs \d: f' = d rho/dh "
            r"\+ eta/h\^2 is off \(check the sign of d rho/dh\)",
        ),
        (
            lambda x, i, eta: adaptive_h(x, i, eta, start_eta_over_n=True),
            r"in 3 steps where Newton-Raphson needs 5: that is the count from h = eta/n; start "
            r"from the exercise's h, eta times the mean nearest-neighbour distance$",
        ),
        (lambda x, i, eta: (adaptive_h(x, i, eta)[0], 1), r"h_i is right, so the count is off"),
        (
            lambda x, i, eta: (adaptive_h(x, i, eta)[0], adaptive_h(x, i, eta)[1] + 5),
            r"h_i is right, so the count is off: count each update once",
        ),
        (
            lambda x, i, eta: (adaptive_h(x, i, eta)[0], 4 * adaptive_h(x, i, eta)[1] + 10),
            r"h_i is right but found slowly, so f' is off",
        ),
        (lambda x, i, eta: fixed_point_h(x, i, eta), r"the fixed-point update h <- eta/rho"),
        (lambda x, i, eta: adaptive_h(x, i, eta, steps=1), r"that is h after one Newton step"),
        (
            lambda x, i, eta: (np.array([adaptive_h(x, i, eta)[0]]), adaptive_h(x, i, eta)[1]),
            r"item 0 .* an array of shape \(1,\); return one number, not an array",
        ),
        (
            lambda x, i, eta: adaptive_h_array_start(x, i, eta),
            r"raised ValueError: .*a number that should be one float is an array of shape \(1,\)",
        ),
        (
            lambda x, i, eta: (1.1 * adaptive_h(x, i, eta)[0], 5),
            r"there rho h / eta = 1\.\d+, not 1",
        ),
        (
            lambda x, i, eta: adaptive_h(x, i, eta, guard=False),
            r"raised FloatingPointError: .*: f' = 0 at the first step here \(no Newton step "
            r"exists\): take the largest allowed step instead, to 0\.8h if f > 0",
        ),
        (
            lambda x, i, eta: adaptive_h_python_floats(x, i, eta, guard=False),
            r"raised ZeroDivisionError: float division by zero: f' = 0 at the first step here",
        ),
        (
            lambda x, i, eta: adaptive_h(x, i, eta, clamp=None),
            r"\(<9 positions>, 4, 1\) raised ValueError: h must be .*: a Newton step without "
            r"the clamp takes h below 0 here: clamp each step to \[0\.8h, 1\.2h\]",
        ),
        (
            lambda x, i, eta: adaptive_h(x, i, eta, clamp=(0.8, None)),
            r"\(<41 positions>, 40, 1\.2\) found h_i = 0\.2588\d+ in 9 steps where "
            r"Newton-Raphson needs 18: that is the count of the whole Newton step; clamp each "
            r"step to \[0\.8h, 1\.2h\]",
        ),
        (lambda x, i, eta: 0.03, r"must return two numbers, h_i > 0 and the steps made"),
        (lambda x, i, eta: (-0.03, 4), r"h_i must be > 0"),
    ],
)
def test_adaptive_h_names_the_slip(answer, message):
    with pytest.raises(CheckFailed, match=message):
        checks.check_adaptive_h(answer)


@pytest.mark.parametrize(
    "check", [checks.check_bias_and_scatter, checks.check_drho_dh, checks.check_adaptive_h]
)
def test_the_stub_gets_through(check):
    def stub(*_):
        raise NotImplementedError("Exercise: replace this line with your solution")

    with pytest.raises(NotImplementedError, match="replace this line"):
        check(stub)


def test_messages_are_one_sentence():
    with pytest.raises(CheckFailed) as caught:
        checks.check_bias_and_scatter(lambda x, eta: bias_and_scatter(x, eta, h=eta / x.size))
    message = str(caught.value)
    assert "\n" not in message and message.count(": ") <= 2


@pytest.mark.parametrize(
    ("check", "shortcut", "named"),
    [
        (
            checks.check_bias_and_scatter,
            lambda x, eta: (lambda h, e: (h * x.size, e.mean(), e.std()))(
                sph.smoothing_length(x, eta),
                sph.density(x, sph.smoothing_length(x, eta), boundary="periodic") / x.size - 1,
            ),
            "sph.density",
        ),
        (
            checks.check_adaptive_h,
            lambda x, i, eta: (float(sph.adaptive_smoothing_lengths(x, m=1.0, eta=eta).h[i]), 5),
            "sph.adaptive_smoothing_lengths",
        ),
    ],
)
def test_library_shortcuts_are_refused(check, shortcut, named):
    with pytest.raises(CheckFailed, match=rf"uses {named}.*which does the exercise for you"):
        check(shortcut)


def _seed_bias(spread):
    """A student's my_seed_bias with a chosen way of measuring the spread of the biases."""

    def my_seed_bias(make, h_n, seeds):
        biases = []
        pooled = []
        for seed in seeds:
            x = make(seed)
            error = sph.density(x, h_n / x.size, boundary="periodic") / x.size - 1
            biases.append(error.mean())
            pooled.extend(error)
        return float(np.mean(biases)), spread(np.array(biases), np.array(pooled))

    return my_seed_bias


def test_the_seed_bias_of_a_loop_passes(capsys):
    checks.check_seed_bias(_seed_bias(lambda b, p: b.std(ddof=1) / np.sqrt(b.size)))
    assert capsys.readouterr().out.startswith("Correct: your mean bias and its standard error")


@pytest.mark.parametrize(
    ("spread", "message"),
    [
        (lambda b, p: b.std() / np.sqrt(b.size), "ddof=0"),
        (lambda b, p: b.std(ddof=1), "divides it by sqrt"),
        (lambda b, p: p.std(ddof=1) / np.sqrt(p.size), "all particles pooled"),
        (lambda b, p: 100 * b.std(ddof=1) / np.sqrt(b.size), "in percent"),
        (lambda b, p: b.var(ddof=1), r"std of the per-seed biases \(ddof=1\) / sqrt\(k\)"),
    ],
    ids=["ddof 0", "the std", "pooled", "percent", "variance"],
)
def test_seed_bias_slips_are_named(spread, message):
    with pytest.raises(checks.CheckFailed, match=message):
        checks.check_seed_bias(_seed_bias(spread))
