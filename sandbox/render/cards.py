"""Title and closing cards of the GIFs: still frames of text (a heading, paragraphs, a
table, a note, a footer), drawn at a GIF's frame size with readable text (``text.py``)."""

from __future__ import annotations

import textwrap
from dataclasses import dataclass

import numpy as np

from .canvas import new_figure
from .palette import TEXT_COLOUR
from .text import make_readable

__all__ = ["Card", "card_figure", "card_rgb"]


@dataclass(frozen=True)
class Card:
    """A still frame of text: a heading, paragraphs, an optional table (rows of cells, the
    first row its header; a row whose other cells are empty is a bold section row), a note
    under the table and a footer (the source of the numbers)."""

    heading: str
    body: str = ""
    table: tuple = ()
    note: str = ""
    footer: str = ""


def card_figure(card: Card, dpi: float = 100, size_in: tuple = (9.6, 6.0)):
    """A figure of ``size_in`` (in) showing ``card``, text made readable; lines of the body and
    note longer than the figure holds are wrapped at spaces."""
    fig = new_figure(*size_in, dpi)
    chars = int(size_in[0] * 72 * 0.9 / (11.5 * 0.53))  # DejaVu Sans: ~0.51 em per character
    fig.text(0.05, 0.93, card.heading, ha="left", va="top", fontsize=15, fontweight="bold",
             color=TEXT_COLOUR, gid="card_heading")
    y, height = 0.84, size_in[1]

    def paragraph(text: str, y: float, gid: str) -> float:
        text = "\n".join(textwrap.fill(line, chars) if line else "" for line in text.splitlines())
        fig.text(0.05, y, text, ha="left", va="top", fontsize=11.5, color=TEXT_COLOUR,
                 linespacing=1.45, gid=gid)
        return y - (text.count("\n") + 1) * 11.5 * 1.45 / 72 / height - 0.04

    if card.body:
        y = paragraph(card.body, y, "card_body")
    if card.table:
        xs = [0.05, 0.50, 0.74, 0.90][:len(card.table[0])]
        for r, row in enumerate(card.table):
            section = r == 0 or not any(str(cell) for cell in row[1:])
            for c, cell in enumerate(row):
                fig.text(xs[c], y, str(cell), ha="left", va="top", fontsize=11,
                         fontweight="bold" if section else "normal", color=TEXT_COLOUR,
                         gid=f"cell{r}_{c}")
            y -= 11 * 1.5 / 72 / height + (0.012 if r == 0 else 0.0)
        y -= 0.04
    if card.note:
        paragraph(card.note, y, "card_note")
    if card.footer:
        fig.text(0.05, 0.04, card.footer, ha="left", va="bottom", fontsize=9.5,
                 color=TEXT_COLOUR, linespacing=1.4, gid="card_footer")
    make_readable(fig)
    return fig


def _rgb(fig) -> np.ndarray:
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def card_rgb(card: Card, size_in: tuple, dpi: float) -> np.ndarray:
    """(H, W, 3) uint8 picture of ``card`` at ``size_in`` (in) and ``dpi``."""
    fig = card_figure(card, dpi, size_in)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
