"""The figure plumbing of the reports: the style (:func:`setup`), the numbered figures with
captions and alt text (:func:`figure`, :func:`figure_html`, :func:`describe_figure`), and the
shared colours. Figures are PNG at modest dpi, so each HTML report stays well under 5 MB."""
from __future__ import annotations

import base64
import html as _html
import io

import numpy as np
import pandas as pd

from ..paper import MODEL_LABELS


#: colours of the two classes (non-interacting, interacting) and of the paper's values
C_NEG, C_POS, C_PAPER, C_CHANCE = "#4477aa", "#ee6677", "#222222", "#888888"
LABEL_NAMES = {0: "does not interact", 1: "interacts"}
FIG_DPI = 80
#: colour-blind-safe colours (Okabe-Ito)
OKABE_ITO = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442",
             "#000000")
#: readable axis labels of the metrics
METRIC_LABELS = {"pooled_auroc": "AUROC, all samples pooled",
                 "average_precision": "average precision",
                 "mean_bin_auroc": "mean AUROC within the distance bins",
                 "bin_auroc": "AUROC within the bin", "sequence_auroc": "sequence AUROC"}


def model_label(m: str) -> str:
    """The paper's name of model ``m`` (e.g. ``lstm`` -> LSTM)."""
    return MODEL_LABELS.get(m, m)




def setup() -> None:
    """Plot style for the reports: PNG output, modest dpi, readable fonts."""
    import matplotlib as mpl

    mpl.rcParams.update({"figure.dpi": FIG_DPI, "savefig.dpi": FIG_DPI,
                         "figure.figsize": (8.0, 4.0), "axes.grid": True, "grid.alpha": 0.3,
                         "axes.spines.top": False, "axes.spines.right": False,
                         "font.size": 10, "legend.frameon": False})
    pd.set_option("display.max_colwidth", None)     # tables show whole values, never "..."
    try:
        from matplotlib_inline.backend_inline import set_matplotlib_formats

        set_matplotlib_formats("png")
    except Exception:  # pragma: no cover - outside IPython
        pass


def load_pyplot():
    import matplotlib.pyplot as plt

    return plt


def note_figure(text: str, size=(8.0, 1.2)):
    plt = load_pyplot()
    fig, ax = plt.subplots(figsize=size)
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True, fontsize=11)
    return fig


def _rng(seed=0):
    return np.random.default_rng(seed)


# ------------------------------------------------------------------------------------------
# numbered figures with captions and alt text (every figure of the reports goes through here)
# ------------------------------------------------------------------------------------------
#: caption -> figure number, per kernel: a notebook numbers its figures 1, 2, ... in order,
#: and re-running a cell (JupyterLab) keeps its figure's number
_FIGURE_NUMBERS: dict[str, int] = {}
#: an axes with more panels than this is described as a grid (rows, columns) in the alt text
_ALT_MAX_PANELS = 6


def _axis_text(ax) -> str:
    parts = []
    title = ax.get_title() or ax.get_title(loc="left")
    if title:
        parts.append(f"'{title}'")
    for name, label, lim in (("x", ax.get_xlabel(), ax.get_xlim()),
                             ("y", ax.get_ylabel(), ax.get_ylim())):
        if label:
            parts.append(f"{name} axis '{label}' from {lim[0]:.3g} to {lim[1]:.3g}")
    leg = ax.get_legend()
    labels = [t.get_text() for t in leg.get_texts()] if leg is not None else []
    if labels:
        parts.append("legend: " + "; ".join(labels))
    return ", ".join(parts)


def describe_figure(fig) -> str:
    """A plain-text description of a matplotlib figure for its alt text: its title, each
    panel's title, axis labels with their ranges and legend entries (a grid of many panels is
    described by its row and column titles). Read from the figure itself, so it is true of what
    is drawn."""
    axes = [a for a in fig.get_axes() if a.get_visible() and a.axison]
    sup = fig._suptitle.get_text() if getattr(fig, "_suptitle", None) is not None else ""
    legends = [t.get_text() for lg in getattr(fig, "legends", []) for t in lg.get_texts()]
    out = [f"Chart: {sup}." if sup else "Chart."]
    if not axes:
        texts = [t.get_text() for a in fig.get_axes() for t in a.texts if t.get_text()]
        return " ".join(out + texts)
    if len(axes) > _ALT_MAX_PANELS:
        rows = list(dict.fromkeys(a.get_ylabel().replace("\n", " ") for a in axes
                                  if a.get_ylabel()))
        cols = list(dict.fromkeys(a.get_title() for a in axes if a.get_title()))
        y0 = axes[0].get_ylim()
        out.append(f"A grid of {len(axes)} panels; rows: {', '.join(rows) or '-'}; columns: "
                   f"{', '.join(cols) or '-'}; y from {y0[0]:.3g} to {y0[1]:.3g}.")
    else:
        out.append(f"{len(axes)} panel{'s' if len(axes) > 1 else ''}.")
        for i, ax in enumerate(axes, 1):
            txt = _axis_text(ax)
            if txt:
                out.append(f"Panel {i}: {txt}." if len(axes) > 1 else f"{txt[0].upper()}{txt[1:]}.")
    if legends:
        out.append("Legend: " + "; ".join(legends) + ".")
    return " ".join(out)


def figure_html(fig, caption: str, number: int, alt: str | None = None) -> str:
    """``fig`` as a self-contained HTML ``<figure>``: the PNG embedded as base64 (no external
    URL), ``alt`` text (``alt``, else the caption and :func:`describe_figure`) and the caption
    line "Figure N. caption"."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=FIG_DPI, bbox_inches="tight")
    b64 = base64.b64encode(buf.getvalue()).decode("ascii")
    alt_text = alt if alt else f"Figure {number}. {caption} {describe_figure(fig)}"
    alt_attr = _html.escape(alt_text, quote=False).replace('"', "&quot;")
    return (f'<figure class="intent-figure" id="figure-{number}" style="margin:0.5em 0 1em 0">'
            f'<img src="data:image/png;base64,{b64}" alt="{alt_attr}"'
            f' style="max-width:100%">'
            f'<figcaption><b>Figure {number}.</b> {_html.escape(caption)}</figcaption></figure>')


def figure(fig, caption: str, alt: str | None = None) -> None:
    """Show ``fig`` in the notebook as a numbered figure: the PNG with real alt text (``alt``,
    else the caption plus a description read from the figure) and the line
    "Figure N. caption" under it; numbers count up per notebook (kernel) in the order the
    captions first appear. The figure is closed so the inline backend does not show it a second
    time. ``fig=None`` (a section without its data) shows nothing. Returns None."""
    if fig is None:
        return None
    n = _FIGURE_NUMBERS.setdefault(caption, len(_FIGURE_NUMBERS) + 1)
    html_ = figure_html(fig, caption, n, alt)
    load_pyplot().close(fig)
    try:
        from IPython.display import display

        display({"text/html": html_, "text/plain": f"Figure {n}. {caption}"}, raw=True)
    except ImportError:  # pragma: no cover - outside IPython
        print(f"Figure {n}. {caption}")
    return None
