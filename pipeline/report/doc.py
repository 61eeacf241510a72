"""A tiny document model, rendered both as Markdown and as HTML.

Blocks: Heading, Para, Table, Figure, Code, Details (a collapsible group). Inline parts of a paragraph
or a table cell: plain text, :class:`Link` (to an anchor or a file) or :class:`Tag` (text with a CSS class,
e.g. a status). File targets are absolute Paths; each renderer makes them relative to where it writes.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class Link:
    text: str
    target: str | Path   # "#anchor" or an absolute file Path


@dataclass(frozen=True)
class Tag:
    text: str
    cls: str


Inline = str | Link | Tag
Cell = Inline | list[Inline]


@dataclass(frozen=True)
class Heading:
    level: int
    text: str
    anchor: str = ""


@dataclass(frozen=True)
class Para:
    parts: list[Inline]


@dataclass(frozen=True)
class Table:
    header: list[str]
    rows: list[list[Cell]]
    caption: str = ""


@dataclass(frozen=True)
class Figure:
    path: Path        # the PNG, absolute
    caption: str
    name: str         # where it goes beside the report, e.g. "figures/calibration/fig_4_10.png"


@dataclass(frozen=True)
class Code:
    text: str
    lang: str = ""


@dataclass(frozen=True)
class Details:
    summary: str
    blocks: list[Block] = field(default_factory=list)


Block = Heading | Para | Table | Figure | Code | Details


@dataclass
class Document:
    title: str
    blocks: list[Block] = field(default_factory=list)

    def add(self, *blocks: Block) -> None:
        self.blocks.extend(blocks)

    def figures(self) -> list[Figure]:
        """Every figure, also those inside Details."""
        found: list[Figure] = []

        def walk(blocks: list[Block]) -> None:
            for b in blocks:
                if isinstance(b, Figure):
                    found.append(b)
                elif isinstance(b, Details):
                    walk(b.blocks)

        walk(self.blocks)
        return found


def anchor(text: str) -> str:
    """An HTML id / Markdown anchor from a name: lower case, alphanumerics and dashes."""
    return "".join(c if c.isalnum() else "-" for c in text.lower()).strip("-")
