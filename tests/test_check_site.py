"""tools/check_site.py, the browser check of the documentation site, finds what it claims to
find: a JavaScript error in a page, a broken link, a broken anchor, an empty image, equations
that MathJax did not typeset, and passes a clean site (checked on a small site made here; the
real site is checked by `make docs`, which CI runs)."""

from __future__ import annotations

import base64
import importlib.util
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")
                 if shutil.which(n)), None)
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="chromium is not installed (Debian: apt-get install -y chromium; "
    ".ci/run installs it); tools/check_site.py needs a real browser")

#: a 1 x 1 PNG
PIXEL = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQ"
                         "DwAEhQGAhKmMIQAAAABJRU5ErkJggg==")


def _checker():
    spec = importlib.util.spec_from_file_location("check_site", ROOT / "tools" / "check_site.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _site(folder: Path, *, broken: bool) -> Path:
    (folder / "sub").mkdir(parents=True)
    (folder / "pixel.png").write_bytes(PIXEL)
    (folder / "empty.png").write_bytes(b"")
    extra = ('<a href="missing.html">gone</a> <a href="sub/page.html#nowhere">no anchor</a>'
             '<img src="empty.png" alt="empty"> <span class="math">x^2</span>') if broken else ""
    (folder / "index.html").write_text(
        "<!DOCTYPE html><html><head><title>index</title></head><body>"
        '<a href="sub/page.html#here">page</a> <a href="https://example.org/">outside</a>'
        f'<img src="pixel.png" alt="pixel"> {extra}</body></html>')
    (folder / "sub" / "page.html").write_text(
        "<!DOCTYPE html><html><head><title>page</title></head><body>"
        '<h1 id="here">here</h1><a href="../index.html">back</a>'
        + ('<script>throw new Error("boom")</script>' if broken else "") + "</body></html>")
    return folder


def test_clean_site_passes(tmp_path):
    problems, counts = _checker().check_site(_site(tmp_path, broken=False), CHROMIUM)
    assert problems == []
    assert counts["pages"] == 2 and counts["images"] == 1 and counts["external links"] == 1
    assert counts["anchors"] == 1


def test_every_kind_of_breakage_is_found(tmp_path):
    site = _site(tmp_path, broken=True)
    problems, _ = _checker().check_site(site, CHROMIUM)
    text = "\n".join(problems)
    assert "broken link (no file missing.html)" in text
    assert "broken anchor #nowhere in sub/page.html" in text
    assert "empty image" in text and "empty.png" in text
    assert "1 equations, 0 typeset by MathJax" in text
    assert "sub/page.html: JavaScript exception: Error: boom" in text
    assert "pixel.png" not in text and "#here" not in text


def test_command_line_exit_status(tmp_path):
    checker = _checker()
    assert checker.main([str(_site(tmp_path / "good", broken=False))]) == 0
    assert checker.main([str(_site(tmp_path / "bad", broken=True))]) == 1
    assert checker.main([str(tmp_path / "nothing")]) == 2
