"""Alternative text for figures, made from the figure itself: titles, axis labels, legends.

:func:`describe_figure` writes one sentence that says what a matplotlib figure shows. The
report build (:mod:`sph_lib.course.reports`) starts each kernel with :func:`install`, which makes
every PNG of a figure carry that sentence as its ``alt`` (display metadata ``image/png.alt``),
so every lesson, new ones included, gets real alternative text with no work; a lesson that
wants its own words gives the cell a ``caption`` in its metadata (it wins). The slider
explorers and the precomputed players describe their figure the same way.
"""

from __future__ import annotations

import re
from typing import Any

__all__ = ["describe_figure", "install", "plain_text"]

_GREEK = {
    "alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "Delta": "Δ", "epsilon": "ε",
    "varepsilon": "ε", "eta": "η", "theta": "θ", "kappa": "κ", "lambda": "λ", "mu": "μ",
    "nu": "ν", "xi": "ξ", "pi": "π", "rho": "ρ", "sigma": "σ", "tau": "τ", "phi": "φ",
    "chi": "χ", "psi": "ψ", "omega": "ω", "Sigma": "Σ", "Omega": "Ω", "nabla": "∇",
    "partial": "∂", "langle": "⟨", "rangle": "⟩", "approx": "≈", "leq": "≤", "le": "≤",
    "geq": "≥", "ge": "≥", "times": "×", "cdot": "·", "pm": "±", "infty": "∞", "sum": "Σ",
    "propto": "∝", "to": "→", "ell": "ℓ",
}  # fmt: skip
_MAX_LEGEND = 6


def plain_text(label: str) -> str:
    """A matplotlib label (mathtext included) as plain text for a screen reader.

    Parameters
    ----------
    label : str
        A title, axis label or legend entry, e.g. ``r"$\\rho_i / n$"``.

    Returns
    -------
    str
        The same words without TeX: ``"ρ_i / n"``.

    Examples
    --------
    >>> plain_text(r"edge density $\\rho_0 / n$ against $\\eta$")
    'edge density ρ_0 / n against η'
    """

    def command(match: re.Match[str]) -> str:
        return _GREEK.get(match.group(1), match.group(1))

    text = label.replace("$", "")
    text = re.sub(r"\\(?:mathrm|mathit|mathbf|text|operatorname)\{([^{}]*)\}", r"\1", text)
    text = re.sub(r"\\frac\{([^{}]*)\}\{([^{}]*)\}", r"(\1)/(\2)", text)
    text = re.sub(r"\\([A-Za-z]+)", command, text)
    text = re.sub(r"\\[,;:! ]", " ", text)
    text = re.sub(r"([_^])\{([^{}]*)\}", r"\1\2", text)
    text = text.replace("{", "").replace("}", "").replace("\\", "")
    return re.sub(r"\s+", " ", text).strip()


def _axes_phrase(ax: Any) -> str:
    title = next((t for t in (ax.get_title(loc) for loc in ("center", "left", "right")) if t), "")
    x, y = plain_text(ax.get_xlabel()), plain_text(ax.get_ylabel())
    phrase = f"“{plain_text(title)}”" if title else "a plot"
    if x and y:
        phrase += f", {y} against {x}"
    elif x:
        phrase += f", with x-axis {x}"
    elif y:
        phrase += f", with y-axis {y}"
    legend = ax.get_legend()
    labels = [plain_text(t.get_text()) for t in legend.get_texts()] if legend else []
    labels = [label for label in labels if label]
    if labels:
        shown = ", ".join(labels[:_MAX_LEGEND])
        more = len(labels) - _MAX_LEGEND
        phrase += f" ({shown}{f' and {more} more' if more > 0 else ''})"
    return phrase


def describe_figure(figure: Any) -> str:
    """One sentence saying what a figure shows, from its titles, axis labels and legends.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure.

    Returns
    -------
    str
        For example ``'Figure: “Density of 100 particles”, ρ against x (η = 0.7, η = 1.2).'``;
        several axes are listed as panels, in the order they were made.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> fig = Figure()
    >>> ax = fig.add_subplot()
    >>> _ = ax.set(title="The kernel", xlabel="$q = r/h$", ylabel="$w(q)$")
    >>> describe_figure(fig)
    'Figure: “The kernel”, w(q) against q = r/h.'
    """
    axes = [
        ax
        for ax in figure.axes
        if ax.get_visible() and ax.get_label() != "<colorbar>" and ax.axison
    ]
    suptitle = figure.get_suptitle() if hasattr(figure, "get_suptitle") else ""
    head = f"Figure “{plain_text(suptitle)}”" if suptitle else "Figure"
    phrases = [_axes_phrase(ax) for ax in axes]
    if not phrases:
        return f"{head}."
    if len(phrases) == 1:
        return f"{head}: {phrases[0]}."
    return f"{head} with {len(phrases)} panels: " + "; ".join(phrases) + "."


def install(shell: Any = None) -> None:
    """Make the kernel's PNG of every matplotlib figure carry :func:`describe_figure` as alt.

    Run at kernel start by the report build (``--IPKernelApp.exec_lines``). It wraps the PNG
    formatter that the inline backend registers for figures, and wraps it again before a cell
    runs and after it if a cell replaced it (the backend's first use, ``%config InlineBackend``).

    Parameters
    ----------
    shell : IPython.core.interactiveshell.InteractiveShell, optional
        The shell; the running one by default.
    """
    from IPython import get_ipython
    from matplotlib.figure import Figure

    shell = get_ipython() if shell is None else shell
    if shell is None:
        return
    import matplotlib
    import matplotlib.pyplot as plt

    plt.switch_backend(matplotlib.get_backend())  # the inline backend registers its formatter

    formatter = shell.display_formatter.formatters["image/png"]

    def wrap() -> None:
        try:
            current = formatter.lookup_by_type(Figure)
        except KeyError:
            return
        if getattr(current, "describes_figures", False):
            return

        def png_with_alt(figure: Any, *args: Any, **kwargs: Any) -> Any:
            result = current(figure, *args, **kwargs)
            if result is None:
                return None
            data, metadata = result if isinstance(result, tuple) else (result, {})
            return data, {**(metadata or {}), "alt": describe_figure(figure)}

        png_with_alt.describes_figures = True  # type: ignore[attr-defined]
        formatter.for_type(Figure, png_with_alt)

    wrap()
    # the inline backend registers its formatter (and its post_execute flush of the figures)
    # when a cell first uses it: wrap before each cell, and after it, ahead of that flush
    shell.events.register("pre_execute", wrap)
    shell.events.register("post_execute", wrap)
