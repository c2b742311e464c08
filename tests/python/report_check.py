"""Checks of a report.html that visp-active writes (summarize; compare), for any test that makes
one: check_report(path) parses it strictly; open_in_browser(path, tmp) opens it in Debian's
chromium, headless, and returns the page as the browser read it and a screenshot of it.

chromium is installed by `make test` (apt-get install --no-install-recommends chromium: 9
packages, 113 MB downloaded, 354 MiB installed, 10 s on the project's machine), which sets
VISP_ACTIVE_REQUIRE_BROWSER=1 so that a missing browser fails there; elsewhere the browser
check is skipped and the strict parse still runs.
"""
from __future__ import annotations

import base64
import io
import os
import shutil
import subprocess
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}
BROWSER_TIMEOUT_S = 120  # chromium starts in about 1 s; this only stops a hung browser


@dataclass
class Page:
    """What a report holds: its title, its sections' titles, its tables (rows of cell texts, the
    header first) and its images (decoded, RGBA arrays)."""
    title: str = ""
    sections: list[str] = field(default_factory=list)
    tables: list[list[list[str]]] = field(default_factory=list)
    images: list[np.ndarray] = field(default_factory=list)
    sources: list[str] = field(default_factory=list)  #: every src and href


class _Strict(HTMLParser):
    """Every element closed in order (void ones excepted), and what Page collects."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack: list[str] = []
        self.errors: list[str] = []
        self.page = Page()
        self.text: list[str] | None = None
        self.doctype = False

    def handle_decl(self, decl):
        self.doctype |= decl.lower() == "doctype html"

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        for name in ("src", "href"):
            if name in attrs:
                self.page.sources.append(attrs[name])
        if tag == "table":
            self.page.tables.append([])
        elif tag == "tr" and self.page.tables:
            self.page.tables[-1].append([])
        elif tag in ("td", "th", "h2", "title"):
            self.text = []
        elif tag == "img":
            src = attrs.get("src", "")
            if not src.startswith("data:image/png;base64,"):
                self.errors.append(f"an image not embedded as PNG data: {src[:60]!r}")
            else:
                from PIL import Image

                image = Image.open(io.BytesIO(base64.b64decode(src.split(",", 1)[1], validate=True)))
                image.load()  # decodes every pixel: a damaged PNG raises here
                if image.format != "PNG":
                    self.errors.append(f"an image that is {image.format}, not PNG")
                self.page.images.append(np.asarray(image.convert("RGBA")))
        if tag not in VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in VOID:
            self.stack.pop()

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1] if self.stack else 'nothing'}")
            return
        self.stack.pop()
        if tag in ("td", "th") and self.text is not None and self.page.tables and self.page.tables[-1]:
            self.page.tables[-1][-1].append("".join(self.text).strip())
        elif tag == "h2" and self.text is not None:
            self.page.sections.append("".join(self.text).strip())
        elif tag == "title" and self.text is not None:
            self.page.title = "".join(self.text).strip()
        if tag in ("td", "th", "h2", "title"):
            self.text = None

    def handle_data(self, data):
        if self.text is not None:
            self.text.append(data)


def parse(html: str, strict: bool = True) -> Page:
    parser = _Strict()
    parser.feed(html)
    parser.close()
    if strict:
        assert parser.doctype, "no <!DOCTYPE html>"
        assert not parser.errors, parser.errors
        assert not parser.stack, f"unclosed: {parser.stack}"
    return parser.page


def check_report(path: str | Path) -> Page:
    """A report.html as visp-active promises it: UTF-8, an HTML5 page whose elements are all
    closed in order, no script, nothing it loads from elsewhere (every image embedded PNG data
    that decodes); returns what it holds."""
    text = Path(path).read_bytes().decode("utf-8")
    assert '<meta charset="utf-8">' in text
    assert "<script" not in text.lower()
    page = parse(text)
    assert all(s.startswith("data:image/png;base64,") for s in page.sources), "the page loads something from elsewhere"
    return page


def browser() -> str | None:
    """chromium's path, or None (pytest.fail where `make test` asked for it)."""
    found = shutil.which("chromium")
    if found is None and os.environ.get("VISP_ACTIVE_REQUIRE_BROWSER") == "1":
        pytest.fail("chromium is not installed, and VISP_ACTIVE_REQUIRE_BROWSER=1 (make test installs it)")
    return found


def open_in_browser(path: str | Path, tmp: Path, height: int = 12000) -> tuple[Page, np.ndarray]:
    """The page as chromium, headless, builds it from ``path`` (its DOM, parsed) and a screenshot
    1280 pixels wide and ``height`` tall (RGBA array). Skips without chromium."""
    chromium = browser()
    if chromium is None:
        pytest.skip("chromium is not installed (make test installs it)")
    url = Path(path).resolve().as_uri()
    # --no-sandbox: its sandbox cannot start as root (CI containers); the page holds no script
    base = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--no-first-run",
            f"--user-data-dir={tmp / 'chromium-profile'}"]
    dom = subprocess.run(base + ["--dump-dom", url], capture_output=True, text=True, timeout=BROWSER_TIMEOUT_S,
                         check=True).stdout
    shot = tmp / "screenshot.png"
    subprocess.run(base + [f"--screenshot={shot}", f"--window-size=1280,{height}", url], capture_output=True,
                   timeout=BROWSER_TIMEOUT_S, check=True)
    from PIL import Image

    return parse(dom, strict=False), np.asarray(Image.open(shot).convert("RGBA"))


def shows(screenshot: np.ndarray, image: np.ndarray, least: int = 100) -> bool:
    """Whether the screenshot shows the image: its most frequent saturated colour (a line, a bar;
    not the white, grey and black of a page) is in the screenshot, within 8 levels, at ``least``
    pixels."""
    rgb = image[..., :3].reshape(-1, 3).astype(int)
    saturated = rgb[(rgb.max(axis=1) - rgb.min(axis=1)) > 100]
    assert saturated.size, "the image has no saturated colour to look for"
    colours, counts = np.unique(saturated, axis=0, return_counts=True)
    colour = colours[np.argmax(counts)]
    found = np.all(np.abs(screenshot[..., :3].astype(int) - colour) <= 8, axis=-1)
    return int(found.sum()) >= least
