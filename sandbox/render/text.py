"""The text-size rule of every GIF: each digit and capital at least MIN_TEXT_PX pixels high.

A glyph's height in pixels is its font size in points x dpi / 72 (the em, in px) times the
share of the em a digit or capital fills: DIGIT_HEIGHT_EM = 0.729 for DejaVu Sans and DejaVu
Sans Mono, matplotlib's fonts here (a test renders digits at the smallest allowed size and
counts their ink rows). So at dpi 100 the smallest font is 8.89 pt; at dpi 70 it would be
12.7 pt, more than the layouts hold.

Every GIF writer calls ``make_readable``, which raises each text of its figure below the
size that meets the rule at GIF_DPI = 100 to that size (tick labels included); committed GIFs
are drawn at dpi >= GIF_DPI (the gif command's default), so their digits are at least 9 px
high. A GIF drawn smaller (a preview at dpi 30 in a test) shrinks with its text, layout intact.
``smallest_text_px`` measures a figure's smallest text at its own dpi, for the tests.
"""

from __future__ import annotations

from matplotlib.figure import Figure
from matplotlib.text import Text

__all__ = ["MIN_TEXT_PX", "GIF_DPI", "DIGIT_HEIGHT_EM", "glyph_px", "min_fontsize_pt", "make_readable",
           "smallest_text_px"]

MIN_TEXT_PX = 9.0  # px, the height of a digit or capital in a committed GIF, at least
GIF_DPI = 100.0  # the lowest dpi of a committed GIF (the gif command's default)
DIGIT_HEIGHT_EM = 0.729  # digit (and capital) height / em of DejaVu Sans (Mono)


def glyph_px(fontsize_pt: float, dpi: float) -> float:
    """px, the height of a digit drawn at ``fontsize_pt`` points in a figure of ``dpi``."""
    return float(fontsize_pt) * float(dpi) / 72.0 * DIGIT_HEIGHT_EM


def min_fontsize_pt(dpi: float, min_px: float = MIN_TEXT_PX) -> float:
    """pt, the smallest font whose digits are ``min_px`` pixels high at ``dpi`` (rounded up to
    0.01 pt)."""
    return -(-round(min_px * 72.0 / (float(dpi) * DIGIT_HEIGHT_EM) * 1e6) // 10_000) / 100


def _texts(fig: Figure) -> list[Text]:
    """The figure's texts that show something (tick labels are made when it is drawn)."""
    return [t for t in fig.findobj(Text) if t.get_text().strip() and t.get_visible()]


def make_readable(fig: Figure, dpi: float = GIF_DPI, min_px: float = MIN_TEXT_PX) -> Figure:
    """Raise every text of ``fig`` whose digits would be less than ``min_px`` high at ``dpi``
    to the smallest size that meets it; larger texts are left as they are. At a figure dpi of
    at least ``dpi`` every digit is then at least ``min_px`` high."""
    size = min_fontsize_pt(dpi, min_px)
    for ax in fig.axes:  # tick labels: also the ones made later, when the figure is drawn
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            current = [t.get_fontsize() for t in axis.get_ticklabels()]
            ax.tick_params(axis=name, which="both", labelsize=max([size] + current))
    for text in fig.findobj(Text):
        if text.get_fontsize() < size:
            text.set_fontsize(size)
    return fig


def smallest_text_px(fig: Figure) -> tuple[float, str]:
    """(px, text): the digit height of the smallest text that ``fig`` shows, at its dpi, and
    that text. Draws the figure first (so tick labels exist)."""
    fig.canvas.draw()
    texts = _texts(fig)
    if not texts:
        return float("inf"), ""
    smallest = min(texts, key=lambda t: t.get_fontsize())
    return glyph_px(smallest.get_fontsize(), fig.dpi), smallest.get_text()
