"""Render a generated page in headless Chromium: which images loaded, which links resolve; a screenshot."""
from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

CHECK = """<script>
window.addEventListener("load", () => {
  const here = location.href.split("#")[0];
  const images = [...document.images].map(i => ({src: i.getAttribute("src").slice(0, 60),
                                                 ok: i.complete && i.naturalWidth > 0}));
  const links = [...document.links].map(a => {
    const [base, hash] = a.href.split("#");
    return {href: a.getAttribute("href"), url: base, same_page: base === here,
            anchor_ok: base !== here || !hash || document.getElementById(decodeURIComponent(hash)) !== null};
  });
  const pre = document.createElement("pre");
  pre.id = "browser-check";
  pre.textContent = JSON.stringify({images, links});
  document.body.appendChild(pre);
});
</script>"""
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--hide-scrollbars"]


def chromium() -> str:
    """The Chromium binary, or skip the test with how to get it."""
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("headless Chromium not found: install Debian's package (apt-get install -y chromium); "
                    ".ci/run installs it")
    return exe


def _run(args: list[str], profile: Path) -> str:
    proc = subprocess.run([chromium(), *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


def check_page(page: Path, screenshot: Path, profile: Path) -> list[str]:
    """Open ``page`` in Chromium; return what is broken (images not loaded, links to nothing).

    Saves a full-width screenshot of the page to ``screenshot``.
    """
    page = page.resolve()
    probe = page.with_name("_browser_check.html")
    probe.write_text(page.read_text().replace("</body>", CHECK + "\n</body>"))
    try:
        dom = _run(["--dump-dom", probe.as_uri()], profile)
    finally:
        probe.unlink()
    m = re.search(r'<pre id="browser-check">(.*?)</pre>', dom, re.S)
    assert m, f"the page did not finish loading in Chromium:\n{dom[-1000:]}"
    result = json.loads(html.unescape(m.group(1)))
    bad = [f"image {i['src']} did not load" for i in result["images"] if not i["ok"]]
    for link in result["links"]:
        url = urlparse(link["url"])
        if not link["anchor_ok"]:
            bad.append(f"link {link['href']}: no such anchor")
        elif link["same_page"]:
            continue
        elif url.scheme != "file":
            bad.append(f"link {link['href']}: not a local file (the report must work offline)")
        elif not Path(unquote(url.path)).exists():
            bad.append(f"link {link['href']}: {unquote(url.path)} does not exist")
    _run([f"--screenshot={screenshot}", "--window-size=1280,2400", page.as_uri()], profile)
    assert screenshot.is_file() and screenshot.read_bytes()[:4] == b"\x89PNG", "no screenshot written"
    if not result["images"]:
        bad.append("no image on the page")
    return bad
