"""Static check of a generated page: every <img src> and <a href> points at something that exists."""
from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse


class _Refs(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.links: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "img":
            self.images.append(a.get("src", ""))
        if tag == "a" and "href" in a:
            self.links.append(a["href"])


def broken_refs(page: Path) -> list[str]:
    """The image sources and link targets of ``page`` that do not resolve (relative to the page)."""
    refs = _Refs()
    refs.feed(page.read_text())
    bad = []
    for src in refs.images:
        if not src.startswith("data:image/png;base64,") and not (page.parent / unquote(src)).is_file():
            bad.append(f"img {src}")
    for href in refs.links:
        url = urlparse(href)
        if url.scheme:  # the report is self-contained: no network, no absolute URLs
            bad.append(f"a {href} (absolute URL)")
        elif href.startswith("#"):
            if href[1:] not in refs.ids:
                bad.append(f"a {href} (no such id)")
        elif not (page.parent / unquote(url.path)).exists():
            bad.append(f"a {href}")
    return bad
