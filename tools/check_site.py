#!/usr/bin/env python3
"""Check the built documentation site in a real headless browser (`make docs` runs it).

Every HTML page of the site (default docs/_build/html) is opened from file:// in headless
Chromium, driven through the DevTools protocol over a pipe (--remote-debugging-pipe; no extra
Python package). The check fails, naming each problem, if

* a page does not load (navigation error, no title, a JavaScript exception, a local resource
  that fails to load: a stylesheet, script, font or image);
* a link points at a local file that does not exist, or outside the site, or at an anchor
  (#id) that the target page does not have;
* an image is empty (not loaded, naturalWidth or naturalHeight 0);
* a page with equations (``.math`` elements) was not typeset by MathJax, or MathJax reports
  an error.

External links (http, https, mailto) are counted, not followed: the check runs offline.
Usage: tools/check_site.py [SITE_DIR] [--chromium PATH]. Exit status 0 when the site is
clean, 1 with the list of problems, 2 when the site or the browser is missing.
"""

from __future__ import annotations

import argparse
import fcntl
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from urllib.parse import unquote, urldefrag, urlparse

#: run in each page once it has loaded: waits for MathJax and the images, then reports
PROBE = r"""
(async () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    await MathJax.startup.promise;
  }
  await Promise.all([...document.images].map(img => img.complete ? null :
    new Promise(done => { img.addEventListener('load', done);
                          img.addEventListener('error', done); })));
  const ids = [...document.querySelectorAll('[id]')].map(e => e.id)
    .concat([...document.querySelectorAll('a[name]')].map(e => e.getAttribute('name')));
  return {
    title: document.title,
    ids: ids,
    links: [...document.querySelectorAll('a[href]')].map(a => a.href),
    resources: [...document.querySelectorAll('link[href]')].map(l => l.href)
      .concat([...document.querySelectorAll('script[src]')].map(s => s.src)),
    images: [...document.images].map(i => ({src: i.src, complete: i.complete,
                                           width: i.naturalWidth, height: i.naturalHeight})),
    math: document.querySelectorAll('.math').length,
    typeset: document.querySelectorAll('mjx-container').length,
    math_errors: document.querySelectorAll('mjx-merror').length,
  };
})()
"""


class Browser:
    """Headless Chromium driven through the DevTools protocol on fds 3 (in) and 4 (out)."""

    def __init__(self, chromium: str, timeout: float = 60.0):
        self.timeout = timeout
        self._profile = tempfile.mkdtemp(prefix="granmix-check-site-")
        self._log = open(Path(self._profile) / "chromium.log", "wb")
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()

        def wire() -> None:  # in the child: the pipe ends become fds 3 and 4 (inheritable;
            # copied above 9 first, so that neither end is overwritten or kept close-on-exec)
            high_r = fcntl.fcntl(to_child_r, fcntl.F_DUPFD, 10)
            high_w = fcntl.fcntl(from_child_w, fcntl.F_DUPFD, 10)
            os.dup2(high_r, 3)
            os.dup2(high_w, 4)

        self.proc = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
             "--remote-debugging-pipe", "--allow-file-access-from-files", "--no-first-run",
             f"--user-data-dir={self._profile}", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self._log,
            close_fds=False, preexec_fn=wire)
        os.close(to_child_r)
        os.close(from_child_w)
        self._buffer = b""
        self._next_id = 0
        self.events: list[dict] = []
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target,
                                 flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Network"):
            self.call(f"{domain}.enable", session=True)

    def _send(self, message: dict) -> None:
        os.write(self._to_child, json.dumps(message).encode() + b"\0")

    def _receive(self, deadline: float) -> dict:
        while b"\0" not in self._buffer:
            if time.monotonic() > deadline:
                raise TimeoutError("no answer from chromium")
            chunk = os.read(self._from_child, 1 << 16)
            if not chunk:
                raise RuntimeError("chromium closed the DevTools pipe")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def call(self, method: str, session: bool = False, **params: object) -> dict:
        self._next_id += 1
        message: dict = {"id": self._next_id, "method": method, "params": params}
        if session:
            message["sessionId"] = self.session
        self._send(message)
        deadline = time.monotonic() + self.timeout
        while True:
            reply = self._receive(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method: str) -> None:
        deadline = time.monotonic() + self.timeout
        while not any(e.get("method") == method for e in self.events):
            self.events.append(self._receive(deadline))

    def open(self, url: str) -> tuple[str | None, dict | None, list[str]]:
        """Load url; return (navigation error, the probe's report, problems seen on the way)."""
        self.events.clear()
        nav = self.call("Page.navigate", session=True, url=url)
        if nav.get("errorText"):
            return nav["errorText"], None, []
        self.wait_for("Page.loadEventFired")
        result = self.call("Runtime.evaluate", session=True, expression=PROBE,
                           awaitPromise=True, returnByValue=True)
        requests = {e["params"]["requestId"]: e["params"]["request"]["url"] for e in self.events
                    if e.get("method") == "Network.requestWillBeSent"}
        problems = []
        if "exceptionDetails" in result:
            problems.append(f"the probe failed: {result['exceptionDetails'].get('text')}")
        for e in self.events:
            if e.get("method") == "Runtime.exceptionThrown":
                details = e["params"]["exceptionDetails"]
                text = details.get("exception", {}).get("description") or details.get("text")
                problems.append(f"JavaScript exception: {text}")
            elif e.get("method") == "Network.loadingFailed":
                url = requests.get(e["params"]["requestId"], "?")
                problems.append(f"a resource failed to load ({e['params'].get('errorText')}): "
                                f"{url}")
        return None, result.get("result", {}).get("value"), problems

    def close(self) -> None:
        try:
            self._send({"id": 0, "method": "Browser.close"})
            self.proc.wait(timeout=10)
        except Exception:
            self.proc.kill()
            self.proc.wait()
        finally:
            os.close(self._to_child)
            os.close(self._from_child)
            self._log.close()
            shutil.rmtree(self._profile, ignore_errors=True)


