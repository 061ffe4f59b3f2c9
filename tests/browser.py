"""Open a local HTML page in headless Debian chromium (via Playwright) and report what it shows."""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium")
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="Debian chromium not installed")

_CANVASES = """() => Array.from(document.querySelectorAll('canvas')).map(c => {
  const gl = c.getContext('webgl2') || c.getContext('webgl');
  return {width: c.width, height: c.height, webgl: gl !== null};
})"""

_IMAGES = """() => Array.from(document.images).map(i => ({
  complete: i.complete, width: i.naturalWidth, height: i.naturalHeight, alt: i.alt
}))"""


@dataclass
class Rendered:
    """What the page did: JavaScript errors, canvases, images, and a screenshot (H, W, 3) in [0, 1]."""

    errors: list[str] = field(default_factory=list)
    canvases: list[dict] = field(default_factory=list)
    frame_canvases: list[dict] = field(default_factory=list)
    images: list[dict] = field(default_factory=list)
    screenshot: np.ndarray | None = None


def render(
    page: Path, shot: Path, size=(640, 480), settle_ms: int = 2500, full_page: bool = False
) -> Rendered:
    """Load ``page`` from file, wait ``settle_ms``, collect errors and elements, screenshot to ``shot``."""
    import matplotlib.image as mpimg
    from playwright.sync_api import sync_playwright

    out = Rendered()
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"],
        )
        try:
            tab = browser.new_page(viewport={"width": size[0], "height": size[1]})
            tab.on("pageerror", lambda error: out.errors.append(f"pageerror: {error}"))
            tab.on(
                "console", lambda m: out.errors.append(f"console: {m.text}") if m.type == "error" else None
            )
            tab.goto(Path(page).resolve().as_uri())
            tab.wait_for_timeout(settle_ms)
            out.canvases = tab.evaluate(_CANVASES)
            out.images = tab.evaluate(_IMAGES)
            for frame in tab.frames[1:]:
                out.frame_canvases += frame.evaluate(_CANVASES)
            tab.screenshot(path=str(shot), full_page=full_page)
        finally:
            browser.close()
    out.screenshot = mpimg.imread(shot)[..., :3]
    return out
