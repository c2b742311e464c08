"""Checks of the figures visp-active draws, for any test of one (summary.png, compare.png): the
texts drawn outside the figure, over one another, or too small to read in print."""
from __future__ import annotations

from unittest import mock


def drawn_texts(fig) -> list:
    """(text, its extent in pixels, its font size) of every text the figure draws: only the texts
    drawn count (a locator's ticks beyond the view are artists that are never drawn)."""
    from matplotlib.text import Text

    drawn, draw = [], Text.draw

    def recording(text, renderer):
        draw(text, renderer)
        if text.get_visible() and text.get_text().strip():
            drawn.append((text.get_text(), text.get_window_extent(renderer), text.get_fontsize()))

    with mock.patch.object(Text, "draw", recording):
        fig.canvas.draw()
    assert drawn, "the figure draws its texts"
    return drawn


def clipped_text(fig) -> list[str]:
    """The texts a figure draws (even in part) outside itself: [] when none is clipped."""
    box = fig.bbox
    # a pixel of slack: extents are rounded to whole pixels
    return [t for t, e, _ in drawn_texts(fig)
            if e.x0 < box.x0 - 1 or e.y0 < box.y0 - 1 or e.x1 > box.x1 + 1 or e.y1 > box.y1 + 1]


def overlapping_text(fig) -> list[tuple[str, str]]:
    """The pairs of texts the figure draws over one another (by more than half a pixel)."""
    drawn = [(t, e.padded(-0.5)) for t, e, _ in drawn_texts(fig)]
    return [(a, b) for j, (a, ea) in enumerate(drawn) for b, eb in drawn[j + 1:] if ea.overlaps(eb)]


def small_text(fig, printed_in: float = 3.5, least_pt: float = 7.0) -> list[str]:
    """The texts smaller than ``least_pt`` when the figure is printed ``printed_in`` wide (one
    column of a two-column paper: 3.5 in)."""
    scale = printed_in / fig.get_figwidth()
    return [t for t, _, size in drawn_texts(fig) if size * scale < least_pt]
