"""Render a :class:`~pipeline.report.doc.Document` as GitHub-flavoured Markdown."""
from __future__ import annotations

import os
from pathlib import Path

from pipeline.report.doc import Block, Cell, Code, Details, Document, Figure, Heading, Inline, Link, Para, Table, Tag


def href(target: str | Path, out_dir: Path) -> str:
    """An anchor as is; a file as a path relative to the report's directory (POSIX separators)."""
    if isinstance(target, str):
        return target
    return Path(os.path.relpath(target, out_dir)).as_posix()


def _escape(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _inline(part: Inline, out_dir: Path) -> str:
    if isinstance(part, Link):
        return f"[{_escape(part.text)}](<{href(part.target, out_dir)}>)"
    if isinstance(part, Tag):
        return f"**{_escape(part.text)}**" if part.cls in ("bad", "warn") else _escape(part.text)
    return _escape(part)


def _cell(cell: Cell, out_dir: Path) -> str:
    parts = cell if isinstance(cell, list) else [cell]
    return "".join(_inline(p, out_dir) for p in parts)


def _block(b: Block, out_dir: Path) -> list[str]:
    if isinstance(b, Heading):
        return ([f'<a id="{b.anchor}"></a>', ""] if b.anchor else []) + [f"{'#' * b.level} {b.text}", ""]
    if isinstance(b, Para):
        return ["".join(_inline(p, out_dir) for p in b.parts), ""]
    if isinstance(b, Table):
        lines = [f"*{_escape(b.caption)}*", ""] if b.caption else []
        lines.append("| " + " | ".join(_escape(h) for h in b.header) + " |")
        lines.append("|" + "|".join("---" for _ in b.header) + "|")
        lines += ["| " + " | ".join(_cell(c, out_dir) for c in row) + " |" for row in b.rows]
        return lines + [""]
    if isinstance(b, Figure):
        return [f"![{_escape(b.caption)}](<{b.name}>)", "", f"*{b.caption}*", ""]
    if isinstance(b, Code):
        return [f"```{b.lang}", b.text.rstrip("\n"), "```", ""]
    if isinstance(b, Details):
        lines = ["<details>", f"<summary>{b.summary}</summary>", ""]
        for inner in b.blocks:
            lines += _block(inner, out_dir)
        return lines + ["</details>", ""]
    raise TypeError(f"unknown block {type(b).__name__}")


def render(doc: Document, out_dir: Path) -> str:
    lines = [f"# {doc.title}", ""]
    for b in doc.blocks:
        lines += _block(b, out_dir)
    return "\n".join(lines).rstrip("\n") + "\n"
