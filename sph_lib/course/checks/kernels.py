"""The checks of lesson 09 (other kernels)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ...kernels import M4, get_kernel
from .engine import (
    CheckFailed,
    _as_float_array,
    _call,
    _close,
    _compare,
    _number,
    _passed,
    _refuse_shortcuts,
)
from .kernel import _TRIAL_SIGMA, _trial_shape

__all__ = ["check_kernel_shape", "check_matched_eta"]


def check_kernel_shape(my_shape: Callable[[Any], Any], kernel: str) -> None:
    """Check ``my_shape(q)`` against the dimensionless shape w(q) of a library kernel.

    Tolerance 1e-9 relative (1e-12 absolute), the worst point reported. The library's kernel
    objects (``sph.M6.shape``, ``sph.KERNELS["M6"]``, ``sph.get_kernel``) are refused.

    Parameters
    ----------
    my_shape : callable
        The student's w(q) for a numpy array of q >= 0.
    kernel : str
        The kernel's name, for example ``"M6"``.

    Raises
    ------
    CheckFailed
        At the worst q where it differs.
    """
    _refuse_shortcuts(my_shape, ("kernels.*",), "write the truncated powers yourself")
    reference = get_kernel(kernel)
    q = np.linspace(0.0, reference.support + 1.0, 701)
    call = f"{my_shape.__name__}(q)"
    got = _as_float_array(my_shape, _call(my_shape, q.copy(), shown="q"), call, shape=q.shape)
    _compare(call, got, reference.shape(q), q, "q")
    _passed(
        f"your shape matches {reference.name}'s w(q) at {q.size} points, "
        f"0 <= q <= {reference.support + 1:g}."
    )


def _trial_kernel() -> Any:
    """A made-up kernel, w = (1 - q/1.7)^2 for q < 1.7, that no table lists (1D only)."""
    from ...kernels import Kernel

    return Kernel(
        name="Trial",
        description="a made-up kernel of the check, (1 - q/1.7)^2",
        support=1.7,
        normalisation_by_dim={1: _TRIAL_SIGMA[1]},
        normalisation_text={1: "3/3.4"},
        shape=_trial_shape,
        shape_derivative=lambda q: np.where(np.asarray(q) < 1.7, -2 / 1.7 * (1 - q / 1.7), 0.0),
    )


def check_matched_eta(my_matched_eta: Callable[[str, float], Any]) -> None:
    """Check ``my_matched_eta(kernel, eta)``: the eta with the same kernel width as M4 at eta.

    Five library kernels and etas, then a made-up kernel "Trial", w = (1 - q/1.7)^2, at
    eta = 1.37: while the check runs it is in ``sph.KERNELS`` (and ``sph.get_kernel``), so a
    function that computes the widths from the kernel passes and typed-in numbers do not.
    Tolerance 1e-3 relative; one float. ``sph.matched_eta`` and ``sph.kernel_width`` are
    refused; the kernels (``sph.KERNELS[name]``, its shape, support and normalisation) are
    allowed.

    Parameters
    ----------
    my_matched_eta : callable
        The student's function of a kernel name and M4's eta.

    Raises
    ------
    CheckFailed
        At the first case off by more than 1e-3 relative, naming the support ratio, the
        normalisation counted twice or left out, and typed-in numbers.
    """
    from ...kernels import KERNELS, kernel_width

    _refuse_shortcuts(
        my_matched_eta,
        ("kernels.matched_eta", "kernels.kernel_width"),
        "compute the two widths from the kernels' shapes yourself",
        ("sph.KERNELS[name] and sph.M4: .shape, .support, .normalisation(1)",),
    )
    trial = _trial_kernel()
    cases = [("M5", 1.2), ("M6", 1.2), ("WendlandC2", 1.2), ("Gaussian", 1.2), ("M6", 2.0)]
    cases += [("Trial", 1.37)]
    for name, eta in cases:
        kernel = trial if name == "Trial" else get_kernel(name)
        call = f"{my_matched_eta.__name__}({name!r}, {eta:g})"
        KERNELS["Trial"] = trial
        try:
            result = _call(my_matched_eta, name, eta, shown=f"{name!r}, {eta:g}")
        except CheckFailed as error:
            if name == "Trial":
                raise CheckFailed(
                    f"{error}: the check also passes a made-up kernel, 'Trial', that no table "
                    "lists (it is in sph.KERNELS while the check runs): compute the widths from "
                    "the kernel's shape"
                ) from None
            raise
        finally:
            del KERNELS["Trial"]
        got = _number(result, call, "one number, the matched eta")
        expected = eta * kernel_width(M4) / kernel_width(kernel)
        if _close(got, expected, rel_tol=1e-3):
            continue
        s4, sk = M4.normalisation(1), kernel.normalisation(1)
        ratio = kernel_width(M4) / kernel_width(kernel)
        slips = {
            "that is the ratio of the supports, eta R_M4 / R (for the B-splines also the ratio "
            "of the variances): match the widths, the standard deviations, the square root of "
            "the second moment": eta * M4.support / kernel.support,
            "the normalisation is counted twice: kernel(q, 1.0) already holds sigma / h, so do "
            "not multiply by normalisation(1) again": eta * ratio * math.sqrt(s4 / sk),
            "the normalisation sigma_1 is missing from the second moment": eta
            * ratio
            * math.sqrt(sk / s4),
            "that is the ratio of the variances: the width is the square root of the second "
            "moment": eta * ratio**2,
        }
        hint = next((f": {why}" for why, v in slips.items() if _close(got, v, rel_tol=1e-3)), "")
        if not hint and name == "Trial":
            hint = (
                ": 'Trial' is a made-up kernel no table lists; compute both widths from the "
                "kernels' shapes"
            )
        raise CheckFailed(
            f"{call} returned {got:.6g}; expected {expected:.6g} (eta times M4's width over "
            f"{name}'s width){hint}"
        )
    _passed(
        f"your matched eta is right for {len({c[0] for c in cases})} kernels and etas, to 1e-3."
    )
