"""report.html: one self-contained page (figures embedded as PNG data, no script, no external
file) that a browser opens from anywhere, made of titled sections of escaped text, tables and
figures."""
from __future__ import annotations

import base64
import html
import io
import json
import math
from pathlib import Path
from typing import Any, Iterable, Sequence

from .. import _io

__all__ = ["page", "section", "paragraph", "table", "figure", "preformatted", "write", "SCREEN_PX"]

SCREEN_PX = 1600  # the width of a report's figures, pixels: a screen's, not a paper column's

_STYLE = """
body { font-family: sans-serif; margin: 2em auto; max-width: 70em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: right; }
th { background: #f0f0f0; } td.text, th.text { text-align: left; }
img { max-width: 100%; } pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; }
p.note { color: #555; font-size: 0.9em; }
"""


def _text(value: Any) -> str:
    return html.escape(str(value), quote=True)


def section(title: str, *blocks: str) -> str:
    """A titled section of blocks made by table(), figure(), preformatted() or paragraph()."""
    return f"<section><h2>{_text(title)}</h2>\n" + "\n".join(blocks) + "\n</section>"


def paragraph(text: str, note: bool = False) -> str:
    return ('<p class="note">' if note else "<p>") + _text(text) + "</p>"


def _cell(value: Any, tag: str) -> str:
    numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
    opening = f"<{tag}>" if numeric else f'<{tag} class="text">'
    return opening + _text("" if value is None else value) + f"</{tag}>"


def table(rows: Iterable[Sequence[Any]], header: Sequence[str]) -> str:
    """An HTML table; cells are escaped text (numbers right-aligned, text left)."""
    head = "<tr>" + "".join(_cell(h, "th") for h in header) + "</tr>"
    body = "".join("<tr>" + "".join(_cell(v, "td") for v in row) + "</tr>\n" for row in rows)
    return f"<table>\n<thead>{head}</thead>\n<tbody>\n{body}</tbody>\n</table>"


def figure(fig: Any, alt: str) -> str:
    """A matplotlib Figure embedded as PNG data (base64), rendered SCREEN_PX wide at least: the
    figures are drawn at a paper column's size (summary.png, compare.png: 3.5 in at 200 dpi, 700
    pixels), which a lab meeting's screen would show blurred."""
    from ..plots import FIGURE_LOCK

    buffer = io.BytesIO()
    with FIGURE_LOCK:  # the one lock of every figure: matplotlib is not thread-safe
        fig.savefig(buffer, format="png", dpi=math.ceil(SCREEN_PX / fig.get_figwidth()))
    encoded = base64.b64encode(buffer.getvalue()).decode("ascii")
    return f'<figure><img alt="{_text(alt)}" src="data:image/png;base64,{encoded}"></figure>'


def preformatted(value: Any) -> str:
    """Text, or data shown as indented JSON, in a <pre> block."""
    text = value if isinstance(value, str) else json.dumps(value, indent=1, sort_keys=True)
    return f"<pre>{_text(text)}</pre>"


def page(title: str, sections: Iterable[str]) -> str:
    """The whole document: a valid HTML5 page holding ``sections``."""
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{_text(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
            f"<h1>{_text(title)}</h1>\n" + "\n".join(sections) + "\n</body>\n</html>\n")


def write(path: str | Path, document: str) -> None:
    """Writes the page atomically (a reader never sees half of it)."""
    _io.write_text(path, document)