def local_path(url: str, root: Path) -> tuple[Path | None, str]:
    """(file, fragment) of a file:// url, or (None, '') for any other scheme."""
    base, fragment = urldefrag(url)
    parsed = urlparse(base)
    if parsed.scheme != "file":
        return None, ""
    return Path(unquote(parsed.path)), fragment


def check_site(root: Path, chromium: str) -> tuple[list[str], dict]:
    """All problems of the site at root, and counts of what was checked."""
    root = root.resolve()
    pages = sorted(p for p in root.rglob("*.html")
                   if p.is_file() and "_static" not in p.relative_to(root).parts)
    problems: list[str] = []
    reports: dict[Path, dict] = {}
    browser = Browser(chromium)
    try:
        for page in pages:
            name = page.relative_to(root)
            error, report, seen = browser.open(page.as_uri())
            if error:
                problems.append(f"{name}: does not load ({error})")
                continue
            if not isinstance(report, dict) or "title" not in report:
                problems.append(f"{name}: the page's report is missing ({report!r:.200}; {seen})")
                continue
            if not report["title"]:
                problems.append(f"{name}: loaded without a title")
                continue
            problems += [f"{name}: {p}" for p in seen]
            reports[page] = report
    finally:
        browser.close()
    counts = {"pages": len(pages), "links": 0, "external links": 0, "anchors": 0,
              "images": 0, "pages with equations": 0, "equations typeset": 0}
    for page, report in reports.items():
        name = page.relative_to(root)
        for url in report["links"] + report["resources"]:
            target, fragment = local_path(url, root)
            if target is None:
                counts["external links"] += 1
                continue
            counts["links"] += 1
            if not target.is_relative_to(root):
                problems.append(f"{name}: link outside the site: {url}")
            elif not target.is_file():
                problems.append(f"{name}: broken link (no file {target.relative_to(root)}): {url}")
            elif fragment and target.suffix == ".html":
                counts["anchors"] += 1
                ids = reports[target]["ids"] if target in reports else None
                if ids is not None and unquote(fragment) not in ids:
                    problems.append(f"{name}: broken anchor #{fragment} in "
                                    f"{target.relative_to(root)}")
        for image in report["images"]:
            counts["images"] += 1
            if not (image["complete"] and image["width"] > 0 and image["height"] > 0):
                problems.append(f"{name}: empty image {image['src']}")
        if report["math"]:
            counts["pages with equations"] += 1
            counts["equations typeset"] += report["typeset"]
            if report["typeset"] < report["math"]:
                problems.append(f"{name}: {report['math']} equations, {report['typeset']} "
                                "typeset by MathJax")
            if report["math_errors"]:
                problems.append(f"{name}: {report['math_errors']} MathJax errors")
    return problems, counts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("site", nargs="?", default="docs/_build/html", type=Path)
    parser.add_argument("--chromium", default=None)
    args = parser.parse_args(argv)
    chromium = args.chromium or next(
        (p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p),
        None)
    if chromium is None:
        print("check_site: no chromium found (Debian: apt-get install -y chromium)",
              file=sys.stderr)
        return 2
    if not (args.site / "index.html").is_file():
        print(f"check_site: no site at {args.site} (build it with make docs)", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    problems, counts = check_site(args.site, chromium)
    summary = ", ".join(f"{v} {k}" for k, v in counts.items())
    if problems:
        print(f"check_site: {len(problems)} problem(s) in {args.site}:", file=sys.stderr)
        for p in problems:
            print(f"  {p}", file=sys.stderr)
        print(f"checked {summary}", file=sys.stderr)
        return 1
    print(f"check_site: {args.site} is clean in headless Chromium: {summary} "
          f"({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
