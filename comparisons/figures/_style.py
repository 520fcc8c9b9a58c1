"""One matplotlib style for every figure of the toolkit (report, gallery, ``compare``).

The style is applied as a context (:func:`figure_style`) rather than globally, so
importing :mod:`comparisons.figures` never changes a user's matplotlib settings.
Colours are named after what they show, so the same model has the same colour
on every page of the report.

Only :func:`figure_style` imports matplotlib (inside the function).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

__all__ = [
    "COLORS",
    "MODEL_LABELS",
    "RC",
    "PAGE_A4",
    "FIG_WIDE",
    "FIG_SQUARE",
    "FIELD_CMAP",
    "figure_style",
    "model_color",
]

#: Colour of each thing drawn (colour-blind safe, Okabe-Ito palette).
COLORS: dict[str, str] = {
    "discrete": "#000000",
    "fni": "#0072B2",
    "sni": "#D55E00",
    "cauchy": "#0072B2",
    "second_gradient": "#D55E00",
    "homogenized": "#009E73",
    "leader": "#CC0000",
    "broken": "#CC0000",
    "hull": "#E69F00",
    "defect": "#CC0000",
    "fit": "#CC79A7",
    "reference": "#9A9A9A",
    "event": "#CC0000",
}

#: The one colour map of |u| for FE fields and shaded lattices alike.
FIELD_CMAP = "viridis"

#: Names of the continuum models as printed in legends and tables.
MODEL_LABELS: dict[str, str] = {
    "cauchy": "Cauchy",
    "second_gradient": "second gradient",
    "homogenized": "homogenized",
    "discrete": "discrete",
}

#: Page and figure sizes in inches.
PAGE_A4 = (8.27, 11.69)
FIG_WIDE = (8.0, 4.2)
FIG_SQUARE = (5.0, 4.4)

#: The rc parameters of the style: vector output with embedded TrueType fonts.
RC: dict[str, object] = {
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "figure.constrained_layout.use": True,
    "font.family": "DejaVu Sans",
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.labelsize": 9.0,
    "axes.linewidth": 0.8,
    "axes.grid": False,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.fontsize": 8.0,
    "legend.frameon": False,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "xtick.direction": "out",
    "ytick.direction": "out",
    "lines.linewidth": 1.3,
    "lines.markersize": 3.0,
    "image.cmap": FIELD_CMAP,
    "pdf.fonttype": 42,
    "ps.fonttype": 42,
    "savefig.bbox": None,
}


def model_color(name: str) -> str:
    """Colour of a model or lattice kind (``cauchy``, ``fni``, ...); grey if unknown."""
    return COLORS.get(name, COLORS["reference"])


@contextlib.contextmanager
def figure_style() -> Iterator[None]:
    """Context in which figures are drawn *and saved* with the toolkit's style.

    Some parameters (``pdf.fonttype``) are read when a figure is saved, so save
    inside the context too. The figure functions of :mod:`comparisons.figures`
    build :class:`matplotlib.figure.Figure` objects directly (no pyplot, no GUI
    backend, no global figure registry).

    Examples
    --------
    >>> with figure_style():
    ...     fig = energy_figure({"run": (t, E)})
    """
    import matplotlib

    with matplotlib.rc_context(RC):
        yield
